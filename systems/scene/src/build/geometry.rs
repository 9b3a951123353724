//! Geometry helpers for the builders: quads and boxes with their faces
//! turned toward a chosen side, pleated cloth, prisms, arches, discs, and
//! world-scaled texture coordinates.

use glam::{Vec2, Vec3};

use super::ObjectDesc;

/// A drape in the plane x = const facing `facing_x` (±1): a sheet `width`
/// metres along z and `height` down from its top edge, pleated along z by
/// a sine of `depth` metres (deepening toward the hem) with `pleats`
/// periods, `nu × nv` cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drape {
    pub width: f32,
    pub height: f32,
    pub depth: f32,
    pub pleats: f32,
    pub facing_x: f32,
    pub nu: u32,
    pub nv: u32,
}

impl ObjectDesc {
    /// A planar quad `a b c d` (in order around its edge), turned so that
    /// its normal points toward `toward` (a point on its front side).
    pub fn quad_facing(&mut self, q: [Vec3; 4], toward: Vec3) -> &mut Self {
        let n = (q[1] - q[0]).cross(q[2] - q[0]);
        let q = if n.dot(toward - q[0]) < 0.0 {
            [q[0], q[3], q[2], q[1]]
        } else {
            q
        };
        let n = (q[1] - q[0]).cross(q[2] - q[0]).normalize();
        let base = self.positions.len() as u32;
        let uv = [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ];
        for (p, t) in q.iter().zip(uv) {
            self.positions.push(*p);
            self.normals.push(n);
            self.uvs.push(t);
        }
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        self
    }

    /// An axis-aligned box from `min` to `max`; `inward` turns its faces to
    /// the inside (a room), otherwise outside (a block). `skip` names faces
    /// left out: 0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z.
    pub fn aabb(&mut self, min: Vec3, max: Vec3, inward: bool, skip: &[usize]) -> &mut Self {
        let c = (min + max) * 0.5;
        let corner = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { max.x } else { min.x },
                if y { max.y } else { min.y },
                if z { max.z } else { min.z },
            )
        };
        let faces: [[Vec3; 4]; 6] = [
            [
                corner(false, false, false),
                corner(false, true, false),
                corner(false, true, true),
                corner(false, false, true),
            ],
            [
                corner(true, false, false),
                corner(true, true, false),
                corner(true, true, true),
                corner(true, false, true),
            ],
            [
                corner(false, false, false),
                corner(true, false, false),
                corner(true, false, true),
                corner(false, false, true),
            ],
            [
                corner(false, true, false),
                corner(true, true, false),
                corner(true, true, true),
                corner(false, true, true),
            ],
            [
                corner(false, false, false),
                corner(true, false, false),
                corner(true, true, false),
                corner(false, true, false),
            ],
            [
                corner(false, false, true),
                corner(true, false, true),
                corner(true, true, true),
                corner(false, true, true),
            ],
        ];
        for (i, f) in faces.iter().enumerate() {
            if skip.contains(&i) {
                continue;
            }
            let centre = (f[0] + f[2]) * 0.5;
            let toward = if inward { c } else { centre + (centre - c) };
            self.quad_facing(*f, toward);
        }
        self
    }

    /// A convex block from its four bottom corners and height (the Cornell
    /// boxes' slanted blocks): faces turned outward.
    pub fn block(&mut self, bottom: [Vec3; 4], height: f32) -> &mut Self {
        let up = Vec3::Y * height;
        let c = (bottom[0] + bottom[1] + bottom[2] + bottom[3]) * 0.25 + up * 0.5;
        let top = bottom.map(|p| p + up);
        let out = |f: [Vec3; 4]| {
            let centre = (f[0] + f[2]) * 0.5;
            centre + (centre - c)
        };
        self.quad_facing(top, out(top));
        for i in 0..4 {
            let j = (i + 1) % 4;
            let f = [bottom[i], bottom[j], top[j], top[i]];
            self.quad_facing(f, out(f));
        }
        self
    }

    /// A vertical `sides`-gon prism (a column) of `radius` from `base` up
    /// `height`, with a top cap; smooth-shaded sides.
    pub fn prism(&mut self, base: Vec3, radius: f32, height: f32, sides: u32) -> &mut Self {
        let start = self.positions.len() as u32;
        for i in 0..=sides {
            let a = i as f32 / sides as f32 * std::f32::consts::TAU;
            let (s, c) = (libm::sinf(a), libm::cosf(a));
            let n = Vec3::new(c, 0.0, s);
            for (k, y) in [0.0, height].into_iter().enumerate() {
                self.positions.push(base + n * radius + Vec3::Y * y);
                self.normals.push(n);
                self.uvs
                    .push(Vec2::new(i as f32 / sides as f32, 1.0 - k as f32));
            }
        }
        for i in 0..sides {
            let (b0, t0, b1, t1) = (
                start + 2 * i,
                start + 2 * i + 1,
                start + 2 * i + 2,
                start + 2 * i + 3,
            );
            // Outward: counter-clockwise seen from outside.
            self.indices.extend_from_slice(&[b0, t0, t1, b0, t1, b1]);
        }
        let centre = self.positions.len() as u32;
        self.positions.push(base + Vec3::Y * height);
        self.normals.push(Vec3::Y);
        self.uvs.push(Vec2::new(0.5, 0.5));
        for i in 0..=sides {
            let a = i as f32 / sides as f32 * std::f32::consts::TAU;
            let (s, c) = (libm::sinf(a), libm::cosf(a));
            self.positions
                .push(base + Vec3::new(c * radius, height, s * radius));
            self.normals.push(Vec3::Y);
            self.uvs.push(Vec2::new(0.5 + 0.5 * c, 0.5 + 0.5 * s));
        }
        for i in 0..sides {
            self.indices
                .extend_from_slice(&[centre, centre + 2 + i, centre + 1 + i]);
        }
        self
    }

    /// A hanging drape (see [`Drape`]) with its top edge's centre at `top`.
    pub fn drape(&mut self, top: Vec3, d: &Drape) -> &mut Self {
        let Drape {
            width,
            height,
            depth,
            pleats,
            facing_x,
            nu,
            nv,
        } = *d;
        let start = self.positions.len() as u32;
        let k = pleats * std::f32::consts::TAU / width;
        for j in 0..=nv {
            let v = j as f32 / nv as f32;
            // Pleats deepen toward the hem.
            let amp = depth * (0.4 + 0.6 * v);
            for i in 0..=nu {
                let u = i as f32 / nu as f32;
                let z = (u - 0.5) * width;
                let x = amp * libm::sinf(k * z);
                let dxdz = amp * k * libm::cosf(k * z);
                self.positions.push(top + Vec3::new(x, -v * height, z));
                self.normals
                    .push(Vec3::new(facing_x, 0.0, -dxdz * facing_x).normalize());
                self.uvs.push(Vec2::new(u, v));
            }
        }
        let row = nu + 1;
        for j in 0..nv {
            for i in 0..nu {
                let a = start + j * row + i;
                let (b, c, d) = (a + 1, a + row + 1, a + row);
                // a (z−, top), b (z+, top), c (z+, lower), d (z−, lower):
                // a b c is counter-clockwise seen from +x.
                let tri = if facing_x > 0.0 {
                    [a, b, c, a, c, d]
                } else {
                    [a, d, c, a, c, b]
                };
                self.indices.extend_from_slice(&tri);
            }
        }
        self
    }

    /// Texture coordinates from world position by box mapping, for the
    /// vertices from `from` on: a vertex whose normal is mostly along x takes
    /// (z, −y), along y (x, z), along z (x, −y), each over `metres` per
    /// texture repeat (v runs down, glTF's texture convention, so a
    /// texture's top row is up on a wall). Replaces the helpers' per-face
    /// 0..1 coordinates, so a pattern keeps its size on every face.
    pub fn box_uvs(&mut self, from: usize, metres: f32) -> &mut Self {
        for i in from..self.positions.len() {
            let p = self.positions[i] + self.translation;
            let n = self.normals[i].abs();
            let (u, v) = if n.x >= n.y && n.x >= n.z {
                (p.z, -p.y)
            } else if n.y >= n.z {
                (p.x, p.z)
            } else {
                (p.x, -p.y)
            };
            self.uvs[i] = Vec2::new(u / metres, v / metres);
        }
        self
    }

    /// A wall pierced by a round arch, in the vertical plane through
    /// `origin` spanned by the horizontal unit `along` and +Y, `thickness`
    /// metres deep on the side `-front` (so the face at `origin` looks
    /// toward `front`). In wall coordinates (s along `along` from `origin`,
    /// y up from `origin`): the wall covers `s0..s1` from `y_spring` to
    /// `y_top`, less a half-disc of `radius` centred at `(0, y_spring)`;
    /// both faces, the arch's soffit (the intrados, a half-cylinder facing
    /// its axis), the two ends and the top face are built, in `segments` steps of the
    /// half circle. What carries it below the springing (columns, jambs) is
    /// built apart. Needs `s0 ≤ −radius`, `s1 ≥ radius`, `y_top > y_spring +
    /// radius`.
    #[allow(clippy::too_many_arguments)]
    pub fn arch(
        &mut self,
        origin: Vec3,
        along: Vec3,
        front: Vec3,
        (s0, s1): (f32, f32),
        (y_spring, y_top): (f32, f32),
        radius: f32,
        thickness: f32,
        segments: u32,
    ) -> &mut Self {
        let at = |s: f32, y: f32, depth: f32| origin + along * s + Vec3::Y * y - front * depth;
        let height = y_top - y_spring;
        // Angles of the arc's vertices, with the rectangle's two top
        // corners' directions added so that every quad is convex.
        let mut angles: Vec<f32> = (0..=segments)
            .map(|i| i as f32 / segments as f32 * std::f32::consts::PI)
            .collect();
        for corner in [libm::atan2f(height, s1), libm::atan2f(height, s0)] {
            if !angles.iter().any(|a| (a - corner).abs() < 1e-4) {
                angles.push(corner);
            }
        }
        angles.sort_by(f32::total_cmp);
        let ray = |a: f32| {
            let (sn, cs) = (libm::sinf(a), libm::cosf(a));
            let mut t = f32::INFINITY;
            if cs > 1e-6 {
                t = t.min(s1 / cs);
            } else if cs < -1e-6 {
                t = t.min(s0 / cs);
            }
            if sn > 1e-6 {
                t = t.min(height / sn);
            }
            let arc = (radius * cs, y_spring + radius * sn);
            let edge = (t * cs, y_spring + t * sn);
            (arc, edge)
        };
        for depth in [0.0, thickness] {
            let toward = at(0.0, y_spring, depth) + front * if depth == 0.0 { 1.0 } else { -1.0 };
            for w in angles.windows(2) {
                let (a0, e0) = ray(w[0]);
                let (a1, e1) = ray(w[1]);
                self.quad_facing(
                    [
                        at(a0.0, a0.1, depth),
                        at(a1.0, a1.1, depth),
                        at(e1.0, e1.1, depth),
                        at(e0.0, e0.1, depth),
                    ],
                    toward,
                );
            }
        }
        // The soffit, facing the arch's axis.
        for i in 0..segments {
            let a0 = i as f32 / segments as f32 * std::f32::consts::PI;
            let a1 = (i + 1) as f32 / segments as f32 * std::f32::consts::PI;
            let p =
                |a: f32, d: f32| at(radius * libm::cosf(a), y_spring + radius * libm::sinf(a), d);
            self.quad_facing(
                [p(a0, 0.0), p(a1, 0.0), p(a1, thickness), p(a0, thickness)],
                at(0.0, y_spring, 0.5 * thickness),
            );
        }
        // Ends.
        for (s, out) in [(s0, -1.0f32), (s1, 1.0)] {
            self.quad_facing(
                [
                    at(s, y_spring, 0.0),
                    at(s, y_top, 0.0),
                    at(s, y_top, thickness),
                    at(s, y_spring, thickness),
                ],
                at(s + out, y_spring, 0.5 * thickness),
            );
        }
        // Top.
        self.quad_facing(
            [
                at(s0, y_top, 0.0),
                at(s1, y_top, 0.0),
                at(s1, y_top, thickness),
                at(s0, y_top, thickness),
            ],
            at(0.0, y_top + 1.0, 0.5 * thickness),
        );
        self
    }

    /// A flat disc of `radius` centred at `centre`, facing `normal`, as a
    /// fan of `segments` triangles.
    pub fn disc(&mut self, centre: Vec3, normal: Vec3, radius: f32, segments: u32) -> &mut Self {
        let n = normal.normalize();
        let a = if n.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
        let e1 = a.cross(n).normalize();
        let e2 = n.cross(e1);
        let start = self.positions.len() as u32;
        self.positions.push(centre);
        self.normals.push(n);
        self.uvs.push(Vec2::new(0.5, 0.5));
        for i in 0..segments {
            let t = i as f32 / segments as f32 * std::f32::consts::TAU;
            let (s, c) = (libm::sinf(t), libm::cosf(t));
            self.positions.push(centre + (e1 * c + e2 * s) * radius);
            self.normals.push(n);
            self.uvs.push(Vec2::new(0.5 + 0.5 * c, 0.5 + 0.5 * s));
        }
        for i in 0..segments {
            let (b, c) = (start + 1 + i, start + 1 + (i + 1) % segments);
            // e1 × e2 = n: counter-clockwise seen from the front.
            self.indices.extend_from_slice(&[start, b, c]);
        }
        self
    }
}
