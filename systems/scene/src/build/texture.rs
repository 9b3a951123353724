//! Procedural base-colour textures for the builders: stone blocks, floor
//! tiles, fluted column shafts, plaster and grass, made from an integer
//! hash and value noise — no randomness, no clock, the same texels on every
//! machine.
//!
//! Every generator works in linear albedo (Rec.709, [0, 1]) and stores
//! sRGB-encoded bytes (IEC 61966-2-1, `eyelight_color::srgb_encode`), which
//! the loader decodes back when it samples. Texture coordinates repeat
//! (glTF's default sampler), so every texture tiles seamlessly: the noise
//! lattice wraps at the texture's edge and the block patterns divide it.

use super::TextureDesc;

/// A 32-bit integer hash (the "lowbias32" mixer: xor-shift, multiply,
/// xor-shift, multiply, xor-shift, constants 0x7feb352d and 0x846ca68b,
/// Wellons 2018, "Prospecting for hash functions").
pub fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// A hash of a lattice point and a seed, as a number in [0, 1).
pub fn hash01(x: u32, y: u32, seed: u32) -> f32 {
    let h =
        hash(x.wrapping_mul(0x9e37_79b9) ^ hash(y.wrapping_add(seed.wrapping_mul(0x85eb_ca6b))));
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Value noise in [0, 1): hashed values on a lattice of `period × period`
/// cells over the texture, bilinearly interpolated with the smoothstep
/// weight `3t² − 2t³`, wrapping at the lattice edge (seamless tiling).
/// `(u, v)` in texture units [0, 1).
pub fn value_noise(u: f32, v: f32, period: u32, seed: u32) -> f32 {
    let (x, y) = (u * period as f32, v * period as f32);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(fx), s(fy));
    let wrap = |i: f32| (i as i64).rem_euclid(period as i64) as u32;
    let (i0, j0) = (wrap(x0), wrap(y0));
    let (i1, j1) = ((i0 + 1) % period, (j0 + 1) % period);
    let a = hash01(i0, j0, seed);
    let b = hash01(i1, j0, seed);
    let c = hash01(i0, j1, seed);
    let d = hash01(i1, j1, seed);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// Three octaves of value noise (periods p, 2p, 4p; weights ½, ¼, ¼),
/// in [0, 1).
pub fn fractal_noise(u: f32, v: f32, period: u32, seed: u32) -> f32 {
    0.5 * value_noise(u, v, period, seed)
        + 0.25 * value_noise(u, v, 2 * period, seed + 1)
        + 0.25 * value_noise(u, v, 4 * period, seed + 2)
}

/// A `size × size` texture of linear albedo `f(u, v)` at texel centres,
/// clamped to [0, 1] and sRGB-encoded.
pub fn from_fn(name: &'static str, size: u32, f: impl Fn(f32, f32) -> [f32; 3]) -> TextureDesc {
    let mut rgba8 = Vec::with_capacity(4 * (size * size) as usize);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = (
                (x as f32 + 0.5) / size as f32,
                (y as f32 + 0.5) / size as f32,
            );
            for c in f(u, v) {
                rgba8.push(srgb_byte(c));
            }
            rgba8.push(255);
        }
    }
    TextureDesc {
        name,
        width: size,
        height: size,
        rgba8,
    }
}

/// The 8-bit sRGB code whose decoded value (`eyelight_color::srgb_decode_u8`,
/// the loader's own decoding) is nearest to the linear value `c` (clamped
/// to [0, 1]): a search over the codes, so the byte does not depend on a
/// platform's `powf`.
pub fn srgb_byte(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let (mut lo, mut hi) = (0u8, 255u8);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if eyelight_color::srgb_decode_u8(mid) <= c {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (dl, dh) = (
        c - eyelight_color::srgb_decode_u8(lo),
        eyelight_color::srgb_decode_u8(hi) - c,
    );
    if dh < dl {
        hi
    } else {
        lo
    }
}

fn scale(rgb: [f32; 3], k: f32) -> [f32; 3] {
    rgb.map(|c| c * k)
}

/// Stone blocks in running bond: `courses` rows of `per_course` blocks
/// (every other row shifted by half a block), each block's albedo `base`
/// scaled by a factor in `1 ± spread` of its own, a fine grain of ±8 %,
/// and joints of `mortar` `joint` texture units wide.
#[allow(clippy::too_many_arguments)]
pub fn ashlar(
    name: &'static str,
    size: u32,
    courses: u32,
    per_course: u32,
    base: [f32; 3],
    spread: f32,
    mortar: [f32; 3],
    joint: f32,
    seed: u32,
) -> TextureDesc {
    from_fn(name, size, |u, v| {
        let row = (v * courses as f32).floor();
        let shift = if row as u32 % 2 == 1 { 0.5 } else { 0.0 };
        let col = (u * per_course as f32 + shift).floor();
        let fu = u * per_course as f32 + shift - col;
        let fv = v * courses as f32 - row;
        let (ju, jv) = (joint * per_course as f32, joint * courses as f32);
        if fu < ju || fv < jv {
            return mortar;
        }
        let block = (col as i64).rem_euclid(per_course as i64) as u32;
        let k = 1.0 + spread * (2.0 * hash01(block, row as u32, seed) - 1.0);
        let grain = 0.92 + 0.16 * fractal_noise(u, v, 16, seed + 7);
        scale(base, k * grain)
    })
}

/// Square floor tiles, `n × n` over the texture, alternating `a` and `b`
/// (a checkerboard), each tile varied by ±`spread`, with a grain of ±6 %
/// and grout lines of `grout` `joint` texture units wide.
#[allow(clippy::too_many_arguments)]
pub fn tiles(
    name: &'static str,
    size: u32,
    n: u32,
    a: [f32; 3],
    b: [f32; 3],
    spread: f32,
    grout: [f32; 3],
    joint: f32,
    seed: u32,
) -> TextureDesc {
    from_fn(name, size, |u, v| {
        let (i, j) = ((u * n as f32).floor(), (v * n as f32).floor());
        let (fu, fv) = (u * n as f32 - i, v * n as f32 - j);
        let jn = joint * n as f32;
        if fu < jn || fv < jn {
            return grout;
        }
        let base = if (i as u32 + j as u32).is_multiple_of(2) {
            a
        } else {
            b
        };
        let k = 1.0 + spread * (2.0 * hash01(i as u32, j as u32, seed) - 1.0);
        let grain = 0.94 + 0.12 * fractal_noise(u, v, 8, seed + 3);
        scale(base, k * grain)
    })
}

/// A fluted shaft unrolled: `flutes` grooves across u (around the
/// column), each darker toward its middle (the groove sees less of the
/// sky: albedo × (0.72 + 0.28·|cos|) across it — a baked occlusion, not a
/// measured one), with faint vertical veining.
pub fn fluted(
    name: &'static str,
    size: u32,
    flutes: u32,
    base: [f32; 3],
    seed: u32,
) -> TextureDesc {
    from_fn(name, size, |u, v| {
        let phase = u * flutes as f32 * std::f32::consts::PI;
        let groove = 0.72 + 0.28 * libm::fabsf(libm::cosf(phase));
        let vein = 0.93 + 0.14 * fractal_noise(u, v, 4, seed);
        scale(base, groove * vein)
    })
}

/// A plain surface (plaster, lawn, gravel): `base` varied by fractal noise
/// of `period` cells by ±`spread`.
pub fn mottled(
    name: &'static str,
    size: u32,
    base: [f32; 3],
    spread: f32,
    period: u32,
    seed: u32,
) -> TextureDesc {
    from_fn(name, size, |u, v| {
        let k = 1.0 + spread * (2.0 * fractal_noise(u, v, period, seed) - 1.0);
        scale(base, k)
    })
}
