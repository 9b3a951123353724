//! What the command-line tests share: the shared images, a scratch folder
//! per test file and process, and running the binary.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The folder of real HDR images beside the checkout (`assets/hdr`).
pub fn shared_hdr() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/hdr");
    assert!(p.is_dir(), "shared images expected at {}", p.display());
    p
}

/// A file of `assets/hdr`.
pub fn shared(name: &str) -> PathBuf {
    shared_hdr().join(name)
}

/// `name` in a scratch folder for test file `suite`, created if missing.
pub fn tmp(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("eyelight-{suite}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Run the `eyelight` binary with `args`.
pub fn eyelight(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eyelight"))
        .args(args)
        .output()
        .expect("run eyelight")
}

/// Run `eyelight COMMAND INPUT OUT EXTRA…` (OUT = `name` in `suite`'s scratch
/// folder), assert it succeeded, and read OUT's pixels.
pub fn pixels_of(
    suite: &str,
    command: &str,
    input: &std::path::Path,
    name: &str,
    extra: &[&str],
) -> Vec<[f32; 3]> {
    let out = tmp(suite, name);
    let mut args = vec![command, input.to_str().unwrap(), out.to_str().unwrap()];
    args.extend(extra);
    let o = eyelight(&args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    eyelight_hdr::read_image(&out, &eyelight_hdr::ReadOptions::default())
        .unwrap()
        .pixels
}

/// Run `eyelight COMMAND INPUT OUT EXTRA…` and assert it was refused as an
/// option that does not apply: exit status 2, one line, nothing written.
/// Returns the line.
pub fn refused(
    suite: &str,
    command: &str,
    input: &std::path::Path,
    name: &str,
    extra: &[&str],
) -> String {
    let out = tmp(suite, name);
    let mut args = vec![command, input.to_str().unwrap(), out.to_str().unwrap()];
    args.extend(extra);
    let e = eyelight(&args);
    let msg = String::from_utf8_lossy(&e.stderr).into_owned();
    assert_eq!(e.status.code(), Some(2), "{args:?}: {msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
    msg
}

/// The markdown table (its `|` lines) that follows the first line of
/// `text` containing `start`: how the CLI tests compare a `--help` table
/// with the command pages under docs/commands.
pub fn table_after(text: &str, start: &str) -> String {
    let mut t = String::new();
    for l in text.lines().skip_while(|l| !l.contains(start)).skip(1) {
        if l.starts_with('|') {
            t += l;
            t.push('\n');
        } else if !t.is_empty() {
            break;
        }
    }
    t
}
