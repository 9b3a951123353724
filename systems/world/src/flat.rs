//! A cheap, analytic CPU renderer for tests and replays without a GPU.
//!
//! Every pixel sees a grey Lambertian surface of albedo `ρ` = 0.5 at the
//! camera, lit by every light that is on without occlusion: illuminance
//! `E = I / d²` (lx) for a point or spot light of `I` cd at distance `d` m
//! (at least 0.25 m; the spot cone is ignored), `E = E_⊥` for a directional
//! light; luminance `L = ρ·E/π` (cd/m², Lambert's law), in the light's
//! colour (unit luminance, so `Y = L`). A vertical ramp (factor 0.5 at the
//! top row to 1.5 at the bottom) gives the frame a spread of luminances.
//! Object poses do not change the frame.
//!
//! Illuminant evidence: it draws no emitter, so an emitter mask it is asked
//! for is all `false`; it models no light field around the eye and no
//! separate irradiance pass, so it refuses a request for `eye_lpv`,
//! `eye_cube` or `surface_irradiance`.

use anyhow::Result;
use eyelight_gpu::FrameReport;
use eyelight_scene::LightKind;

use crate::renderer::{FrameIlluminants, FrameInputs, HdrFrame, Renderer};

/// The test renderer (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FlatRenderer {
    pub width: u32,
    pub height: u32,
}

impl Renderer for FlatRenderer {
    fn render(&mut self, inputs: &FrameInputs) -> Result<HdrFrame> {
        let req = inputs.illuminants;
        for (asked, name) in [
            (req.eye_lpv, "eye_lpv"),
            (req.eye_cube, "eye_cube"),
            (req.surface_irradiance, "surface_irradiance"),
        ] {
            if asked {
                anyhow::bail!(
                    "the flat renderer makes no {name} illuminant evidence (use a renderer that does, e.g. the GPU renderer)"
                );
            }
        }
        const ALBEDO: f32 = 0.5;
        let mut rgb = [0f32; 3];
        for l in &inputs.lights {
            let e = match l.kind {
                LightKind::Directional => l.intensity,
                _ => {
                    let d2 = (l.position - inputs.camera.position).length_squared();
                    l.intensity / d2.max(0.0625)
                }
            };
            let lum = ALBEDO * e / std::f32::consts::PI;
            for (c, k) in rgb.iter_mut().zip(l.color) {
                *c += lum * k;
            }
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let mut pixels = Vec::with_capacity(w * h);
        for y in 0..h {
            let ramp = 0.5 + y as f32 / (h.max(2) - 1) as f32;
            pixels.extend(std::iter::repeat_n(rgb.map(|c| c * ramp), w));
        }
        Ok(HdrFrame {
            width: self.width,
            height: self.height,
            pixels,
            report: FrameReport::default(),
            illuminants: FrameIlluminants {
                emitter_mask: if req.emitter_mask {
                    vec![false; w * h]
                } else {
                    Vec::new()
                },
                ..FrameIlluminants::default()
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eyelight_scene::{Camera, Light};
    use glam::{Quat, Vec3};

    #[test]
    fn a_point_light_gives_lamberts_luminance() {
        // 100 cd at 2 m: E = 25 lx; L = 0.5 · 25 / π cd/m² at ramp 1 (the
        // middle row of 3).
        let inputs = FrameInputs {
            camera: Camera {
                name: "c".into(),
                position: Vec3::ZERO,
                rotation: Quat::IDENTITY,
                yfov: 1.0,
                aspect: None,
                znear: 0.01,
                zfar: None,
            },
            lights: vec![Light {
                name: "l".into(),
                kind: LightKind::Point,
                position: Vec3::new(0.0, 2.0, 0.0),
                direction: Vec3::NEG_Y,
                color: [1.0, 1.0, 1.0],
                intensity: 100.0,
                range: None,
                stands_in_for: None,
            }],
            objects: vec![],
            cascades: vec![],
            illuminants: Default::default(),
        };
        let f = FlatRenderer {
            width: 2,
            height: 3,
        }
        .render(&inputs)
        .unwrap();
        let want = 0.5 * 25.0 / std::f32::consts::PI;
        assert!((f.pixels[2][1] - want).abs() < 1e-5 * want);
        assert!((f.pixels[0][1] - 0.5 * want).abs() < 1e-5 * want);
        assert!((f.pixels[4][1] - 1.5 * want).abs() < 1e-5 * want);
    }
}
