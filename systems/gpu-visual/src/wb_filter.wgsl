// The spatial filters of the filtered illuminant estimators (general grey
// world, grey edge, second-order grey edge), mirroring
// `eyelight_whitebalance::estimate` for n > 0 or sigma > 0 step by step:
//
// 1. `clean`: a pixel with a channel NaN, infinite or >= clip is "hard"
//    (set to 0, bit 0 of the mask); negative channels are clamped to 0 and
//    mark only their own pixel (bit 1).
// 1'. `downsample` (instead of `clean` when factor k > 1): one output per
//    k x k block of the input (partial blocks at the right and bottom
//    border hold the pixels inside): hard if any pixel is hard (value 0),
//    else sum over the block in row-major order of max(v, 0) * (1/n), with
//    the CPU's 1/n (`weights`: inside, bottom, right, corner); bit 1 if any
//    pixel has a negative channel. Everything after runs on this frame.
// 2. `dilate_rows`, `dilate_cols`: the hard set dilated by a square of
//    radius `reach` (Chebyshev distance), the outer `border` rows and
//    columns excluded, then the negative pixels added:
//    `eyelight_whitebalance::filter::dilate`.
// 3. `blur_rows`, `blur_cols` (sigma >= 0.1): the separable FIR of
//    `eyelight_image::filter::gaussian` with the CPU's sampled kernel
//    (radius ceil(4 sigma)) and its border rule (weights renormalised over
//    the taps inside the image, 1 / sum of those taps, from the CPU's
//    table): per output one sum over the taps in ascending order.
// 4. `finish`: the value (n = 0), the gradient magnitude (n = 1) or the
//    Hessian's Frobenius norm (n = 2) of `eyelight_whitebalance::filter::
//    derivative_magnitude` (central differences, 0 on the outermost
//    pixels), NaN where the mask excludes the pixel, so that the power
//    mean of whitebalance.wgsl (usable = finite) reads exactly the CPU's
//    usable set.
//
// Every output is one fixed expression of its inputs: reruns give the same
// bits.

struct Filter {
    width: u32,
    height: u32,
    // Gaussian FIR radius; 0: no blur.
    radius: u32,
    // Derivative order n: 0, 1 or 2.
    order: u32,
    // Dilation radius and excluded border, pixels.
    reach: u32,
    border: u32,
    clip: f32,
    // Downsampling factor and the input frame's size.
    factor: u32,
    src_width: u32,
    src_height: u32,
    _pad: u32,
    _pad2: u32,
    // 1/n of the blocks: inside, bottom partial, right partial, corner.
    weights: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> rgb: array<f32>;
@group(0) @binding(1) var<uniform> fp: Filter;
@group(0) @binding(2) var<storage, read_write> img_a: array<f32>;
@group(0) @binding(3) var<storage, read_write> img_b: array<f32>;
@group(0) @binding(4) var<storage, read_write> mask: array<u32>;
@group(0) @binding(5) var<storage, read_write> mask_tmp: array<u32>;
// The kernel (2r + 1 taps), then the renormalisation table: entry
// t0 * (r + 1) + (t1 - r) is 1 / sum(k[t0..=t1]) (t0 in 0..=r, t1 in r..=2r).
@group(0) @binding(6) var<storage, read> taps: array<f32>;

fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) < 0x7f800000u;
}

fn load(i: u32) -> vec3<f32> {
    return vec3<f32>(rgb[3u * i], rgb[3u * i + 1u], rgb[3u * i + 2u]);
}

fn get_a(i: u32) -> vec3<f32> {
    return vec3<f32>(img_a[3u * i], img_a[3u * i + 1u], img_a[3u * i + 2u]);
}

fn get_b(i: u32) -> vec3<f32> {
    return vec3<f32>(img_b[3u * i], img_b[3u * i + 1u], img_b[3u * i + 2u]);
}

fn set_a(i: u32, v: vec3<f32>) {
    img_a[3u * i] = v.x;
    img_a[3u * i + 1u] = v.y;
    img_a[3u * i + 2u] = v.z;
}

fn set_b(i: u32, v: vec3<f32>) {
    img_b[3u * i] = v.x;
    img_b[3u * i + 1u] = v.y;
    img_b[3u * i + 2u] = v.z;
}

// The renormalisation of the FIR at position x of a line of n.
fn norm(x: u32, n: u32) -> f32 {
    let r = fp.radius;
    let t0 = select(0u, r - x, x < r);
    let t1 = min(r + (n - 1u - x), 2u * r);
    return taps[2u * r + 1u + t0 * (r + 1u) + (t1 - r)];
}

@compute @workgroup_size(16, 16)
fn clean(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= fp.width || g.y >= fp.height) {
        return;
    }
    let i = g.y * fp.width + g.x;
    let c = load(i);
    let hard = !(finite(c.x) && finite(c.y) && finite(c.z)
        && c.x < fp.clip && c.y < fp.clip && c.z < fp.clip);
    let negative = c.x < 0.0 || c.y < 0.0 || c.z < 0.0;
    if (hard) {
        set_a(i, vec3<f32>(0.0));
    } else {
        set_a(i, max(c, vec3<f32>(0.0)));
    }
    mask[i] = select(0u, 1u, hard) | select(0u, 2u, negative);
}

@compute @workgroup_size(16, 16)
fn downsample(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= fp.width || g.y >= fp.height) {
        return;
    }
    let k = fp.factor;
    let x0 = g.x * k;
    let y0 = g.y * k;
    let x1 = min(x0 + k, fp.src_width);
    let y1 = min(y0 + k, fp.src_height);
    let right = x1 - x0 < k;
    let bottom = y1 - y0 < k;
    var r = fp.weights.x;
    if (right && bottom) {
        r = fp.weights.w;
    } else if (right) {
        r = fp.weights.z;
    } else if (bottom) {
        r = fp.weights.y;
    }
    var acc = vec3<f32>(0.0);
    var hard = false;
    var negative = false;
    for (var y = y0; y < y1; y++) {
        for (var x = x0; x < x1; x++) {
            let c = load(y * fp.src_width + x);
            hard = hard || !(finite(c.x) && finite(c.y) && finite(c.z)
                && c.x < fp.clip && c.y < fp.clip && c.z < fp.clip);
            negative = negative || c.x < 0.0 || c.y < 0.0 || c.z < 0.0;
            acc = acc + max(c, vec3<f32>(0.0)) * r;
        }
    }
    let i = g.y * fp.width + g.x;
    if (hard) {
        set_a(i, vec3<f32>(0.0));
    } else {
        set_a(i, acc);
    }
    mask[i] = select(0u, 1u, hard) | select(0u, 2u, negative);
}

@compute @workgroup_size(16, 16)
fn dilate_rows(@builtin(global_invocation_id) g: vec3<u32>) {
    let w = fp.width;
    if (g.x >= w || g.y >= fp.height) {
        return;
    }
    let row = g.y * w;
    var out = 0u;
    if (g.x < fp.border || g.x + fp.border >= w) {
        out = 1u;
    } else {
        let lo = select(0u, g.x - fp.reach, g.x > fp.reach);
        let hi = min(g.x + fp.reach, w - 1u);
        for (var x = lo; x <= hi; x++) {
            out = out | (mask[row + x] & 1u);
        }
    }
    mask_tmp[row + g.x] = out;
}

@compute @workgroup_size(16, 16)
fn dilate_cols(@builtin(global_invocation_id) g: vec3<u32>) {
    let w = fp.width;
    let h = fp.height;
    if (g.x >= w || g.y >= h) {
        return;
    }
    let i = g.y * w + g.x;
    var out = 0u;
    if (g.y < fp.border || g.y + fp.border >= h) {
        out = 1u;
    } else {
        let lo = select(0u, g.y - fp.reach, g.y > fp.reach);
        let hi = min(g.y + fp.reach, h - 1u);
        for (var y = lo; y <= hi; y++) {
            out = out | mask_tmp[y * w + g.x];
        }
    }
    // Negative channels exclude their own pixel only (bit 1, read by this
    // thread alone before it writes).
    mask[i] = out | ((mask[i] >> 1u) & 1u);
}

@compute @workgroup_size(16, 16)
fn blur_rows(@builtin(global_invocation_id) g: vec3<u32>) {
    let w = fp.width;
    if (g.x >= w || g.y >= fp.height) {
        return;
    }
    let r = fp.radius;
    let row = g.y * w;
    var acc = vec3<f32>(0.0);
    for (var t = 0u; t <= 2u * r; t++) {
        // Source x + t - r; taps outside the line read the zero extension
        // (they add nothing and are skipped).
        if (g.x + t >= r && g.x + t - r < w) {
            acc = acc + taps[t] * get_a(row + g.x + t - r);
        }
    }
    set_b(row + g.x, acc * norm(g.x, w));
}

@compute @workgroup_size(16, 16)
fn blur_cols(@builtin(global_invocation_id) g: vec3<u32>) {
    let w = fp.width;
    let h = fp.height;
    if (g.x >= w || g.y >= h) {
        return;
    }
    let r = fp.radius;
    var acc = vec3<f32>(0.0);
    for (var t = 0u; t <= 2u * r; t++) {
        if (g.y + t >= r && g.y + t - r < h) {
            acc = acc + taps[t] * get_b((g.y + t - r) * w + g.x);
        }
    }
    set_a(g.y * w + g.x, acc * norm(g.y, h));
}

@compute @workgroup_size(16, 16)
fn finish(@builtin(global_invocation_id) g: vec3<u32>) {
    let w = fp.width;
    let h = fp.height;
    if (g.x >= w || g.y >= h) {
        return;
    }
    let i = g.y * w + g.x;
    var v = vec3<f32>(0.0);
    if (fp.order == 0u) {
        v = get_a(i);
    } else if (g.x >= 1u && g.y >= 1u && g.x + 1u < w && g.y + 1u < h && w >= 3u) {
        let l = get_a(i - 1u);
        let m = get_a(i);
        let rr = get_a(i + 1u);
        let u = get_a(i - w);
        let d = get_a(i + w);
        if (fp.order == 1u) {
            let fx = 0.5 * (rr - l);
            let fy = 0.5 * (d - u);
            v = sqrt(fx * fx + fy * fy);
        } else {
            let fxx = rr - 2.0 * m + l;
            let fyy = d - 2.0 * m + u;
            let fxy = 0.25 * ((get_a(i + w + 1u) - get_a(i - w + 1u))
                - (get_a(i + w - 1u) - get_a(i - w - 1u)));
            v = sqrt(fxx * fxx + 2.0 * fxy * fxy + fyy * fyy);
        }
    }
    if (mask[i] != 0u) {
        v = vec3<f32>(bitcast<f32>(0x7fc00000u));
    }
    set_b(i, v);
}
