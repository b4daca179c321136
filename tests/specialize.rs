//! The specialisation passes, checked on the naga module the GPU runs (not
//! on names alone), and the images they produce against the unspecialised form.

mod common;

use naga::{Expression, MathFunction, Module, Statement};
use quadray::CompileOptions;
use quadray::passes::PassOptions;
use quadray::terms::Term;

/// Compiles with the unrolled kernel, whose one function per trace level
/// shows what prune left (tests/kernel.rs covers the looped form).
fn compile(scene: &str, passes: PassOptions) -> quadray::Compiled {
    let passes = PassOptions { kernel: quadray::passes::KernelChoice::Unrolled, ..passes };
    let path = format!("{}/scenes/{scene}", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(path).unwrap();
    let options = CompileOptions { width: Some(160), height: Some(120), passes, ..Default::default() };
    quadray::compile_source(&source, scene, &options).unwrap()
}

fn uses_math(module: &Module, wanted: MathFunction) -> bool {
    let functions = module.functions.iter().map(|(_, f)| f).chain(module.entry_points.iter().map(|e| &e.function));
    functions
        .into_iter()
        .any(|f| f.expressions.iter().any(|(_, e)| matches!(e, Expression::Math { fun, .. } if *fun == wanted)))
}

/// Calls `visit` for every call statement in `block`, nested blocks included.
fn for_each_call(block: &naga::Block, visit: &mut dyn FnMut(naga::Handle<naga::Function>)) {
    for statement in block.iter() {
        match statement {
            Statement::Call { function, .. } => visit(*function),
            Statement::Block(b) => for_each_call(b, visit),
            Statement::If { accept, reject, .. } => {
                for_each_call(accept, visit);
                for_each_call(reject, visit);
            }
            Statement::Switch { cases, .. } => cases.iter().for_each(|c| for_each_call(&c.body, visit)),
            Statement::Loop { body, continuing, .. } => {
                for_each_call(body, visit);
                for_each_call(continuing, visit);
            }
            _ => {}
        }
    }
}

/// How many call statements in the module target each function.
fn call_counts(module: &Module) -> std::collections::HashMap<naga::Handle<naga::Function>, usize> {
    let mut counts = std::collections::HashMap::new();
    let bodies =
        module.functions.iter().map(|(_, f)| &f.body).chain(module.entry_points.iter().map(|e| &e.function.body));
    for body in bodies {
        for_each_call(body, &mut |f| *counts.entry(f).or_default() += 1);
    }
    counts
}

/// The functions `function` calls.
fn callees(function: &naga::Function) -> std::collections::HashSet<naga::Handle<naga::Function>> {
    let mut set = std::collections::HashSet::new();
    for_each_call(&function.body, &mut |f| {
        set.insert(f);
    });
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
    for (name, _) in common::scenes() {
        let special = compile(&name, PassOptions::default());
        let general = compile(&name, PassOptions::none());
        let f = quadray::passes::features_used(&special.ir);
        let bounces = special.ir.max_bounces > 0;
        assert_eq!(
            uses_math(&special.validated.module, MathFunction::Reflect),
            f.has(Term::Mirror) || f.has(Term::Dielectric),
            "{name}"
        );
        assert_eq!(uses_math(&special.validated.module, MathFunction::Refract), f.has(Term::Dielectric), "{name}");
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
    for (name, _) in common::scenes() {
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
            assert!(
                apart <= 1.0 / 255.0 || error <= general_error,
                "{name} with {pass}: RMSE {:.3}/255",
                apart * 255.0
            );
        }
    }
}

/// Depth levels are functions, one per level: code size grows by the same
/// amount per level, up to the limit of max_bounces.
#[test]
fn code_size_is_linear_in_depth() {
    let path = format!("{}/scenes/showcase.ron", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(path).unwrap();
    let size = |bounces: u32| {
        let options = CompileOptions { bounces: Some(bounces), ..Default::default() };
        let compiled = quadray::compile_source(&source, "showcase.ron", &options).unwrap();
        let module = &compiled.validated.module;
        let expressions: usize = module.functions.iter().map(|(_, f)| f.expressions.len()).sum();
        (compiled.shader.wgsl.lines().count(), expressions)
    };
    let limit = quadray::lower::MAX_BOUNCES;
    let (a, b, c) = (size(limit / 4), size(limit / 2), size(limit));
    assert_eq!(c.0 - b.0, 2 * (b.0 - a.0), "WGSL lines: {a:?} {b:?} {c:?}");
    assert_eq!(c.1 - b.1, 2 * (b.1 - a.1), "naga expressions: {a:?} {b:?} {c:?}");
}

/// Cases of every `switch` in one function of the module, default included.
fn switch_cases(module: &Module, name: &str) -> usize {
    fn count(block: &naga::Block) -> usize {
        block
            .iter()
            .map(|s| match s {
                Statement::Switch { cases, .. } => cases.len() + cases.iter().map(|c| count(&c.body)).sum::<usize>(),
                Statement::Block(b) => count(b),
                Statement::If { accept, reject, .. } => count(accept) + count(reject),
                Statement::Loop { body, continuing, .. } => count(body) + count(continuing),
                _ => 0,
            })
            .sum()
    }
    let (_, f) = module.functions.iter().find(|(_, f)| f.name.as_deref() == Some(name)).expect(name);
    count(&f.body)
}

/// The cost model's count of shading cases is the emitted shader's, nested
/// dielectrics included (glass.ron has three; every dielectric used to get a
/// case of its own), and the index outside a dielectric is one function
/// testing each dielectric once.
#[test]
fn the_cost_model_counts_the_shading_cases_the_shader_has() {
    for (name, _) in common::scenes() {
        let compiled = compile(&name, PassOptions::default());
        let module = &compiled.validated.module;
        let materials = compiled.ir.materials.len();
        if compiled.ir.objects.is_empty() {
            continue;
        }
        assert_eq!(compiled.spec.shading.cases.len(), materials, "{name}: one case per material used");
        assert_eq!(switch_cases(module, "surface_at"), materials, "{name}");
        let outside =
            module.functions.iter().filter(|(_, f)| f.name.as_deref().is_some_and(|n| n.contains("outside_ior")));
        let dielectrics = compiled.ir.objects.iter().filter(|o| compiled.ir.materials[o.material].terms.ior.is_some());
        let features = quadray::passes::features_used(&compiled.ir);
        let nested = features.nested_dielectrics;
        assert_eq!(outside.count(), usize::from(nested), "{name}");
        // Absorption's medium search tests the same interiors (§4.3).
        let tested = nested || features.has(quadray::terms::Term::Absorption);
        assert_eq!(compiled.spec.shading.nested.len(), if tested { dielectrics.count() } else { 0 }, "{name}");
    }
}

/// `inspect` words each quadric's routine exactly as the comment above its
/// routine in the WGSL does, on every catalogue scene: one description, in
/// the passes, read by both.
#[test]
fn inspect_describes_each_routine_as_its_wgsl_comment_does() {
    let mut centred = 0;
    for (name, _) in common::scenes() {
        let compiled = compile(&name, PassOptions::default());
        let report = quadray::inspect::report(&compiled, None, &name);
        let wgsl = &compiled.shader.wgsl;
        for object in &report.objects {
            for q in &object.quadrics {
                let comment = (wgsl.lines())
                    .find(|l| l.starts_with(&format!("// {}: shape", q.function)))
                    .or_else(|| wgsl.contains("QR_TABLE").then_some(""))
                    .unwrap_or_else(|| panic!("{name}: no comment for {}", q.function));
                if !comment.is_empty() {
                    assert!(
                        comment.ends_with(&format!("; {}", q.routine)),
                        "{name}: {comment:?} against {:?}",
                        q.routine
                    );
                }
                centred += usize::from(q.routine.contains("centred"));
            }
        }
    }
    assert!(centred > 0, "no catalogue quadric is traced in its centred frame");
}
