//! A crypt under a cloister: the default walkthrough, dark to bright and
//! back. A vaulted hall (7 m wide, 5 m high, 14 m long along −Z from its
//! closed end at z = 0, floor 1.2 m below the court) with two rows of fluted
//! columns carrying round arches, lit by two dim lanterns; at its far end a
//! flight of six steps climbs to a round-arched doorway in the 0.8 m wall of
//! a 20 m × 20 m courtyard open to the sky. The court has an arcade of
//! columns and arches along each side, open walks behind them, lawn beds and
//! a fountain, and a sun disc in a blue sky.
//!
//! Materials are textured procedurally ([`super::texture`]): sandstone
//! ashlar walls, a terracotta-and-cream tiled crypt floor, plaster vaults,
//! fluted marble shafts, grey paving, lawn.
//!
//! Sun: a directional light of 10⁵ lx (as the corridor scene: direct
//! sunlight at a high sun), 5500 K, 50° high, from behind the crypt and a
//! little to the −x side, so the court's near wall throws a shadow about
//! 7.5 m deep (9 m / tan 50°) over the doorway and the far wall, the +x
//! arcade and the far half of the floor are sunlit. Sky: uniform, seen at
//! 2·10⁴/π ≈ 6.4·10³ cd/m² ([`super::corridor::SKY_LUMINANCE`]) in a
//! clear-sky blue ([`SKY_COLOR`]), lighting the scene through two
//! directional lights that stand in for it, 45° high from +X and from −Z —
//! the sides the sun does not reach. A uniform sky of luminance `L` gives
//! an open horizontal surface `E_h = πL` and an open vertical one `πL/2`;
//! two lights of `E_h/√2` at 45° give the floor `2·(E_h/√2)·sin 45° = E_h`
//! and a wall facing either of them `(E_h/√2)·cos 45° = E_h/2`, as the sky
//! does, where a single light from overhead would leave every shaded wall
//! black ([`SKY_SIDE_LUX`]; `E_h` = 2·10⁴ lx as the corridor scene's sky).
//! Lanterns: 40 cd each, 2700 K, 2.6 m over the crypt floor.
//!
//! The sun disc is geometry: an emissive disc [`SUN_DISTANCE`] m from the
//! point [`SUN_VIEWPOINT`] in the court, in the sun's direction, facing that
//! point, seen from there [`SUN_ANGULAR_RADIUS_DEG`]° in radius (the real
//! sun is 0.27°; larger, so that a frame of a few hundred pixels shows it as
//! a disc). Its luminance is the sun's illuminance over the disc's solid
//! angle from that point ([`sun_disc_luminance`]), so a renderer that
//! lights with emitting surfaces would get the sun's 10⁵ lx there; the sun
//! light stands in for it (`stands_in_for`), so the renderers light with
//! the directional light, show the disc, and the disc casts no shadow of
//! the sun. Seen from elsewhere it shifts by parallax (about 2° per metre
//! of walk across the line of sight); the walk looks at it only near that
//! point.

use glam::Vec3;

use super::texture::{ashlar, fluted, mottled, tiles};
use super::{CameraDesc, LightDesc, MaterialDesc, ObjectDesc, SceneDesc, SkyDesc};
use crate::build::corridor::{SKY_LUMINANCE, SKY_LUX, SUN_LUX};
use crate::light_color::LightColor;
use crate::model::LightKind;

/// The sky's colour: a clear-sky blue, linear Rec.709 (brought to unit
/// luminance). A clear sky's zenith is far bluer than daylight
/// (correlated colour temperatures of 10⁴-2.5·10⁴ K are measured, CIE
/// 15:2004 daylight loci end at 25 000 K); this is bluer still, a blue a
/// viewer reads as sky on a display.
pub const SKY_COLOR: LightColor = LightColor::Rgb(0.22, 0.42, 1.0);

/// Each of the two sky lights, lx: `E_h / √2` (see the module doc).
pub const SKY_SIDE_LUX: f32 = SKY_LUX / std::f32::consts::SQRT_2;

/// The unit vector toward the sun: 50° high, 25° off +Z toward −X.
pub fn toward_sun() -> Vec3 {
    let (e, a) = (50f32.to_radians(), 25f32.to_radians());
    Vec3::new(
        -libm::sinf(a) * libm::cosf(e),
        libm::sinf(e),
        libm::cosf(a) * libm::cosf(e),
    )
}

/// Where the walk looks at the sun from (an eye 1.6 m over the court).
pub const SUN_VIEWPOINT: Vec3 = Vec3::new(0.0, 1.6, -26.0);
/// The disc's distance from [`SUN_VIEWPOINT`], m.
pub const SUN_DISTANCE: f32 = 30.0;
/// The disc's angular radius seen from [`SUN_VIEWPOINT`], degrees.
pub const SUN_ANGULAR_RADIUS_DEG: f32 = 1.0;
/// Triangles of the disc's fan.
pub const SUN_SEGMENTS: u32 = 32;

/// The disc's radius, m.
pub fn sun_disc_radius() -> f32 {
    SUN_DISTANCE * libm::tanf(SUN_ANGULAR_RADIUS_DEG.to_radians())
}

/// The disc's luminance, cd/m²: `E / Ω` with `E` the sun's illuminance
/// ([`SUN_LUX`]) and `Ω = A / d²` the solid angle of the fan (area `A =
/// ½ n r² sin(2π/n)`, `n` [`SUN_SEGMENTS`]) at the distance `d` it faces
/// (small-angle form, 5·10⁻⁵ relative at 1°): a disc of uniform luminance
/// `L` subtending `Ω` gives `E = L Ω` on a surface facing it.
pub fn sun_disc_luminance() -> f64 {
    let (r, n) = (sun_disc_radius() as f64, SUN_SEGMENTS as f64);
    let area = 0.5 * n * r * r * (std::f64::consts::TAU / n).sin();
    let omega = area / (SUN_DISTANCE as f64).powi(2);
    SUN_LUX as f64 / omega
}

// Heights (m): the court floor is y = 0.
const CRYPT_FLOOR: f32 = -1.2;
const CRYPT_TOP: f32 = 3.8;
const CRYPT_HALF_WIDTH: f32 = 3.5;
/// The crypt's far wall (hall side) and the court's near wall (court side).
const WALL_Z: (f32, f32) = (-14.0, -14.8);
const COURT_HALF: f32 = 10.0;
const COURT_FAR_Z: f32 = -34.8;
const COURT_WALL_TOP: f32 = 9.0;

// Material indices.
const STONE: usize = 0;
const TILES: usize = 1;
const PLASTER: usize = 2;
const MARBLE: usize = 3;
const PAVING: usize = 4;
const LAWN: usize = 5;
const DRESSED: usize = 6;
const SUN_DISC: usize = 7;
const LANTERN_A: usize = 8;
const LANTERN_B: usize = 9;
const SHELL: usize = 10;

const LANTERN_CD: f32 = 40.0;
const LANTERN_SIDE: f32 = 0.2;

fn materials() -> Vec<MaterialDesc> {
    let lantern = |name| {
        // A cube of side a seen face-on emits I = L a² toward the viewer.
        let l = LANTERN_CD as f64 / (LANTERN_SIDE as f64).powi(2);
        MaterialDesc::emitter(name, [0.8; 3], LightColor::Kelvin(2700.0), l)
    };
    vec![
        MaterialDesc::textured(
            "sandstone_ashlar",
            ashlar(
                "sandstone_ashlar",
                128,
                8,
                4,
                [0.52, 0.43, 0.31],
                0.14,
                [0.33, 0.3, 0.26],
                0.012,
                11,
            ),
        ),
        MaterialDesc::textured(
            "crypt_tiles",
            tiles(
                "crypt_tiles",
                128,
                4,
                [0.42, 0.17, 0.09],
                [0.58, 0.52, 0.4],
                0.1,
                [0.2, 0.18, 0.16],
                0.015,
                23,
            ),
        ),
        MaterialDesc::textured(
            "plaster",
            mottled("plaster", 64, [0.55, 0.52, 0.47], 0.12, 4, 31),
        ),
        MaterialDesc::textured(
            "fluted_marble",
            fluted("fluted_marble", 64, 20, [0.72, 0.69, 0.63], 41),
        ),
        MaterialDesc::textured(
            "paving",
            tiles(
                "paving",
                128,
                2,
                [0.44, 0.42, 0.38],
                [0.36, 0.35, 0.32],
                0.12,
                [0.22, 0.21, 0.2],
                0.01,
                53,
            ),
        ),
        MaterialDesc::textured("lawn", mottled("lawn", 64, [0.1, 0.22, 0.05], 0.35, 8, 61)),
        MaterialDesc::textured(
            "dressed_stone",
            mottled("dressed_stone", 64, [0.6, 0.55, 0.46], 0.1, 6, 71),
        ),
        MaterialDesc::emitter(
            "sun_disc",
            [0.0; 3],
            LightColor::Kelvin(5500.0),
            sun_disc_luminance(),
        ),
        lantern("lantern_a"),
        lantern("lantern_b"),
        // The crypt's outer shell: never in view, and black, so that the
        // LPV (whose cells are coarser than the crypt's walls are thick)
        // gets no sun- or sky-lit surface right outside the walls to leak
        // through them.
        MaterialDesc::diffuse("crypt_shell", [0.0; 3]),
    ]
}

/// A column: square plinth, fluted shaft, square capital, from `base` (on
/// the floor) up to `top` (where the arches spring).
fn column(shafts: &mut ObjectDesc, blocks: &mut ObjectDesc, base: Vec3, top: f32, r: f32) {
    let (plinth, capital) = (0.25f32, 0.3f32);
    blocks.aabb(
        base + Vec3::new(-1.5 * r, 0.0, -1.5 * r),
        base + Vec3::new(1.5 * r, plinth, 1.5 * r),
        false,
        &[2],
    );
    blocks.aabb(
        Vec3::new(base.x - 1.7 * r, top - capital, base.z - 1.7 * r),
        Vec3::new(base.x + 1.7 * r, top, base.z + 1.7 * r),
        false,
        &[3],
    );
    shafts.prism(
        base + Vec3::Y * plinth,
        r,
        top - capital - base.y - plinth,
        20,
    );
}

/// An arcade: columns at `zs` along the line x = `x`, round arches between
/// neighbours springing at `spring`, the wall above them up to `top`,
/// `thickness` deep centred on the line, faces toward ±x.
#[allow(clippy::too_many_arguments)]
fn arcade(
    walls: &mut ObjectDesc,
    shafts: &mut ObjectDesc,
    blocks: &mut ObjectDesc,
    x: f32,
    floor: f32,
    zs: &[f32],
    spring: f32,
    top: f32,
    thickness: f32,
    r: f32,
) {
    for &z in zs {
        column(shafts, blocks, Vec3::new(x, floor, z), spring, r);
    }
    for w in zs.windows(2) {
        let (za, zb) = (w[0], w[1]);
        let half = 0.5 * (za - zb).abs();
        let mid = 0.5 * (za + zb);
        walls.arch(
            Vec3::new(x + 0.5 * thickness, 0.0, mid),
            Vec3::NEG_Z,
            Vec3::X,
            (-half, half),
            (spring, top),
            half - 1.7 * r,
            thickness,
            12,
        );
    }
}

/// A quad in a plane of constant z facing `facing` (±1): x0..x1, y0..y1.
fn wall_z(o: &mut ObjectDesc, z: f32, (x0, x1): (f32, f32), (y0, y1): (f32, f32), facing: f32) {
    o.quad_facing(
        [
            Vec3::new(x0, y0, z),
            Vec3::new(x1, y0, z),
            Vec3::new(x1, y1, z),
            Vec3::new(x0, y1, z),
        ],
        Vec3::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), z + facing),
    );
}

pub fn build() -> SceneDesc {
    let (hw, cf, ct) = (CRYPT_HALF_WIDTH, CRYPT_FLOOR, CRYPT_TOP);
    let (wz_in, wz_out) = WALL_Z;
    // --- The crypt.
    let mut crypt_walls = ObjectDesc::new("crypt_walls", STONE, Vec3::ZERO);
    crypt_walls.aabb(
        Vec3::new(-hw, cf, wz_in),
        Vec3::new(hw, ct, 0.0),
        true,
        &[2, 3, 4],
    );
    let mut crypt_floor = ObjectDesc::new("crypt_floor", TILES, Vec3::ZERO);
    crypt_floor.aabb(
        Vec3::new(-hw, cf, wz_in),
        Vec3::new(hw, ct, 0.0),
        true,
        &[0, 1, 3, 4, 5],
    );
    let mut vault = ObjectDesc::new("crypt_vault", PLASTER, Vec3::ZERO);
    vault.aabb(
        Vec3::new(-hw, cf, wz_in - 0.01),
        Vec3::new(hw, ct, 0.0),
        true,
        &[0, 1, 2, 4, 5],
    );
    // The crypt's outer shell, 0.6 m outside its walls and 0.8 m over its
    // vault, facing out: with the inner faces it makes walls and a roof
    // thick enough that the shadow maps' filtering and offsets let no
    // sunlight leak in at the corners. Black (see its material).
    let mut shell = ObjectDesc::new("crypt_shell", SHELL, Vec3::ZERO);
    shell.aabb(
        Vec3::new(-hw - 0.6, cf - 0.6, wz_out),
        Vec3::new(hw + 0.6, ct + 0.8, 0.6),
        false,
        &[2, 4],
    );
    let mut shafts = ObjectDesc::new("columns", MARBLE, Vec3::ZERO);
    let mut blocks = ObjectDesc::new("column_blocks", DRESSED, Vec3::ZERO);
    let mut arches = ObjectDesc::new("arches", STONE, Vec3::ZERO);
    for x in [-2.0f32, 2.0] {
        arcade(
            &mut arches,
            &mut shafts,
            &mut blocks,
            x,
            cf,
            &[-2.5, -5.5, -8.5],
            1.8,
            ct - 0.01,
            0.4,
            0.2,
        );
    }
    // Stairs: six steps of 0.2 m up to the court's level, 0.55 m treads,
    // the last running into the doorway.
    let mut stairs = ObjectDesc::new("stairs", DRESSED, Vec3::ZERO);
    let (steps, rise, run, z_first) = (6u32, 0.2f32, 0.55f32, -10.7f32);
    for k in 0..steps {
        let z = z_first - run * k as f32;
        let (y0, y1) = (cf + rise * k as f32, cf + rise * (k + 1) as f32);
        let z_next = if k + 1 == steps { wz_out } else { z - run };
        wall_z(&mut stairs, z, (-hw, hw), (y0, y1), 1.0);
        stairs.quad_facing(
            [
                Vec3::new(-hw, y1, z),
                Vec3::new(hw, y1, z),
                Vec3::new(hw, y1, z_next),
                Vec3::new(-hw, y1, z_next),
            ],
            Vec3::new(0.0, y1 + 1.0, z),
        );
    }
    // The crypt's far wall and the court's near wall: one 0.8 m wall with a
    // round-arched doorway 2.4 m wide, 3.4 m high over the top step.
    let (door_half, door_spring) = (1.2f32, 2.2f32);
    let mut near_wall = ObjectDesc::new("near_wall", STONE, Vec3::ZERO);
    near_wall.arch(
        Vec3::new(0.0, 0.0, wz_in),
        Vec3::X,
        Vec3::Z,
        (-hw, hw),
        (door_spring, ct),
        door_half,
        wz_in - wz_out,
        12,
    );
    // Crypt side, beside the doorway, down to the crypt floor.
    wall_z(
        &mut near_wall,
        wz_in,
        (-hw, -door_half),
        (cf, door_spring),
        1.0,
    );
    wall_z(
        &mut near_wall,
        wz_in,
        (door_half, hw),
        (cf, door_spring),
        1.0,
    );
    // Court side beside the doorway and around the arch's panel.
    let c = COURT_HALF;
    wall_z(
        &mut near_wall,
        wz_out,
        (-hw, -door_half),
        (0.0, door_spring),
        -1.0,
    );
    wall_z(
        &mut near_wall,
        wz_out,
        (door_half, hw),
        (0.0, door_spring),
        -1.0,
    );
    wall_z(
        &mut near_wall,
        wz_out,
        (-c, -hw),
        (0.0, COURT_WALL_TOP),
        -1.0,
    );
    wall_z(&mut near_wall, wz_out, (hw, c), (0.0, COURT_WALL_TOP), -1.0);
    wall_z(
        &mut near_wall,
        wz_out,
        (-hw, hw),
        (ct, COURT_WALL_TOP),
        -1.0,
    );
    // The doorway's jambs.
    for (x, facing) in [(-door_half, 1.0f32), (door_half, -1.0)] {
        near_wall.quad_facing(
            [
                Vec3::new(x, 0.0, wz_in),
                Vec3::new(x, 0.0, wz_out),
                Vec3::new(x, door_spring, wz_out),
                Vec3::new(x, door_spring, wz_in),
            ],
            Vec3::new(x + facing, 1.0, 0.5 * (wz_in + wz_out)),
        );
    }

    // --- The court.
    let court_c = Vec3::new(0.0, 4.0, 0.5 * (wz_out + COURT_FAR_Z));
    let mut court_walls = ObjectDesc::new("court_walls", STONE, Vec3::ZERO);
    for q in [
        // Far wall, side walls.
        [
            Vec3::new(-c, 0.0, COURT_FAR_Z),
            Vec3::new(c, 0.0, COURT_FAR_Z),
            Vec3::new(c, COURT_WALL_TOP, COURT_FAR_Z),
            Vec3::new(-c, COURT_WALL_TOP, COURT_FAR_Z),
        ],
        [
            Vec3::new(-c, 0.0, wz_out),
            Vec3::new(-c, 0.0, COURT_FAR_Z),
            Vec3::new(-c, COURT_WALL_TOP, COURT_FAR_Z),
            Vec3::new(-c, COURT_WALL_TOP, wz_out),
        ],
        [
            Vec3::new(c, 0.0, wz_out),
            Vec3::new(c, 0.0, COURT_FAR_Z),
            Vec3::new(c, COURT_WALL_TOP, COURT_FAR_Z),
            Vec3::new(c, COURT_WALL_TOP, wz_out),
        ],
    ] {
        court_walls.quad_facing(q, court_c);
    }
    let mut paving = ObjectDesc::new("court_floor", PAVING, Vec3::ZERO);
    paving.quad_facing(
        [
            Vec3::new(-c, 0.0, wz_out),
            Vec3::new(c, 0.0, wz_out),
            Vec3::new(c, 0.0, COURT_FAR_Z),
            Vec3::new(-c, 0.0, COURT_FAR_Z),
        ],
        court_c,
    );
    // Walks along both sides behind an arcade at x = ±7, its wall 4.4 m
    // high, open to the sky: a roof over them would leave their insides
    // black, lit by nothing the light setting's LPV carries that far.
    let zs: Vec<f32> = (0..5).map(|i| -17.0 - 4.2 * i as f32).collect();
    let (spring, arcade_top) = (2.6f32, 4.4f32);
    for side in [-1.0f32, 1.0] {
        arcade(
            &mut arches,
            &mut shafts,
            &mut blocks,
            7.0 * side,
            0.0,
            &zs,
            spring,
            arcade_top,
            0.5,
            0.25,
        );
        // The arcade's end piers run to the near and far walls.
        let (z_first, z_last) = (zs[0], zs[zs.len() - 1]);
        for (z0, z1) in [(wz_out, z_first), (z_last, COURT_FAR_Z)] {
            arches.aabb(
                Vec3::new(7.0 * side - 0.25, 0.0, z1.min(z0)),
                Vec3::new(7.0 * side + 0.25, arcade_top, z1.max(z0)),
                false,
                &[2, 3],
            );
        }
    }
    // Four lawn beds and a fountain in the middle.
    let mut lawn = ObjectDesc::new("lawn", LAWN, Vec3::ZERO);
    let zc = 0.5 * (wz_out + COURT_FAR_Z);
    for (sx, sz) in [(-1.0f32, -1.0f32), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let (x0, x1) = (sx * 1.8, sx * 5.6);
        let (z0, z1) = (zc + sz * 1.8, zc + sz * 7.6);
        lawn.aabb(
            Vec3::new(x0.min(x1), 0.0, z0.min(z1)),
            Vec3::new(x0.max(x1), 0.12, z0.max(z1)),
            false,
            &[2],
        );
    }
    let mut fountain = ObjectDesc::new("fountain", DRESSED, Vec3::ZERO);
    let centre = Vec3::new(0.0, 0.0, zc);
    fountain.prism(centre, 1.4, 0.5, 8);
    fountain.prism(centre, 0.25, 1.3, 8);
    fountain.prism(centre + Vec3::Y * 1.3, 0.7, 0.15, 12);

    // --- Lanterns and the sun disc.
    let lantern_at = [
        Vec3::new(0.0, cf + 2.6, -3.0),
        Vec3::new(0.0, cf + 2.6, -8.0),
    ];
    let lanterns: Vec<ObjectDesc> = lantern_at
        .iter()
        .zip([("lantern_a", LANTERN_A), ("lantern_b", LANTERN_B)])
        .map(|(p, (name, m))| {
            let mut o = ObjectDesc::new(name, m, Vec3::ZERO);
            o.aabb(
                *p - Vec3::splat(0.5 * LANTERN_SIDE),
                *p + Vec3::splat(0.5 * LANTERN_SIDE),
                false,
                &[],
            );
            o
        })
        .collect();
    let s = toward_sun();
    let mut sun = ObjectDesc::new("sun_disc", SUN_DISC, Vec3::ZERO);
    sun.disc(
        SUN_VIEWPOINT + s * SUN_DISTANCE,
        -s,
        sun_disc_radius(),
        SUN_SEGMENTS,
    );

    // World-scaled texture coordinates: 2.4 m per ashlar repeat (0.6 m ×
    // 0.3 m blocks), 2 m per tile repeat (0.5 m crypt tiles, 1 m paving).
    for (o, metres) in [
        (&mut crypt_walls, 2.4),
        (&mut near_wall, 2.4),
        (&mut court_walls, 2.4),
        (&mut arches, 2.4),
        (&mut crypt_floor, 2.0),
        (&mut paving, 2.0),
        (&mut vault, 2.0),
        (&mut stairs, 1.5),
        (&mut blocks, 1.0),
        (&mut lawn, 2.0),
        (&mut fountain, 1.5),
    ] {
        o.box_uvs(0, metres);
    }
    // The shafts keep the prism's own coordinates: u around, v along.

    let mut objects = vec![
        crypt_walls,
        shell,
        crypt_floor,
        vault,
        stairs,
        near_wall,
        court_walls,
        paving,
        arches,
        shafts,
        blocks,
        lawn,
        fountain,
        sun,
    ];
    objects.extend(lanterns);
    let lamp = |name, position, object| LightDesc {
        name,
        kind: LightKind::Point,
        position,
        direction: Vec3::NEG_Y,
        color: LightColor::Kelvin(2700.0),
        intensity: LANTERN_CD,
        stands_in_for: Some(object),
    };
    let sky_light = |name, toward: Vec3| LightDesc {
        name,
        kind: LightKind::Directional,
        position: Vec3::new(0.0, 30.0, -25.0),
        direction: -toward,
        color: SKY_COLOR,
        intensity: SKY_SIDE_LUX,
        stands_in_for: Some(crate::model::SKY),
    };
    SceneDesc {
        name: "cloister",
        materials: materials(),
        objects,
        lights: vec![
            LightDesc {
                name: "sun",
                kind: LightKind::Directional,
                position: Vec3::new(0.0, 30.0, -10.0),
                direction: -s,
                color: LightColor::Kelvin(5500.0),
                intensity: SUN_LUX,
                stands_in_for: Some("sun_disc"),
            },
            sky_light("sky_east", Vec3::new(1.0, 1.0, 0.0)),
            sky_light("sky_north", Vec3::new(0.0, 1.0, -1.0)),
            lamp("lantern_a", lantern_at[0], "lantern_a"),
            lamp("lantern_b", lantern_at[1], "lantern_b"),
        ],
        cameras: vec![CameraDesc {
            name: "camera",
            // In the court by the doorway, toward the sunlit far corner.
            position: Vec3::new(-1.0, 1.6, -16.5),
            target: Vec3::new(3.0, 2.5, -30.0),
            yfov: 60f32.to_radians(),
            aspect: 16.0 / 9.0,
        }],
        sky: Some(SkyDesc {
            color: SKY_COLOR,
            luminance: SKY_LUMINANCE,
        }),
    }
}
