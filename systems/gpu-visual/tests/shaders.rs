//! Contract: every WGSL source of `eyelight_gpu_visual::SHADERS` validates with naga on the
//! CPU and every WGSL file of the crate is listed there (the checks of
//! `systems/gpu-core/tests/wgsl`).

#[path = "../../gpu-core/tests/wgsl/mod.rs"]
mod wgsl;

#[test]
fn every_shader_of_the_crate_validates() {
    wgsl::every_listed_shader_validates(eyelight_gpu_visual::SHADERS);
}

#[test]
fn every_shader_of_the_crate_is_listed_and_matches_its_file() {
    wgsl::every_file_is_listed(env!("CARGO_MANIFEST_DIR"), eyelight_gpu_visual::SHADERS);
}
