//! The WGSL checks every GPU crate runs on its own shaders (included by path from each
//! crate's `tests/shaders.rs`): every source a crate lists parses and validates with naga on
//! the CPU (no adapter needed) as the device receives it, and every WGSL file under the
//! crate's `src/` is part of a listed source (so no shader ships unvalidated or unused). An
//! empty walk is a failure, not a pass.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};

/// The `.wgsl` files under `dir`, sorted, skipping `target`.
pub fn wgsl_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n == "target") {
                continue;
            }
            wgsl_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "wgsl") {
            out.push(p);
        }
    }
}

/// naga's parse and full validation of `source`, or the error naming `name`.
pub fn validate(name: &str, source: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| format!("{name}: {}", e.emit_to_string(source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| format!("{name}: {}", e.emit_to_string(source)))?;
    Ok(())
}

/// Every listed source validates.
pub fn every_listed_shader_validates(shaders: &[(&str, &str)]) {
    assert!(!shaders.is_empty(), "no shader listed");
    let errors: Vec<String> = shaders
        .iter()
        .filter_map(|(name, text)| validate(name, text).err())
        .collect();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

/// Every WGSL file under `manifest_dir/src` is listed under its path relative to `src`, and
/// its listed source is the file's text, possibly followed by shared parts appended to it;
/// nothing is listed that is not a file.
pub fn every_file_is_listed(manifest_dir: &str, shaders: &[(&str, &str)]) {
    let src = Path::new(manifest_dir).join("src");
    let mut files = Vec::new();
    wgsl_files(&src, &mut files);
    assert!(!files.is_empty(), "no WGSL file under {}", src.display());
    for f in &files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let listed = shaders.iter().find(|(n, _)| *n == rel);
        let (_, text) = listed.unwrap_or_else(|| panic!("{rel} is not in SHADERS"));
        let file = std::fs::read_to_string(f).unwrap();
        assert!(
            text.starts_with(&file),
            "{rel}: SHADERS does not begin with the file"
        );
    }
    assert_eq!(files.len(), shaders.len());
}
