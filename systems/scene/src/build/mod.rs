//! Procedural scenes: a plain description ([`SceneDesc`]) built in code,
//! written to glTF by [`crate::write::to_gltf`], committed in
//! `assets/scenes/` by `eyelight scenes`.
//!
//! Each builder is a pure function: the same description, hence the same
//! bytes, on every machine (no randomness, no clock, no hash-map order).

pub mod atrium;
pub mod bedroom;
pub mod cloister;
pub mod cornell;
pub mod corridor;
pub mod geometry;
pub mod orange_room;
pub mod spectral;
pub mod texture;

use glam::{Vec2, Vec3};

use crate::light_color::LightColor;
use crate::model::LightKind;

/// A scene before it is written: objects in their local frames.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// File stem in `assets/scenes/` (`cornell` → `cornell.gltf`).
    pub name: &'static str,
    pub materials: Vec<MaterialDesc>,
    pub objects: Vec<ObjectDesc>,
    pub lights: Vec<LightDesc>,
    pub cameras: Vec<CameraDesc>,
    /// The sky seen where rays leave the scene (see
    /// [`crate::model::Scene::sky`]); `None`: black.
    pub sky: Option<SkyDesc>,
}

/// A uniform sky of `luminance` cd/m² with the chromaticity of `color`.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyDesc {
    pub color: LightColor,
    pub luminance: f64,
}

impl SkyDesc {
    /// Linear Rec.709 cd/m² per channel.
    pub fn rgb(&self) -> [f32; 3] {
        let u = self.color.unit_rgb().expect("builder colours are valid");
        [0, 1, 2].map(|c| (u[c] * self.luminance) as f32)
    }
}

/// A diffuse material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    pub name: &'static str,
    /// Diffuse albedo, linear Rec.709 in [0, 1]; with a texture, the factor
    /// its decoded texels are multiplied by (glTF's rule).
    pub albedo: [f32; 3],
    /// Base-colour texture, written as an embedded PNG; `None`: none.
    pub texture: Option<TextureDesc>,
    /// Emitted luminance per channel, cd/m² (see
    /// [`crate::model::Material::emission`]); zeros for none.
    pub emission: [f32; 3],
}

impl MaterialDesc {
    pub fn diffuse(name: &'static str, albedo: [f32; 3]) -> MaterialDesc {
        MaterialDesc {
            name,
            albedo,
            texture: None,
            emission: [0.0; 3],
        }
    }

    /// A diffuse material whose albedo is the texture's (factor 1).
    pub fn textured(name: &'static str, texture: TextureDesc) -> MaterialDesc {
        MaterialDesc {
            name,
            albedo: [1.0; 3],
            texture: Some(texture),
            emission: [0.0; 3],
        }
    }

    /// An emitter of `luminance` cd/m² with the chromaticity of `color`.
    pub fn emitter(
        name: &'static str,
        albedo: [f32; 3],
        color: LightColor,
        luminance: f64,
    ) -> MaterialDesc {
        let rgb = color.unit_rgb().expect("builder colours are valid");
        MaterialDesc {
            name,
            albedo,
            texture: None,
            emission: rgb.map(|c| (c * luminance) as f32),
        }
    }
}

/// A base-colour texture: RGBA, 8 bits, sRGB-encoded, top row first (the
/// form [`crate::model::Texture`] loads back).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureDesc {
    pub name: &'static str,
    pub width: u32,
    pub height: u32,
    /// `width · height · 4` bytes.
    pub rgba8: Vec<u8>,
}

/// One mesh node: triangles in the node's frame, placed at `translation`
/// (the node's origin is the pivot scenario object tracks rotate about).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjectDesc {
    pub name: String,
    pub material: usize,
    pub translation: Vec3,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    pub indices: Vec<u32>,
}

impl ObjectDesc {
    pub fn new(name: impl Into<String>, material: usize, translation: Vec3) -> ObjectDesc {
        ObjectDesc {
            name: name.into(),
            material,
            translation,
            ..ObjectDesc::default()
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// A punctual light.
#[derive(Clone, Debug, PartialEq)]
pub struct LightDesc {
    pub name: &'static str,
    pub kind: LightKind,
    pub position: Vec3,
    /// Direction the light shines along (need not be unit length).
    pub direction: Vec3,
    pub color: LightColor,
    /// cd (point, spot) or lx (directional).
    pub intensity: f32,
    pub stands_in_for: Option<&'static str>,
}

/// A perspective camera looking from `position` at `target`, +Y up.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraDesc {
    pub name: &'static str,
    pub position: Vec3,
    pub target: Vec3,
    /// Vertical field of view, radians.
    pub yfov: f32,
    pub aspect: f32,
}

impl SceneDesc {
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(ObjectDesc::triangle_count).sum()
    }
}

/// Every project scene, in a fixed order.
pub fn all() -> Vec<SceneDesc> {
    vec![
        cornell::build(),
        corridor::build(),
        orange_room::build(),
        bedroom::build(),
        atrium::build(),
        cloister::build(),
    ]
}
