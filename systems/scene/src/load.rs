//! glTF 2.0 loading (`.gltf` with data-URI or external buffers, and `.glb`)
//! into the [`Scene`] model.
//!
//! The file is untrusted: every count and size is checked against the data
//! that holds it and against the limits below before anything is
//! allocated; a damaged file gives one [`SceneError`] naming the file and
//! the element, never a panic. Buffers and images are resolved here (data
//! URIs, the GLB binary chunk, or files beside the scene — relative paths
//! only, no `..`, no other scheme), not by the `gltf` crate's importer.
//!
//! Supported: meshes (triangles, strips and fans; positions, normals,
//! `TEXCOORD_0`, indices), node hierarchies (flattened to world space),
//! `baseColorFactor` and `baseColorTexture`, `emissiveFactor` with
//! `KHR_materials_emissive_strength`, `KHR_lights_punctual`, perspective
//! cameras. Named once in the returned warnings and otherwise ignored:
//! skins, morph targets, animations, the metallic lobe, normal / occlusion
//! / emissive textures, alpha modes, orthographic cameras, extensions other
//! than the two above. Refused: points and lines, sparse accessors, a base
//! colour on another texture set than `TEXCOORD_0`, a required extension
//! this loader lacks.

use std::collections::HashMap;
use std::io::Cursor;
use std::path::{Component, Path, PathBuf};

use glam::{Mat3, Mat4, Vec2, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::khr_lights_punctual::Kind;
use gltf::mesh::Mode;

use crate::error::SceneError;
use crate::light_color::{to_f32, unit_luminance};
use crate::model::{Camera, Light, LightKind, Material, Mesh, Scene, Texture};

/// Largest scene file, and largest external buffer or image file, bytes.
pub const MAX_FILE_BYTES: u64 = 512 << 20;
/// Most vertices over all meshes after flattening instances.
pub const MAX_VERTICES: usize = 1 << 24;
/// Most triangles over all meshes after flattening instances.
pub const MAX_TRIANGLES: usize = 1 << 24;
/// Largest texture side, texels.
pub const MAX_TEXTURE_SIDE: u32 = 8192;
/// Deepest node hierarchy (a cycle in a damaged file ends here).
pub const MAX_NODE_DEPTH: usize = 128;
/// Most node visits while flattening (bounds a hierarchy that shares nodes).
pub const MAX_NODE_VISITS: usize = 1 << 20;

/// What the caller requires of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// Refuse a scene without a perspective camera (default true; a
    /// scenario with its own camera path may turn it off).
    pub require_camera: bool,
    /// Refuse a scene without a punctual light (default true).
    pub require_light: bool,
}

impl Default for LoadOptions {
    fn default() -> LoadOptions {
        LoadOptions {
            require_camera: true,
            require_light: true,
        }
    }
}

/// A loaded scene and what of the file it ignored, each kind named once
/// ("2 skins are not supported (ignored: meshes drawn in their rest pose)").
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    pub scene: Scene,
    pub warnings: Vec<String>,
}

/// Load a `.gltf` or `.glb` file.
pub fn load_gltf(path: &Path, options: &LoadOptions) -> Result<Loaded, SceneError> {
    let bytes = read_bounded(path, path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_gltf_bytes(&bytes, path, base, options)
}

/// Load glTF from bytes; `file` names it in messages and `base` is the
/// folder external buffers and images are read from.
pub fn load_gltf_bytes(
    bytes: &[u8],
    file: &Path,
    base: &Path,
    options: &LoadOptions,
) -> Result<Loaded, SceneError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(SceneError::TooLarge {
            file: file.into(),
            size: bytes.len() as u64,
            limit: MAX_FILE_BYTES,
        });
    }
    let gltf = parse(bytes, file)?;
    let mut loader = Loader {
        file: file.to_path_buf(),
        base: base.to_path_buf(),
        doc: &gltf.document,
        blob: gltf.blob.as_deref(),
        buffers: Vec::new(),
        warnings: Warnings::default(),
        scene: Scene::default(),
        materials: HashMap::new(),
        textures: HashMap::new(),
        vertices: 0,
        triangles: 0,
    };
    loader.load_buffers()?;
    loader.note_unsupported();
    loader.walk_nodes()?;
    if options.require_camera && loader.scene.cameras.is_empty() {
        return Err(SceneError::NoCamera { file: file.into() });
    }
    if options.require_light && loader.scene.lights.is_empty() {
        return Err(SceneError::NoLight { file: file.into() });
    }
    Ok(Loaded {
        scene: loader.scene,
        warnings: loader.warnings.finish(),
    })
}

/// Parse and validate the JSON (and GLB container).
///
/// The `gltf` crate's validation (1.4) indexes the accessor a primitive's
/// `POSITION` names before it checks that the index exists, and panics on a
/// damaged file; that index is checked here first, then the crate validates
/// the rest.
fn parse(bytes: &[u8], file: &Path) -> Result<gltf::Gltf, SceneError> {
    let unchecked =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| parse_error(file, e))?;
    let json = unchecked.document.into_json();
    let accessors = json.accessors.len();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let position = prim
                .attributes
                .get(&gltf::json::validation::Checked::Valid(
                    gltf::Semantic::Positions,
                ))
                .map(|index| index.value());
            if let Some(index) = position.filter(|&i| i >= accessors) {
                return Err(SceneError::Parse {
                    file: file.into(),
                    message: format!(
                        "meshes[{m}].primitives[{p}].attributes.POSITION: accessor {index} \
                         does not exist ({accessors} accessors)"
                    ),
                });
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| parse_error(file, e))?;
    Ok(gltf::Gltf {
        document,
        blob: unchecked.blob,
    })
}

fn parse_error(file: &Path, e: gltf::Error) -> SceneError {
    let message = match e {
        gltf::Error::Validation(list) => {
            let parts: Vec<String> = list
                .iter()
                .take(5)
                .map(|(path, err)| format!("{path}: {err}"))
                .collect();
            let more = list.len().saturating_sub(5);
            if more > 0 {
                format!("{} (and {more} more)", parts.join("; "))
            } else {
                parts.join("; ")
            }
        }
        other => other.to_string(),
    };
    SceneError::Parse {
        file: file.into(),
        message,
    }
}

/// Read a file of at most [`MAX_FILE_BYTES`], checking the size first.
fn read_bounded(path: &Path, named: &Path) -> Result<Vec<u8>, SceneError> {
    let io = |error| SceneError::Io {
        file: named.into(),
        error,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_FILE_BYTES {
        return Err(SceneError::TooLarge {
            file: named.into(),
            size,
            limit: MAX_FILE_BYTES,
        });
    }
    std::fs::read(path).map_err(io)
}

/// Warnings, one line per kind, in the order first met; counts summed.
#[derive(Default)]
struct Warnings {
    items: Vec<(&'static str, usize, &'static str)>,
    extensions: Vec<String>,
}

impl Warnings {
    fn add(&mut self, what: &'static str, n: usize, consequence: &'static str) {
        if n == 0 {
            return;
        }
        match self.items.iter_mut().find(|(w, _, _)| *w == what) {
            Some(item) => item.1 += n,
            None => self.items.push((what, n, consequence)),
        }
    }

    fn finish(self) -> Vec<String> {
        let mut out: Vec<String> = self
            .items
            .into_iter()
            .map(|(what, n, consequence)| format!("{n} × {what} not supported ({consequence})"))
            .collect();
        for ext in self.extensions {
            out.push(format!("extension {ext} not supported (ignored)"));
        }
        out
    }
}

struct Loader<'a> {
    file: PathBuf,
    base: PathBuf,
    doc: &'a gltf::Document,
    blob: Option<&'a [u8]>,
    buffers: Vec<Vec<u8>>,
    warnings: Warnings,
    scene: Scene,
    /// glTF material index (None: the default material) → scene index.
    materials: HashMap<Option<usize>, usize>,
    /// glTF texture index → scene index.
    textures: HashMap<usize, usize>,
    vertices: usize,
    triangles: usize,
}

impl<'a> Loader<'a> {
    fn invalid(&self, element: impl Into<String>, what: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            file: self.file.clone(),
            element: element.into(),
            what: what.into(),
        }
    }

    fn unsupported(&self, element: impl Into<String>, what: impl Into<String>) -> SceneError {
        SceneError::Unsupported {
            file: self.file.clone(),
            element: element.into(),
            what: what.into(),
        }
    }

    fn load_buffers(&mut self) -> Result<(), SceneError> {
        for buffer in self.doc.buffers() {
            let element = format!("buffer {}", buffer.index());
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => self
                    .blob
                    .ok_or_else(|| {
                        self.invalid(
                            &element,
                            "refers to a GLB binary chunk the file does not have",
                        )
                    })?
                    .to_vec(),
                gltf::buffer::Source::Uri(uri) => self.read_uri(uri, &element)?,
            };
            if data.len() < buffer.length() {
                return Err(self.invalid(
                    &element,
                    format!(
                        "holds {} bytes, byteLength says {}",
                        data.len(),
                        buffer.length()
                    ),
                ));
            }
            self.buffers.push(data);
        }
        Ok(())
    }

    /// The bytes of a data URI or of a file beside the scene.
    fn read_uri(&self, uri: &str, element: &str) -> Result<Vec<u8>, SceneError> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let Some((_, payload)) = rest.split_once(";base64,") else {
                return Err(self.unsupported(element, "a data URI that is not base64"));
            };
            return crate::base64::decode(payload)
                .map_err(|e| self.invalid(element, format!("data URI: {e}")));
        }
        let relative = percent_decode(uri)
            .ok_or_else(|| self.invalid(element, format!("URI '{uri}' is not valid")))?;
        let rel = Path::new(&relative);
        let plain = rel
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
        if uri.contains("://") || !plain {
            return Err(self.unsupported(
                element,
                format!(
                    "URI '{uri}' (only data URIs and relative paths inside the scene's folder)"
                ),
            ));
        }
        let path = self.base.join(rel);
        read_bounded(&path, &path)
    }

    fn note_unsupported(&mut self) {
        let doc = self.doc;
        self.warnings.add(
            "animations",
            doc.animations().count(),
            "ignored: scenarios animate scenes",
        );
        self.warnings.add(
            "skins",
            doc.skins().count(),
            "ignored: meshes drawn in their rest pose",
        );
        for ext in doc.extensions_used() {
            if !SUPPORTED_EXTENSIONS.contains(&ext)
                && !self.warnings.extensions.iter().any(|e| e == ext)
            {
                self.warnings.extensions.push(ext.to_string());
            }
        }
    }

    fn walk_nodes(&mut self) -> Result<(), SceneError> {
        let doc = self.doc;
        let scene = doc
            .default_scene()
            .or_else(|| doc.scenes().next())
            .ok_or_else(|| self.invalid("scenes", "the file has no scene"))?;
        self.scene.sky = self.sky(&scene)?;
        let mut stack: Vec<(gltf::Node<'a>, Mat4, usize)> =
            scene.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
        stack.reverse();
        let mut visits = 0usize;
        while let Some((node, parent, depth)) = stack.pop() {
            visits += 1;
            let element = format!("node {}", node.index());
            if depth > MAX_NODE_DEPTH || visits > MAX_NODE_VISITS {
                return Err(self.invalid(
                    element,
                    format!("node hierarchy deeper than {MAX_NODE_DEPTH} or larger than {MAX_NODE_VISITS} visits (a cycle?)"),
                ));
            }
            let local = Mat4::from_cols_array_2d(&node.transform().matrix());
            let world = parent * local;
            if !world.is_finite() {
                return Err(self.invalid(element, "transform is not finite"));
            }
            if let Some(mesh) = node.mesh() {
                self.add_mesh(&node, &mesh, world)?;
            }
            if let Some(light) = node.light() {
                self.add_light(&node, &light, world)?;
            }
            if let Some(camera) = node.camera() {
                self.add_camera(&node, &camera, world)?;
            }
            let children: Vec<_> = node.children().collect();
            for child in children.into_iter().rev() {
                stack.push((child, world, depth + 1));
            }
        }
        Ok(())
    }

    fn add_mesh(
        &mut self,
        node: &gltf::Node,
        mesh: &gltf::Mesh,
        world: Mat4,
    ) -> Result<(), SceneError> {
        let object = node
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("node {}", node.index()));
        let normal_matrix = Mat3::from_mat4(world);
        let det = normal_matrix.determinant();
        if det == 0.0 || !det.is_finite() {
            return Err(self.invalid(format!("node {}", node.index()), "transform is singular"));
        }
        let normal_matrix = normal_matrix.inverse().transpose();
        let mirrored = det < 0.0;
        for prim in mesh.primitives() {
            let element = format!("mesh {} primitive {}", mesh.index(), prim.index());
            let mode = prim.mode();
            if matches!(
                mode,
                Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
            ) {
                return Err(self.unsupported(&element, format!("mode {}", mode_name(mode))));
            }
            self.warnings.add(
                "morph targets",
                prim.morph_targets().count(),
                "ignored: base shape drawn",
            );
            let pos_acc = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| self.invalid(&element, "has no POSITION attribute"))?;
            let count = pos_acc.count();
            if self.vertices + count > MAX_VERTICES {
                return Err(self.invalid(
                    &element,
                    format!("more than {MAX_VERTICES} vertices in the scene"),
                ));
            }
            let positions = self.read_f32(
                &pos_acc,
                &format!("{element} POSITION"),
                &[Dimensions::Vec3],
            )?;
            let normals = match prim.get(&gltf::Semantic::Normals) {
                Some(acc) => {
                    if acc.count() != count {
                        return Err(self.invalid(&element, "NORMAL and POSITION counts differ"));
                    }
                    Some(self.read_f32(&acc, &format!("{element} NORMAL"), &[Dimensions::Vec3])?)
                }
                None => None,
            };
            let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
                Some(acc) => {
                    if acc.count() != count {
                        return Err(self.invalid(&element, "TEXCOORD_0 and POSITION counts differ"));
                    }
                    Some(self.read_f32(
                        &acc,
                        &format!("{element} TEXCOORD_0"),
                        &[Dimensions::Vec2],
                    )?)
                }
                None => None,
            };
            let raw_indices = match prim.indices() {
                Some(acc) => {
                    let ix = self.read_indices(&acc, &format!("{element} indices"))?;
                    if let Some(bad) = ix.iter().find(|&&i| i as usize >= count) {
                        return Err(self.invalid(
                            &element,
                            format!("index {bad} is past the {count} vertices"),
                        ));
                    }
                    ix
                }
                None => (0..count as u32).collect(),
            };
            let mut indices = triangulate(mode, &raw_indices);
            if indices.len() / 3 + self.triangles > MAX_TRIANGLES {
                return Err(self.invalid(
                    &element,
                    format!("more than {MAX_TRIANGLES} triangles in the scene"),
                ));
            }
            let new_vertices = if normals.is_some() {
                count
            } else {
                indices.len()
            };
            if self.vertices + new_vertices > MAX_VERTICES {
                return Err(self.invalid(
                    &element,
                    format!("more than {MAX_VERTICES} vertices in the scene"),
                ));
            }
            if mirrored {
                for tri in indices.chunks_exact_mut(3) {
                    tri.swap(1, 2);
                }
            }
            let material = self.material(prim.material())?;

            let mut out = Mesh {
                object: object.clone(),
                node: node.index(),
                pivot: world.transform_point3(Vec3::ZERO),
                material,
                ..Mesh::default()
            };
            let world_pos: Vec<Vec3> = positions
                .chunks_exact(3)
                .map(|p| world.transform_point3(Vec3::new(p[0], p[1], p[2])))
                .collect();
            let world_uv: Vec<Vec2> = match &uvs {
                Some(uv) => uv.chunks_exact(2).map(|t| Vec2::new(t[0], t[1])).collect(),
                None => vec![Vec2::ZERO; count],
            };
            match normals {
                Some(n) => {
                    out.positions = world_pos;
                    out.normals = n
                        .chunks_exact(3)
                        .map(|v| (normal_matrix * Vec3::new(v[0], v[1], v[2])).normalize_or_zero())
                        .collect();
                    out.uvs = world_uv;
                    out.indices = indices;
                }
                None => {
                    // glTF: without normals, flat normals; every corner gets
                    // its own vertex.
                    for tri in indices.chunks_exact(3) {
                        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| world_pos[i as usize]);
                        let n = (b - a).cross(c - a).normalize_or_zero();
                        for &i in tri {
                            out.indices.push(out.positions.len() as u32);
                            out.positions.push(world_pos[i as usize]);
                            out.normals.push(n);
                            out.uvs.push(world_uv[i as usize]);
                        }
                    }
                }
            }
            self.vertices += out.positions.len();
            self.triangles += out.indices.len() / 3;
            self.scene.meshes.push(out);
        }
        Ok(())
    }

    /// The scene index of a glTF material, converting it on first use.
    fn material(&mut self, m: gltf::Material) -> Result<usize, SceneError> {
        if let Some(&i) = self.materials.get(&m.index()) {
            return Ok(i);
        }
        let el = match m.index() {
            Some(i) => format!("material {i}"),
            None => "default material".to_string(),
        };
        let pbr = m.pbr_metallic_roughness();
        let f = pbr.base_color_factor();
        let albedo = [f[0], f[1], f[2]];
        if !albedo
            .iter()
            .all(|v| v.is_finite() && (0.0..=1.0).contains(v))
        {
            return Err(self.invalid(&el, format!("baseColorFactor {albedo:?} is outside [0, 1]")));
        }
        if m.index().is_some()
            && (pbr.metallic_factor() > 0.0 || pbr.metallic_roughness_texture().is_some())
        {
            self.warnings.add(
                "metallic lobes",
                1,
                "materials treated as diffuse with their base colour",
            );
        }
        self.warnings.add(
            "normal textures",
            m.normal_texture().is_some() as usize,
            "ignored",
        );
        self.warnings.add(
            "occlusion textures",
            m.occlusion_texture().is_some() as usize,
            "ignored",
        );
        self.warnings.add(
            "emissive textures",
            m.emissive_texture().is_some() as usize,
            "emissive factor used alone",
        );
        self.warnings.add(
            "alpha modes",
            (m.alpha_mode() != gltf::material::AlphaMode::Opaque) as usize,
            "surfaces drawn opaque",
        );
        let albedo_texture = match pbr.base_color_texture() {
            Some(info) => {
                if info.tex_coord() != 0 {
                    return Err(self.unsupported(
                        &el,
                        format!(
                            "baseColorTexture on TEXCOORD_{} (only TEXCOORD_0)",
                            info.tex_coord()
                        ),
                    ));
                }
                Some(self.texture(info.texture())?)
            }
            None => None,
        };
        let strength = m.emissive_strength().unwrap_or(1.0);
        let emission = m.emissive_factor().map(|e| e * strength);
        if !emission.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(self.invalid(
                &el,
                format!("emission {emission:?} is negative or not finite"),
            ));
        }
        let material = Material {
            name: m.name().map(str::to_string).unwrap_or_else(|| el.clone()),
            albedo,
            albedo_texture,
            emission,
        };
        self.scene.materials.push(material);
        let i = self.scene.materials.len() - 1;
        self.materials.insert(m.index(), i);
        Ok(i)
    }

    fn texture(&mut self, t: gltf::Texture) -> Result<usize, SceneError> {
        if let Some(&i) = self.textures.get(&t.index()) {
            return Ok(i);
        }
        let image = t.source();
        let element = format!("image {}", image.index());
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => self.view_bytes(&view, &element)?.to_vec(),
            gltf::image::Source::Uri { uri, .. } => self.read_uri(uri, &element)?,
        };
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        limits.max_alloc = Some(4 * (MAX_TEXTURE_SIDE as u64).pow(2) + (64 << 20));
        let mut reader = image::ImageReader::new(Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| self.invalid(&element, e.to_string()))?;
        reader.limits(limits);
        let decoded = reader
            .decode()
            .map_err(|e| self.invalid(&element, format!("cannot decode: {e}")))?
            .to_rgba8();
        let texture = Texture {
            name: image
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| element.clone()),
            width: decoded.width(),
            height: decoded.height(),
            rgba8: decoded.into_raw(),
        };
        if texture.width == 0 || texture.height == 0 {
            return Err(self.invalid(&element, "image is empty"));
        }
        self.scene.textures.push(texture);
        let i = self.scene.textures.len() - 1;
        self.textures.insert(t.index(), i);
        Ok(i)
    }

    /// The bytes of a buffer view, checked against its buffer.
    fn view_bytes(&self, view: &gltf::buffer::View, element: &str) -> Result<&[u8], SceneError> {
        let buffer = &self.buffers[view.buffer().index()];
        let end = view.offset().checked_add(view.length());
        match end {
            Some(end) if end <= buffer.len() => Ok(&buffer[view.offset()..end]),
            _ => Err(self.invalid(
                element,
                format!(
                    "buffer view {} ({} bytes at {}) lies outside buffer {} ({} bytes)",
                    view.index(),
                    view.length(),
                    view.offset(),
                    view.buffer().index(),
                    buffer.len()
                ),
            )),
        }
    }

    /// An accessor's bytes, after checking that every element lies inside
    /// its view: (view bytes, offset, stride, components, component size).
    fn accessor_layout<'b>(
        &'b self,
        acc: &gltf::Accessor,
        element: &str,
    ) -> Result<(&'b [u8], usize, usize, usize, usize), SceneError> {
        if acc.sparse().is_some() {
            return Err(self.unsupported(element, format!("sparse accessor {}", acc.index())));
        }
        let view = acc.view().ok_or_else(|| {
            self.unsupported(
                element,
                format!("accessor {} without a buffer view", acc.index()),
            )
        })?;
        let bytes = self.view_bytes(&view, element)?;
        let comps = match acc.dimensions() {
            Dimensions::Scalar => 1,
            Dimensions::Vec2 => 2,
            Dimensions::Vec3 => 3,
            Dimensions::Vec4 => 4,
            _ => return Err(self.unsupported(element, "a matrix accessor")),
        };
        let csize = match acc.data_type() {
            DataType::I8 | DataType::U8 => 1,
            DataType::I16 | DataType::U16 => 2,
            DataType::U32 | DataType::F32 => 4,
        };
        let elem = comps * csize;
        let stride = view.stride().unwrap_or(elem);
        let count = acc.count();
        let end = count
            .checked_sub(1)
            .map(|last| {
                last.checked_mul(stride)
                    .and_then(|v| v.checked_add(acc.offset()))
                    .and_then(|v| v.checked_add(elem))
            })
            .unwrap_or(Some(0));
        match end {
            Some(end) if end <= bytes.len() && stride >= elem => {
                Ok((bytes, acc.offset(), stride, comps, csize))
            }
            _ => Err(self.invalid(
                element,
                format!(
                    "accessor {} ({count} × {elem} bytes, stride {stride}, offset {}) does not fit buffer view {} ({} bytes)",
                    acc.index(),
                    acc.offset(),
                    view.index(),
                    bytes.len()
                ),
            )),
        }
    }

    /// Float components of an accessor of one of `dims`: f32, or normalised
    /// integers (glTF's rule: unsigned `v / max`, signed `max(v / max, −1)`).
    fn read_f32(
        &self,
        acc: &gltf::Accessor,
        element: &str,
        dims: &[Dimensions],
    ) -> Result<Vec<f32>, SceneError> {
        if !dims.contains(&acc.dimensions()) {
            return Err(self.invalid(
                element,
                format!(
                    "accessor {} is {:?}, expected {:?}",
                    acc.index(),
                    acc.dimensions(),
                    dims[0]
                ),
            ));
        }
        let ty = acc.data_type();
        if ty != DataType::F32 && !acc.normalized() {
            return Err(self.unsupported(
                element,
                format!("accessor {} of non-normalised integers", acc.index()),
            ));
        }
        let (bytes, offset, stride, comps, csize) = self.accessor_layout(acc, element)?;
        let mut out = Vec::with_capacity(acc.count() * comps);
        for i in 0..acc.count() {
            let start = offset + i * stride;
            for c in 0..comps {
                let b = &bytes[start + c * csize..start + (c + 1) * csize];
                out.push(match ty {
                    DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                    DataType::U32 => {
                        u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / u32::MAX as f32
                    }
                    DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
                    DataType::U8 => b[0] as f32 / 255.0,
                    DataType::I16 => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
                    DataType::I8 => (b[0] as i8 as f32 / 127.0).max(-1.0),
                });
            }
        }
        if out.iter().any(|x| !x.is_finite()) {
            return Err(self.invalid(
                element,
                format!("accessor {} holds a non-finite value", acc.index()),
            ));
        }
        Ok(out)
    }

    fn read_indices(&self, acc: &gltf::Accessor, element: &str) -> Result<Vec<u32>, SceneError> {
        let ty = acc.data_type();
        let ok = acc.dimensions() == Dimensions::Scalar
            && matches!(ty, DataType::U8 | DataType::U16 | DataType::U32)
            && !acc.normalized();
        if !ok {
            return Err(self.invalid(
                element,
                format!("accessor {} is not unsigned scalar indices", acc.index()),
            ));
        }
        let (bytes, offset, stride, _, _) = self.accessor_layout(acc, element)?;
        Ok((0..acc.count())
            .map(|i| {
                let b = &bytes[offset + i * stride..];
                match ty {
                    DataType::U8 => b[0] as u32,
                    DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                }
            })
            .collect())
    }

    fn add_light(
        &mut self,
        node: &gltf::Node,
        light: &gltf::khr_lights_punctual::Light,
        world: Mat4,
    ) -> Result<(), SceneError> {
        let element = format!("light {}", light.index());
        let (_, rotation, translation) = world.to_scale_rotation_translation();
        let kind = match light.kind() {
            Kind::Point => LightKind::Point,
            Kind::Directional => LightKind::Directional,
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let ok = inner_cone_angle >= 0.0
                    && inner_cone_angle < outer_cone_angle
                    && outer_cone_angle <= std::f32::consts::FRAC_PI_2 + 1e-6;
                if !ok {
                    return Err(self.invalid(
                        &element,
                        format!("spot cone angles {inner_cone_angle}, {outer_cone_angle} are not 0 ≤ inner < outer ≤ π/2"),
                    ));
                }
                LightKind::Spot {
                    inner_cone_angle,
                    outer_cone_angle,
                }
            }
        };
        let c = light.color();
        let color = unit_luminance([c[0] as f64, c[1] as f64, c[2] as f64])
            .map_err(|e| self.invalid(&element, e.to_string()))?;
        let intensity = light.intensity();
        if !(intensity.is_finite() && intensity >= 0.0) {
            return Err(self.invalid(
                &element,
                format!("intensity {intensity} is negative or not finite"),
            ));
        }
        if let Some(r) = light.range() {
            if !(r.is_finite() && r > 0.0) {
                return Err(self.invalid(&element, format!("range {r} is not positive")));
            }
        }
        let stands_in_for = light.extras().as_ref().and_then(|raw| {
            let v: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
            v.get("eyelight")?
                .get("stands_in_for")?
                .as_str()
                .map(str::to_string)
        });
        let name = light
            .name()
            .or(node.name())
            .map(str::to_string)
            .unwrap_or_else(|| element.clone());
        self.scene.lights.push(Light {
            name,
            kind,
            position: translation,
            direction: (rotation * Vec3::NEG_Z).normalize(),
            color: to_f32(color),
            intensity,
            range: light.range(),
            stands_in_for,
        });
        Ok(())
    }

    /// The scene's `{"eyelight": {"sky_luminance": [r, g, b]}}` extras:
    /// three finite, non-negative cd/m² values.
    fn sky(&self, scene: &gltf::Scene) -> Result<Option<[f32; 3]>, SceneError> {
        let element = format!("scene {} extras", scene.index());
        let Some(raw) = scene.extras().as_ref() else {
            return Ok(None);
        };
        let v: serde_json::Value = serde_json::from_str(raw.get())
            .map_err(|e| self.invalid(&element, format!("not JSON: {e}")))?;
        let Some(sky) = v.get("eyelight").and_then(|e| e.get("sky_luminance")) else {
            return Ok(None);
        };
        let values: Option<Vec<f64>> = sky
            .as_array()
            .filter(|a| a.len() == 3)
            .and_then(|a| a.iter().map(serde_json::Value::as_f64).collect());
        match values {
            Some(v) if v.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= 1e9) => {
                Ok(Some([v[0] as f32, v[1] as f32, v[2] as f32]))
            }
            _ => Err(self.invalid(
                &element,
                "sky_luminance must be three numbers in 0..=1e9 cd/m²",
            )),
        }
    }

    fn add_camera(
        &mut self,
        node: &gltf::Node,
        camera: &gltf::Camera,
        world: Mat4,
    ) -> Result<(), SceneError> {
        let element = format!("camera {}", camera.index());
        let p = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => p,
            gltf::camera::Projection::Orthographic(_) => {
                self.warnings.add("orthographic cameras", 1, "ignored");
                return Ok(());
            }
        };
        let yfov = p.yfov();
        if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
            return Err(self.invalid(&element, format!("yfov {yfov} rad is not in (0, π)")));
        }
        if let Some(a) = p.aspect_ratio() {
            if !(a.is_finite() && a > 0.0) {
                return Err(self.invalid(&element, format!("aspectRatio {a} is not positive")));
            }
        }
        let znear = p.znear();
        if !(znear.is_finite() && znear > 0.0) || p.zfar().is_some_and(|f| f.is_nan() || f <= znear)
        {
            return Err(self.invalid(&element, "znear must be positive and below zfar"));
        }
        let (_, rotation, position) = world.to_scale_rotation_translation();
        let name = camera
            .name()
            .or(node.name())
            .map(str::to_string)
            .unwrap_or_else(|| element.clone());
        self.scene.cameras.push(Camera {
            name,
            position,
            rotation: rotation.normalize(),
            yfov,
            aspect: p.aspect_ratio(),
            znear,
            zfar: p.zfar(),
        });
        Ok(())
    }
}

/// The extensions this loader reads (everything else used is a warning).
pub const SUPPORTED_EXTENSIONS: &[&str] =
    &["KHR_lights_punctual", "KHR_materials_emissive_strength"];

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// A triangle list from triangles, a strip (alternating winding kept
/// counter-clockwise) or a fan; a trailing partial triangle is dropped.
fn triangulate(mode: Mode, ix: &[u32]) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (0..ix.len().saturating_sub(2))
            .flat_map(|i| {
                if i % 2 == 0 {
                    [ix[i], ix[i + 1], ix[i + 2]]
                } else {
                    [ix[i + 1], ix[i], ix[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..ix.len().saturating_sub(1))
            .flat_map(|i| [ix[0], ix[i], ix[i + 1]])
            .collect(),
        _ => ix[..ix.len() / 3 * 3].to_vec(),
    }
}

/// `%XX` escapes of a URI path decoded (`None`: a bad escape or not UTF-8).
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}
