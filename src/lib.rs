//! quadray compiles a scene of quadric objects into one WGSL compute shader
//! specialised to it, validates it with naga and renders it with wgpu.
//!
//! The stages, one module each: [`scene`] (RON -> scene types), [`lower`]
//! (scene -> [`ir`]), [`passes`] (what the shader contains), [`codegen`]
//! (IR -> WGSL), [`validate`] (naga), [`gpu`] (wgpu), [`image_io`] (PNG),
//! [`page`] (the browser page). [`compile`] runs them in order.
//!
//! ```no_run
//! let source = std::fs::read_to_string("scenes/showcase.ron").unwrap();
//! let options = quadray::CompileOptions { width: Some(320), height: Some(240), ..Default::default() };
//! let compiled = quadray::compile_source(&source, "showcase.ron", &options).unwrap();
//! let gpu = quadray::gpu::Gpu::new(&Default::default()).unwrap();
//! let image = quadray::render(&gpu, &compiled, Default::default()).unwrap();
//! quadray::image_io::write_png("showcase.png".as_ref(), &image, &compiled.abi.display).unwrap();
//! ```

#![warn(missing_docs)]

pub mod abi;
pub mod adaptive;
pub mod bench;
pub mod codegen;
pub mod diagnostic;
pub mod display;
mod error;
pub mod generic;
pub mod gpu;
pub mod image_io;
pub mod inspect;
pub mod ir;
pub mod limits;
pub mod lower;
pub mod metrics;
pub mod page;
pub mod passes;
mod pipeline;
pub mod reference;
pub mod scene;
pub mod stress;
pub mod terms;
pub mod translate;
pub mod validate;

pub use abi::Aov;
pub use error::Error;
pub use pipeline::{
    CompileOptions, Compiled, Frame, Rendered, adaptive_rendered, compile, compile_source, load_shader, plan,
    refuse_cut_trees, render, render_counted, render_module, render_on, time_rendered,
};
