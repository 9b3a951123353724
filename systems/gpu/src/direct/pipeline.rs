//! Pipeline building blocks of the raster passes over the scene's triangles (shadow maps,
//! reflective shadow maps, G-buffer), so that each pass states only what differs: its shader,
//! entry points, vertex attributes, colour targets and depth bias; with the compute and
//! bind-group helpers of `eyelight_gpu_core::pipeline`, which every GPU crate shares.

use crate::frame::Vertex;
pub use eyelight_gpu_core::pipeline::{
    buffer_group, compute_pipeline, layouts, shader, storage_entry, texture_entry,
    texture_entry_dim, uniform_entry,
};

/// Depth format of every raster pass (G-buffer, shadow maps, reflective shadow maps).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Which [`Vertex`] fields a raster pass reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexInputs {
    /// Position (location 0) and object index (location 4): depth-only passes.
    PositionObject,
    /// Every field: position 0, normal 1, uv 2, material 3, object 4.
    All,
}

/// What differs between the raster passes over the scene's triangles: every one draws the
/// [`Vertex`] buffer as a two-sided triangle list with a `Less` depth test into
/// [`DEPTH_FORMAT`].
pub struct RasterDesc<'a> {
    pub label: &'a str,
    pub layout: &'a wgpu::PipelineLayout,
    pub module: &'a wgpu::ShaderModule,
    pub vertex_entry: &'a str,
    pub inputs: VertexInputs,
    /// Fragment entry point and colour target formats; `None` for depth only.
    pub fragment: Option<(&'a str, &'a [wgpu::TextureFormat])>,
    /// Constant and slope-scaled depth bias (shadow maps), `(0, 0.0)` for none.
    pub depth_bias: (i32, f32),
}

/// The render pipeline of `desc`.
pub fn raster_pipeline(device: &wgpu::Device, desc: &RasterDesc) -> wgpu::RenderPipeline {
    let position_object = [
        wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x3,
            offset: 0,
            shader_location: 0,
        },
        wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Uint32,
            offset: std::mem::offset_of!(Vertex, object) as u64,
            shader_location: 4,
        },
    ];
    let all = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Uint32, 4 => Uint32
    ];
    let attributes: &[wgpu::VertexAttribute] = match desc.inputs {
        VertexInputs::PositionObject => &position_object,
        VertexInputs::All => &all,
    };
    let targets: Vec<Option<wgpu::ColorTargetState>> = desc
        .fragment
        .map(|(_, formats)| {
            formats
                .iter()
                .map(|&format| {
                    Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(desc.label),
        layout: Some(desc.layout),
        vertex: wgpu::VertexState {
            module: desc.module,
            entry_point: Some(desc.vertex_entry),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: wgpu::DepthBiasState {
                constant: desc.depth_bias.0,
                slope_scale: desc.depth_bias.1,
                clamp: 0.0,
            },
        }),
        multisample: Default::default(),
        fragment: desc.fragment.map(|(entry, _)| wgpu::FragmentState {
            module: desc.module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Records a raster pass drawing every triangle of the scene (instances `instances`, which a
/// shader may read as a layer index) into `colour` targets cleared to 0 and `depth` cleared to
/// 1.
#[allow(clippy::too_many_arguments)]
pub fn draw_scene(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
    colour: &[&wgpu::TextureView],
    depth: &wgpu::TextureView,
    vertices: &wgpu::Buffer,
    indices: &wgpu::Buffer,
    index_count: u32,
    instances: std::ops::Range<u32>,
) {
    let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = colour
        .iter()
        .map(|view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &attachments,
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    pass.set_vertex_buffer(0, vertices.slice(..));
    pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed(0..index_count, 0, instances);
}
