//! The light levels the scenes and scenarios promise, from the loaded
//! files by closed-form direct lighting (Lambertian `L = ρ_Y·E/π`, point
//! light `E = I·cos θ/d²`, directional `E = E⊥·cos θ`; no shadows, no
//! interreflection): the Cornell floor under its lamp, the corridor's dim
//! floor against the courtyard's sunlit far wall, the cloister's crypt
//! against its court, and the solid angle of its sun disc.

use std::path::Path;

use eyelight_color::luminance;
use eyelight_scene::{load_gltf, Light, LightKind, LoadOptions, Scene};
use glam::Vec3;

fn scene(name: &str) -> Scene {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/scenes/{name}.gltf"));
    load_gltf(&p, &LoadOptions::default()).unwrap().scene
}

/// Direct illuminance at `p` on a surface of normal `n` from `light`, lx.
fn illuminance(light: &Light, p: Vec3, n: Vec3) -> f64 {
    match light.kind {
        LightKind::Directional => (light.intensity * n.dot(-light.direction).max(0.0)) as f64,
        _ => {
            let d = light.position - p;
            (light.intensity * n.dot(d.normalize()).max(0.0) / d.length_squared()) as f64
        }
    }
}

fn albedo_y(scene: &Scene, material: &str) -> f64 {
    let m = scene.materials.iter().find(|m| m.name == material).unwrap();
    luminance(m.albedo.map(f64::from))
}

#[test]
fn the_cornell_floor_under_the_lamp_gets_office_light() {
    let s = scene("cornell");
    let e = illuminance(&s.lights[0], Vec3::new(0.278, 0.0, 0.2795), Vec3::Y);
    println!("Cornell floor under the lamp: {e:.0} lx");
    assert!((440.0..470.0).contains(&e), "{e}");
}

#[test]
fn the_corridor_is_dim_and_the_courtyard_wall_is_bright() {
    let s = scene("corridor");
    let lamp = &s.lights[s.light_index("corridor_lamp").unwrap()];
    let floor = Vec3::new(0.0, 0.0, -3.0);
    let l_floor =
        albedo_y(&s, "corridor_floor") * illuminance(lamp, floor, Vec3::Y) / std::f64::consts::PI;
    let wall = Vec3::new(0.0, 2.0, -26.0);
    let e_wall: f64 = ["sun", "sky"]
        .iter()
        .map(|n| illuminance(&s.lights[s.light_index(n).unwrap()], wall, Vec3::Z))
        .sum();
    let l_wall = albedo_y(&s, "court_wall") * e_wall / std::f64::consts::PI;
    println!(
        "corridor floor under the lamp: {l_floor:.2} cd/m², sunlit far wall: {l_wall:.0} cd/m²"
    );
    assert!((0.1..2.0).contains(&l_floor), "{l_floor}");
    assert!((5e3..2e4).contains(&l_wall), "{l_wall}");
    assert!(
        l_wall / l_floor > 1e4,
        "four decades between corridor and courtyard"
    );
}

/// The mean luminance of a material's albedo: its factor times the mean
/// of its decoded texels (a texture's albedo is what the renderers
/// multiply the factor by).
fn mean_albedo_y(scene: &Scene, material: &str) -> f64 {
    let m = scene.materials.iter().find(|m| m.name == material).unwrap();
    let factor = luminance(m.albedo.map(f64::from));
    let Some(t) = m.albedo_texture.map(|i| &scene.textures[i]) else {
        return factor;
    };
    let n = (t.width * t.height) as usize;
    let sum: f64 = (0..n)
        .map(|i| {
            let d = |b: u8| eyelight_color::srgb_decode_u8(b) as f64;
            let px = &t.rgba8[4 * i..4 * i + 3];
            luminance([d(px[0]), d(px[1]), d(px[2])])
        })
        .sum();
    factor * sum / n as f64
}

#[test]
fn the_crypt_is_dim_and_the_cloister_is_bright() {
    let s = scene("cloister");
    let floor = Vec3::new(0.0, -1.2, -3.0);
    let e_floor: f64 = ["lantern_a", "lantern_b"]
        .iter()
        .map(|n| illuminance(&s.lights[s.light_index(n).unwrap()], floor, Vec3::Y))
        .sum();
    let l_floor = mean_albedo_y(&s, "crypt_tiles") * e_floor / std::f64::consts::PI;
    let sunlit = |p: Vec3, n: Vec3, material: &str| {
        let e: f64 = ["sun", "sky_east", "sky_north"]
            .iter()
            .map(|l| illuminance(&s.lights[s.light_index(l).unwrap()], p, n))
            .sum();
        mean_albedo_y(&s, material) * e / std::f64::consts::PI
    };
    let l_wall = sunlit(Vec3::new(0.0, 4.0, -34.8), Vec3::Z, "sandstone_ashlar");
    let l_paving = sunlit(Vec3::new(0.0, 0.0, -30.0), Vec3::Y, "paving");
    println!(
        "crypt floor under a lantern: {l_floor:.2} cd/m², sunlit far wall: {l_wall:.0} cd/m², \
         sunlit paving: {l_paving:.0} cd/m²"
    );
    assert!((0.1..2.0).contains(&l_floor), "{l_floor}");
    assert!((3e3..2e4).contains(&l_wall), "{l_wall}");
    assert!((3e3..2e4).contains(&l_paving), "{l_paving}");
    assert!(
        l_wall.min(l_paving) / l_floor > 1e4,
        "four decades between crypt and court"
    );
}

/// The solid angle of the triangle `a b c` seen from the origin, sr (Van
/// Oosterom & Strackee 1983: tan(Ω/2) = a·(b×c) / (abc + (a·b)c + (a·c)b
/// + (b·c)a), lengths abc).
fn solid_angle(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * num.atan2(den).abs()
}

#[test]
fn the_sun_disc_gives_the_suns_illuminance_where_the_walk_looks_at_it() {
    let s = scene("cloister");
    let sun = &s.lights[s.light_index("sun").unwrap()];
    assert_eq!(sun.stands_in_for.as_deref(), Some("sun_disc"));
    let disc = s.meshes.iter().find(|m| m.object == "sun_disc").unwrap();
    let eye = eyelight_scene::build::cloister::SUN_VIEWPOINT;
    let omega: f64 = disc
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| disc.positions[i as usize] - eye);
            solid_angle(a, b, c)
        })
        .sum();
    let l = luminance(s.materials[disc.material].emission.map(f64::from));
    let e = l * omega;
    let centre = disc.positions[0] - eye;
    let off = centre
        .normalize()
        .dot(-sun.direction)
        .min(1.0)
        .acos()
        .to_degrees();
    println!(
        "sun disc: {l:.3e} cd/m² over {omega:.3e} sr = {e:.0} lx (sun light {} lx), \
         {off:.4}° off the sun's direction",
        sun.intensity
    );
    assert!((e / sun.intensity as f64 - 1.0).abs() < 0.01, "{e}");
    assert!(off < 0.01, "{off}°");
    // A clear-sky blue: blue above green above red.
    let sky = s.sky.unwrap();
    assert!(sky[2] > sky[1] && sky[1] > sky[0], "{sky:?}");
}

#[test]
fn the_cloister_sky_lights_give_what_a_uniform_sky_gives() {
    // A uniform sky of luminance L: πL on an open horizontal surface,
    // πL/2 on an open vertical one (half the sky, cosine-weighted).
    let s = scene("cloister");
    let sky: Vec<&Light> = s
        .lights
        .iter()
        .filter(|l| l.stands_in_for.as_deref() == Some(eyelight_scene::SKY))
        .collect();
    assert_eq!(sky.len(), 2);
    let l_sky = luminance(s.sky.unwrap().map(f64::from));
    let e = |n: Vec3| -> f64 { sky.iter().map(|l| illuminance(l, Vec3::ZERO, n)).sum() };
    let pi_l = std::f64::consts::PI * l_sky;
    println!(
        "sky {l_sky:.0} cd/m²: horizontal {:.0} lx (πL = {pi_l:.0}), walls facing +x {:.0} lx, −z {:.0} lx",
        e(Vec3::Y),
        e(Vec3::X),
        e(Vec3::NEG_Z)
    );
    assert!((e(Vec3::Y) / pi_l - 1.0).abs() < 1e-3);
    for n in [Vec3::X, Vec3::NEG_Z] {
        assert!((e(n) / (0.5 * pi_l) - 1.0).abs() < 1e-3, "{n}");
    }
}
