//! The only module that knows wgpu. [`Gpu`] owns the adapter and device;
//! [`render`] runs a validated shader over the image in tiles.

mod device;
mod dispatch;
mod generic;
mod readback;

pub use device::{AdapterChoice, Gpu, GpuError};
pub use dispatch::{RenderSettings, render};
pub use generic::{GenericPipeline, GenericScene, PreparedShader};
