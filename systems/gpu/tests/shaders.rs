//! Contract: every WGSL source of `eyelight_gpu::SHADERS` validates with naga on the CPU as
//! the device receives it (the passes that read the camera's G-buffer with
//! `direct/position.wgsl` appended), every WGSL file of the crate is listed there (the checks
//! of `systems/gpu-core/tests/wgsl`), and every WGSL file of the workspace belongs to one of
//! the GPU crates, which each run these checks on their own.

use std::path::Path;

#[path = "../../gpu-core/tests/wgsl/mod.rs"]
mod wgsl;

#[test]
fn every_shader_of_the_crate_validates() {
    wgsl::every_listed_shader_validates(eyelight_gpu::SHADERS);
}

#[test]
fn every_shader_of_the_crate_is_listed_and_matches_its_file() {
    wgsl::every_file_is_listed(env!("CARGO_MANIFEST_DIR"), eyelight_gpu::SHADERS);
}

#[test]
fn the_shared_position_reconstruction_is_appended_to_every_pass_reading_the_gbuffer() {
    let position = eyelight_gpu::direct::POSITION_SHADER;
    for (name, text) in [
        ("direct/shade.wgsl", eyelight_gpu::direct::SHADE_SHADER),
        ("lpv/lookup.wgsl", eyelight_gpu::lpv::LOOKUP_SHADER),
        ("rsm/camera.wgsl", eyelight_gpu::rsm::CAMERA_SHADER),
    ] {
        assert!(text.ends_with(position), "{name}");
        assert!(text.contains("gbuffer_point("), "{name} does not call it");
        // Once: the reconstruction is not written out again in the pass.
        assert_eq!(
            text.matches("far - depth * (far - near)").count(),
            1,
            "{name}"
        );
    }
}

#[test]
fn every_wgsl_file_of_the_workspace_belongs_to_a_gpu_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    wgsl::wgsl_files(&root.join("systems"), &mut files);
    wgsl::wgsl_files(&root.join("src"), &mut files);
    assert!(!files.is_empty(), "no WGSL file under {}", root.display());
    let crates =
        ["gpu", "gpu-core", "gpu-visual"].map(|c| root.join("systems").join(c).join("src"));
    for f in &files {
        assert!(
            crates.iter().any(|c| f.starts_with(c)),
            "{} is outside the GPU crates' src/, which validate their shaders",
            f.display()
        );
    }
}
