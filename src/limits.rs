//! The limits of the drivers and of WebGPU that the passes and codegen
//! keep to, in one place. Lavapipe's LLVM back end (gallivm) breaks two of
//! them silently, so the shader is shaped to stay clear of them rather than
//! trusting the driver to report them.

/// Loop iterations one invocation may run. Lavapipe's LLVM back end
/// (gallivm) ends every loop once the loops of an invocation have run
/// 65,535 iterations between them (`LP_MAX_TGSI_LOOP_ITERATIONS`, "shared
/// between every loop"), without a word: glass.ron past 21 bounces with
/// min_weight 0 came out with a grey core, darker as depth grew, which the
/// maths forbids. The looped form stops first and marks the pixel, so the
/// renderer can refuse the picture; this is the margin it keeps.
pub const LOOP_ITERATIONS: u32 = 65_000;

/// Lanes lavapipe runs in one SIMD vector (8 f32 with AVX2). Its loop limit
/// counts iterations of the vector, which runs a loop while any lane is in
/// it; a lane counting its own steps therefore stops all of them in time
/// only if each lane keeps to 1/LANES of the limit.
pub const LANES: u32 = 8;

/// Levels of nested control flow lavapipe's LLVM back end keeps
/// (`LP_MAX_TGSI_NESTING`); deeper code is miscompiled without a word.
pub const NESTING: u32 = 80;

/// The unrolled form is chosen only while its estimated control-flow
/// nesting stays under this: [`NESTING`] is lavapipe's limit,
/// and the estimate leaves out what inlining adds inside a level.
pub const UNROLLED_NESTING: u32 = 60;

/// Cases of one `switch` at most. Lavapipe keeps [`NESTING`] levels of
/// nested control flow, and a switch, like every early return, nests one
/// level per case once lowered: 80 objects rendered black. So the shader's dispatch functions have one
/// exit, and their switches run over ranges of at most this many cases.
pub const MAX_SWITCH_CASES: usize = 32;

/// Bytes of one uniform buffer binding that every WebGPU implementation
/// offers by default (maxUniformBufferBindingSize): 64 KiB.
pub const UNIFORM_BINDING_BYTES: usize = 1 << 16;
