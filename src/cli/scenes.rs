//! `eyelight scenes [--out DIR] [--check]`: write the project's procedural
//! scenes as glTF (`DIR/NAME.gltf`, default `assets/scenes`), or check that
//! the files there equal what the builders produce, byte for byte.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use eyelight_scene::build;
use eyelight_scene::write::to_gltf;

#[derive(Debug, Args)]
pub struct ScenesArgs {
    /// Folder of the scene files (created if missing).
    #[arg(long, default_value = "assets/scenes")]
    pub out: PathBuf,
    /// Write nothing; fail if a file is missing or differs from its builder.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: &ScenesArgs) -> anyhow::Result<ExitCode> {
    if args.check {
        // A folder that cannot be listed is one error, not one per scene.
        std::fs::read_dir(&args.out).with_context(|| format!("{}", args.out.display()))?;
    } else {
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    }
    let mut stale = Vec::new();
    for desc in build::all() {
        let path = args.out.join(format!("{}.gltf", desc.name));
        let text = to_gltf(&desc);
        if args.check {
            match std::fs::read(&path) {
                Ok(bytes) if bytes == text.as_bytes() => {
                    println!(
                        "{}: up to date ({} triangles)",
                        path.display(),
                        desc.triangle_count()
                    );
                }
                Ok(_) => stale.push(format!("{}: differs from its builder", path.display())),
                Err(e) => stale.push(format!("{}: {e}", path.display())),
            }
        } else {
            eyelight_hdr::write_atomic(&path, text.as_bytes())?;
            println!(
                "{}: {} triangles, {} lights, {} bytes",
                path.display(),
                desc.triangle_count(),
                desc.lights.len(),
                text.len()
            );
        }
    }
    if !stale.is_empty() {
        // One error line: each stale file, then the cure.
        anyhow::bail!(
            "{}; run `eyelight scenes --out {}` to rewrite them",
            stale.join("; "),
            args.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
