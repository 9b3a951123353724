//! Contract: the GPU stages of the indirect light before and after propagation agree with the
//! CPU specification (`eyelight_lpv`) and with closed forms, on whatever adapter the
//! environment selects (lavapipe in CI; no adapter is a failure, not a skip):
//!
//! - **RSM** (`RsmPass`): under a point light of intensity `I` above a square floor of albedo
//!   ρ, the texels' flux sums to `ρ·I·Ω` with `Ω = 4·asin(a²/(a² + h²))` the square's solid
//!   angle (within 2 %, the coverage of edge texels); under a directional light straight down
//!   to `ρ·E·A` (within 3 %); every covered texel lies on the floor with its normal.
//! - **VPL injection** (`LpvInjectPass`) equals `eyelight_lpv::inject_vpls` on random texels
//!   (invalid ones included) and on the RSM's own texels: the same counts per cascade, every
//!   coefficient within `1e-5` × the cascade's largest |value| (fixed-point rounding and the
//!   CPU's f32 sums) plus `2e-5` × one VPL's largest coefficient (the device's rounding of a
//!   shared VPL's share); no overflow.
//! - **Geometry injection** equals `eyelight_lpv::inject_geometry` over two views (merge by
//!   the largest `a₀`), within `1e-5` × the largest |value| + `2⁻²²`.
//! - **Lookup** (`LpvLookupPass`) equals `eyelight_lpv::indirect_irradiance` (dampening and
//!   cascade blending included) at random points inside, at the border of and outside the
//!   cascades, within `1e-5` × the largest irradiance.
//! - Outputs are pre-filled with NaN (an unwritten value fails); reruns give identical bits.

use eyelight_gpu::frame::ObjectTransform;
use eyelight_gpu::inject::Batch;
use eyelight_gpu::{
    DirectRenderer, GpuContext, Light, LpvInjectPass, LpvLookupPass, LpvPropagationPass, Material,
    RsmPass, RsmSettings, SceneBuffers, SceneData, Vertex,
};
use eyelight_lpv::{
    indirect_irradiance, indirect_irradiance_occluded, inject_geometry, inject_vpls,
    sample_triangles, Cascade, LookupOptions, LpvConfig, PropagationOptions, RsmTexel, ShVolume,
    Surfel,
};
use glam::{Mat4, Vec3};

fn ctx() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("{e}"))
}

/// A small deterministic generator (64-bit LCG, top bits), so the test needs no crate.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > 0.2 && l < 1.0 {
                return v / l;
            }
        }
    }
}

fn config() -> LpvConfig {
    LpvConfig {
        resolution: 8,
        cascades: 3,
        finest_cell_size: 0.25,
        blend_cells: 1.0,
    }
}

fn floor_scene(half: f32, albedo: f32) -> SceneData {
    let v = |x: f32, z: f32| Vertex {
        position: [x, 0.0, z],
        normal: [0.0, 1.0, 0.0],
        uv: [0.0, 0.0],
        material: 0,
        object: 0,
    };
    SceneData {
        vertices: vec![
            v(-half, -half),
            v(half, -half),
            v(half, half),
            v(-half, half),
        ],
        indices: vec![0, 2, 1, 0, 3, 2],
        materials: vec![Material::new([albedo; 3], [0.0; 3])],
        objects: vec![ObjectTransform::new(Mat4::IDENTITY)],
        textures: vec![],
    }
}

fn records(bytes: &[u8]) -> Vec<RsmTexel> {
    let f: Vec<f32> = bytemuck::pod_collect_to_vec(bytes);
    f.chunks_exact(10)
        .map(|c| RsmTexel {
            position: [c[0], c[1], c[2]],
            normal: [c[3], c[4], c[5]],
            flux: [c[6], c[7], c[8]],
            area: c[9],
        })
        .collect()
}

fn flatten(texels: &[RsmTexel]) -> Vec<f32> {
    texels
        .iter()
        .flat_map(|t| {
            let mut v = Vec::with_capacity(10);
            v.extend_from_slice(&t.position);
            v.extend_from_slice(&t.normal);
            v.extend_from_slice(&t.flux);
            v.push(t.area);
            v
        })
        .collect()
}

/// Renders the RSMs of `lights` over the floor and returns the texel records.
fn rsm_texels(ctx: &GpuContext, lights: &[Light], size: u32) -> Vec<RsmTexel> {
    rsm_texels_and_views(ctx, lights, size).0
}

/// As [`rsm_texels`], with the views.
fn rsm_texels_and_views(
    ctx: &GpuContext,
    lights: &[Light],
    size: u32,
) -> (Vec<RsmTexel>, Vec<eyelight_gpu::rsm::RsmView>) {
    let scene = SceneBuffers::new(ctx, &floor_scene(10.0, 0.5)).unwrap();
    let direct = DirectRenderer::new(ctx, 16, 16).unwrap();
    let settings = RsmSettings {
        size,
        layers: 6,
        ..RsmSettings::default()
    };
    let mut rsm = RsmPass::new(ctx, settings, 16, 16).unwrap();
    let binding = rsm.bind(ctx, &scene, &direct);
    let nan = vec![f32::NAN; (rsm.texels().size() / 4) as usize];
    ctx.queue
        .write_buffer(rsm.texels(), 0, bytemuck::cast_slice(&nan));
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    let report = rsm
        .encode_rsm(
            ctx,
            &mut enc,
            &scene,
            &binding,
            lights,
            scene.bounds(),
            0.25,
        )
        .unwrap();
    ctx.queue.submit([enc.finish()]);
    let count = rsm.texel_count() as u64;
    assert_eq!(report.without_rsm, 0);
    (
        records(&ctx.read_buffer(rsm.texels(), count * 40).unwrap()),
        rsm.views().to_vec(),
    )
}

#[test]
fn rsm_flux_of_a_point_light_over_a_floor_is_rho_i_omega() {
    let ctx = ctx();
    let (i, h, a, rho) = (100.0f32, 2.0f32, 10.0f32, 0.5f32);
    let light = Light::point(Vec3::new(0.0, h, 0.0), Vec3::splat(i));
    let texels = rsm_texels(&ctx, &[light], 48);
    assert_eq!(texels.len(), 6 * 48 * 48);
    let mut sum = 0.0f64;
    let mut covered = 0;
    for t in &texels {
        assert!(
            t.position.iter().chain(&t.flux).all(|v| v.is_finite()),
            "unwritten texel {t:?}"
        );
        if t.area == 0.0 {
            continue;
        }
        covered += 1;
        assert!(t.position[1].abs() < 1e-3, "texel off the floor: {t:?}");
        assert!(t.normal[1] > 0.999, "texel normal {t:?}");
        sum += t.flux[0] as f64;
    }
    let omega = 4.0 * ((a * a) as f64 / (a * a + h * h) as f64).asin();
    let want = (rho * i) as f64 * omega;
    let err = (sum - want).abs() / want;
    println!(
        "point light: {covered} texels, Σ Φ = {sum:.4} lm, ρ·I·Ω = {want:.4} lm, error {err:.2e}"
    );
    assert!(err < 0.02, "Σ Φ = {sum}, want {want}");
}

#[test]
fn rsm_flux_of_a_directional_light_is_rho_e_area() {
    let ctx = ctx();
    let (e, rho, a) = (1000.0f32, 0.5f32, 10.0f32);
    let light = Light::directional(Vec3::NEG_Y, Vec3::splat(e));
    let (texels, views) = rsm_texels_and_views(&ctx, &[light], 128);
    let delta = views[0].texel as f64;
    let mut sum = 0.0f64;
    for t in texels.iter().filter(|t| t.area > 0.0) {
        // Each texel: Φ = ρ·E⊥·δ², area δ².
        let want = (rho * e) as f64 * delta * delta;
        assert!(
            ((t.flux[1] as f64) - want).abs() <= 1e-5 * want,
            "texel {t:?}, want Φ = {want}"
        );
        assert!(((t.area as f64) - delta * delta).abs() <= 1e-5 * delta * delta);
        sum += t.flux[1] as f64;
    }
    let want = (rho * e * 4.0 * a * a) as f64;
    // Texel centres decide coverage: each edge of the square is off by at most half a texel.
    let bound = (rho * e) as f64 * (4.0 * a as f64 * delta + 4.0 * delta * delta);
    println!(
        "directional light: δ = {delta:.4} m, Σ Φ = {sum:.1} lm, ρ·E·A = {want:.1} lm, \
         |difference| {:.1} ≤ {bound:.1}",
        (sum - want).abs()
    );
    assert!(
        (sum - want).abs() <= bound,
        "Σ Φ = {sum}, want {want} ± {bound}"
    );
}

/// Random texels in and around the cascades, a few invalid ones among them.
fn random_texels(rng: &mut Lcg, count: usize) -> Vec<RsmTexel> {
    (0..count)
        .map(|k| {
            let p = Vec3::new(
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
            );
            let n = rng.unit();
            let mut t = RsmTexel {
                position: p.into(),
                normal: n.into(),
                flux: [
                    rng.range(0.0, 2.0),
                    rng.range(0.0, 2.0),
                    rng.range(0.0, 2.0),
                ],
                area: rng.range(0.0, 0.6).powi(2),
            };
            match k % 97 {
                1 => t.position[0] = f32::NAN,
                2 => t.flux[1] = -1.0,
                3 => t.normal = [0.0; 3],
                4 => t.area = f32::INFINITY,
                _ => {}
            }
            t
        })
        .collect()
}

fn upload(ctx: &GpuContext, data: &[f32]) -> wgpu::Buffer {
    wgpu::util::DeviceExt::create_buffer_init(
        &ctx.device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("records"),
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::STORAGE,
        },
    )
}

fn max_abs(v: &[f32]) -> f64 {
    v.iter().fold(0.0f64, |m, &x| m.max((x as f64).abs()))
}

/// Injects `views` of texels on the GPU (VPLs from `vpl_views`, every view as geometry);
/// returns the injected light volumes, geometry volumes and counts.
fn gpu_inject(
    ctx: &GpuContext,
    cascades: &[Cascade],
    views: &[&[RsmTexel]],
    vpl_views: usize,
) -> (Vec<ShVolume>, Vec<Vec<f32>>, eyelight_gpu::InjectCounts) {
    let n = cascades[0].resolution;
    let mut lpv = LpvPropagationPass::new(ctx, &vec![n; cascades.len()]).unwrap();
    lpv.fill_inputs(ctx, f32::NAN);
    let inject = LpvInjectPass::new(ctx, n, cascades.len()).unwrap();
    let all: Vec<RsmTexel> = views.iter().flat_map(|v| v.iter().copied()).collect();
    let buffer = upload(ctx, &flatten(&all));
    let binding = inject.bind(ctx, &[&buffer], &lpv).unwrap();
    let mut first = 0u32;
    let batches: Vec<Batch> = views
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let b = Batch {
                source: 0,
                first,
                count: v.len() as u32,
                vpls: k < vpl_views,
                geometry: true,
            };
            first += v.len() as u32;
            b
        })
        .collect();
    let bound: f32 = all
        .iter()
        .filter(|t| t.flux.iter().all(|f| f.is_finite() && *f >= 0.0))
        .map(|t| t.flux.iter().fold(0.0f32, |m, &f| m.max(f)))
        .sum::<f32>()
        .max(1e-6);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    inject
        .encode(ctx, &mut enc, &binding, cascades, &batches, bound)
        .unwrap();
    inject.encode_counts_copy(&mut enc);
    ctx.queue.submit([enc.finish()]);
    let counts = inject.read_counts(ctx).unwrap();
    lpv.set_geometry(true);
    (
        lpv.read_injected(ctx).unwrap(),
        lpv.read_geometry(ctx).unwrap(),
        counts,
    )
}

fn check_vpls(
    name: &str,
    cascades: &[Cascade],
    texels: &[RsmTexel],
    gpu: &[ShVolume],
    counts: &eyelight_gpu::InjectCounts,
) {
    let mut cpu: Vec<ShVolume> = cascades
        .iter()
        .map(|c| ShVolume::new(c.resolution))
        .collect();
    let report = inject_vpls(cascades, &mut cpu, texels).unwrap();
    let injected: Vec<u32> = report.injected.iter().map(|&v| v as u32).collect();
    assert_eq!(counts.vpls, injected, "{name}: VPLs per cascade");
    assert_eq!(
        counts.vpl_rejected as u64, report.rejected,
        "{name}: rejected"
    );
    assert_eq!(counts.vpl_outside as u64, report.outside, "{name}: outside");
    assert_eq!(counts.vpl_overflow, 0, "{name}: overflow");
    // A VPL shared between two cascades takes a share `(inner + b − reach)/b` of its flux
    // (`Cascade::injection_weight`): the device's division may round the reach (≤ 16 cells
    // here) differently by a few ulps, `≤ 2⁻²³·16·8 ≈ 1.5·10⁻⁵` cells, which moves the share
    // by as much over `b = 1` cell: at most `2·10⁻⁵` of one VPL's largest coefficient
    // `Φ_max·c₁/π`.
    let vpl_max = texels
        .iter()
        .flat_map(|t| t.flux)
        .filter(|f| f.is_finite())
        .fold(0.0f64, |m, f| m.max(f as f64))
        * 1.0233267
        / std::f64::consts::PI;
    for (k, (c, g)) in cpu.iter().zip(gpu).enumerate() {
        let scale = max_abs(c.as_slice());
        let mut worst = 0.0f64;
        for (i, (&a, &b)) in c.as_slice().iter().zip(g.as_slice()).enumerate() {
            assert!(
                b.is_finite(),
                "{name}: cascade {k} value {i} is {b} (unwritten?)"
            );
            worst = worst.max((a as f64 - b as f64).abs());
        }
        println!(
            "{name}: cascade {k}: {} VPLs, max |gpu − cpu| = {worst:.3e} of max {scale:.3e}",
            injected[k]
        );
        assert!(
            worst <= 1e-5 * scale + 2e-5 * vpl_max,
            "{name}: cascade {k}: {worst} > 1e-5 × {scale} + 2e-5 × {vpl_max}"
        );
    }
}

#[test]
fn vpl_and_geometry_injection_match_the_cpu_specification() {
    let ctx = ctx();
    let cascades = config().cascades_around(Vec3::new(0.3, -0.2, 0.1)).unwrap();
    let mut rng = Lcg(7);
    let a = random_texels(&mut rng, 3000);
    let b = random_texels(&mut rng, 1500);
    let (gpu, gv, counts) = gpu_inject(&ctx, &cascades, &[&a, &b], 2);
    let both: Vec<RsmTexel> = a.iter().chain(&b).copied().collect();
    check_vpls("random texels", &cascades, &both, &gpu, &counts);

    let sa: Vec<Surfel> = a.iter().map(|t| t.surfel()).collect();
    let sb: Vec<Surfel> = b.iter().map(|t| t.surfel()).collect();
    let mut surfels_in = vec![0u32; cascades.len()];
    let mut rejected = 0u64;
    for (k, c) in cascades.iter().enumerate() {
        let (cpu, report) = inject_geometry(c, &[&sa, &sb]);
        surfels_in[k] = report.injected.iter().sum::<u64>() as u32;
        rejected += report.rejected;
        assert_eq!(
            counts.surfel_outside[k] as u64, report.outside,
            "cascade {k} outside"
        );
        let scale = max_abs(cpu.as_slice());
        let mut worst = 0.0f64;
        for (i, (&x, &y)) in cpu.as_slice().iter().zip(&gv[k]).enumerate() {
            assert!(
                y.is_finite(),
                "geometry cascade {k} value {i} is {y} (unwritten?)"
            );
            worst = worst.max((x as f64 - y as f64).abs());
        }
        println!("geometry cascade {k}: max |gpu − cpu| = {worst:.3e} of max {scale:.3e}");
        assert!(
            worst <= 1e-5 * scale + 2f64.powi(-22),
            "geometry cascade {k}: {worst}"
        );
    }
    assert_eq!(counts.surfels, surfels_in, "surfels per cascade");
    assert_eq!(counts.surfel_rejected as u64, rejected, "surfels rejected");
    assert_eq!(counts.geometry_overflow, 0);

    // Reruns: the same bits.
    let (gpu2, gv2, counts2) = gpu_inject(&ctx, &cascades, &[&a, &b], 2);
    assert_eq!(counts, counts2);
    for (x, y) in gpu.iter().zip(&gpu2) {
        assert!(x
            .as_slice()
            .iter()
            .zip(y.as_slice())
            .all(|(p, q)| p.to_bits() == q.to_bits()));
    }
    for (x, y) in gv.iter().zip(&gv2) {
        assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}

#[test]
fn injection_of_rsm_texels_matches_the_cpu_specification() {
    let ctx = ctx();
    let light = Light::spot(
        Vec3::new(0.2, 1.5, -0.1),
        Vec3::new(0.1, -1.0, 0.05),
        Vec3::splat(50.0),
        0.3,
        0.7,
    );
    let texels = rsm_texels(&ctx, &[light], 32);
    let cascades = config().cascades_around(Vec3::new(0.0, 0.5, 0.0)).unwrap();
    let (gpu, _, counts) = gpu_inject(&ctx, &cascades, &[&texels], 1);
    check_vpls("spot RSM", &cascades, &texels, &gpu, &counts);
    assert!(counts.vpls.iter().sum::<u32>() > 100, "{counts:?}");
}

#[test]
fn lookup_matches_the_cpu_specification() {
    let ctx = ctx();
    let cascades = config().cascades_around(Vec3::new(0.1, 0.2, -0.3)).unwrap();
    let mut rng = Lcg(11);
    let texels = random_texels(&mut rng, 800);
    let mut injected: Vec<ShVolume> = cascades
        .iter()
        .map(|c| ShVolume::new(c.resolution))
        .collect();
    inject_vpls(&cascades, &mut injected, &texels).unwrap();
    let mut lpv = LpvPropagationPass::new(&ctx, &[8, 8, 8]).unwrap();
    let volumes = lpv
        .propagate(&ctx, &injected, None, &PropagationOptions::default())
        .unwrap();
    let lookup = LpvLookupPass::new(&ctx, 8, 3, 4, 4).unwrap();
    for dampen in [true, false] {
        let options = LookupOptions {
            dampen,
            ..LookupOptions::default()
        };
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        lookup
            .encode_volumes(&ctx, &mut enc, &lpv, &cascades, &options)
            .unwrap();
        ctx.queue.submit([enc.finish()]);
        let points: Vec<([f32; 3], [f32; 3])> = (0..2000)
            .map(|_| {
                let r = 4.5;
                let p = Vec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r));
                (p.into(), rng.unit().into())
            })
            .collect();
        let gpu = lookup
            .lookup_points(&ctx, &cascades, &options, &points)
            .unwrap();
        let cpu: Vec<[f32; 3]> = points
            .iter()
            .map(|(p, n)| {
                indirect_irradiance(
                    &cascades,
                    &volumes,
                    Vec3::from(*p),
                    Vec3::from(*n),
                    &options,
                )
                .unwrap()
            })
            .collect();
        let scale = cpu.iter().flatten().fold(0.0f64, |m, &v| m.max(v as f64));
        assert!(scale > 0.0);
        let mut worst = 0.0f64;
        let mut lit = 0;
        for (k, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
            for (a, b) in c.iter().zip(g) {
                assert!(b.is_finite(), "point {k}: {b} (unwritten?)");
                worst = worst.max((*a as f64 - *b as f64).abs());
            }
            lit += (c[0] > 0.0) as usize;
        }
        println!("lookup (dampen {dampen}): {lit} of {} points lit, max |gpu − cpu| = {worst:.3e} of max {scale:.3e}", points.len());
        assert!(lit > 300, "{lit} points lit");
        assert!(worst <= 1e-5 * scale, "lookup: {worst} > 1e-5 × {scale}");
    }
}

/// The lookup's visibility of coarse cells through the finest geometry volume
/// (`eyelight_lpv::visibility`) on the GPU: the walls of a closed 1.5 m box (surface samples)
/// in the geometry volumes, VPLs inside and outside it; every lookup within 1e-5 of the largest
/// value of the CPU specification's `indirect_irradiance_occluded`, and the visibility changes
/// the answer (else the test would not test it).
#[test]
fn lookup_with_visibility_matches_the_cpu_specification() {
    let ctx = ctx();
    let cascades = config().cascades_around(Vec3::new(0.1, 0.2, -0.3)).unwrap();
    let mut rng = Lcg(31);
    let texels = random_texels(&mut rng, 800);
    let mut injected: Vec<ShVolume> = cascades
        .iter()
        .map(|c| ShVolume::new(c.resolution))
        .collect();
    inject_vpls(&cascades, &mut injected, &texels).unwrap();
    let (lo, hi) = (Vec3::new(-0.7, -0.6, -0.8), Vec3::new(0.8, 0.9, 0.7));
    let mut tris = Vec::new();
    for a in 0..3 {
        for side in [lo, hi] {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let corner = |u: f32, v: f32| {
                let mut p = Vec3::ZERO;
                p[a] = side[a];
                p[b] = u;
                p[c] = v;
                p
            };
            let (p0, p1, p2, p3) = (
                corner(lo[b], lo[c]),
                corner(hi[b], lo[c]),
                corner(hi[b], hi[c]),
                corner(lo[b], hi[c]),
            );
            tris.push([p0, p1, p2]);
            tris.push([p0, p2, p3]);
        }
    }
    let surfels = sample_triangles(&tris, 0.5 * cascades[0].cell_size).surfels;
    let views: [&[Surfel]; 1] = [&surfels];
    let gvs: Vec<_> = cascades
        .iter()
        .map(|c| inject_geometry(c, &views).0)
        .collect();
    let mut lpv = LpvPropagationPass::new(&ctx, &[8, 8, 8]).unwrap();
    let volumes = lpv
        .propagate(&ctx, &injected, Some(&gvs), &PropagationOptions::default())
        .unwrap();
    let lookup = LpvLookupPass::new(&ctx, 8, 3, 4, 4).unwrap();
    let options = LookupOptions::default();
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    lookup
        .encode_volumes(&ctx, &mut enc, &lpv, &cascades, &options)
        .unwrap();
    ctx.queue.submit([enc.finish()]);
    let points: Vec<([f32; 3], [f32; 3])> = (0..2000)
        .map(|_| {
            let r = 1.2;
            let p = Vec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r));
            (p.into(), rng.unit().into())
        })
        .collect();
    let gpu = lookup
        .lookup_points(&ctx, &cascades, &options, &points)
        .unwrap();
    let (mut worst, mut scale, mut changed) = (0.0f64, 0.0f64, 0);
    for ((p, n), g) in points.iter().zip(&gpu) {
        let (p, n) = (Vec3::from(*p), Vec3::from(*n));
        let c = indirect_irradiance_occluded(&cascades, &volumes, Some(&gvs[0]), p, n, &options)
            .unwrap();
        let plain = indirect_irradiance(&cascades, &volumes, p, n, &options).unwrap();
        changed += (plain != c) as usize;
        for (a, b) in c.iter().zip(g) {
            assert!(b.is_finite(), "{b} (unwritten?)");
            worst = worst.max((*a as f64 - *b as f64).abs());
            scale = scale.max(*a as f64);
        }
    }
    println!(
        "lookup with visibility: {changed} of {} points changed by it, max |gpu − cpu| = {worst:.3e} of max {scale:.3e}",
        points.len()
    );
    assert!(scale > 0.0);
    assert!(changed > 50, "{changed} points changed by the visibility");
    assert!(worst <= 1e-5 * scale, "lookup: {worst} > 1e-5 × {scale}");
}

/// Cascades nothing was injected into are neither propagated nor looked up
/// (`encode_active`, `encode_volumes_active`): the lookup then gives the same bits as
/// sampling their all-zero volumes, and matches the CPU specification over the full set.
#[test]
fn lookup_of_empty_cascades_is_skipped_exactly() {
    let ctx = ctx();
    let cascades = config().cascades_around(Vec3::new(0.1, 0.2, -0.3)).unwrap();
    let mut rng = Lcg(23);
    let texels = random_texels(&mut rng, 800);
    let mut injected: Vec<ShVolume> = cascades
        .iter()
        .map(|c| ShVolume::new(c.resolution))
        .collect();
    inject_vpls(&cascades, &mut injected, &texels).unwrap();
    // Only the coarsest cascade holds light.
    for v in injected.iter_mut().take(2) {
        *v = ShVolume::new(v.resolution());
    }
    let options = PropagationOptions::default();
    let volumes = eyelight_lpv::propagate(&injected, None, &options).unwrap();
    let mut lpv = LpvPropagationPass::new(&ctx, &[8, 8, 8]).unwrap();
    lpv.upload(&ctx, &injected, None).unwrap();
    let active = [false, false, true];
    let lookup = LpvLookupPass::new(&ctx, 8, 3, 4, 4).unwrap();
    let points: Vec<([f32; 3], [f32; 3])> = (0..2000)
        .map(|_| {
            let r = 4.5;
            let p = Vec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r));
            (p.into(), rng.unit().into())
        })
        .collect();
    let look = LookupOptions {
        dampen: true,
        ..LookupOptions::default()
    };
    let run = |mask: Option<&[bool]>| {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        lpv.encode_active(&ctx, &mut enc, &options, mask).unwrap();
        lookup
            .encode_volumes_active(&ctx, &mut enc, &lpv, &cascades, &look, mask)
            .unwrap();
        ctx.queue.submit([enc.finish()]);
        lookup
            .lookup_points(&ctx, &cascades, &look, &points)
            .unwrap()
    };
    let masked = run(Some(&active));
    let full = run(None);
    let bits = |v: &[[f32; 3]]| -> Vec<u32> { v.iter().flatten().map(|x| x.to_bits()).collect() };
    assert_eq!(
        bits(&masked),
        bits(&full),
        "skipping empty cascades changed bits"
    );
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for ((p, n), g) in points.iter().zip(&masked) {
        let c = indirect_irradiance(&cascades, &volumes, Vec3::from(*p), Vec3::from(*n), &look)
            .unwrap();
        for (a, b) in c.iter().zip(g) {
            worst = worst.max((*a as f64 - *b as f64).abs());
            scale = scale.max(*a as f64);
        }
    }
    assert!(scale > 0.0);
    assert!(worst <= 1e-5 * scale, "lookup: {worst} > 1e-5 × {scale}");
    // A mask of the wrong length is an error, not a panic.
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    assert!(lookup
        .encode_volumes_active(&ctx, &mut enc, &lpv, &cascades, &look, Some(&[true]))
        .is_err());
}

/// The scene's surface samples (`eyelight_gpu::inject::samples`), moved on the GPU by a
/// rotation and a translation of their object: the same points, normals and areas as the CPU
/// specification's samples (`eyelight_lpv::sample_triangles`) moved by the same matrix
/// (within 1e-5 m and 1e-5), every sample written, and an emissive material's samples
/// carrying `π·L·A` (a Lambertian emitter's flux) while others carry none.
#[test]
fn surface_samples_move_with_their_object_and_emit_pi_l_a() {
    let ctx = ctx();
    let mut data = floor_scene(1.0, 0.5);
    data.materials
        .push(Material::new([0.5; 3], [2.0, 1.0, 0.5]));
    data.materials[1].emission[3] = 1.0;
    // A second square, emissive, 1 m above.
    let base = data.vertices.len() as u32;
    for v in data.vertices.clone() {
        let mut w = v;
        w.position[1] = 1.0;
        w.material = 1;
        data.vertices.push(w);
    }
    let more: Vec<u32> = data.indices.iter().map(|i| i + base).collect();
    data.indices.extend(more);
    let model = Mat4::from_translation(Vec3::new(0.3, -0.2, 1.5))
        * Mat4::from_quat(glam::Quat::from_rotation_y(0.7) * glam::Quat::from_rotation_x(0.2));
    data.objects = vec![ObjectTransform::new(model)];
    let scene = SceneBuffers::new(&ctx, &data).unwrap();
    let spacing = 0.125;
    let pass = eyelight_gpu::inject::samples::SurfaceSamplePass::new(&ctx, &scene, &data, spacing)
        .unwrap();
    assert_eq!(pass.spacing(), spacing);
    let nan = vec![f32::NAN; (pass.texels().size() / 4) as usize];
    ctx.queue
        .write_buffer(pass.texels(), 0, bytemuck::cast_slice(&nan));
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut enc);
    ctx.queue.submit([enc.finish()]);
    let got = records(
        &ctx.read_buffer(pass.texels(), pass.count() as u64 * 40)
            .unwrap(),
    );
    let tris: Vec<[Vec3; 3]> = data
        .indices
        .chunks_exact(3)
        .map(|t| {
            let p = |i: u32| Vec3::from(data.vertices[i as usize].position);
            [p(t[0]), p(t[1]), p(t[2])]
        })
        .collect();
    let want = eyelight_lpv::sample_triangles(&tris, spacing);
    assert_eq!(got.len(), want.surfels.len());
    // 2 m squares in two triangles of 2.83 m edges: 23² pieces per triangle.
    assert_eq!(got.len(), 4 * 23 * 23);
    let mut emitted = [0.0f64; 3];
    for ((g, w), &t) in got.iter().zip(&want.surfels).zip(&want.triangle) {
        let p = model.transform_point3(Vec3::from(w.position));
        let n = model.transform_vector3(Vec3::from(w.normal)).normalize();
        assert!((Vec3::from(g.position) - p).length() < 1e-5, "{g:?} vs {p}");
        assert!((Vec3::from(g.normal) - n).length() < 1e-5, "{g:?} vs {n}");
        assert!((g.area - w.area).abs() <= 1e-6 * w.area);
        if t >= 2 {
            for (e, f) in emitted.iter_mut().zip(g.flux) {
                *e += f as f64;
            }
        } else {
            assert_eq!(g.flux, [0.0; 3]);
        }
    }
    // π·L·A over the emissive square of 4 m².
    for (e, l) in emitted.iter().zip([2.0f64, 1.0, 0.5]) {
        let want = std::f64::consts::PI * l * 4.0;
        assert!((e / want - 1.0).abs() < 1e-4, "{e} vs {want}");
    }
}
