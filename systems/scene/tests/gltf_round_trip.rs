//! Every procedural scene survives glTF: what a builder describes is what
//! the loader reads back from the file it wrote (counts, bounds, the lights'
//! photometric units, emission in cd/m²), and the committed files in
//! `assets/scenes/` are byte for byte what the builders produce now.

use std::path::{Path, PathBuf};

use eyelight_color::luminance;
use eyelight_scene::build::{self, SceneDesc};
use eyelight_scene::write::to_gltf;
use eyelight_scene::{load_gltf, load_gltf_bytes, Aabb, LightKind, LoadOptions, Scene};
use glam::Vec3;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes")
}

fn load(desc: &SceneDesc) -> (Scene, Vec<String>) {
    let text = to_gltf(desc);
    let loaded = load_gltf_bytes(
        text.as_bytes(),
        Path::new(desc.name),
        Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", desc.name));
    (loaded.scene, loaded.warnings)
}

fn desc_bounds(desc: &SceneDesc) -> Aabb {
    Aabb::of_points(
        desc.objects
            .iter()
            .flat_map(|o| o.positions.iter().map(move |p| *p + o.translation)),
    )
    .unwrap()
}

#[test]
fn committed_scene_files_equal_the_builders_byte_for_byte() {
    for desc in build::all() {
        let path = assets().join(format!("{}.gltf", desc.name));
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            committed == to_gltf(&desc).as_bytes(),
            "{} differs from its builder: run `cargo run -- scenes`",
            path.display()
        );
    }
}

#[test]
fn the_builders_are_deterministic() {
    let a: Vec<String> = build::all().iter().map(to_gltf).collect();
    let b: Vec<String> = build::all().iter().map(to_gltf).collect();
    assert_eq!(a, b);
}

#[test]
fn every_builder_round_trips_through_gltf() {
    for desc in build::all() {
        let (scene, warnings) = load(&desc);
        assert!(warnings.is_empty(), "{}: {warnings:?}", desc.name);
        assert_eq!(scene.meshes.len(), desc.objects.len(), "{}", desc.name);
        assert_eq!(
            scene.triangle_count(),
            desc.triangle_count(),
            "{}",
            desc.name
        );
        assert!(
            (32..=5000).contains(&desc.triangle_count()),
            "{}: {} triangles",
            desc.name,
            desc.triangle_count()
        );
        for (mesh, obj) in scene.meshes.iter().zip(&desc.objects) {
            assert_eq!(mesh.object, obj.name);
            assert_eq!(mesh.pivot, obj.translation);
            assert_eq!(mesh.indices, obj.indices);
            assert_eq!(mesh.positions.len(), obj.positions.len());
            for (n, m) in mesh.normals.iter().zip(&obj.normals) {
                assert!((*n - *m).length() < 1e-6, "{}: normal {n} vs {m}", obj.name);
            }
            for (p, q) in mesh.positions.iter().zip(&obj.positions) {
                assert_eq!(*p, *q + obj.translation);
            }
            // Front faces point the way the stored normals do.
            for tri in mesh.indices.chunks_exact(3) {
                let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| mesh.positions[i as usize]);
                let geo = (b - a).cross(c - a);
                let n = mesh.normals[tri[0] as usize];
                assert!(
                    geo.dot(n) > 0.0,
                    "{}: a triangle faces away from its normal",
                    obj.name
                );
            }
        }
        let bounds = scene.bounds().unwrap();
        let want = desc_bounds(&desc);
        assert_eq!(bounds, want, "{}", desc.name);
        assert_eq!(scene.lights.len(), desc.lights.len());
        for (l, d) in scene.lights.iter().zip(&desc.lights) {
            assert_eq!(l.name, d.name);
            assert_eq!(l.kind, d.kind);
            assert_eq!(l.intensity, d.intensity, "{}: units unchanged", l.name);
            let y = luminance(l.color.map(f64::from));
            assert!((y - 1.0).abs() < 1e-6, "{}: colour luminance {y}", l.name);
            let want = d.color.unit_rgb().unwrap();
            for (got, want) in l.color.iter().zip(want) {
                assert!((*got as f64 - want).abs() < 1e-6);
            }
            assert!(
                (l.direction - d.direction.normalize()).length() < 1e-6,
                "{}: direction",
                l.name
            );
            if !matches!(l.kind, LightKind::Directional) {
                assert!((l.position - d.position).length() < 1e-6);
            }
            assert_eq!(l.stands_in_for.as_deref(), d.stands_in_for);
            if let Some(obj) = d.stands_in_for {
                // An emissive object of the scene, or its sky.
                let there = if obj == eyelight_scene::SKY {
                    scene.sky.is_some()
                } else {
                    scene.has_object(obj)
                };
                assert!(there, "{}: stands in for a missing object", l.name);
            }
        }
        match &desc.sky {
            Some(sky) => {
                let got = scene.sky.expect("the sky round-trips");
                for (g, w) in got.iter().zip(sky.rgb()) {
                    assert_eq!(*g, w, "{}: sky", desc.name);
                }
            }
            None => assert_eq!(scene.sky, None, "{}: sky", desc.name),
        }
        assert_eq!(scene.cameras.len(), desc.cameras.len());
        for (c, d) in scene.cameras.iter().zip(&desc.cameras) {
            assert!((c.position - d.position).length() < 1e-6);
            let want = (d.target - d.position).normalize();
            assert!(
                (c.forward() - want).length() < 1e-5,
                "{}: camera forward",
                desc.name
            );
            assert_eq!(c.yfov, d.yfov);
            assert_eq!(c.aspect, Some(d.aspect));
        }
        assert_eq!(scene.materials.len(), desc.materials.len());
        for m in &scene.materials {
            let d = desc.materials.iter().find(|d| d.name == m.name).unwrap();
            assert_eq!(m.albedo, d.albedo);
            for c in 0..3 {
                let rel = (m.emission[c] - d.emission[c]).abs() / d.emission[c].max(1.0);
                assert!(
                    rel < 1e-6,
                    "{}: emission {:?} vs {:?}",
                    m.name,
                    m.emission,
                    d.emission
                );
            }
        }
    }
}

#[test]
fn cornell_box_has_the_canonical_size_light_and_units() {
    let (scene, _) = load(&build::cornell::build());
    let b = scene.bounds().unwrap();
    // Cornell data: 556 × 548.8 × 559.2 mm outer extents.
    assert!(
        (b.size() - Vec3::new(0.556, 0.5488, 0.5592)).length() < 1e-6,
        "{:?}",
        b.size()
    );
    let light = &scene.lights[0];
    // On-axis intensity of a Lambertian 130 × 105 mm quad of 10⁴ cd/m².
    assert!((light.intensity - 136.5).abs() < 1e-3);
    assert!((light.direction - Vec3::NEG_Y).length() < 1e-6);
    let emitter = scene.materials.iter().find(|m| m.is_emissive()).unwrap();
    let y = luminance(emitter.emission.map(f64::from));
    assert!((y - 1.0e4).abs() < 0.1, "emitted luminance {y} cd/m²");
    // Camera: 35 mm lens on 25 mm film.
    let fov = scene.cameras[0].yfov.to_degrees();
    assert!((fov - 39.3077).abs() < 1e-3, "{fov}");
}

#[test]
fn sunlit_scenes_have_daylight_illuminance() {
    for desc in [build::corridor::build(), build::atrium::build()] {
        let (scene, _) = load(&desc);
        let sun = &scene.lights[scene.light_index("sun").unwrap()];
        assert_eq!(sun.kind, LightKind::Directional);
        assert_eq!(sun.intensity, 1.0e5, "lx");
        assert!(sun.direction.y < -0.5, "the sun shines down");
    }
    let (bedroom, _) = load(&build::bedroom::build());
    let moon = &bedroom.lights[bedroom.light_index("moon").unwrap()];
    assert!(moon.intensity < 1.0, "moonlight is below 1 lx");
}

#[test]
fn the_orange_lamp_is_orange() {
    let (scene, _) = load(&build::orange_room::build());
    let c = scene.lights[0].color;
    // 2000 K: much more red than blue, at unit luminance.
    assert!(c[0] > 2.0 && c[2] < 0.1, "{c:?}");
}

#[test]
fn committed_files_load_from_disk() {
    for desc in build::all() {
        let path = assets().join(format!("{}.gltf", desc.name));
        let loaded = load_gltf(&path, &LoadOptions::default()).unwrap();
        assert_eq!(loaded.scene.triangle_count(), desc.triangle_count());
    }
}

#[test]
fn textured_materials_load_back_texel_for_texel() {
    let mut textured = 0;
    for desc in build::all() {
        let (scene, _) = load(&desc);
        // The loader keeps the materials meshes use, in their order of use.
        for m in &scene.materials {
            let d = desc.materials.iter().find(|d| d.name == m.name).unwrap();
            match (&d.texture, m.albedo_texture) {
                (None, None) => {}
                (Some(t), Some(i)) => {
                    let got = &scene.textures[i];
                    assert_eq!(got.name, t.name, "{}", d.name);
                    assert_eq!((got.width, got.height), (t.width, t.height), "{}", d.name);
                    assert!(got.rgba8 == t.rgba8, "{}: texels differ", d.name);
                    assert_eq!(m.albedo, d.albedo, "{}: factor", d.name);
                    textured += 1;
                }
                (want, got) => panic!("{}: texture {:?} loaded as {got:?}", d.name, want.is_some()),
            }
        }
    }
    assert!(textured >= 5, "{textured} textured materials");
}
