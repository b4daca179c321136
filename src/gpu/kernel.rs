//! A compute entry point with its own bindings, dispatched as one grid:
//! bytes in, bytes out. It exists so tests can run the compiler's emitted
//! routines (a quadric's `q{id}_span`, say) on batches of inputs through the
//! same naga module and driver the renderer uses, rather than through a
//! Rust copy of the math, and so shaders that do not follow quadray's ABI
//! (the anchors' generic shader) can be timed the way quadray's are.

use super::dispatch::create_pipeline;
use super::timing::{TileTimer, TimeSource};
use super::{Gpu, GpuError, Timing};
use crate::abi::Abi;
use wgpu::util::DeviceExt;

/// A compute entry point of a validated module and its buffers (group 0):
/// read-only inputs and one output.
#[derive(Debug, Clone, Copy)]
pub struct Dispatch<'a> {
    /// Name of the `@compute` entry point.
    pub entry_point: &'a str,
    /// (binding, bytes) of each `var<storage, read>` input; none may be empty.
    pub inputs: &'a [(u32, &'a [u8])],
    /// Binding of the `var<storage, read_write>` output, which starts zeroed.
    pub output_binding: u32,
    /// Bytes of the output buffer returned; not zero. Rounded up to 4 on the
    /// device, so an `arrayLength` in the shader sees whole elements only
    /// when the sizes are whole elements.
    pub output_len: usize,
    /// Workgroups dispatched in x, y and z.
    pub workgroups: [u32; 3],
}

/// Runs `dispatch` once and returns its output bytes.
pub fn run_kernel(gpu: &Gpu, module: &naga::Module, dispatch: &Dispatch<'_>) -> Result<Vec<u8>, GpuError> {
    let prepared = Prepared::new(gpu, module, dispatch)?;
    prepared.dispatch(gpu, None)?;
    prepared.output(gpu)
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
) -> Result<(Timing, Vec<u8>), GpuError> {
    let started = std::time::Instant::now();
    let prepared = Prepared::new(gpu, module, dispatch)?;
    // The first dispatch finishes pipeline creation (drivers may compile lazily).
    prepared.dispatch(gpu, None)?;
    let pipeline_seconds = started.elapsed().as_secs_f64();
    let timer = TileTimer::new(gpu);
    let source = if timer.is_some() { TimeSource::Timestamps } else { TimeSource::SubmitToCompletion };
    let mut frames = Vec::with_capacity(runs);
    for i in 0..warmup + runs.max(1) {
        let frame_started = std::time::Instant::now();
        prepared.dispatch(gpu, timer.as_ref())?;
        let seconds = match &timer {
            Some(timer) => timer.read_ns(gpu).map_err(GpuError::Lost)? * 1e-9,
            None => frame_started.elapsed().as_secs_f64(),
        };
        if i >= warmup {
            frames.push(seconds);
        }
    }
    Ok((Timing { frames, source, pipeline_seconds }, prepared.output(gpu)?))
}

/// A dispatch's pipeline, buffers and bind group, made once.
struct Prepared {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    // Kept alive for the bind group.
    _inputs: Vec<wgpu::Buffer>,
    output: wgpu::Buffer,
    output_len: usize,
    workgroups: [u32; 3],
}

impl Prepared {
    fn new(gpu: &Gpu, module: &naga::Module, dispatch: &Dispatch<'_>) -> Result<Self, GpuError> {
        if dispatch.output_len == 0 || dispatch.inputs.iter().any(|(_, bytes)| bytes.is_empty()) {
            return Err(GpuError::Pipeline("a kernel's inputs and output must not be empty".into()));
        }
        let workgroup = module
            .entry_points
            .iter()
            .find(|e| e.stage == naga::ShaderStage::Compute && e.name == dispatch.entry_point)
            .map(|e| e.workgroup_size)
            .ok_or_else(|| GpuError::Pipeline(format!("no compute entry point named {}", dispatch.entry_point)))?;
        // Only the entry point and workgroup matter to the pipeline.
        let abi = Abi {
            width: 1,
            height: 1,
            samples: 1,
            entry_point: dispatch.entry_point.into(),
            workgroup,
            aov: None,
            table: None,
            values: None,
            adaptive: None,
            flat: false,
            display: Default::default(),
        };
        let pipeline = create_pipeline(gpu, module, &abi)?;
        let device = &gpu.device;
        let inputs: Vec<wgpu::Buffer> = dispatch
            .inputs
            .iter()
            .map(|(_, bytes)| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("kernel input"),
                    contents: bytes,
                    usage: wgpu::BufferUsages::STORAGE,
                })
            })
            .collect();
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("kernel output"),
            size: (dispatch.output_len as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let mut entries: Vec<wgpu::BindGroupEntry> = dispatch
            .inputs
            .iter()
            .zip(&inputs)
            .map(|((binding, _), buffer)| wgpu::BindGroupEntry {
                binding: *binding,
                resource: buffer.as_entire_binding(),
            })
            .collect();
        entries.push(wgpu::BindGroupEntry { binding: dispatch.output_binding, resource: output.as_entire_binding() });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("kernel"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Pipeline(error.to_string()));
        }
        Ok(Self {
            pipeline,
            bind_group,
            _inputs: inputs,
            output,
            output_len: dispatch.output_len,
            workgroups: dispatch.workgroups,
        })
    }

    /// One dispatch, submitted and waited for.
    fn dispatch(&self, gpu: &Gpu, timer: Option<&TileTimer>) -> Result<(), GpuError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("kernel") });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("kernel"),
                timestamp_writes: timer.map(TileTimer::pass_writes),
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            let [x, y, z] = self.workgroups;
            pass.dispatch_workgroups(x, y, z);
        }
        if let Some(timer) = timer {
            timer.resolve(&mut encoder);
        }
        gpu.queue.submit([encoder.finish()]);
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Pipeline(error.to_string()));
        }
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Lost(e.to_string()))?;
        match gpu.take_failure() {
            Some(failure) => Err(GpuError::Lost(failure)),
            None => Ok(()),
        }
    }

    /// The output buffer's first `output_len` bytes.
    fn output(&self, gpu: &Gpu) -> Result<Vec<u8>, GpuError> {
        let floats = (self.output.size() / 4) as usize;
        let values = super::readback::read_floats(gpu, &self.output, floats).map_err(GpuError::Lost)?;
        Ok(values.iter().flat_map(|f| f.to_ne_bytes()).take(self.output_len).collect())
    }
}
