//! Contract: every WGSL source of `eyelight_gpu_core::SHADERS` validates with naga on the CPU
//! and every WGSL file of the crate is listed there; the validator is no rubber stamp.

#[path = "wgsl/mod.rs"]
mod wgsl;

#[test]
fn every_shader_of_the_crate_validates() {
    wgsl::every_listed_shader_validates(eyelight_gpu_core::SHADERS);
}

#[test]
fn every_shader_of_the_crate_is_listed_and_matches_its_file() {
    wgsl::every_file_is_listed(env!("CARGO_MANIFEST_DIR"), eyelight_gpu_core::SHADERS);
}

#[test]
fn a_broken_shader_is_refused() {
    // The validator is not a rubber stamp: a type error is caught.
    let bad = "@compute @workgroup_size(1) fn main() { let x: u32 = 1.5; }";
    assert!(wgsl::validate("bad.wgsl", bad).is_err());
}
