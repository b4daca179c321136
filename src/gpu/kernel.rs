//! One compute dispatch over a batch of inputs: bytes in, bytes out. It
//! exists so tests can run the compiler's emitted routines (a quadric's
//! `q{id}_span`, say) on batches of inputs through the same naga module and
//! driver the renderer uses, rather than through a Rust copy of the math.

use super::dispatch::create_pipeline;
use super::{Gpu, GpuError};
use crate::abi::Abi;
use wgpu::util::DeviceExt;

/// A compute entry point of a validated module and the bindings (group 0)
/// of its two buffers.
#[derive(Debug, Clone, Copy)]
pub struct Kernel<'a> {
    /// Name of the `@compute` entry point.
    pub entry_point: &'a str,
    /// Binding of the input, a `var<storage, read>` holding the input bytes.
    pub input_binding: u32,
    /// Binding of the output, a `var<storage, read_write>` that starts zeroed.
    pub output_binding: u32,
    /// Workgroups dispatched in x, y and z.
    pub workgroups: [u32; 3],
}

/// Runs `kernel` once on `input` and returns the first `output_len` bytes of
/// its output buffer. Neither may be empty; sizes are rounded up to 4 bytes,
/// so an `arrayLength` in the shader sees whole elements only when the
/// caller's sizes are whole elements.
pub fn run_kernel(
    gpu: &Gpu,
    module: &naga::Module,
    kernel: &Kernel<'_>,
    input: &[u8],
    output_len: usize,
) -> Result<Vec<u8>, GpuError> {
    if input.is_empty() || output_len == 0 {
        return Err(GpuError::Pipeline("a kernel's input and output must not be empty".into()));
    }
    let workgroup = module
        .entry_points
        .iter()
        .find(|e| e.stage == naga::ShaderStage::Compute && e.name == kernel.entry_point)
        .map(|e| e.workgroup_size)
        .ok_or_else(|| GpuError::Pipeline(format!("no compute entry point named {}", kernel.entry_point)))?;
    // Only the entry point and workgroup matter to the pipeline.
    let abi = Abi { width: 1, height: 1, samples: 1, entry_point: kernel.entry_point.into(), workgroup, aov: None };
    let pipeline = create_pipeline(gpu, module, &abi)?;

    let device = &gpu.device;
    let size = (output_len as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("kernel input"),
        contents: input,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("kernel output"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("kernel readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });

    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("kernel"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry { binding: kernel.input_binding, resource: input.as_entire_binding() },
            wgpu::BindGroupEntry { binding: kernel.output_binding, resource: output.as_entire_binding() },
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("kernel") });
    {
        let mut pass =
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("kernel"), timestamp_writes: None });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        let [x, y, z] = kernel.workgroups;
        pass.dispatch_workgroups(x, y, z);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
    gpu.queue.submit([encoder.finish()]);
    if let Some(error) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Pipeline(error.to_string()));
    }

    let mut bytes = super::readback::read_buffer(gpu, &readback).map_err(GpuError::Lost)?;
    if let Some(failure) = gpu.take_failure() {
        return Err(GpuError::Lost(failure));
    }
    bytes.truncate(output_len);
    Ok(bytes)
}
