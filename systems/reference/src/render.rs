//! Progressive rendering of one frame: samples are added in passes, each
//! pixel keeps exact sums of its samples and of their squares
//! ([`crate::accum`]), so the mean and the variance of the mean are known
//! at any time.
//!
//! Sample s of pixel p is drawn from its own random stream
//! ([`Rng::for_sample`]) and the sums are integers, so a render is
//! bit-identical for any thread count, any split of the samples into
//! passes, and any split of the sample range over processes whose
//! accumulations are added afterwards.

use eyelight_scene::{Camera, Light, Scene};
use glam::Vec3;
use rayon::prelude::*;

use crate::accum::Accumulation;
use crate::rng::Rng;
use crate::trace::{Bounces, Emitters, Tracer};

/// Largest frame, pixels (8192²).
pub const MAX_PIXELS: u64 = 1 << 26;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    pub bounces: Bounces,
    pub emitters: Emitters,
    /// Seed of every random stream.
    pub seed: u64,
    /// Jitter each sample uniformly over its pixel (a box filter, which is
    /// what averaging a rasterised frame over sub-pixel offsets gives);
    /// `false`: every sample through the pixel centre, as a rasteriser
    /// samples without anti-aliasing.
    pub jitter: bool,
}

impl Default for Options {
    /// One bounce (what the LPV models), stand-ins as the renderer lights,
    /// seed 1, jittered.
    fn default() -> Options {
        Options {
            bounces: Bounces::One,
            emitters: Emitters::StandIns,
            seed: 1,
            jitter: true,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ReferenceError {
    #[error("frame size {width}x{height}: each side must be at least 1 and the frame at most {MAX_PIXELS} pixels")]
    Size { width: u32, height: u32 },
    #[error("camera '{0}': the vertical field of view must be in (0, π)")]
    FieldOfView(String),
    #[error("mesh {mesh}: material {material} does not exist ({materials} materials)")]
    Material {
        mesh: usize,
        material: usize,
        materials: usize,
    },
    #[error("material '{0}': texture {1} does not exist")]
    Texture(String, usize),
    #[error("samples {0}: must be in 1..={max}", max = crate::eye::MAX_EYE_SAMPLES)]
    EyeSamples(u32),
    #[error("eye at {0:?} looking along {1:?}: the position must be finite and the direction finite and non-zero")]
    EyeRay([f32; 3], [f32; 3]),
}

/// The pinhole camera of a scene camera: rays through the image plane at
/// distance 1 along the view direction, vertical half-extent tan(fov/2),
/// horizontal half-extent that times width/height — the projection of the
/// GPU renderer.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pinhole {
    pub(crate) origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
}

impl Pinhole {
    /// The pinhole of `camera` for a `width × height` frame (unchecked:
    /// [`Reference::new`] checks the size and the field of view).
    pub(crate) fn of(camera: &Camera, width: u32, height: u32) -> Pinhole {
        let tan = libm::tanf(0.5 * camera.yfov);
        let aspect = width as f32 / height as f32;
        let r = camera.rotation.normalize();
        Pinhole {
            origin: camera.position,
            forward: r * Vec3::NEG_Z,
            right: r * Vec3::X * (tan * aspect),
            up: r * Vec3::Y * tan,
        }
    }

    /// The unit direction through the frame point (`fx`, `fy`) in pixels
    /// from the top-left corner.
    pub(crate) fn direction(&self, fx: f32, fy: f32, width: u32, height: u32) -> Vec3 {
        let sx = 2.0 * fx / width as f32 - 1.0;
        let sy = 1.0 - 2.0 * fy / height as f32;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }
}

/// Check a frame's size and its camera's field of view.
pub(crate) fn check_view(camera: &Camera, width: u32, height: u32) -> Result<(), ReferenceError> {
    if width == 0 || height == 0 || width as u64 * height as u64 > MAX_PIXELS {
        return Err(ReferenceError::Size { width, height });
    }
    if !(camera.yfov > 0.0 && camera.yfov < std::f32::consts::PI) {
        return Err(ReferenceError::FieldOfView(camera.name.clone()));
    }
    Ok(())
}

/// A frame being rendered.
pub struct Reference {
    tracer: Tracer,
    eye: Pinhole,
    width: u32,
    height: u32,
    options: Options,
    acc: Accumulation,
}

impl Reference {
    /// Prepare a `width × height` frame of `scene`, lit by `lights`, seen
    /// from `camera`. No sample is taken yet.
    pub fn new(
        scene: &Scene,
        lights: &[Light],
        camera: &Camera,
        width: u32,
        height: u32,
        options: Options,
    ) -> Result<Reference, ReferenceError> {
        check_view(camera, width, height)?;
        for (i, m) in scene.meshes.iter().enumerate() {
            if m.material >= scene.materials.len() {
                return Err(ReferenceError::Material {
                    mesh: i,
                    material: m.material,
                    materials: scene.materials.len(),
                });
            }
        }
        for m in &scene.materials {
            if let Some(t) = m.albedo_texture.filter(|&t| t >= scene.textures.len()) {
                return Err(ReferenceError::Texture(m.name.clone(), t));
            }
        }
        let eye = Pinhole::of(camera, width, height);
        Ok(Reference {
            tracer: Tracer::new(scene, lights, options.bounces, options.emitters),
            eye,
            width,
            height,
            options,
            acc: Accumulation::new(width, height, 0),
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Samples per pixel taken so far.
    pub fn samples(&self) -> u32 {
        self.acc.samples()
    }

    /// Drop every sample taken and continue from sample `first`: the
    /// samples `first..` of the one sequence, for a render split over
    /// several processes ([`Accumulation::absorb`] joins them).
    pub fn start_at(&mut self, first: u32) {
        self.acc = Accumulation::new(self.width, self.height, first);
    }

    /// The exact sums of the samples taken.
    pub fn accumulation(&self) -> &Accumulation {
        &self.acc
    }

    /// Take `spp` more samples in every pixel (rows in parallel).
    pub fn add_samples(&mut self, spp: u32) {
        let (w, h) = (self.width as usize, self.height as usize);
        let first = self.acc.end() as u64;
        let (tracer, eye, o) = (&self.tracer, self.eye, self.options);
        self.acc
            .sums_mut()
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(y, row)| {
                for (x, s) in row.iter_mut().enumerate() {
                    let pixel = (y * w + x) as u64;
                    for k in first..first + spp as u64 {
                        let mut rng = Rng::for_sample(o.seed, pixel, k);
                        let (jx, jy) = if o.jitter {
                            (rng.next_f32(), rng.next_f32())
                        } else {
                            (0.5, 0.5)
                        };
                        let dir = eye.direction(x as f32 + jx, y as f32 + jy, w as u32, h as u32);
                        let (t, i) = tracer.radiance(eye.origin, dir, &mut rng);
                        s.add_sample(t.to_array(), i.to_array());
                    }
                }
            });
        self.acc.counted(spp);
    }

    /// The mean radiance per pixel, cd/m² (linear Rec.709), row-major, top
    /// row first.
    pub fn mean(&self) -> Vec<[f32; 3]> {
        self.acc.mean()
    }

    /// The indirect term alone (see [`crate::trace`]).
    pub fn indirect(&self) -> Vec<[f32; 3]> {
        self.acc.indirect()
    }

    /// The direct term (light reflected off at most one surface; see
    /// [`crate::trace`]): total minus indirect, per sample.
    pub fn direct(&self) -> Vec<[f32; 3]> {
        self.acc.direct()
    }

    /// The variance of each pixel's mean, (cd/m²)²: the unbiased sample
    /// variance over the samples, divided by their number (0 with fewer
    /// than two samples).
    pub fn variance(&self) -> Vec<[f32; 3]> {
        self.acc.variance()
    }

    /// The variance of each pixel's indirect mean.
    pub fn indirect_variance(&self) -> Vec<[f32; 3]> {
        self.acc.indirect_variance()
    }

    /// The frame's own noise: the relative standard error of the frame's
    /// mean luminance (Rec.709 Y), and the median over lit pixels of each
    /// pixel's relative standard error.
    pub fn noise(&self) -> Noise {
        self.acc.noise()
    }
}

/// A render's own noise (see [`Reference::noise`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Standard error of the frame's mean luminance over that mean
    /// (pixels treated as independent).
    pub frame_relative_error: f64,
    /// Median over pixels with light of σ(pixel mean) / pixel mean.
    pub median_pixel_relative_error: f64,
    /// Mean luminance of the frame, cd/m².
    pub mean_luminance: f64,
}
