//! The only module that knows wgpu. [`Gpu`] owns the adapter and device;
//! [`render`] runs a validated shader over the image in tiles.
//! [`run_kernel`] runs one compute entry point on a batch of input bytes, so
//! tests can run the emitted routines on the device.

mod device;
mod dispatch;
mod generic;
mod kernel;
mod readback;
mod timing;

pub use device::{AdapterChoice, Gpu, GpuError};
pub use dispatch::{
    Frame, GPU_TILE, Next, Pipeline, RenderSettings, TimedRender, Timing, default_tile, render, render_adaptive,
    render_adaptive_on, render_on, time_render, time_render_adaptive,
};
pub use generic::{GenericPipeline, GenericScene};
pub use kernel::{Dispatch, run_kernel, time_dispatch};
pub use timing::TimeSource;
