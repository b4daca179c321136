//! Random valid scenes (every shape kind, random transforms, mirrors,
//! glass, textures, lights; tests/common/random.rs) rendered on the GPU and
//! by the f64 reference at 48×36 with 4 samples, compared: the primary-hit
//! ids and the 8-bit colour. The catalogue's thresholds do not apply to
//! random quadrics, whose silhouettes graze the pixel centres and whose
//! reflections chain; the bounds below were set from measurement (see each).
//! Seeds are fixed, so a failure repeats.

mod common;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use quadray::{Aov, CompileOptions};

/// Largest share of pixels whose primary-hit object differs: 5 of the
/// 1,728 (measured on lavapipe: no id differed in any of 576 pictures with
/// something in them, the 64 here and 512 more of other seeds).
const MAX_ID_MISMATCH: f64 = 5.0 / 1728.0;
/// Largest colour RMSE, in [0, 1] units of 8-bit sRGB (measured: at most
/// 1.38/255 over the 64 here, 2.82/255 over the 576; margin about 1.4×).
const MAX_RMSE: f64 = 4.0 / 255.0;

/// (id mismatch, RMSE, share of pixels whose primary ray hits an object).
fn compare(scene: &quadray::scene::Scene) -> Result<(f64, f64, f64), String> {
    let Some(gpu) = common::gpu() else { return Ok((0.0, 0.0, 0.0)) };
    let options = CompileOptions { width: Some(48), height: Some(36), samples: Some(4), ..Default::default() };
    let color = quadray::compile(scene, &options).map_err(|e| e.report())?;
    let ids = quadray::compile(scene, &CompileOptions { aov: Some(Aov::Id), ..options }).map_err(|e| e.report())?;
    let gpu_color = match quadray::render(gpu, &color, Default::default()) {
        Ok(image) => image,
        // A tree past the driver's budget is reported, not drawn: nothing to compare.
        Err(quadray::Error::RaysCut { .. }) => return Ok((0.0, 0.0, 0.0)),
        Err(e) => return Err(e.report()),
    };
    let gpu_ids: Vec<f32> = quadray::render(gpu, &ids, Default::default())
        .map_err(|e| e.report())?
        .pixels
        .chunks(4)
        .map(|p| p[0])
        .collect();
    let cpu_color = quadray::reference::render(&color.ir, &Default::default());
    let cpu_ids = quadray::reference::render_aov(&color.ir, Aov::Id).data;
    if gpu_color.non_finite() > 0 {
        return Err(format!("{} non-finite values on the GPU", gpu_color.non_finite()));
    }
    let mismatch = quadray::metrics::id_mismatch(&gpu_ids, &cpu_ids);
    let c = quadray::metrics::compare_rgba8(&gpu_color.to_srgb8(), &cpu_color.to_srgb8())?;
    let hits = cpu_ids.iter().filter(|id| **id != 0.0).count() as f64 / cpu_ids.len() as f64;
    Ok((mismatch, c.rmse, hits))
}

/// One random scene: skipped when its picture is (nearly) empty, else
/// within the bounds.
fn check(scene: &quadray::scene::Scene) -> Result<(), TestCaseError> {
    let (mismatch, rmse, hits) = compare(scene).map_err(TestCaseError::fail)?;
    // Most random intersections of shapes are empty or off screen; only
    // pictures with something in them count.
    prop_assume!(hits >= 0.05, "{:.1}% of the pixels hit an object", hits * 100.0);
    eprintln!("hits {:.0}%, id mismatch {:.3}%, RMSE {:.2}/255", hits * 100.0, mismatch * 100.0, rmse * 255.0);
    prop_assert!(
        mismatch <= MAX_ID_MISMATCH,
        "id mismatch {:.3}% over {:.3}%",
        mismatch * 100.0,
        MAX_ID_MISMATCH * 100.0
    );
    prop_assert!(rmse <= MAX_RMSE, "RMSE {:.2}/255 over {:.2}/255", rmse * 255.0, MAX_RMSE * 255.0);
    Ok(())
}

fn config(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig { cases, failure_persistence: None, rng_seed: RngSeed::Fixed(seed), ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config(64, 0x7175_6164_7261_7921))]

    #[test]
    fn random_scenes_agree_with_the_reference(scene in common::random::valid_scene()) {
        check(&scene)?;
    }
}

proptest! {
    #![proptest_config(config(256, 0x6469_6666_6572_656e))]

    /// The same with four times the scenes, other seeds: the release tier.
    #[test]
    #[ignore]
    fn many_random_scenes_agree_with_the_reference(scene in common::random::valid_scene()) {
        check(&scene)?;
    }
}

/// Points inside an object lie inside the boxes found for it
/// (`passes::object_box`, which the table's hierarchy uses, and the wider
/// `passes::world_box` of a literal object's box test): for each boxed
/// object of a random scene, rotations and uneven scales included, 20,000
/// points around the box (out to twice its size and a unit beyond) and
/// 20,000 in a cube of side 40. An object built of parts (§2.3) holds the
/// points of its parts, by the reference's inside test.
fn boxes_hold_interiors(scene: &quadray::scene::Scene) -> Result<usize, TestCaseError> {
    let module = quadray::lower::lower(scene).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
    let boxes: Vec<_> = module
        .objects
        .iter()
        .flat_map(|o| [quadray::passes::object_box(o), quadray::passes::world_box(o)].map(|b| (o, b)))
        .collect();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut unit = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    for (object, bounds) in &boxes {
        let Some(b) = bounds else { continue };
        let (lo, hi) = (glam::DVec3::from_array(b.min), glam::DVec3::from_array(b.max));
        let (mid, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        let slack = 1e-9 * (1.0 + lo.abs().max(hi.abs()).max_element());
        for i in 0..40_000 {
            let r = glam::DVec3::new(unit(), unit(), unit()) * 2.0 - 1.0;
            let p = if i % 2 == 0 { mid + r * (half * 2.0 + 1.0) } else { r * 20.0 };
            if quadray::reference::contains_point(object, p) {
                checked += 1;
                let outside = (p - lo).min_element() < -slack || (hi - p).min_element() < -slack;
                prop_assert!(
                    !outside,
                    "object {:?}: {p} is inside it but outside its box {lo}..{hi}; {:#?}",
                    object.name,
                    object.quadrics
                );
            }
        }
    }
    Ok(checked)
}

proptest! {
    #![proptest_config(config(64, 0x626f_7865_735f_6f6b))]

    #[test]
    fn bounding_boxes_hold_every_sampled_interior_point(scene in common::random::valid_scene()) {
        let checked = boxes_hold_interiors(&scene)?;
        eprintln!("interior points checked: {checked}");
    }
}
