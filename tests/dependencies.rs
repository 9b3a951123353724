//! Contract: the crates depend on each other, and on crates.io, exactly as docs/ARCHITECTURE.md
//! draws it ("Crate dependencies"). Every member of the workspace (and the root crate) is in
//! the table below with its `[dependencies]` and `[dev-dependencies]`, read from its own
//! Cargo.toml; a crate added to the workspace, or a dependency added to or removed from a
//! crate, fails here until the table (and the picture) say so. On top of the table, the rules
//! the picture states: `color` is the leaf; only `hdr`, `scene`, the world (its scene and its
//! snapshots) and the two programs (the command line, the fuzzer) reach an image codec; `tonemap`, `adapt` and `whitebalance` do not
//! depend on each other; the GPU visual system and the GI renderer each stand on the GPU core
//! without the other; no library crate depends on the command line.
//!
//! Why: a game that embeds `eyelight-adapt`, `eyelight-tonemap` or `eyelight-gpu-visual` must
//! not pull in image codecs or the renderer, and one model lives in one crate.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The workspace root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The dependency names of each section of a Cargo.toml, by section name
/// (`dependencies`, `dev-dependencies`). Dependencies are one line each (`name.workspace =
/// true` or `name = { … }`); a section this reader does not know (a target-specific table, a
/// multi-line dependency table) is an error, not a silent gap.
fn sections(path: &Path) -> (BTreeSet<String>, BTreeSet<String>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (mut deps, mut dev) = (BTreeSet::new(), BTreeSet::new());
    let mut section = String::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            section = line.trim_matches(|c| c == '[' || c == ']').to_owned();
            assert!(
                !section.contains("dependencies")
                    || section == "dependencies"
                    || section == "dev-dependencies"
                    || section == "workspace.dependencies",
                "{}: [{section}] is a dependency table this test does not read",
                path.display()
            );
            continue;
        }
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let out = match section.as_str() {
            "dependencies" => &mut deps,
            "dev-dependencies" => &mut dev,
            _ => continue,
        };
        assert!(
            !line.ends_with('{') && !line.ends_with('['),
            "{}: a multi-line dependency ({line}) this test does not read",
            path.display()
        );
        let name = line
            .split(|c: char| c == '.' || c == '=' || c.is_whitespace())
            .next()
            .unwrap();
        out.insert(name.to_owned());
    }
    (deps, dev)
}

/// The `members` of the root Cargo.toml's `[workspace]`.
fn members() -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let start = text.find("members = [").expect("no workspace members");
    let list = &text[start + "members = [".len()..];
    let list = &list[..list.find(']').unwrap()];
    list.split(',')
        .map(|m| m.trim().trim_matches('"'))
        .filter(|m| !m.is_empty())
        .map(str::to_owned)
        .collect()
}

/// A crate of the table: its directory, `[dependencies]`, `[dev-dependencies]`.
struct Crate {
    dir: &'static str,
    deps: &'static [&'static str],
    dev: &'static [&'static str],
}

/// The crate graph of docs/ARCHITECTURE.md, every workspace crate (`.` is the command line).
const GRAPH: &[Crate] = &[
    Crate {
        dir: "systems/color",
        deps: &["thiserror"],
        dev: &["proptest"],
    },
    Crate {
        dir: "systems/eye",
        deps: &["eyelight-color", "libm"],
        dev: &[],
    },
    Crate {
        dir: "systems/image",
        deps: &["eyelight-color", "libm", "rayon"],
        dev: &["eyelight-hdr", "proptest"],
    },
    Crate {
        dir: "systems/hdr",
        deps: &[
            "eyelight-color",
            "eyelight-image",
            "exr",
            "half",
            "image",
            "libm",
            "thiserror",
        ],
        dev: &["proptest"],
    },
    Crate {
        dir: "systems/tonemap",
        deps: &[
            "eyelight-color",
            "eyelight-eye",
            "eyelight-image",
            "clap",
            "libm",
            "rayon",
            "thiserror",
        ],
        dev: &["eyelight-hdr", "proptest"],
    },
    Crate {
        dir: "systems/adapt",
        deps: &[
            "eyelight-color",
            "eyelight-eye",
            "eyelight-image",
            "libm",
            "thiserror",
        ],
        dev: &["eyelight-tonemap", "proptest"],
    },
    Crate {
        dir: "systems/whitebalance",
        deps: &[
            "eyelight-color",
            "eyelight-image",
            "libm",
            "rayon",
            "thiserror",
        ],
        dev: &["eyelight-hdr", "proptest"],
    },
    Crate {
        dir: "systems/observer",
        deps: &[
            "eyelight-color",
            "eyelight-tonemap",
            "eyelight-whitebalance",
            "eyelight-adapt",
        ],
        dev: &[],
    },
    Crate {
        dir: "systems/scene",
        deps: &[
            "eyelight-color",
            "glam",
            "gltf",
            "image",
            "libm",
            "ron",
            "serde",
            "serde_json",
            "thiserror",
        ],
        dev: &[
            "eyelight-adapt",
            "eyelight-tonemap",
            "eyelight-whitebalance",
            "anyhow",
            "proptest",
        ],
    },
    Crate {
        dir: "systems/lpv",
        deps: &["glam", "libm", "rayon", "thiserror"],
        dev: &["anyhow", "criterion", "proptest"],
    },
    Crate {
        dir: "systems/reference",
        deps: &["eyelight-scene", "glam", "libm", "rayon", "thiserror"],
        dev: &["proptest"],
    },
    Crate {
        dir: "systems/gpu-core",
        deps: &[
            "eyelight-color",
            "eyelight-image",
            "bytemuck",
            "libm",
            "pollster",
            "thiserror",
            "wgpu",
        ],
        dev: &["eyelight-adapt", "eyelight-hdr", "criterion", "naga"],
    },
    Crate {
        dir: "systems/gpu-visual",
        deps: &[
            "eyelight-gpu-core",
            "eyelight-color",
            "eyelight-eye",
            "eyelight-image",
            "eyelight-tonemap",
            "eyelight-whitebalance",
            "eyelight-adapt",
            "eyelight-observer",
            "bevy_ecs",
            "bytemuck",
            "libm",
            "wgpu",
        ],
        // Itself with the `ecs` feature, so that its tests always build the integration.
        dev: &[
            "eyelight-gpu-visual",
            "eyelight-hdr",
            "bevy_ecs",
            "criterion",
            "naga",
            "pollster",
        ],
    },
    Crate {
        dir: "systems/gpu",
        deps: &[
            "eyelight-gpu-core",
            "eyelight-color",
            "eyelight-lpv",
            "bytemuck",
            "glam",
            "wgpu",
        ],
        dev: &["criterion", "naga"],
    },
    Crate {
        dir: "systems/world",
        deps: &[
            "eyelight-color",
            "eyelight-image",
            "eyelight-hdr",
            "eyelight-tonemap",
            "eyelight-whitebalance",
            "eyelight-adapt",
            "eyelight-observer",
            "eyelight-scene",
            "eyelight-gpu",
            "eyelight-gpu-visual",
            "eyelight-lpv",
            "eyelight-reference",
            "anyhow",
            "bevy_ecs",
            "bytemuck",
            "fdeflate",
            "glam",
        ],
        dev: &[],
    },
    Crate {
        dir: "fuzz",
        deps: &[
            "eyelight-hdr",
            "eyelight-scene",
            "anyhow",
            "exr",
            "half",
            "image",
        ],
        dev: &[],
    },
    Crate {
        dir: ".",
        deps: &[
            "eyelight-color",
            "eyelight-hdr",
            "eyelight-tonemap",
            "eyelight-whitebalance",
            "eyelight-adapt",
            "eyelight-observer",
            "eyelight-scene",
            "eyelight-gpu-core",
            "eyelight-gpu-visual",
            "eyelight-gpu",
            "eyelight-reference",
            "eyelight-lpv",
            "eyelight-world",
            "ab_glyph",
            "anyhow",
            "bevy_ecs",
            "bytemuck",
            "clap",
            "glam",
            "image",
            "indicatif",
            "png",
            "plotters",
            "plotters-backend",
            "rayon",
            "serde",
            "serde_json",
            "winit",
        ],
        dev: &["criterion", "proptest", "roxmltree"],
    },
];

/// Image codecs (and the crates that wrap them).
const CODECS: &[&str] = &[
    "eyelight-hdr",
    "exr",
    "image",
    "png",
    "jpeg-decoder",
    "zune-jpeg",
    "gltf",
];

fn entry(dir: &str) -> &'static Crate {
    GRAPH
        .iter()
        .find(|c| c.dir == dir)
        .unwrap_or_else(|| panic!("{dir} is not in the table"))
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| (*s).to_owned()).collect()
}

#[test]
fn every_crate_of_the_workspace_is_in_the_table() {
    let mut want: BTreeSet<String> = members();
    want.insert(".".to_owned());
    let have: BTreeSet<String> = GRAPH.iter().map(|c| c.dir.to_owned()).collect();
    assert_eq!(
        have, want,
        "the table's crates against the workspace's members"
    );
}

#[test]
fn every_crate_depends_on_exactly_what_the_table_says() {
    for c in GRAPH {
        let (deps, dev) = sections(&root().join(c.dir).join("Cargo.toml"));
        assert_eq!(deps, set(c.deps), "{}/Cargo.toml [dependencies]", c.dir);
        assert_eq!(dev, set(c.dev), "{}/Cargo.toml [dev-dependencies]", c.dir);
    }
}

#[test]
fn only_the_file_readers_and_the_programs_reach_a_codec() {
    // The world reads its scenario's scene (through `scene`) and writes its snapshots
    // atomically (`hdr::write_atomic`).
    let readers = ["systems/hdr", "systems/scene", "systems/world", "fuzz", "."];
    for c in GRAPH {
        let codecs: Vec<&&str> = c.deps.iter().filter(|d| CODECS.contains(d)).collect();
        if readers.contains(&c.dir) {
            assert!(!codecs.is_empty(), "{} reads files", c.dir);
        } else {
            assert!(codecs.is_empty(), "{} depends on codecs {codecs:?}", c.dir);
        }
    }
}

#[test]
fn the_layers_stand_apart() {
    // The leaf.
    assert!(entry("systems/color")
        .deps
        .iter()
        .all(|d| !d.starts_with("eyelight-")));
    // One model per crate: the visual-system crates do not depend on each other.
    for (a, b) in [
        ("systems/tonemap", "eyelight-adapt"),
        ("systems/tonemap", "eyelight-whitebalance"),
        ("systems/adapt", "eyelight-tonemap"),
        ("systems/adapt", "eyelight-whitebalance"),
        ("systems/whitebalance", "eyelight-tonemap"),
        ("systems/whitebalance", "eyelight-adapt"),
        // The GPU visual system and the GI renderer, each alone on the core.
        ("systems/gpu-visual", "eyelight-gpu"),
        ("systems/gpu", "eyelight-gpu-visual"),
        ("systems/gpu-core", "eyelight-gpu"),
        ("systems/gpu-core", "eyelight-gpu-visual"),
        // The observer's rules are the CPU's: no device.
        ("systems/observer", "eyelight-gpu-core"),
        ("systems/observer", "eyelight-gpu-visual"),
    ] {
        assert!(!entry(a).deps.contains(&b), "{a} depends on {b}");
    }
    for gpu in ["systems/gpu-visual", "systems/gpu"] {
        assert!(entry(gpu).deps.contains(&"eyelight-gpu-core"), "{gpu}");
    }
    // No library crate depends on the command line (the root package `eyelight`).
    for c in GRAPH {
        assert!(
            !c.deps.contains(&"eyelight"),
            "{} depends on the command line",
            c.dir
        );
    }
}

#[test]
fn the_architecture_names_every_crate() {
    // Its layout lists each crate's directory on a line of its own: `  NAME/` under
    // `systems/`, `NAME/` at the top.
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    for c in GRAPH.iter().filter(|c| c.dir != ".") {
        let line = match c.dir.strip_prefix("systems/") {
            Some(name) => format!("  {name}/ "),
            None => format!("{}/ ", c.dir),
        };
        assert!(
            doc.lines().any(|l| l.starts_with(&line)),
            "docs/ARCHITECTURE.md's layout does not list {}",
            c.dir
        );
    }
}
