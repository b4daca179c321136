//! Dispatch of the generic baseline shader (`crate::generic`), and of a
//! compiled shader whose pipeline is created once and rendered many times,
//! so the two can be timed without pipeline creation.
//!
//! Both share one tile loop, the same as [`super::render`]'s: the tile
//! uniform at binding 0, the rgba32float tile texture at binding 1, one
//! dispatch and one read-back per tile. The generic shader adds its scene
//! buffers at bindings 2..=6.

use super::dispatch::create_pipeline;
use super::readback::read_texture;
use super::{Gpu, GpuError, RenderSettings};
use crate::abi::Abi;
use wgpu::util::DeviceExt;

/// A scene as the generic shader's buffers, in bytes (see
/// `crate::generic::Packed::scene`). No slice may be empty.
#[derive(Debug, Clone, Copy)]
pub struct GenericScene<'a> {
    pub width: u32,
    pub height: u32,
    /// The uniform header, binding 2.
    pub header: &'a [u8],
    /// Read-only storage, bindings 3..=6.
    pub quadrics: &'a [u8],
    pub objects: &'a [u8],
    pub materials: &'a [u8],
    pub lights: &'a [u8],
}

/// The generic shader's pipeline, created once; renders any scene.
pub struct GenericPipeline {
    pipeline: wgpu::ComputePipeline,
    workgroup: [u32; 3],
}

impl GenericPipeline {
    /// Creates the pipeline from the validated generic module
    /// (`crate::generic::generic_module`).
    pub fn new(gpu: &Gpu, module: &naga::Module) -> Result<Self, GpuError> {
        let entry = module
            .entry_points
            .iter()
            .find(|e| e.stage == naga::ShaderStage::Compute)
            .ok_or_else(|| GpuError::Pipeline("the generic shader has no compute entry point".into()))?;
        // Only the entry point and workgroup matter to the pipeline.
        let abi = Abi {
            width: 1,
            height: 1,
            samples: 1,
            entry_point: entry.name.clone(),
            workgroup: entry.workgroup_size,
            aov: None,
        };
        let pipeline = create_pipeline(gpu, module, &abi)?;
        Ok(Self { pipeline, workgroup: entry.workgroup_size })
    }

    /// Renders a packed scene: the full image as linear RGBA f32, row-major.
    pub fn render(&self, gpu: &Gpu, scene: &GenericScene<'_>, settings: RenderSettings) -> Result<Vec<f32>, GpuError> {
        let device = &gpu.device;
        let buffer = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        let buffers = [
            buffer("generic header", scene.header, wgpu::BufferUsages::UNIFORM),
            buffer("generic quadrics", scene.quadrics, storage),
            buffer("generic objects", scene.objects, storage),
            buffer("generic materials", scene.materials, storage),
            buffer("generic lights", scene.lights, storage),
        ];
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: 2 + i as u32, resource: b.as_entire_binding() })
            .collect();
        render_tiles(gpu, &self.pipeline, self.workgroup, scene.width, scene.height, settings, &entries)
    }
}

/// A compiled (or any validated quadray) shader whose pipeline is created
/// once: [`super::render`] without the pipeline creation on every call.
pub struct PreparedShader {
    pipeline: wgpu::ComputePipeline,
    abi: Abi,
}

impl PreparedShader {
    pub fn new(gpu: &Gpu, module: &naga::Module, abi: &Abi) -> Result<Self, GpuError> {
        Ok(Self { pipeline: create_pipeline(gpu, module, abi)?, abi: abi.clone() })
    }

    /// Renders the image the shader's ABI describes, as [`super::render`] does.
    pub fn render(&self, gpu: &Gpu, settings: RenderSettings) -> Result<Vec<f32>, GpuError> {
        render_tiles(gpu, &self.pipeline, self.abi.workgroup, self.abi.width, self.abi.height, settings, &[])
    }
}

/// The tile loop: bindings 0 (tile uniform) and 1 (tile texture) plus `extra`.
fn render_tiles(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    workgroup: [u32; 3],
    width: u32,
    height: u32,
    settings: RenderSettings,
    extra: &[wgpu::BindGroupEntry],
) -> Result<Vec<f32>, GpuError> {
    let device = &gpu.device;
    let tile = settings.tile.clamp(1, gpu.limits.max_texture_dimension_2d);
    let tile_uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("qr_tile"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let output = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("qr_output"),
        size: wgpu::Extent3d { width: tile.min(width), height: tile.min(height), depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = output.create_view(&wgpu::TextureViewDescriptor::default());
    let mut entries = vec![
        wgpu::BindGroupEntry { binding: 0, resource: tile_uniform.as_entire_binding() },
        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&view) },
    ];
    entries.extend(extra.iter().cloned());
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("quadray"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    });
    if let Some(error) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Pipeline(error.to_string()));
    }

    let (w_px, h_px) = (width as usize, height as usize);
    let mut image = vec![0.0f32; w_px * h_px * 4];
    for y in (0..height).step_by(tile as usize) {
        for x in (0..width).step_by(tile as usize) {
            let (w, h) = (tile.min(width - x), tile.min(height - y));
            let fail = |reason: String| GpuError::Tile { x, y, w, h, reason };
            gpu.queue.write_buffer(&tile_uniform, 0, bytemuck::cast_slice(&[x, y, w, h]));
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tile") });
            {
                let mut pass =
                    encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tile"), timestamp_writes: None });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(w.div_ceil(workgroup[0]), h.div_ceil(workgroup[1]), 1);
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
                let start = ((y as usize + row) * w_px + x as usize) * 4;
                image[start..start + src.len()].copy_from_slice(src);
            }
        }
    }
    Ok(image)
}
