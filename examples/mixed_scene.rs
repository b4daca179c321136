//! Writes a scene of N distinct objects (`quadray::bench::mixed_scene`):
//! every shape kind, each object with its own rotation and scale.
//!
//! `cargo run --release --example mixed_scene -- N [SEED] > mixed.ron`

fn main() {
    let mut args = std::env::args().skip(1);
    let n = args.next().and_then(|a| a.parse().ok()).unwrap_or(400);
    let seed = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    print!("{}", quadray::bench::mixed_scene(n, seed));
}
