//! Contract: `eyelight scenes` writes every procedural scene as glTF, the
//! same bytes as the committed `assets/scenes/`; `--check` passes on the
//! committed folder and fails, naming the file, when one differs.

mod common;

use std::path::PathBuf;

fn committed() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

#[test]
fn scenes_writes_the_committed_files_and_check_passes() {
    let out = common::tmp("cli-scenes", "written");
    let o = common::eyelight(&["scenes", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names = [
        "cornell",
        "corridor",
        "orange_room",
        "bedroom",
        "atrium",
        "cloister",
    ];
    for n in names {
        let file = format!("{n}.gltf");
        let a = std::fs::read(out.join(&file)).unwrap();
        let b = std::fs::read(committed().join(&file)).unwrap();
        assert!(a == b, "{file} differs from the committed one");
    }
    let o = common::eyelight(&["scenes", "--check", "--out", committed().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout)
            .matches("up to date")
            .count(),
        names.len()
    );
}

#[test]
fn check_names_a_file_that_differs() {
    let out = common::tmp("cli-scenes", "stale");
    let o = common::eyelight(&["scenes", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    std::fs::write(out.join("bedroom.gltf"), "{}").unwrap();
    let o = common::eyelight(&["scenes", "--check", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bedroom.gltf: differs from its builder"),
        "{err}"
    );
    assert!(!err.contains("cornell"), "{err}");
}
