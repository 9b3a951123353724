//! The Gaussian blur of `eyelight_image::filter::gaussian` on the device
//! (`gaussian.wgsl`): the sampled FIR below σ = 4 px
//! (`RECURSIVE_FROM_SIGMA`), the recursive filter of Young & van Vliet
//! 1995 ("Recursive implementation of the Gaussian filter", Signal
//! Processing 44) from there, each with the CPU's border renormalisation,
//! coefficients, padding and pass order, so that the CPU stays the
//! specification. Everything a blur needs — coefficients, normalisers,
//! parameters, bind groups — is made once in [`Blur::new`]; recording one
//! is three dispatches at most.

use eyelight_image::filter::gaussian::{
    fir_norm, fir_radius, gaussian_kernel, yvv_coefficients, yvv_norm, RECURSIVE_FROM_SIGMA,
};
use wgpu::util::DeviceExt;

use super::super::{bind_buffers, compute_pipeline, layout, Slot};

/// The shader of the blur passes.
pub const SHADER: &str = include_str!("gaussian.wgsl");

/// The blur pipelines, shared by every blur of an operator.
pub(crate) struct BlurPipelines {
    layout: wgpu::BindGroupLayout,
    copy: wgpu::ComputePipeline,
    fir_x: wgpu::ComputePipeline,
    fir_y: wgpu::ComputePipeline,
    yvv_cols: wgpu::ComputePipeline,
    yvv_rows: wgpu::ComputePipeline,
}

impl BlurPipelines {
    pub(crate) fn new(d: &wgpu::Device) -> BlurPipelines {
        use Slot::*;
        let layout = layout(d, "gaussian", &[Read, Write, Write, Write, Read, Uniform]);
        let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gaussian"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gaussian.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let p = |e| compute_pipeline(d, &pl, &module, e);
        BlurPipelines {
            copy: p("copy"),
            fir_x: p("fir_x"),
            fir_y: p("fir_y"),
            yvv_cols: p("yvv_cols"),
            yvv_rows: p("yvv_rows"),
            layout,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    Copy,
    Fir,
    Recursive,
}

/// The method of `GaussianBlur::blur` for σ pixels, and the FIR radius or
/// the recursive padding (`⌈4σ⌉`).
fn method(sigma: f32) -> (Method, usize) {
    if !(sigma.is_finite() && sigma >= 0.1) {
        (Method::Copy, 0)
    } else if sigma < RECURSIVE_FROM_SIGMA {
        (Method::Fir, fir_radius(sigma))
    } else {
        (Method::Recursive, fir_radius(sigma))
    }
}

/// Floats of the scratch buffer a blur of σ on a `w × h` image needs (the
/// recursive filter's causal lines; 1 for the others).
pub(crate) fn scratch_len(w: usize, h: usize, sigma: f32) -> usize {
    match method(sigma) {
        (Method::Recursive, pad) => ((h + pad) * w).max(h * (w + pad)),
        _ => 1,
    }
}

/// One blur of a fixed σ on a fixed `w × h` image, from one buffer into
/// another (made once).
pub(crate) struct Blur {
    method: Method,
    w: u32,
    h: u32,
    group: wgpu::BindGroup,
}

/// The buffers of a blur: source and destination (`w·h` f32), an
/// intermediate image (`w·h`) and the scratch ([`scratch_len`]).
pub(crate) struct BlurBuffers<'a> {
    pub src: &'a wgpu::Buffer,
    pub dst: &'a wgpu::Buffer,
    pub tmp: &'a wgpu::Buffer,
    pub scratch: &'a wgpu::Buffer,
}

impl Blur {
    /// The blur by σ pixels of a `w × h` image (`GaussianBlur::blur`'s
    /// method for σ, its coefficients computed here as the CPU computes
    /// them).
    pub(crate) fn new(
        d: &wgpu::Device,
        p: &BlurPipelines,
        w: usize,
        h: usize,
        sigma: f32,
        b: BlurBuffers,
    ) -> Blur {
        let (m, r) = method(sigma);
        let mut coef = Vec::new();
        let mut c = [0.0f32; 4];
        let (mut nx, mut ny) = (Vec::new(), Vec::new());
        match m {
            Method::Copy => coef.push(0.0),
            Method::Fir => {
                gaussian_kernel(sigma, &mut coef);
                fir_norm(&coef, w, &mut nx);
                fir_norm(&coef, h, &mut ny);
                coef.extend_from_slice(&nx);
                coef.extend_from_slice(&ny);
            }
            Method::Recursive => {
                let k = yvv_coefficients(sigma as f64);
                c = [k.0, k.1, k.2, k.3];
                let mut line = Vec::new();
                yvv_norm(w, r, k, &mut line, &mut nx);
                yvv_norm(h, r, k, &mut line, &mut ny);
                coef.extend_from_slice(&nx);
                coef.extend_from_slice(&ny);
            }
        }
        let coef = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("gaussian coefficients"),
            contents: bytemuck::cast_slice(&coef),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let words: [u32; 8] = [
            w as u32,
            h as u32,
            r as u32,
            r as u32,
            c[0].to_bits(),
            c[1].to_bits(),
            c[2].to_bits(),
            c[3].to_bits(),
        ];
        let params = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("gaussian params"),
            contents: bytemuck::cast_slice(&words),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let group = bind_buffers(
            d,
            &p.layout,
            "gaussian",
            &[b.src, b.dst, b.tmp, b.scratch, &coef, &params],
        );
        Blur {
            method: m,
            w: w as u32,
            h: h as u32,
            group,
        }
    }

    /// Records the blur.
    pub(crate) fn encode(&self, p: &BlurPipelines, pass: &mut wgpu::ComputePass) {
        pass.set_bind_group(0, &self.group, &[]);
        let (gx, gy) = (self.w.div_ceil(16), self.h.div_ceil(16));
        match self.method {
            Method::Copy => {
                pass.set_pipeline(&p.copy);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            Method::Fir => {
                pass.set_pipeline(&p.fir_x);
                pass.dispatch_workgroups(gx, gy, 1);
                pass.set_pipeline(&p.fir_y);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            Method::Recursive => {
                pass.set_pipeline(&p.yvv_cols);
                pass.dispatch_workgroups(self.w.div_ceil(64), 1, 1);
                pass.set_pipeline(&p.yvv_rows);
                pass.dispatch_workgroups(self.h.div_ceil(64), 1, 1);
            }
        }
    }
}
