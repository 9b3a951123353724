//! How far a point's surroundings reach: distances from a point to the
//! scene's nearest surfaces along a fixed set of directions, by exact
//! ray–triangle tests (Möller & Trumbore, "Fast, minimum storage
//! ray-triangle intersection", JGT 2(1), 1997). The LPV's cell fit uses
//! [`surroundings`] as the size of the space the camera stands in.

use glam::Vec3;

use crate::model::Scene;

/// The 26 directions of a 3×3×3 neighbourhood (6 faces, 12 edges, 8
/// corners), normalised, in a fixed order.
pub fn directions() -> Vec<Vec3> {
    let mut out = Vec::with_capacity(26);
    for z in -1i32..=1 {
        for y in -1i32..=1 {
            for x in -1i32..=1 {
                if (x, y, z) != (0, 0, 0) {
                    out.push(Vec3::new(x as f32, y as f32, z as f32).normalize());
                }
            }
        }
    }
    out
}

/// Distance (m) from `origin` along the unit `dir` to the nearest triangle of
/// `scene` (either side), or `None` when the ray hits nothing.
pub fn ray_distance(scene: &Scene, origin: Vec3, dir: Vec3) -> Option<f32> {
    let mut best = f32::INFINITY;
    for m in &scene.meshes {
        for t in m.indices.chunks_exact(3) {
            let (Some(&a), Some(&b), Some(&c)) = (
                m.positions.get(t[0] as usize),
                m.positions.get(t[1] as usize),
                m.positions.get(t[2] as usize),
            ) else {
                continue;
            };
            let (e1, e2) = (b - a, c - a);
            let p = dir.cross(e2);
            let det = e1.dot(p);
            if det.abs() < 1e-12 {
                continue;
            }
            let inv = 1.0 / det;
            let s = origin - a;
            let u = s.dot(p) * inv;
            if !(0.0..=1.0).contains(&u) {
                continue;
            }
            let q = s.cross(e1);
            let v = dir.dot(q) * inv;
            if v < 0.0 || u + v > 1.0 {
                continue;
            }
            let d = e2.dot(q) * inv;
            if d > 0.0 && d < best {
                best = d;
            }
        }
    }
    best.is_finite().then_some(best)
}

/// How far the space around `eye` reaches (m): the farthest of the nearest
/// surfaces over the 26 [`directions`], when at least half of them see a
/// surface (the eye is enclosed); `None` when more than half see nothing
/// (the eye stands in the open). In a closed cube of side `2a` this is the
/// corner distance, `a·√3`, wherever the eye stands inside along the
/// diagonal's directions; from a corner of a room, its far corner. Cost: 26
/// rays × the scene's triangles.
pub fn surroundings(scene: &Scene, eye: Vec3) -> Option<f32> {
    let hits: Vec<f32> = directions()
        .into_iter()
        .filter_map(|dir| ray_distance(scene, eye, dir))
        .collect();
    if 2 * hits.len() < 26 {
        return None;
    }
    hits.into_iter().reduce(f32::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Material, Mesh};

    fn cube(half: f32) -> Scene {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        // Each face of the cube [-half, half]³ as two triangles.
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let base = positions.len() as u32;
                for (su, sv) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    let mut p = Vec3::ZERO;
                    p[axis] = sign * half;
                    p[u] = su * half;
                    p[v] = sv * half;
                    positions.push(p);
                }
                indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        let normals = vec![Vec3::Y; positions.len()];
        let uvs = vec![glam::Vec2::ZERO; positions.len()];
        Scene {
            meshes: vec![Mesh {
                object: "cube".into(),
                positions,
                normals,
                uvs,
                indices,
                material: 0,
                ..Mesh::default()
            }],
            materials: vec![Material::default()],
            ..Scene::default()
        }
    }

    #[test]
    fn a_closed_cube_reaches_its_corners() {
        let m = surroundings(&cube(1.5), Vec3::ZERO).unwrap();
        assert!((m - 1.5 * 3f32.sqrt()).abs() < 1e-5, "{m}");
        // From near a corner, the far corner: (2.9, 2.9, 2.9) away along the diagonal.
        let e = Vec3::splat(-1.4);
        let m = surroundings(&cube(1.5), e).unwrap();
        assert!((m - 2.9 * 3f32.sqrt()).abs() < 1e-4, "{m}");
    }

    #[test]
    fn a_ray_meets_the_nearest_face() {
        let s = cube(2.0);
        let d = ray_distance(&s, Vec3::new(0.5, 0.0, 0.0), Vec3::X).unwrap();
        assert!((d - 1.5).abs() < 1e-6, "{d}");
        assert_eq!(ray_distance(&s, Vec3::new(5.0, 0.0, 0.0), Vec3::X), None);
    }

    #[test]
    fn an_eye_in_the_open_has_no_surroundings() {
        // Outside the cube, most directions see nothing.
        assert_eq!(surroundings(&cube(1.0), Vec3::new(10.0, 0.0, 0.0)), None);
    }
}
