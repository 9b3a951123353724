//! The scene's surface samples on the GPU: fixed object-space samples of every triangle
//! (`eyelight_lpv::surface`), moved by their objects' transforms into texel records each
//! frame (`samples.wgsl`), for the geometry volumes and the emissive VPLs. Unlike the camera
//! surfels they do not depend on the view, so the geometry volume of a static scene keeps its
//! bits while the camera moves.

use crate::context::{new_buffer, GpuContext, GpuError};
use crate::direct::pipeline::{compute_pipeline, layouts, shader, storage_entry};
use crate::direct::SceneBuffers;
use crate::frame::SceneData;
use crate::rsm::TEXEL_FLOATS;
use glam::Vec3;

/// The sample-moving shader.
pub const SAMPLES_SHADER: &str = include_str!("samples.wgsl");

/// f32 per sample record (position, area, normal, object, material, 3 unused).
pub const SAMPLE_FLOATS: usize = 12;

/// Most samples of a scene (`2²⁰`, 40 MiB of texel records): [`SurfaceSamplePass::new`]
/// doubles the spacing until the scene's samples fit.
pub const MAX_SAMPLES: u64 = 1 << 20;

const GROUP: u32 = 64;

/// The surface samples of one scene and the pass that moves them.
pub struct SurfaceSamplePass {
    samples: wgpu::Buffer,
    texels: wgpu::Buffer,
    count: u32,
    spacing: f32,
    pipeline: wgpu::ComputePipeline,
    group: wgpu::BindGroup,
}

/// The samples of `data`'s triangles (in the space of each triangle's object) at `spacing`
/// m, doubled until at most [`MAX_SAMPLES`]: the records and the spacing used.
pub fn sample_records(data: &SceneData, spacing: f32) -> (Vec<f32>, u32, f32) {
    let tri = |t: &[u32]| {
        let p = |i: u32| Vec3::from(data.vertices[i as usize].position);
        [p(t[0]), p(t[1]), p(t[2])]
    };
    let mut spacing = spacing;
    loop {
        let total: u64 = data
            .indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = tri(t);
                eyelight_lpv::surface::sample_count(a, b, c, spacing) as u64
            })
            .sum();
        if total <= MAX_SAMPLES || spacing >= 1e6 || spacing.is_nan() {
            break;
        }
        spacing *= 2.0;
    }
    let triangles: Vec<[Vec3; 3]> = data.indices.chunks_exact(3).map(tri).collect();
    let s = eyelight_lpv::sample_triangles(&triangles, spacing);
    let mut records = Vec::with_capacity(s.surfels.len() * SAMPLE_FLOATS);
    for (sf, &t) in s.surfels.iter().zip(&s.triangle) {
        let v = data.vertices[data.indices[3 * t as usize] as usize];
        let p = sf.position;
        let n = sf.normal;
        records.extend_from_slice(&[
            p[0],
            p[1],
            p[2],
            sf.area,
            n[0],
            n[1],
            n[2],
            f32::from_bits(v.object),
            f32::from_bits(v.material),
            0.0,
            0.0,
            0.0,
        ]);
    }
    (records, s.surfels.len() as u32, spacing)
}

impl SurfaceSamplePass {
    /// Samples `data` (the scene as `scene` holds it) at `spacing` m ([`sample_records`]) and
    /// uploads them. Errors on a scene with no sample.
    pub fn new(
        ctx: &GpuContext,
        scene: &SceneBuffers,
        data: &SceneData,
        spacing: f32,
    ) -> Result<SurfaceSamplePass, GpuError> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(GpuError::Unsupported(format!(
                "a surface-sample spacing of {spacing} m (finite and > 0 needed)"
            )));
        }
        let (records, count, spacing) = sample_records(data, spacing);
        if count == 0 {
            return Err(GpuError::Unsupported(
                "a scene whose triangles give no surface sample (all degenerate)".into(),
            ));
        }
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            use wgpu::ShaderStages as S;
            let samples = new_buffer(
                d,
                "surface samples",
                (records.len() * 4) as u64,
                U::STORAGE | U::COPY_DST,
            );
            ctx.queue
                .write_buffer(&samples, 0, bytemuck::cast_slice(&records));
            let texels = new_buffer(
                d,
                "surface sample texels",
                count as u64 * TEXEL_FLOATS as u64 * 4,
                U::STORAGE | U::COPY_SRC | U::COPY_DST,
            );
            let (layout, pipeline_layout) = layouts(
                d,
                "surface samples",
                &[
                    storage_entry(0, S::COMPUTE, true),
                    storage_entry(1, S::COMPUTE, true),
                    storage_entry(2, S::COMPUTE, true),
                    storage_entry(3, S::COMPUTE, false),
                ],
            );
            let module = shader(d, "inject/samples.wgsl", SAMPLES_SHADER);
            let pipeline = compute_pipeline(
                d,
                "surface samples",
                &pipeline_layout,
                &module,
                "move_samples",
            );
            let group = crate::direct::pipeline::buffer_group(
                d,
                "surface samples",
                &layout,
                &[&samples, &scene.objects, &scene.materials, &texels],
            );
            SurfaceSamplePass {
                samples,
                texels,
                count,
                spacing,
                pipeline,
                group,
            }
        })
    }

    /// Records the move of every sample into [`Self::texels`] by the current object
    /// transforms and materials.
    pub fn encode(&self, enc: &mut wgpu::CommandEncoder) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("surface samples"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        pass.dispatch_workgroups(self.count.div_ceil(GROUP), 1, 1);
    }

    /// The texel records (`count` of [`TEXEL_FLOATS`] f32).
    pub fn texels(&self) -> &wgpu::Buffer {
        &self.texels
    }

    /// The object-space sample records ([`SAMPLE_FLOATS`] f32 each).
    pub fn samples(&self) -> &wgpu::Buffer {
        &self.samples
    }

    /// Samples.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// The spacing the samples were made at, m (larger than asked when the scene needed
    /// more than [`MAX_SAMPLES`]).
    pub fn spacing(&self) -> f32 {
        self.spacing
    }
}
