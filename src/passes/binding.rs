//! Binding: whether each value of the scene is baked into the shader as a
//! literal or read at run time from a row of the `qr_values` uniform.
//!
//! The job decides, from what it varies:
//! - a still render ([`Job::Still`]) bakes every value;
//! - the draft of `quadray watch` ([`Job::Draft`]) makes the values an edit
//!   most often changes live: colours, material factors, lights, ambient,
//!   background and the camera's axes;
//! - a moving camera ([`Job::Camera`]) makes the camera live and, since the
//!   eye is the origin of the tracing frame, every position measured from
//!   it: the quadrics' centres, offsets and constants, the boxes, the
//!   lights' positions and the textures' phases. What a move of the eye
//!   leaves alone (a quadric's quadratic part, a slab's normal, a sphere's
//!   radius, a material) stays baked.
//!
//! A live value is printed from the same template site as a baked one
//! (codegen's `Live`), so one source gives every variant. The host forms
//! the rows in f64, in the frame's own eye-centred tracing frame, by the
//! same lowering a baked compile runs ([`crate::Compiled::rebind`]): the
//! shader never adds a large offset in f32, so a live value is as exact
//! as a baked one.

use super::PassEntry;

/// What a render varies, which decides each value's binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Job {
    /// One picture: every value baked (the fastest frame).
    #[default]
    Still,
    /// `quadray watch`'s draft: the often-edited values live, so an edit of
    /// only those reaches the page without a compile.
    Draft,
    /// A camera that moves (an orbit, the page's drag): the camera and every
    /// position measured from the eye live.
    Camera,
}

/// A kind of value the shader reads: the unit of the binding decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ValueKind {
    /// A material's colour, a texture's two colours and its mean.
    Colour,
    /// The material factors a draft may change (diffuse, specular, ...;
    /// [`crate::terms::Live`]).
    Factor,
    /// A light's colour.
    LightColour,
    /// Where a light is: a position, a cell's corner (measured from the eye).
    LightPlace,
    /// The direction to a directional light, which a move of the eye leaves
    /// alone.
    LightDirection,
    /// The ambient light and the background.
    Sky,
    /// The camera's forward, right and up axes, scaled to the view, and the
    /// ray cones' spread.
    CameraAxes,
    /// Positions measured from the eye ("positions from the eye" in
    /// `inspect`): a quadric's centre, offset, linear
    /// part and constant, an object's box, a texture's phase and the colour
    /// its phase makes even.
    Placement,
}

impl ValueKind {
    /// Every kind, in the order `inspect` lists them.
    pub const ALL: [ValueKind; 8] = [
        ValueKind::Colour,
        ValueKind::Factor,
        ValueKind::LightColour,
        ValueKind::LightPlace,
        ValueKind::LightDirection,
        ValueKind::Sky,
        ValueKind::CameraAxes,
        ValueKind::Placement,
    ];

    /// Its name in `inspect`.
    pub fn name(self) -> &'static str {
        match self {
            ValueKind::Colour => "material colours",
            ValueKind::Factor => "material factors",
            ValueKind::LightColour => "light colours",
            ValueKind::LightPlace => "light positions",
            ValueKind::LightDirection => "light directions",
            ValueKind::Sky => "ambient and background",
            ValueKind::CameraAxes => "camera axes and cone spread",
            ValueKind::Placement => "positions from the eye",
        }
    }

    /// Whether `job` makes values of this kind live, and why in words.
    fn decide(self, job: Job) -> (bool, &'static str) {
        use ValueKind::*;
        match (job, self) {
            (Job::Still, _) => (false, "a still render bakes every value"),
            (Job::Draft, Colour | Factor | LightColour | LightPlace | LightDirection | Sky | CameraAxes) => {
                (true, "the draft takes an edit of it without a compile")
            }
            (Job::Draft, Placement) => (false, "an edit of geometry recompiles the draft"),
            (Job::Camera, CameraAxes) => (true, "the camera turns"),
            (Job::Camera, LightPlace | Placement) => {
                (true, "the eye moves, and positions are measured from it (the tracing frame's origin)")
            }
            (Job::Camera, Colour | Factor | LightColour | LightDirection | Sky) => {
                (false, "a moving camera leaves it alone")
            }
        }
    }
}

/// What the binding pass decided: per kind of value whether it is live.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Binding {
    /// Per [`ValueKind::ALL`], whether that kind is live.
    live: [bool; ValueKind::ALL.len()],
}

impl Binding {
    /// Whether values of `kind` are read from `qr_values`.
    pub fn is_live(&self, kind: ValueKind) -> bool {
        self.live[ValueKind::ALL.iter().position(|&k| k == kind).expect("ALL holds every kind")]
    }

    /// Whether some kind is live.
    pub fn any_live(&self) -> bool {
        self.live.iter().any(|&l| l)
    }

    /// The kinds that are live, in [`ValueKind::ALL`]'s order.
    pub fn live_kinds(&self) -> impl Iterator<Item = ValueKind> + '_ {
        ValueKind::ALL.into_iter().filter(|&k| self.is_live(k))
    }
}

/// Decides each kind's binding for `job`, logging each decision.
pub(super) fn decide(job: Job, log: &mut Vec<PassEntry>) -> Binding {
    let mut binding = Binding { live: [false; ValueKind::ALL.len()] };
    if job == Job::Still {
        let (_, why) = ValueKind::Colour.decide(job);
        log.push(PassEntry { pass: "binding", subject: "every value".into(), decision: format!("baked: {why}") });
        return binding;
    }
    for (i, kind) in ValueKind::ALL.into_iter().enumerate() {
        let (live, why) = kind.decide(job);
        binding.live[i] = live;
        log.push(PassEntry {
            pass: "binding",
            subject: kind.name().into(),
            decision: format!("{}: {why}", if live { "live" } else { "baked" }),
        });
    }
    binding
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_still_bakes_everything_and_a_camera_leaves_materials_baked() {
        let still = decide(Job::Still, &mut Vec::new());
        assert!(!still.any_live());
        let camera = decide(Job::Camera, &mut Vec::new());
        assert!(camera.is_live(ValueKind::Placement) && camera.is_live(ValueKind::CameraAxes));
        assert!(!camera.is_live(ValueKind::Colour) && !camera.is_live(ValueKind::Factor));
        let draft = decide(Job::Draft, &mut Vec::new());
        assert!(draft.is_live(ValueKind::Colour) && !draft.is_live(ValueKind::Placement));
    }
}
