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

/// A compute entry point with its own bindings (group 0): read-only input
/// buffers and one output buffer, dispatched as one grid. For measuring
/// shaders that do not follow quadray's ABI (the anchors' generic shader)
/// the same way quadray's are measured.
#[derive(Debug, Clone, Copy)]
pub struct Dispatch<'a> {
    /// Name of the `@compute` entry point.
    pub entry_point: &'a str,
    /// (binding, bytes) of each `var<storage, read>` input.
    pub inputs: &'a [(u32, &'a [u8])],
    /// Binding of the `var<storage, read_write>` output, which starts zeroed.
    pub output_binding: u32,
    /// Bytes of the output buffer.
    pub output_len: usize,
    /// Workgroups dispatched in x, y and z.
    pub workgroups: [u32; 3],
}

/// Times `dispatch`: pipeline creation (with the first dispatch), then
/// `warmup` + `runs` dispatches, each timed like a quadray frame
/// (timestamps around its compute pass where the device has them). Returns
/// the timing and the last output.
pub fn time_dispatch(
    gpu: &Gpu,
    module: &naga::Module,
    dispatch: &Dispatch<'_>,
    warmup: usize,
    runs: usize,
) -> Result<(super::Timing, Vec<u8>), GpuError> {
    use super::timing::{TileTimer, TimeSource};
    let started = std::time::Instant::now();
    let workgroup = module
        .entry_points
        .iter()
        .find(|e| e.stage == naga::ShaderStage::Compute && e.name == dispatch.entry_point)
        .map(|e| e.workgroup_size)
        .ok_or_else(|| GpuError::Pipeline(format!("no compute entry point named {}", dispatch.entry_point)))?;
    let abi = Abi { width: 1, height: 1, samples: 1, entry_point: dispatch.entry_point.into(), workgroup, aov: None };
    let pipeline = create_pipeline(gpu, module, &abi)?;
    let device = &gpu.device;
    let inputs: Vec<(u32, wgpu::Buffer)> = dispatch
        .inputs
        .iter()
        .map(|(binding, bytes)| {
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("dispatch input"),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE,
            });
            (*binding, buffer)
        })
        .collect();
    let size = (dispatch.output_len as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("dispatch output"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut entries: Vec<wgpu::BindGroupEntry> =
        inputs.iter().map(|(binding, buffer)| wgpu::BindGroupEntry { binding: *binding, resource: buffer.as_entire_binding() }).collect();
    entries.push(wgpu::BindGroupEntry { binding: dispatch.output_binding, resource: output.as_entire_binding() });
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let bind_group =
        device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("dispatch"), layout: &pipeline.get_bind_group_layout(0), entries: &entries });
    if let Some(error) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Pipeline(error.to_string()));
    }
    let timer = TileTimer::new(gpu);
    let source = if timer.is_some() { TimeSource::Timestamps } else { TimeSource::SubmitToCompletion };
    let mut frames = Vec::with_capacity(runs);
    let mut pipeline_seconds = 0.0;
    for i in 0..=warmup + runs.max(1) {
        let frame_started = std::time::Instant::now();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dispatch") });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("dispatch"),
                timestamp_writes: timer.as_ref().map(TileTimer::pass_writes),
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            let [x, y, z] = dispatch.workgroups;
            pass.dispatch_workgroups(x, y, z);
        }
        if let Some(timer) = &timer {
            timer.resolve(&mut encoder);
        }
        gpu.queue.submit([encoder.finish()]);
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Lost(e.to_string()))?;
        let seconds = match &timer {
            Some(timer) => timer.read_ns(gpu).map_err(GpuError::Lost)? * 1e-9,
            None => frame_started.elapsed().as_secs_f64(),
        };
        if i == 0 {
            // The first dispatch finishes pipeline creation (drivers may compile lazily).
            pipeline_seconds = started.elapsed().as_secs_f64();
        } else if i > warmup {
            frames.push(seconds);
        }
    }
    if let Some(failure) = gpu.take_failure() {
        return Err(GpuError::Lost(failure));
    }
    let bytes = super::readback::read_floats(gpu, &output, (size / 4) as usize)
        .map_err(GpuError::Lost)?
        .iter()
        .flat_map(|f| f.to_ne_bytes())
        .take(dispatch.output_len)
        .collect();
    Ok((super::Timing { frames, source, pipeline_seconds }, bytes))
}
