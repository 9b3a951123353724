//! Writing a [`SceneDesc`] as glTF 2.0: one JSON `.gltf` file with its
//! buffer embedded as a base64 data URI.
//!
//! Deterministic bytes: the JSON is serialised from structs (field order
//! fixed by the code, not by a map), floats by serde_json's shortest
//! round-trip form, one buffer laid out object by object. Every attribute
//! is f32 and every index u32, so every view is 4-byte aligned. Base-colour
//! textures are embedded as PNG data URIs, one image per textured material,
//! encoded by the `image` crate's PNG encoder at its fixed default settings
//! (the same bytes for the same texels with the locked crate version).

use glam::{Mat3, Quat, Vec3};
use serde::Serialize;

use crate::build::{CameraDesc, LightDesc, SceneDesc};
use crate::model::LightKind;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// The glTF JSON text of `desc`, ending in a newline.
pub fn to_gltf(desc: &SceneDesc) -> String {
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();

    let mut push_view = |bin: &mut Vec<u8>, bytes: Vec<u8>, target: u32| -> usize {
        views.push(BufferView {
            buffer: 0,
            byte_offset: bin.len(),
            byte_length: bytes.len(),
            target,
        });
        bin.extend_from_slice(&bytes);
        views.len() - 1
    };

    for obj in &desc.objects {
        let floats = |v: &mut dyn Iterator<Item = f32>| -> Vec<u8> {
            v.flat_map(f32::to_le_bytes).collect()
        };
        let pos = push_view(
            &mut bin,
            floats(&mut obj.positions.iter().flat_map(|p| p.to_array())),
            ARRAY_BUFFER,
        );
        let nrm = push_view(
            &mut bin,
            floats(&mut obj.normals.iter().flat_map(|p| p.to_array())),
            ARRAY_BUFFER,
        );
        let uv = push_view(
            &mut bin,
            floats(&mut obj.uvs.iter().flat_map(|p| p.to_array())),
            ARRAY_BUFFER,
        );
        let idx = push_view(
            &mut bin,
            obj.indices.iter().flat_map(|i| i.to_le_bytes()).collect(),
            ELEMENT_ARRAY_BUFFER,
        );
        let (min, max) = obj.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let n = obj.positions.len();
        let base = accessors.len();
        accessors.push(Accessor::new(pos, FLOAT, n, "VEC3", Some((min, max))));
        accessors.push(Accessor::new(nrm, FLOAT, n, "VEC3", None));
        accessors.push(Accessor::new(uv, FLOAT, n, "VEC2", None));
        accessors.push(Accessor::new(
            idx,
            UNSIGNED_INT,
            obj.indices.len(),
            "SCALAR",
            None,
        ));
        meshes.push(MeshJson {
            name: obj.name.clone(),
            primitives: vec![Primitive {
                attributes: Attributes {
                    position: base,
                    normal: base + 1,
                    texcoord_0: base + 2,
                },
                indices: base + 3,
                material: obj.material,
                mode: 4,
            }],
        });
        nodes.push(Node {
            name: obj.name.clone(),
            mesh: Some(meshes.len() - 1),
            translation: nonzero(obj.translation),
            ..Node::default()
        });
    }

    let mut lights = Vec::new();
    for (i, l) in desc.lights.iter().enumerate() {
        lights.push(light_json(l));
        nodes.push(Node {
            name: l.name.to_string(),
            translation: nonzero(l.position),
            rotation: Some(look_rotation(l.direction).to_array()),
            extensions: Some(NodeExtensions {
                khr_lights_punctual: NodeLight { light: i },
            }),
            ..Node::default()
        });
    }
    let mut cameras = Vec::new();
    for (i, c) in desc.cameras.iter().enumerate() {
        cameras.push(camera_json(c));
        nodes.push(Node {
            name: c.name.to_string(),
            camera: Some(i),
            translation: nonzero(c.position),
            rotation: Some(look_rotation(c.target - c.position).to_array()),
            ..Node::default()
        });
    }

    let mut images = Vec::new();
    let mut textures = Vec::new();
    let materials = desc
        .materials
        .iter()
        .map(|m| {
            let base_color_texture = m.texture.as_ref().map(|t| {
                images.push(ImageJson {
                    name: t.name.to_string(),
                    uri: format!(
                        "data:image/png;base64,{}",
                        crate::base64::encode(&png_bytes(t))
                    ),
                });
                textures.push(TextureJson {
                    source: images.len() - 1,
                });
                TextureRef {
                    index: textures.len() - 1,
                }
            });
            let peak = m.emission.iter().copied().fold(0.0f32, f32::max);
            let (factor, strength) = if peak > 1.0 {
                (m.emission.map(|e| e / peak), Some(peak))
            } else {
                (m.emission, None)
            };
            MaterialJson {
                name: m.name.to_string(),
                pbr_metallic_roughness: Pbr {
                    base_color_factor: [m.albedo[0], m.albedo[1], m.albedo[2], 1.0],
                    base_color_texture,
                    metallic_factor: 0.0,
                    roughness_factor: 1.0,
                },
                emissive_factor: (peak > 0.0).then_some(factor),
                extensions: strength.map(|s| MaterialExtensions {
                    strength: EmissiveStrength {
                        emissive_strength: s,
                    },
                }),
            }
        })
        .collect::<Vec<_>>();
    let uses_strength = materials.iter().any(|m| m.extensions.is_some());
    let mut used = vec!["KHR_lights_punctual"];
    if uses_strength {
        used.push("KHR_materials_emissive_strength");
    }

    let root = Root {
        asset: Asset {
            generator: "eyelight-scene",
            version: "2.0",
        },
        extensions_used: used,
        extensions: RootExtensions {
            khr_lights_punctual: RootLights { lights },
        },
        scene: 0,
        scenes: vec![SceneJson {
            name: desc.name.to_string(),
            nodes: (0..nodes.len()).collect(),
            extras: desc.sky.as_ref().map(|s| SceneExtras {
                eyelight: SkyJson {
                    sky_luminance: s.rgb(),
                },
            }),
        }],
        nodes,
        meshes,
        materials,
        textures,
        images,
        cameras,
        accessors,
        buffer_views: views,
        buffers: vec![Buffer {
            byte_length: bin.len(),
            uri: format!(
                "data:application/octet-stream;base64,{}",
                crate::base64::encode(&bin)
            ),
        }],
    };
    let mut text = serde_json::to_string_pretty(&root).expect("plain structs serialise");
    text.push('\n');
    text
}

/// A texture's texels as PNG (8-bit RGBA).
fn png_bytes(t: &crate::build::TextureDesc) -> Vec<u8> {
    use image::ImageEncoder;
    assert_eq!(
        t.rgba8.len(),
        4 * t.width as usize * t.height as usize,
        "texture {}: {}×{} needs {} bytes",
        t.name,
        t.width,
        t.height,
        4 * t.width * t.height
    );
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(&t.rgba8, t.width, t.height, image::ExtendedColorType::Rgba8)
        .expect("an in-memory PNG of checked size encodes");
    out
}

/// The rotation taking glTF's local −Z (the way lights and cameras point)
/// to `dir`, keeping +Y up where it can (a vertical `dir` uses −Z as up).
pub fn look_rotation(dir: Vec3) -> Quat {
    let back = -dir.normalize();
    let up_hint = if back.cross(Vec3::Y).length_squared() < 1e-8 {
        Vec3::NEG_Z
    } else {
        Vec3::Y
    };
    let right = up_hint.cross(back).normalize();
    let up = back.cross(right);
    Quat::from_mat3(&Mat3::from_cols(right, up, back)).normalize()
}

fn nonzero(v: Vec3) -> Option<[f32; 3]> {
    (v != Vec3::ZERO).then(|| v.to_array())
}

fn light_json(l: &LightDesc) -> LightJson {
    let color = l.color.unit_rgb().expect("builder colours are valid");
    let (kind, spot) = match l.kind {
        LightKind::Point => ("point", None),
        LightKind::Directional => ("directional", None),
        LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => (
            "spot",
            Some(Spot {
                inner_cone_angle,
                outer_cone_angle,
            }),
        ),
    };
    LightJson {
        name: l.name.to_string(),
        kind,
        color: color.map(|c| c as f32),
        intensity: l.intensity,
        spot,
        extras: l.stands_in_for.map(|s| LightExtras {
            eyelight: StandIn {
                stands_in_for: s.to_string(),
            },
        }),
    }
}

fn camera_json(c: &CameraDesc) -> CameraJson {
    CameraJson {
        name: c.name.to_string(),
        kind: "perspective",
        perspective: Perspective {
            aspect_ratio: c.aspect,
            yfov: c.yfov,
            znear: 0.01,
        },
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Root {
    asset: Asset,
    extensions_used: Vec<&'static str>,
    extensions: RootExtensions,
    scene: usize,
    scenes: Vec<SceneJson>,
    nodes: Vec<Node>,
    meshes: Vec<MeshJson>,
    materials: Vec<MaterialJson>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    textures: Vec<TextureJson>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    images: Vec<ImageJson>,
    cameras: Vec<CameraJson>,
    accessors: Vec<Accessor>,
    buffer_views: Vec<BufferView>,
    buffers: Vec<Buffer>,
}

#[derive(Serialize)]
struct Asset {
    generator: &'static str,
    version: &'static str,
}

#[derive(Serialize)]
struct RootExtensions {
    #[serde(rename = "KHR_lights_punctual")]
    khr_lights_punctual: RootLights,
}

#[derive(Serialize)]
struct RootLights {
    lights: Vec<LightJson>,
}

#[derive(Serialize)]
struct LightJson {
    name: String,
    #[serde(rename = "type")]
    kind: &'static str,
    color: [f32; 3],
    intensity: f32,
    #[serde(skip_serializing_if = "Option::is_none")]
    spot: Option<Spot>,
    #[serde(skip_serializing_if = "Option::is_none")]
    extras: Option<LightExtras>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Spot {
    inner_cone_angle: f32,
    outer_cone_angle: f32,
}

#[derive(Serialize)]
struct LightExtras {
    eyelight: StandIn,
}

#[derive(Serialize)]
struct StandIn {
    stands_in_for: String,
}

#[derive(Serialize)]
struct SceneJson {
    name: String,
    nodes: Vec<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    extras: Option<SceneExtras>,
}

#[derive(Serialize)]
struct SceneExtras {
    eyelight: SkyJson,
}

#[derive(Serialize)]
struct SkyJson {
    sky_luminance: [f32; 3],
}

#[derive(Serialize, Default)]
struct Node {
    name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    mesh: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    camera: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    translation: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation: Option<[f32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    extensions: Option<NodeExtensions>,
}

#[derive(Serialize, Default)]
struct NodeExtensions {
    #[serde(rename = "KHR_lights_punctual")]
    khr_lights_punctual: NodeLight,
}

#[derive(Serialize, Default)]
struct NodeLight {
    light: usize,
}

#[derive(Serialize)]
struct MeshJson {
    name: String,
    primitives: Vec<Primitive>,
}

#[derive(Serialize)]
struct Primitive {
    attributes: Attributes,
    indices: usize,
    material: usize,
    mode: u32,
}

#[derive(Serialize)]
struct Attributes {
    #[serde(rename = "POSITION")]
    position: usize,
    #[serde(rename = "NORMAL")]
    normal: usize,
    #[serde(rename = "TEXCOORD_0")]
    texcoord_0: usize,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MaterialJson {
    name: String,
    pbr_metallic_roughness: Pbr,
    #[serde(skip_serializing_if = "Option::is_none")]
    emissive_factor: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    extensions: Option<MaterialExtensions>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Pbr {
    base_color_factor: [f32; 4],
    #[serde(skip_serializing_if = "Option::is_none")]
    base_color_texture: Option<TextureRef>,
    metallic_factor: f32,
    roughness_factor: f32,
}

#[derive(Serialize)]
struct TextureRef {
    index: usize,
}

#[derive(Serialize)]
struct TextureJson {
    source: usize,
}

#[derive(Serialize)]
struct ImageJson {
    name: String,
    uri: String,
}

#[derive(Serialize)]
struct MaterialExtensions {
    #[serde(rename = "KHR_materials_emissive_strength")]
    strength: EmissiveStrength,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct EmissiveStrength {
    emissive_strength: f32,
}

#[derive(Serialize)]
struct CameraJson {
    name: String,
    #[serde(rename = "type")]
    kind: &'static str,
    perspective: Perspective,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Perspective {
    aspect_ratio: f32,
    yfov: f32,
    znear: f32,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Accessor {
    buffer_view: usize,
    component_type: u32,
    count: usize,
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max: Option<[f32; 3]>,
}

impl Accessor {
    fn new(
        view: usize,
        component_type: u32,
        count: usize,
        kind: &'static str,
        bounds: Option<(Vec3, Vec3)>,
    ) -> Accessor {
        Accessor {
            buffer_view: view,
            component_type,
            count,
            kind,
            min: bounds.map(|b| b.0.to_array()),
            max: bounds.map(|b| b.1.to_array()),
        }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct BufferView {
    buffer: usize,
    byte_offset: usize,
    byte_length: usize,
    target: u32,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Buffer {
    byte_length: usize,
    uri: String,
}
