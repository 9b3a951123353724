//! White balance of a still image on the GPU: the passes
//! `eyelight balance --gpu` runs (the CPU command is the specification).
//!
//! The image is uploaded once; [`StillBalance::estimate`] runs a
//! [`WhiteBalancePass`] estimate on it (any estimator),
//! [`StillBalance::log_average`] the luminance statistics' log-average
//! (for a CIECAM02 degree of adaptation from the image), and
//! [`StillBalance::apply`] the correction matrix (the prepare pass of
//! [`ToneMapPass`], with the CPU's identity skip) and reads the balanced
//! pixels back. The matrix itself is made on the CPU from the estimate
//! (`eyelight_whitebalance::correction`), a few f64 operations.

use crate::context::{GpuContext, GpuError};
use crate::stats::LuminanceStatsPass;
use crate::tonemap::ToneMapPass;
use crate::whitebalance::WhiteBalancePass;
use eyelight_color::Mat3f;
use eyelight_whitebalance::{Estimate, EstimateOptions, Estimator};

/// A still image on the device with the passes that balance it.
pub struct StillBalance {
    width: u32,
    height: u32,
    stats: LuminanceStatsPass,
    wb: WhiteBalancePass,
    wb_group: wgpu::BindGroup,
    tonemap: ToneMapPass,
    prepare_group: wgpu::BindGroup,
    output: wgpu::Buffer,
}

impl StillBalance {
    /// Uploads the `width × height` linear Rec.709 `pixels` (row-major).
    pub fn new(
        gpu: &GpuContext,
        width: u32,
        height: u32,
        pixels: &[[f32; 3]],
    ) -> Result<StillBalance, GpuError> {
        let n = width
            .checked_mul(height)
            .filter(|&n| n > 0 && n as usize == pixels.len())
            .ok_or_else(|| {
                GpuError::Unsupported(format!(
                    "{} pixels for a {width}×{height} image",
                    pixels.len()
                ))
            })?;
        let stats = LuminanceStatsPass::new(gpu, n)?;
        stats.upload(gpu, pixels)?;
        let mut wb = WhiteBalancePass::new(gpu, n)?;
        let wb_group = wb.bind(gpu, stats.input());
        let tonemap = ToneMapPass::new(gpu, n)?;
        let output = gpu.checked(|| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("balanced"),
                size: n as u64 * 12,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        })?;
        let prepare_group = tonemap.bind_prepare(gpu, stats.input(), &output);
        Ok(StillBalance {
            width,
            height,
            stats,
            wb,
            wb_group,
            tonemap,
            prepare_group,
            output,
        })
    }

    /// The illuminant estimate of the image ([`WhiteBalancePass::estimate`]).
    pub fn estimate(
        &mut self,
        gpu: &GpuContext,
        estimator: &Estimator,
        opts: &EstimateOptions,
    ) -> Result<Estimate, GpuError> {
        let size = (self.width, self.height);
        self.wb.estimate(gpu, &self.wb_group, size, estimator, opts)
    }

    /// The image's log-average luminance `exp(mean(ln(δ + Y)))`, cd/m² if
    /// the image is (the statistics pass, the mirror of
    /// `eyelight_hdr::luminance_stats`).
    pub fn log_average(&self, gpu: &GpuContext, delta: f64) -> Result<f64, GpuError> {
        let n = self.width * self.height;
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.stats.encode(gpu, &mut enc, n, delta)?;
        gpu.queue.submit([enc.finish()]);
        Ok(self.stats.read(gpu, n, delta)?.log_average)
    }

    /// `m · pixel` for every pixel (the identity leaves the image as it is,
    /// as `eyelight_whitebalance::apply`), read back.
    pub fn apply(&self, gpu: &GpuContext, m: &Mat3f) -> Result<Vec<[f32; 3]>, GpuError> {
        let n = self.width * self.height;
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.tonemap
            .encode_prepare(gpu, &mut enc, &self.prepare_group, n, Some(m), 1.0)?;
        gpu.queue.submit([enc.finish()]);
        let bytes = gpu.read_buffer(&self.output, n as u64 * 12)?;
        Ok(bytes
            .chunks_exact(12)
            .map(|c| {
                let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                [f(0), f(4), f(8)]
            })
            .collect())
    }
}
