//! The specialisation passes, checked on the naga module the GPU runs (not
//! on names alone), and the images they produce against the unspecialised form.

mod common;

use naga::{Expression, MathFunction, Module, Statement};
use quadray::CompileOptions;
use quadray::passes::PassOptions;

fn compile(scene: &str, passes: PassOptions) -> quadray::Compiled {
    let path = format!("{}/scenes/{scene}", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(path).unwrap();
    let options = CompileOptions { width: Some(160), height: Some(120), passes, ..Default::default() };
    quadray::compile_source(&source, scene, &options).unwrap()
}

fn uses_math(module: &Module, wanted: MathFunction) -> bool {
    let functions = module.functions.iter().map(|(_, f)| f).chain(module.entry_points.iter().map(|e| &e.function));
    functions.into_iter().any(|f| f.expressions.iter().any(|(_, e)| matches!(e, Expression::Math { fun, .. } if *fun == wanted)))
}

/// How many call statements in the module target each function.
fn call_counts(module: &Module) -> std::collections::HashMap<naga::Handle<naga::Function>, usize> {
    fn walk(block: &naga::Block, counts: &mut std::collections::HashMap<naga::Handle<naga::Function>, usize>) {
        for statement in block.iter() {
            match statement {
                Statement::Call { function, .. } => *counts.entry(*function).or_default() += 1,
                Statement::Block(b) => walk(b, counts),
                Statement::If { accept, reject, .. } => {
                    walk(accept, counts);
                    walk(reject, counts);
                }
                Statement::Switch { cases, .. } => cases.iter().for_each(|c| walk(&c.body, counts)),
                Statement::Loop { body, continuing, .. } => {
                    walk(body, counts);
                    walk(continuing, counts);
                }
                _ => {}
            }
        }
    }
    let mut counts = std::collections::HashMap::new();
    for (_, f) in module.functions.iter() {
        walk(&f.body, &mut counts);
    }
    for e in &module.entry_points {
        walk(&e.function.body, &mut counts);
    }
    counts
}

/// The functions `function` calls.
fn callees(function: &naga::Function) -> std::collections::HashSet<naga::Handle<naga::Function>> {
    fn collect(block: &naga::Block, set: &mut std::collections::HashSet<naga::Handle<naga::Function>>) {
        for s in block.iter() {
            match s {
                Statement::Call { function, .. } => {
                    set.insert(*function);
                }
                Statement::Block(b) => collect(b, set),
                Statement::If { accept, reject, .. } => {
                    collect(accept, set);
                    collect(reject, set);
                }
                Statement::Switch { cases, .. } => cases.iter().for_each(|c| collect(&c.body, set)),
                Statement::Loop { body, continuing, .. } => {
                    collect(body, set);
                    collect(continuing, set);
                }
                _ => {}
            }
        }
    }
    let mut set = std::collections::HashSet::new();
    collect(&function.body, &mut set);
    set
}

/// The nearest-hit search, found by its name, checked by its shape: it
/// calls one routine per object.
fn nearest_hit(compiled: &quadray::Compiled) -> naga::Handle<naga::Function> {
    let module = &compiled.validated.module;
    let (handle, function) =
        module.functions.iter().find(|(_, f)| f.name.as_deref() == Some("intersect_scene")).expect("intersect_scene");
    assert_eq!(callees(function).len(), compiled.ir.objects.len());
    handle
}

/// The number of trace levels: the functions that call the nearest-hit search.
fn trace_levels(compiled: &quadray::Compiled) -> usize {
    let nearest = nearest_hit(compiled);
    compiled.validated.module.functions.iter().filter(|(_, f)| callees(f).contains(&nearest)).count()
}

/// How often the object routines are called, at most.
fn object_routine_calls(compiled: &quadray::Compiled) -> usize {
    let module = &compiled.validated.module;
    let routines = callees(&module.functions[nearest_hit(compiled)]);
    let calls = call_counts(module);
    routines.iter().map(|h| calls.get(h).copied().unwrap_or(0)).max().unwrap_or(0)
}

#[test]
fn diffuse_only_scene_has_no_reflection_and_one_trace_level() {
    let compiled = compile("diffuse_only.ron", PassOptions::default());
    let module = &compiled.validated.module;
    assert!(!uses_math(module, MathFunction::Reflect), "a reflect() survived");
    assert!(!uses_math(module, MathFunction::Refract), "a refract() survived");
    assert_eq!(trace_levels(&compiled), 1);

    let general = compile("diffuse_only.ron", PassOptions::none());
    let module = &general.validated.module;
    assert!(uses_math(module, MathFunction::Reflect) && uses_math(module, MathFunction::Refract));
    assert_eq!(trace_levels(&general), general.ir.max_bounces as usize + 1);
}

#[test]
fn a_scene_without_lights_traces_no_shadow_ray() {
    // Each object routine is called from the nearest-hit search only; with
    // lights, the shadow test calls it too.
    let dark = compile("no_lights.ron", PassOptions::default());
    assert_eq!(object_routine_calls(&dark), 1, "an object routine is called twice: a shadow ray is traced");
    assert!(!uses_math(&dark.validated.module, MathFunction::Pow), "the specular term survived");

    let general = compile("no_lights.ron", PassOptions::none());
    assert_eq!(object_routine_calls(&general), 2, "the unspecialised form traces shadow rays");
    assert!(uses_math(&general.validated.module, MathFunction::Pow));
}

#[test]
fn every_scene_keeps_its_features_and_the_general_form_has_all() {
    for path in common::scene_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let special = compile(&name, PassOptions::default());
        let general = compile(&name, PassOptions::none());
        let f = special.ir.features();
        let bounces = special.ir.max_bounces > 0;
        assert_eq!(uses_math(&special.validated.module, MathFunction::Reflect), f.mirror || f.dielectric, "{name}");
        assert_eq!(uses_math(&special.validated.module, MathFunction::Refract), f.dielectric, "{name}");
        assert_eq!(uses_math(&general.validated.module, MathFunction::Refract), bounces, "{name}");
        assert_eq!(trace_levels(&general), general.ir.max_bounces as usize + 1, "{name}");
    }
}

/// Each pass alone, and all of them, give the image of the unspecialised
/// form within the accuracy threshold, or a picture closer to the f64
/// reference than it (the slab and sphere routines are better conditioned
/// than the general form, e.g. for the thin mirrors of mirrors.ron).
#[test]
fn passes_do_not_change_the_picture() {
    let Some(gpu) = common::gpu() else { return };
    let each = [
        ("all", PassOptions::default()),
        ("classify", PassOptions { classify: true, ..PassOptions::none() }),
        ("bounds", PassOptions { bounds: true, ..PassOptions::none() }),
        ("prune", PassOptions { prune: true, ..PassOptions::none() }),
    ];
    let rmse = |a: &quadray::image_io::FloatImage, b: &quadray::image_io::FloatImage| {
        quadray::metrics::compare_rgba8(&a.to_srgb8(), &b.to_srgb8()).unwrap().rmse
    };
    for path in common::scene_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let general = compile(&name, PassOptions::none());
        let truth = quadray::reference::render(&general.ir, &Default::default());
        let unspecialised = quadray::render(gpu, &general, Default::default()).unwrap();
        let general_error = rmse(&unspecialised, &truth);
        for (pass, options) in each {
            let image = quadray::render(gpu, &compile(&name, options), Default::default()).unwrap();
            let (apart, error) = (rmse(&image, &unspecialised), rmse(&image, &truth));
            eprintln!(
                "{name:<20} {pass:<9} RMSE {:.3}/255 against --no-specialize; against the reference {:.3}/255 (unspecialised {:.3}/255)",
                apart * 255.0,
                error * 255.0,
                general_error * 255.0
            );
            assert!(apart <= 1.0 / 255.0 || error <= general_error, "{name} with {pass}: RMSE {:.3}/255", apart * 255.0);
        }
    }
}
