//! Dispatch of the generic baseline shader (`crate::generic`): the same
//! tile loop as [`super::render`] (`dispatch::run_tiles`: tile uniform at
//! binding 0, the tile's output buffer at binding 1, one dispatch and
//! one read-back per tile), plus the scene's buffers at bindings 2..=7.

use super::dispatch::{Next, PassShape, adaptive_passes, create_pipeline, run_tiles, time_tiles};
use crate::adaptive::Passes;

/// The binding (group 0) of an adaptive generic module's list of pixels to
/// refine: `qr_refine` in src/generic/generic.wgsl.
pub const REFINE_BINDING: u32 = 8;
use super::{Gpu, GpuError, RenderSettings, TimedRender};
use crate::abi::Abi;
use wgpu::util::DeviceExt;

/// A scene as the generic shader's buffers, in bytes (see
/// `crate::generic::Packed::scene`). No slice may be empty.
#[derive(Debug, Clone, Copy)]
pub struct GenericScene<'a> {
    /// Image width in pixels, as in the header.
    pub width: u32,
    /// Image height in pixels, as in the header.
    pub height: u32,
    /// The uniform header, binding 2.
    pub header: &'a [u8],
    /// Binding 3 (read-only storage, or uniform in the variant for scenes
    /// that fit).
    pub quadrics: &'a [u8],
    /// Binding 4.
    pub objects: &'a [u8],
    /// Binding 5.
    pub materials: &'a [u8],
    /// Binding 6.
    pub lights: &'a [u8],
    /// Binding 7: the solids' parts and cuts.
    pub solids: &'a [u8],
}

/// The generic shader's pipeline, created once; renders any scene.
pub struct GenericPipeline {
    pipeline: wgpu::ComputePipeline,
    workgroup: [u32; 3],
    /// The scene arrays are uniform buffers, not storage.
    uniform: bool,
    /// The module reads the solids (binding 7): a variant for scenes
    /// without a difference, union or merge leaves them out.
    solids: bool,
    /// The module makes an adaptive picture in two passes (binding 8, the
    /// pixels to refine).
    adaptive: bool,
    /// Its first pass writes the flat picture too ([`crate::abi::FLAT`]).
    flat: bool,
}

/// The scene's buffers on the device, in binding order 2..=7.
struct SceneBuffers([wgpu::Buffer; 6]);

impl SceneBuffers {
    /// With `uniform`, the five scene arrays go into uniform buffers of one
    /// whole binding each (the module declares them at that length).
    fn new(gpu: &Gpu, scene: &GenericScene<'_>, uniform: bool) -> Result<Self, GpuError> {
        let bytes = crate::abi::UNIFORM_BINDING_BYTES;
        let arrays = [scene.quadrics, scene.objects, scene.materials, scene.lights, scene.solids];
        if uniform && arrays.iter().any(|a| a.len() > bytes) {
            return Err(GpuError::Pipeline(format!(
                "the generic shader's uniform variant holds {bytes} bytes per scene array; this scene needs the \
                 storage variant"
            )));
        }
        let buffer = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let array = |label: &str, contents: &[u8]| {
            if uniform {
                let mut whole = contents.to_vec();
                whole.resize(bytes, 0);
                buffer(label, &whole, wgpu::BufferUsages::UNIFORM)
            } else {
                buffer(label, contents, wgpu::BufferUsages::STORAGE)
            }
        };
        Ok(Self([
            buffer("generic header", scene.header, wgpu::BufferUsages::UNIFORM),
            array("generic quadrics", scene.quadrics),
            array("generic objects", scene.objects),
            array("generic materials", scene.materials),
            array("generic lights", scene.lights),
            array("generic solids", scene.solids),
        ]))
    }

    /// The bindings the module has: the solids' only where it reads them.
    fn entries(&self, solids: bool) -> Vec<wgpu::BindGroupEntry<'_>> {
        let used = if solids { self.0.len() } else { self.0.len() - 1 };
        self.0[..used]
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: 2 + i as u32, resource: b.as_entire_binding() })
            .collect()
    }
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
            table: None,
            values: None,
            adaptive: None,
            flat: false,
            display: Default::default(),
        };
        let pipeline = create_pipeline(gpu, module, &abi)?;
        // The variant whose scene arrays are uniform buffers (binding 3 tells).
        let uniform = module.global_variables.iter().any(|(_, g)| {
            g.binding.as_ref().is_some_and(|b| (b.group, b.binding) == (0, 3)) && g.space == naga::AddressSpace::Uniform
        });
        let binds =
            |n: u32| module.global_variables.iter().any(|(_, g)| g.binding.as_ref().is_some_and(|b| b.binding == n));
        let (solids, adaptive) = (binds(7), binds(REFINE_BINDING));
        let flat = module.constants.iter().any(|(_, c)| c.name.as_deref() == Some(crate::abi::FLAT));
        Ok(Self { pipeline, workgroup: entry.workgroup_size, uniform, solids, adaptive, flat })
    }

    /// Whether the module makes an adaptive picture ([`Self::render_adaptive`]).
    pub fn is_adaptive(&self) -> bool {
        self.adaptive
    }

    /// An adaptive module's passes (docs/semantics.md §3.1), as
    /// [`super::render_adaptive`] runs a compiled one's: the first pass,
    /// then each batch `next` picks.
    pub fn render_adaptive(
        &self,
        gpu: &Gpu,
        scene: &GenericScene<'_>,
        settings: RenderSettings,
        next: Next<'_>,
    ) -> Result<Passes, GpuError> {
        let buffers = SceneBuffers::new(gpu, scene, self.uniform)?;
        let shape = PassShape {
            workgroup: self.workgroup,
            width: scene.width,
            height: scene.height,
            refine_binding: REFINE_BINDING,
            flat: self.flat,
        };
        Ok(adaptive_passes(gpu, &self.pipeline, shape, &buffers.entries(self.solids), settings, next, None)?.0)
    }

    /// Renders a packed scene: the full image as linear RGBA f32, row-major.
    pub fn render(&self, gpu: &Gpu, scene: &GenericScene<'_>, settings: RenderSettings) -> Result<Vec<f32>, GpuError> {
        let buffers = SceneBuffers::new(gpu, scene, self.uniform)?;
        let frame = run_tiles(
            gpu,
            &self.pipeline,
            self.workgroup,
            scene.width,
            scene.height,
            settings,
            &buffers.entries(self.solids),
            None,
        )?;
        Ok(frame.pixels)
    }

    /// `warmup` frames, then `runs` timed ones (GPU timestamps where the
    /// device has them), as [`super::time_render`] times a compiled shader.
    /// The scene is uploaded once, before them.
    pub fn time(
        &self,
        gpu: &Gpu,
        scene: &GenericScene<'_>,
        settings: RenderSettings,
        warmup: usize,
        runs: usize,
        pipeline_seconds: f64,
    ) -> Result<TimedRender, GpuError> {
        let buffers = SceneBuffers::new(gpu, scene, self.uniform)?;
        time_tiles(
            gpu,
            &self.pipeline,
            self.workgroup,
            (scene.width, scene.height),
            settings,
            &buffers.entries(self.solids),
            (warmup, runs),
            pipeline_seconds,
        )
    }
}
