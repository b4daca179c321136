//! How the renderer shows a shader's linear picture in 8 bits
//! (docs/semantics.md §9.1): the exposure and the tone map, one definition
//! for the IR, the ABI, every renderer's encode and the page.

/// What is done to the linear picture before its 8-bit sRGB encode (§9.1):
/// the exposure, then the tone map, channel by channel. The picture itself
/// (and its OpenEXR file) stays linear and unclamped.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Display {
    /// Stops: every value is multiplied by 2^exposure. Kept as f32, the
    /// shader's `QR_EXPOSURE`, so every renderer scales alike.
    pub exposure: f32,
    /// The curve applied after the exposure.
    pub tone_map: ToneMap,
}

/// A tone map: a curve from scaled linear radiance to displayed linear
/// values in [0, 1] (§9.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub enum ToneMap {
    /// The value itself (the encode clamps it to [0, 1]).
    #[default]
    None = 0,
    /// x / (1 + x).
    Reinhard = 1,
    /// Narkowicz's fit of the ACES filmic curve,
    /// x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), clamped to [0, 1].
    Aces = 2,
}

impl ToneMap {
    /// Every tone map, in the order of their `QR_TONE_MAP` codes.
    const ALL: [ToneMap; 3] = [ToneMap::None, ToneMap::Reinhard, ToneMap::Aces];

    /// Its code in `QR_TONE_MAP`.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The tone map of a `QR_TONE_MAP` code.
    pub fn from_code(code: u32) -> Option<ToneMap> {
        Self::ALL.get(code as usize).copied()
    }
}

impl Display {
    /// The most stops either way an exposure may take.
    pub const MAX_STOPS: f32 = 32.0;

    /// Whether the picture is shown as it is (no exposure, no tone map).
    pub fn is_identity(&self) -> bool {
        self.exposure == 0.0 && self.tone_map == ToneMap::None
    }

    /// The factor the exposure multiplies by, 2^exposure in f64.
    pub fn scale(&self) -> f64 {
        f64::from(self.exposure).exp2()
    }

    /// The displayed value of linear channel value `v`, in f64 from the f32
    /// value and rounded to f32 at the end: the page computes the same
    /// operations in JavaScript's f64, so both give the same bits.
    pub fn map(&self, v: f32) -> f32 {
        if self.is_identity() {
            return v;
        }
        let x = f64::from(v) * self.scale();
        let y = match self.tone_map {
            ToneMap::None => x,
            ToneMap::Reinhard => x / (1.0 + x),
            ToneMap::Aces => (x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0),
        };
        y as f32
    }
}
