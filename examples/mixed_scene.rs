//! Writes a scene of N distinct objects (`quadray::bench::mixed_scene`):
//! every shape kind, each object with its own rotation and scale, moved by
//! an offset if one is given.
//!
//! `cargo run --release --example mixed_scene -- N [SEED [X Y Z]] > mixed.ron`

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let n = args.first().map_or(400, |&v| v as usize);
    let seed = args.get(1).map_or(1, |&v| v as u64);
    let offset = if args.len() >= 5 { [args[2], args[3], args[4]] } else { [0.0; 3] };
    print!("{}", quadray::bench::mixed_scene_at(n, seed, offset));
}
