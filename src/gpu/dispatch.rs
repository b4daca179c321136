//! Pipeline creation and tiled dispatch of a quadray shader.

use super::readback::read_floats;
use super::timing::{TileTimer, TimeSource};
use super::{Gpu, GpuError};
use crate::abi::Abi;
use crate::adaptive::{Batch, Passes as AdaptivePasses, Traced};
use std::borrow::Cow;
use std::time::Instant;

/// How a render is split up on the device.
#[derive(Debug, Clone, Copy)]
pub struct RenderSettings {
    /// Side of the square tiles dispatched one at a time, so that no single
    /// dispatch runs long enough to trip a driver watchdog; None: the
    /// adapter's own ([`default_tile`]).
    pub tile: Option<u32>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self { tile: None }
    }
}

/// The tile side on a GPU: 256² pixels a dispatch.
pub const GPU_TILE: u32 = 256;

/// The tile side when none is asked for: [`GPU_TILE`] on a GPU, whose
/// display driver may reset a long dispatch; the whole picture on a CPU
/// device (lavapipe, llvmpipe), which has no watchdog and runs each
/// dispatch's tail on fewer cores than it has (mixed_400 at 640×480:
/// the whole `render` 0.51–0.54 s warm in 256² tiles, 0.43–0.44 s in one).
pub fn default_tile(info: &wgpu::AdapterInfo) -> u32 {
    if info.device_type == wgpu::DeviceType::Cpu { u32::MAX } else { GPU_TILE }
}

/// Renders a validated module: the full image as linear RGBA f32, row-major.
pub fn render(gpu: &Gpu, module: &naga::Module, abi: &Abi, settings: RenderSettings) -> Result<Vec<f32>, GpuError> {
    render_on(gpu, &Pipeline::new(gpu, module, abi)?, abi, settings)
}

/// A quadray shader's compute pipeline, built once: every frame of the same
/// code (the text without its rows, [`crate::codegen::Shader::without_table_rows`])
/// runs on it, each with its own rows ([`Abi::table`], [`Abi::values`]).
pub struct Pipeline {
    pipeline: wgpu::ComputePipeline,
}

impl Pipeline {
    /// Builds the pipeline of a validated module.
    pub fn new(gpu: &Gpu, module: &naga::Module, abi: &Abi) -> Result<Self, GpuError> {
        Ok(Self { pipeline: create_pipeline(gpu, module, abi)? })
    }
}

/// Renders on a pipeline built for the same code, with `abi`'s rows.
pub fn render_on(gpu: &Gpu, pipeline: &Pipeline, abi: &Abi, settings: RenderSettings) -> Result<Vec<f32>, GpuError> {
    let rows = Rows::upload(gpu, abi);
    let extra = rows.entries();
    let frame = run_tiles(gpu, &pipeline.pipeline, abi.workgroup, abi.width, abi.height, settings, &extra, None)?;
    Ok(frame.pixels)
}

/// Picks the batch an adaptive shader's next pass traces from the first
/// pass's pixels as the colour test reads them (its flat picture where it
/// writes one, [`crate::abi::FLAT`]) and the passes traced since
/// ([`crate::adaptive::Plan::next`]); None when the picture is done.
pub type Next<'a> = &'a mut dyn FnMut(&[f32], &[Traced]) -> Option<Batch>;

/// Renders an adaptive shader ([`crate::abi::ADAPTIVE`]) in its passes
/// with one pipeline: the picture, then each batch `next` picks, one
/// invocation a sample, in a grid [`crate::abi::REFINE_ROW`] wide.
pub fn render_adaptive(
    gpu: &Gpu,
    module: &naga::Module,
    abi: &Abi,
    settings: RenderSettings,
    next: Next<'_>,
) -> Result<AdaptivePasses, GpuError> {
    render_adaptive_on(gpu, &Pipeline::new(gpu, module, abi)?, abi, settings, next)
}

/// [`render_adaptive`] on a pipeline built for the same code, with `abi`'s rows.
pub fn render_adaptive_on(
    gpu: &Gpu,
    pipeline: &Pipeline,
    abi: &Abi,
    settings: RenderSettings,
    next: Next<'_>,
) -> Result<AdaptivePasses, GpuError> {
    let rows = Rows::upload(gpu, abi);
    Ok(adaptive_passes(gpu, &pipeline.pipeline, PassShape::of(abi), &rows.entries(), settings, next, None)?.0)
}

/// Device time of all the passes (with a timer), and wall time of the
/// marks between them, in seconds.
pub(super) struct PassTimes {
    device_s: Option<f64>,
    mark_s: f64,
}

/// The shape of an adaptive shader's passes: its workgroup and image, the
/// binding of its refine list (group 0).
#[derive(Debug, Clone, Copy)]
pub struct PassShape {
    /// The entry point's workgroup size.
    pub workgroup: [u32; 3],
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The list's binding: [`crate::abi::REFINE_BINDING`] in a compiled
    /// shader, 8 in the generic one.
    pub refine_binding: u32,
    /// The first pass writes each pixel's flat picture after its colour
    /// ([`crate::abi::FLAT`]), which the colour test reads.
    pub flat: bool,
}

impl PassShape {
    /// A compiled adaptive shader's passes.
    fn of(abi: &Abi) -> Self {
        PassShape {
            workgroup: abi.workgroup,
            width: abi.width,
            height: abi.height,
            refine_binding: crate::abi::REFINE_BINDING.1,
            flat: abi.flat,
        }
    }
}

/// The passes of [`render_adaptive`] on a pipeline made already, its
/// bindings but the list's in `base`.
pub(super) fn adaptive_passes(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    shape: PassShape,
    base: &[wgpu::BindGroupEntry<'_>],
    settings: RenderSettings,
    next: Next<'_>,
    timer: Option<&TileTimer>,
) -> Result<(AdaptivePasses, PassTimes), GpuError> {
    use crate::abi::REFINE_ROW;
    use wgpu::util::DeviceExt;
    let list = |words: &[u32]| {
        gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("qr_refine"),
            contents: bytemuck::cast_slice(words),
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    fn with_list<'a>(
        base: &[wgpu::BindGroupEntry<'a>],
        binding: u32,
        buffer: &'a wgpu::Buffer,
    ) -> Vec<wgpu::BindGroupEntry<'a>> {
        let mut entries = base.to_vec();
        entries.push(wgpu::BindGroupEntry { binding, resource: buffer.as_entire_binding() });
        entries
    }
    let ns = |frame: &Frame| frame.device_ns.map(|ns| ns * 1e-9);
    let none = list(&Batch::FIRST_PASS);
    let planes = if shape.flat { 2 } else { 1 };
    let first = run_tiles_of(
        gpu,
        pipeline,
        shape.workgroup,
        (shape.width, shape.height, planes),
        settings,
        &with_list(base, shape.refine_binding, &none),
        timer,
    )?;
    let mut device_s = ns(&first);
    // The colours, and what the colour test reads: the flat picture where
    // the first pass writes it, else the colours.
    let (colours, flat): (Vec<f32>, Option<Vec<f32>>) = if shape.flat {
        let pairs = first.pixels.chunks_exact(8);
        (pairs.clone().flat_map(|p| &p[..4]).copied().collect(), Some(pairs.flat_map(|p| &p[4..]).copied().collect()))
    } else {
        (first.pixels, None)
    };
    let test: &[f32] = flat.as_deref().unwrap_or(&colours);
    let mut mark_s = 0.0;
    let mut traced: Vec<Traced> = Vec::new();
    loop {
        let started = Instant::now();
        let batch = next(test, &traced);
        mark_s += started.elapsed().as_secs_f64();
        let Some(batch) = batch.filter(|b| b.invocations() > 0) else { break };
        let buffer = list(&batch.words());
        // One invocation a sample.
        let invocations = batch.invocations();
        let (width, rows) = (REFINE_ROW.min(invocations), invocations.div_ceil(REFINE_ROW));
        let grid = run_tiles(
            gpu,
            pipeline,
            shape.workgroup,
            width,
            rows,
            settings,
            &with_list(base, shape.refine_binding, &buffer),
            timer,
        )?;
        device_s = device_s.zip(ns(&grid)).map(|(a, b)| a + b);
        let mut values = grid.pixels;
        values.truncate(invocations as usize * 4);
        traced.push(Traced { batch, values });
    }
    Ok((AdaptivePasses { first: colours, traced }, PassTimes { device_s, mark_s }))
}

/// Times an adaptive shader: pipeline creation, then `warmup` + `runs`
/// frames, each all its passes' device time (or submit to completion) plus
/// the marks between them. Returns the timing and the last frame.
pub fn time_render_adaptive(
    gpu: &Gpu,
    module: &naga::Module,
    abi: &Abi,
    settings: RenderSettings,
    (warmup, runs): (usize, usize),
    next: Next<'_>,
) -> Result<(Timing, AdaptivePasses), GpuError> {
    let started = Instant::now();
    let pipeline = create_pipeline(gpu, module, abi)?;
    let rows = Rows::upload(gpu, abi);
    let pipeline_seconds = started.elapsed().as_secs_f64();
    let timer = TileTimer::new(gpu);
    let source = if timer.is_some() { TimeSource::Timestamps } else { TimeSource::SubmitToCompletion };
    let mut frames = Vec::with_capacity(runs);
    let mut last = None;
    for i in 0..warmup + runs.max(1) {
        let started = Instant::now();
        let base = rows.entries();
        let (frame, times) =
            adaptive_passes(gpu, &pipeline, PassShape::of(abi), &base, settings, next, timer.as_ref())?;
        let seconds = times.device_s.map_or_else(|| started.elapsed().as_secs_f64(), |s| s + times.mark_s);
        if i >= warmup {
            frames.push(seconds);
        }
        last = Some(frame);
    }
    let last = last.expect("one frame at least");
    Ok((Timing { frames, source, pipeline_seconds }, last))
}

/// Where a shader's table was uploaded (see [`crate::abi::TableMemory`]).
enum TableResource {
    Buffer(wgpu::Buffer),
    Texture(wgpu::TextureView),
}

/// The table of a shader that has one, filled from its QR_TABLE.
fn table_resource(gpu: &Gpu, abi: &Abi) -> Option<TableResource> {
    use crate::abi::{TABLE_TEXTURE_WIDTH, TableMemory};
    use wgpu::util::DeviceExt;
    let rows = abi.table.as_ref()?;
    let count = rows.len() / 4;
    Some(match TableMemory::for_rows(count) {
        TableMemory::Uniform => {
            TableResource::Buffer(gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("qr_table"),
                contents: bytemuck::cast_slice(rows),
                usage: wgpu::BufferUsages::UNIFORM,
            }))
        }
        TableMemory::Texture => {
            let height = TableMemory::texture_height(count);
            let mut texels = rows.clone();
            texels.resize(4 * (TABLE_TEXTURE_WIDTH * height) as usize, 0);
            let texture = gpu.device.create_texture_with_data(
                &gpu.queue,
                &wgpu::TextureDescriptor {
                    label: Some("qr_table"),
                    size: wgpu::Extent3d { width: TABLE_TEXTURE_WIDTH, height, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba32Float,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&texels),
            );
            TableResource::Texture(texture.create_view(&Default::default()))
        }
    })
}

/// A shader's rows on the device: its table and its live values.
struct Rows {
    table: Option<TableResource>,
    values: Option<wgpu::Buffer>,
}

impl Rows {
    /// Uploads the rows `abi` carries.
    fn upload(gpu: &Gpu, abi: &Abi) -> Self {
        use wgpu::util::DeviceExt;
        let values = abi.values.as_ref().map(|rows| {
            gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("qr_values"),
                contents: bytemuck::cast_slice(rows),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        });
        Self { table: table_resource(gpu, abi), values }
    }

    /// Their bind group entries.
    fn entries(&self) -> Vec<wgpu::BindGroupEntry<'_>> {
        let table = self.table.as_ref().map(|t| wgpu::BindGroupEntry {
            binding: crate::abi::TABLE_BINDING.1,
            resource: match t {
                TableResource::Buffer(b) => b.as_entire_binding(),
                TableResource::Texture(v) => wgpu::BindingResource::TextureView(v),
            },
        });
        let values = (self.values.as_ref())
            .map(|b| wgpu::BindGroupEntry { binding: crate::abi::VALUES_BINDING.1, resource: b.as_entire_binding() });
        table.into_iter().chain(values).collect()
    }
}

/// One rendered frame and the device time it took.
pub struct Frame {
    /// Linear RGBA f32, row-major, top row first.
    pub pixels: Vec<f32>,
    /// Sum over batches of tiles of the device time of their compute passes, in ns,
    /// when timestamps were written.
    pub device_ns: Option<f64>,
}

/// Tiles whose outputs together stay under this many bytes are dispatched
/// in one submission and read back together.
const BATCH_BYTES: u64 = 64 << 20;

/// The tile loop every renderer shares: bindings 0 (tile uniform) and 1
/// (the tile's output buffer) plus `extra`. Tiles are dispatched one at a
/// time (no dispatch runs long enough to trip a watchdog), but recorded in
/// batches: one compute pass, one submission and one read-back per batch,
/// each checked for errors before the next. On lavapipe a submission and
/// read-back per 256² tile cost about as much as the shading of a simple
/// scene.
pub(crate) fn run_tiles(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    workgroup: [u32; 3],
    width: u32,
    height: u32,
    settings: RenderSettings,
    extra: &[wgpu::BindGroupEntry],
    timer: Option<&TileTimer>,
) -> Result<Frame, GpuError> {
    run_tiles_of(gpu, pipeline, workgroup, (width, height, 1), settings, extra, timer)
}

/// [`run_tiles`] of a shader that writes `planes` values a pixel (the
/// adaptive first pass of [`crate::abi::FLAT`] writes two): the frame's
/// pixels hold 4 · planes floats each, a pixel's values together.
fn run_tiles_of(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    workgroup: [u32; 3],
    (width, height, planes): (u32, u32, u32),
    settings: RenderSettings,
    extra: &[wgpu::BindGroupEntry],
    timer: Option<&TileTimer>,
) -> Result<Frame, GpuError> {
    let device = &gpu.device;
    let limits = device.limits();
    let value_bytes = 16 * u64::from(planes);
    // A tile's output (16 bytes a value) must fit one storage binding.
    let largest = ((limits.max_storage_buffer_binding_size as f64 / value_bytes as f64).sqrt() as u32).max(1);
    let tile = settings.tile.unwrap_or_else(|| default_tile(&gpu.info)).clamp(1, largest);
    let uniform_stride = u64::from(limits.min_uniform_buffer_offset_alignment).max(16);
    let storage_align = u64::from(limits.min_storage_buffer_offset_alignment).max(16);
    let mut tiles = Vec::new();
    for y in (0..height).step_by(tile as usize) {
        for x in (0..width).step_by(tile as usize) {
            tiles.push([x, y, tile.min(width - x), tile.min(height - y)]);
        }
    }
    let out_bytes = |t: &[u32; 4]| u64::from(t[2]) * u64::from(t[3]) * value_bytes;
    let mut batches: Vec<Vec<[u32; 4]>> = Vec::new();
    let mut batch_bytes = 0;
    for t in tiles {
        let bytes = out_bytes(&t).next_multiple_of(storage_align);
        match batches.last_mut() {
            Some(batch) if batch_bytes + bytes <= BATCH_BYTES => {
                batch.push(t);
                batch_bytes += bytes;
            }
            _ => {
                batches.push(vec![t]);
                batch_bytes = bytes;
            }
        }
    }

    let (w_px, h_px) = (width as usize, height as usize);
    let floats_a_pixel = 4 * planes as usize;
    let mut pixels = vec![0.0f32; w_px * h_px * floats_a_pixel];
    let mut device_ns = timer.map(|_| 0.0);
    for batch in &batches {
        let [x, y, w, h] = batch[0];
        let fail = |reason: String| GpuError::Tile { x, y, w, h, reason };
        let uniforms: Vec<u8> = batch
            .iter()
            .flat_map(|t| {
                let mut slot = bytemuck::cast_slice::<u32, u8>(t).to_vec();
                slot.resize(uniform_stride as usize, 0);
                slot
            })
            .collect();
        let tile_uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("qr_tile"),
            size: uniforms.len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        gpu.queue.write_buffer(&tile_uniform, 0, &uniforms);
        let mut offsets = Vec::with_capacity(batch.len());
        let mut total = 0;
        for t in batch {
            offsets.push(total);
            total += out_bytes(t).next_multiple_of(storage_align);
        }
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("qr_output"),
            size: total,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let layout = pipeline.get_bind_group_layout(0);
        let bind_groups: Vec<wgpu::BindGroup> = batch
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut entries = vec![
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &tile_uniform,
                            offset: i as u64 * uniform_stride,
                            size: wgpu::BufferSize::new(16),
                        }),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &output,
                            offset: offsets[i],
                            size: wgpu::BufferSize::new(out_bytes(t)),
                        }),
                    },
                ];
                entries.extend(extra.iter().cloned());
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("quadray"),
                    layout: &layout,
                    entries: &entries,
                })
            })
            .collect();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tiles") });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("tiles"),
                timestamp_writes: timer.map(TileTimer::pass_writes),
            });
            pass.set_pipeline(pipeline);
            for (t, bind_group) in batch.iter().zip(&bind_groups) {
                pass.set_bind_group(0, bind_group, &[]);
                pass.dispatch_workgroups(t[2].div_ceil(workgroup[0]), t[3].div_ceil(workgroup[1]), 1);
            }
        }
        if let Some(timer) = timer {
            timer.resolve(&mut encoder);
        }
        gpu.queue.submit([encoder.finish()]);
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(fail(error.to_string()));
        }
        let floats = read_floats(gpu, &output, (total / 4) as usize).map_err(fail)?;
        if let (Some(timer), Some(sum)) = (timer, device_ns.as_mut()) {
            *sum += timer.read_ns(gpu).map_err(fail)?;
        }
        if let Some(failure) = gpu.take_failure() {
            return Err(fail(failure));
        }
        for (t, offset) in batch.iter().zip(&offsets) {
            let [x, y, w, h] = *t;
            let base = (*offset / 4) as usize;
            let row_floats = w as usize * floats_a_pixel;
            for row in 0..h as usize {
                let src = &floats[base + row * row_floats..base + (row + 1) * row_floats];
                let start = ((y as usize + row) * w_px + x as usize) * floats_a_pixel;
                pixels[start..start + src.len()].copy_from_slice(src);
            }
        }
    }
    Ok(Frame { pixels, device_ns })
}

/// Per-frame times of repeated renders, after warm-up frames.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Timing {
    /// Seconds per measured frame, in order.
    pub frames: Vec<f64>,
    /// Timestamps or submit-to-completion.
    pub source: TimeSource,
    /// Seconds to create the pipeline and run one 1×1 dispatch (drivers
    /// may compile lazily, on first use).
    pub pipeline_seconds: f64,
}

impl Timing {
    /// The median frame time in seconds.
    pub fn median(&self) -> f64 {
        let mut sorted = self.frames.clone();
        sorted.sort_by(f64::total_cmp);
        match sorted.len() {
            0 => f64::NAN,
            n if n % 2 == 1 => sorted[n / 2],
            n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
        }
    }

    /// (min, max) frame time in seconds.
    pub fn spread(&self) -> (f64, f64) {
        let min = self.frames.iter().copied().fold(f64::INFINITY, f64::min);
        let max = self.frames.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (min, max)
    }
}

/// Times a renderer given as a pipeline plus its extra bindings: `warmup`
/// frames, then `runs` measured ones, with timestamps where the device has them.
pub(crate) fn time_tiles(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    workgroup: [u32; 3],
    (width, height): (u32, u32),
    settings: RenderSettings,
    extra: &[wgpu::BindGroupEntry],
    (warmup, runs): (usize, usize),
    pipeline_seconds: f64,
) -> Result<TimedRender, GpuError> {
    let timer = TileTimer::new(gpu);
    let source = if timer.is_some() { TimeSource::Timestamps } else { TimeSource::SubmitToCompletion };
    let mut frames = Vec::with_capacity(runs);
    let mut pixels = Vec::new();
    for i in 0..warmup + runs.max(1) {
        let started = Instant::now();
        let frame = run_tiles(gpu, pipeline, workgroup, width, height, settings, extra, timer.as_ref())?;
        let seconds = frame.device_ns.map_or_else(|| started.elapsed().as_secs_f64(), |ns| ns * 1e-9);
        if i >= warmup {
            frames.push(seconds);
        }
        pixels = frame.pixels;
    }
    Ok(TimedRender { timing: Timing { frames, source, pipeline_seconds }, pixels })
}

/// Frame times and the last frame's image.
pub struct TimedRender {
    /// The measured frames.
    pub timing: Timing,
    /// Linear RGBA f32 of the last frame.
    pub pixels: Vec<f32>,
}

/// Times a quadray shader: pipeline creation (with a 1×1 dispatch), then
/// `warmup` + `runs` frames.
pub fn time_render(
    gpu: &Gpu,
    module: &naga::Module,
    abi: &Abi,
    settings: RenderSettings,
    warmup: usize,
    runs: usize,
) -> Result<TimedRender, GpuError> {
    let started = Instant::now();
    let pipeline = create_pipeline(gpu, module, abi)?;
    let rows = Rows::upload(gpu, abi);
    let extra = rows.entries();
    run_tiles(gpu, &pipeline, abi.workgroup, 1, 1, settings, &extra, None)?;
    let pipeline_seconds = started.elapsed().as_secs_f64();
    time_tiles(
        gpu,
        &pipeline,
        abi.workgroup,
        (abi.width, abi.height),
        settings,
        &extra,
        (warmup, runs),
        pipeline_seconds,
    )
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
