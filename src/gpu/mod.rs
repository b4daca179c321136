//! The only module that knows wgpu. [`Gpu`] owns the adapter and device;
//! [`render`] runs a validated shader over the image in tiles.

mod device;
mod dispatch;
mod generic;
mod readback;
mod timing;

pub use device::{AdapterChoice, Gpu, GpuError};
pub use dispatch::{Frame, RenderSettings, TimedRender, Timing, render, time_render};
pub use timing::TimeSource;
pub use generic::{GenericPipeline, GenericScene};
