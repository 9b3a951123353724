//! How far a point's surroundings reach: distances from a point to the
//! scene's nearest surfaces along a fixed set of directions, through the
//! path tracer's BVH (`eyelight_reference::bvh`). The LPV's cell fit uses
//! [`surroundings`] as the size of the space the camera stands in.

use eyelight_reference::bvh::Bvh;
use glam::Vec3;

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

/// How far the space around `eye` reaches (m): the farthest of the nearest
/// surfaces over the 26 [`directions`], when at least half of them see a
/// surface (the eye is enclosed); `None` when more than half see nothing
/// (the eye stands in the open). In a closed cube of side `2a` this is the
/// corner distance, `a·√3`, wherever the eye stands inside along the
/// diagonal's directions; from a corner of a room, its far corner. Cost: 26
/// rays through `bvh` (build it once per scene:
/// `Bvh::new(eyelight_reference::geometry::triangles(scene))`).
pub fn surroundings(bvh: &Bvh, eye: Vec3) -> Option<f32> {
    let hits: Vec<f32> = directions()
        .into_iter()
        .filter_map(|dir| bvh.closest(eye, dir, 0.0, f32::INFINITY).map(|h| h.t))
        .collect();
    if 2 * hits.len() < 26 {
        return None;
    }
    hits.into_iter().reduce(f32::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use eyelight_reference::geometry::triangles;
    use eyelight_scene::{Material, Mesh, Scene};

    fn bvh(scene: &Scene) -> Bvh {
        Bvh::new(triangles(scene))
    }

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
        let m = surroundings(&bvh(&cube(1.5)), Vec3::ZERO).unwrap();
        assert!((m - 1.5 * 3f32.sqrt()).abs() < 1e-5, "{m}");
        // From near a corner, the far corner: (2.9, 2.9, 2.9) away along the diagonal.
        let e = Vec3::splat(-1.4);
        let m = surroundings(&bvh(&cube(1.5)), e).unwrap();
        assert!((m - 2.9 * 3f32.sqrt()).abs() < 1e-4, "{m}");
    }

    #[test]
    fn a_ray_meets_the_nearest_face() {
        let b = bvh(&cube(2.0));
        let d = b.closest(Vec3::new(0.5, 0.0, 0.0), Vec3::X, 0.0, f32::INFINITY);
        assert!((d.unwrap().t - 1.5).abs() < 1e-6, "{d:?}");
        assert_eq!(
            b.closest(Vec3::new(5.0, 0.0, 0.0), Vec3::X, 0.0, f32::INFINITY),
            None
        );
    }

    #[test]
    fn an_eye_in_the_open_has_no_surroundings() {
        // Outside the cube, most directions see nothing.
        assert_eq!(
            surroundings(&bvh(&cube(1.0)), Vec3::new(10.0, 0.0, 0.0)),
            None
        );
    }
}
