//! The numerical methods of a shader: options the passes decide with (the
//! principal-frame routine needs stable roots, the Newton step its flag)
//! and codegen formats.

/// Secondary-ray origin offset of [`Offset::Scaled`], relative to
/// max(|p|∞, |o|∞): the hit point and the origin of the ray that found it.
pub const SCALED_OFFSET: f64 = 1e-5;
/// Secondary-ray origin offset of [`Offset::Fixed`], in world units.
pub const FIXED_OFFSET: f64 = 1e-3;

/// The numerical methods of the generated shader, each switchable so its
/// effect on accuracy can be measured against the naive form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Numerics {
    /// How a quadric's roots are solved.
    pub roots: Roots,
    /// How far secondary rays start from the surface.
    pub offset: Offset,
    /// The frame the shader traces in.
    pub frame: Frame,
    /// One Newton step of the hit's t before shading, on hits of quadrics
    /// without a sphere, slab or plane routine. Off by default: with the
    /// principal-frame routine it no longer pays (docs/accuracy.md).
    pub newton: bool,
}

impl Numerics {
    /// The textbook form: (−b ± √(b² − 4ac)) / 2a, a fixed 1e-3 offset, world
    /// space, no Newton step.
    pub fn naive() -> Self {
        Self { roots: Roots::Naive, offset: Offset::Fixed, frame: Frame::World, newton: false }
    }
}

/// Root solving.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Roots {
    /// q = −(b' + sign(b')·√disc), t = q/a and c/q; spheres form the
    /// discriminant from the ray's distance to the centre (Hearn–Baker).
    #[default]
    Stable,
    /// The textbook (−b ± √(b² − 4ac)) / 2a.
    Naive,
}

/// Secondary-ray origin offsets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Offset {
    /// [`SCALED_OFFSET`] · max(|p|∞, |o|∞): grows with the magnitudes the
    /// hit point was computed from.
    #[default]
    Scaled,
    /// A fixed 1e-3 world units.
    Fixed,
}

/// The tracing frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Frame {
    /// Every quadric moved (in f64, at compile time) so the eye is the origin.
    #[default]
    Camera,
    /// World coordinates as written.
    World,
}
