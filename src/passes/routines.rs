//! Routines: how each quadric's routine is formed and what else the shader
//! computes per object, decided here so codegen only formats.
//!
//! - The principal frame: General and AxisAligned quadrics are traced in
//!   their principal frame (centred, and rotated for General, in f64) when
//!   roots are stable, the forms were classified, and the frame pays from
//!   the eye ([`super::principal::pays_from`]).
//! - Inside tests: with nested dielectrics, the ior outside a dielectric
//!   depends on which other dielectrics contain the point, so each
//!   dielectric object gets an inside test (and its quadrics a value).
//! - The Newton set: with `--newton`, the quadrics without a closed-form
//!   special case (AxisAligned, General) get a Newton step on their hits.

use super::principal::{Principal, pays_from, principal};
use super::{Form, Numerics, PassEntry, Roots};
use crate::ir;

/// What the routines pass decided.
pub(super) struct Routines {
    pub principal: Vec<Vec<Option<Principal>>>,
    pub inside_tests: Vec<bool>,
    pub refined: Vec<usize>,
}

pub(super) fn decide(
    module: &ir::Module,
    forms: &[Vec<Form>],
    features: &super::Features,
    classified: bool,
    numerics: &Numerics,
    log: &mut Vec<PassEntry>,
) -> Routines {
    let mut refined = Vec::new();
    let principal = (module.objects.iter().zip(forms).zip(module.quadric_ids()))
        .map(|((object, forms), ids)| {
            (object.quadrics.iter().zip(forms).zip(ids))
                .map(|((q, form), id)| {
                    let quadratic = matches!(form, Form::AxisAligned | Form::General);
                    if quadratic && numerics.newton {
                        refined.push(id);
                    }
                    let centred = quadratic
                        && classified
                        && numerics.roots == Roots::Stable
                        && pays_from(&q.coeffs, module.camera.eye);
                    if quadratic && classified && numerics.roots == Roots::Stable {
                        log.push(PassEntry {
                            pass: "routines",
                            subject: format!("q{id} ({} of \"{}\")", q.source, object.name),
                            decision: if centred {
                                "principal frame, centred in f64".into()
                            } else {
                                "frame origin: the eye is close to a surface large against its distance".into()
                            },
                        });
                    }
                    centred.then(|| principal(&q.coeffs, *form == Form::AxisAligned))
                })
                .collect()
        })
        .collect();
    let inside_tests = module
        .objects
        .iter()
        .map(|o| {
            let media = features.nested_dielectrics || features.has(crate::terms::Term::Absorption);
            media && module.materials[o.material].terms.ior.is_some()
        })
        .collect();
    Routines { principal, inside_tests, refined }
}
