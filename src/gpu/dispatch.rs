//! Pipeline creation and tiled dispatch of a quadray shader.

use super::readback::read_texture;
use super::{Gpu, GpuError};
use crate::abi::Abi;
use std::borrow::Cow;

/// How a render is split up on the device.
#[derive(Debug, Clone, Copy)]
pub struct RenderSettings {
    /// Side of the square tiles dispatched one at a time, so that no single
    /// dispatch runs long enough to trip a driver watchdog.
    pub tile: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self { tile: 256 }
    }
}

/// Renders a validated module: the full image as linear RGBA f32, row-major.
pub fn render(gpu: &Gpu, module: &naga::Module, abi: &Abi, settings: RenderSettings) -> Result<Vec<f32>, GpuError> {
    let device = &gpu.device;
    let tile = settings.tile.clamp(1, gpu.limits.max_texture_dimension_2d);
    let pipeline = create_pipeline(gpu, module, abi)?;

    let tile_uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("qr_tile"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let output = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("qr_output"),
        size: wgpu::Extent3d { width: tile.min(abi.width), height: tile.min(abi.height), depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = output.create_view(&wgpu::TextureViewDescriptor::default());
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("quadray"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: tile_uniform.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&view) },
        ],
    });

    let (width, height) = (abi.width as usize, abi.height as usize);
    let mut image = vec![0.0f32; width * height * 4];
    for y in (0..abi.height).step_by(tile as usize) {
        for x in (0..abi.width).step_by(tile as usize) {
            let (w, h) = (tile.min(abi.width - x), tile.min(abi.height - y));
            let fail = |reason: String| GpuError::Tile { x, y, w, h, reason };
            gpu.queue.write_buffer(&tile_uniform, 0, bytemuck::cast_slice(&[x, y, w, h]));
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tile") });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tile"), timestamp_writes: None });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(w.div_ceil(abi.workgroup[0]), h.div_ceil(abi.workgroup[1]), 1);
            }
            gpu.queue.submit([encoder.finish()]);
            if let Some(error) = pollster::block_on(scope.pop()) {
                return Err(fail(error.to_string()));
            }
            let texels = read_texture(gpu, &output, w, h).map_err(fail)?;
            if let Some(failure) = gpu.take_failure() {
                return Err(fail(failure));
            }
            for row in 0..h as usize {
                let src = &texels[row * w as usize * 4..(row + 1) * w as usize * 4];
                let start = ((y as usize + row) * width + x as usize) * 4;
                image[start..start + src.len()].copy_from_slice(src);
            }
        }
    }
    Ok(image)
}

/// Creates the compute pipeline from the already validated module.
pub(super) fn create_pipeline(gpu: &Gpu, module: &naga::Module, abi: &Abi) -> Result<wgpu::ComputePipeline, GpuError> {
    let device = &gpu.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("quadray scene"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(module.clone())),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("quadray scene"),
        layout: None,
        module: &shader,
        entry_point: Some(&abi.entry_point),
        compilation_options: Default::default(),
        cache: None,
    });
    if let Some(error) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Pipeline(error.to_string()));
    }
    if let Some(failure) = gpu.take_failure() {
        return Err(GpuError::Pipeline(failure));
    }
    Ok(pipeline)
}
