//! The catalogue of bad inputs: every subcommand of `eyelight`, each kind of
//! bad input that applies to it, run through the real binary.
//!
//! Every row must fail with a non-zero exit status and exactly one line on
//! stderr that starts with `error: `, names the file (or the option), holds
//! the cause exactly once, shows no Rust debug formatting, and leaves nothing
//! at the row's output paths. The subcommands come from the clap command
//! itself: a new subcommand without rows fails [`catalogue`], and so does a
//! (command, kind) cell with neither rows nor a stated reason why the kind
//! does not apply. docs/reliability.md holds the coverage table this file
//! generates; [`the_reliability_doc_lists_the_catalogue`] keeps them equal
//! (`EYELIGHT_BLESS=1 cargo test --test cli_errors` rewrites the doc's table).
//!
//! The expected OS causes come from the OS, not from the code under test: the
//! test performs the same operation (open, read, create) on the same path and
//! takes the message of the error it gets.
//!
//! Two kinds need care because CI runs as root, for whom permission bits do
//! not stop a read or a write:
//!
//! - **unreadable file**: `/proc/self/mem`. It opens for its own process, but
//!   reading it at offset 0 fails with EIO ("Input/output error") because
//!   address 0 is never mapped, for root too. (A `chmod 000` file is readable
//!   by root; a FIFO with no writer would hang the reader.)
//! - **read-only folder**: `/sys`. sysfs refuses to create a file at its top
//!   level, for root too (EACCES, or EROFS where it is mounted read-only).
//!   (A `chmod 555` folder takes root's files.) The test checks first that it
//!   does refuse.
//!
//! Clap's usage errors (a value its parser refuses, such as `--op nope`) go
//! through the same printer rule: `eyelight` prints clap's message, possible
//! values and tips on one line and leaves out the usage lines, exit status 2;
//! their rows assert the one line names the option and the value.

use std::collections::BTreeMap;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use clap::CommandFactory;

/// Kinds of bad input, the catalogue's columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Missing,
    Directory,
    Unreadable,
    Empty,
    OtherFormat,
    Truncated,
    OutMissingFolder,
    OutParentIsFile,
    OutReadOnly,
    BadValue,
}

const KINDS: [Kind; 10] = [
    Kind::Missing,
    Kind::Directory,
    Kind::Unreadable,
    Kind::Empty,
    Kind::OtherFormat,
    Kind::Truncated,
    Kind::OutMissingFolder,
    Kind::OutParentIsFile,
    Kind::OutReadOnly,
    Kind::BadValue,
];

impl Kind {
    /// The column's title in docs/reliability.md.
    fn title(self) -> &'static str {
        match self {
            Kind::Missing => "missing file",
            Kind::Directory => "folder for a file",
            Kind::Unreadable => "unreadable file",
            Kind::Empty => "empty file",
            Kind::OtherFormat => "other format",
            Kind::Truncated => "truncated file",
            Kind::OutMissingFolder => "output: folder missing",
            Kind::OutParentIsFile => "output: under a file",
            Kind::OutReadOnly => "output: read-only folder",
            Kind::BadValue => "bad option value",
        }
    }
}

/// Cells where a kind does not apply, with the reason (the doc's notes).
const NOT_APPLICABLE: &[(&str, Kind, &str)] = &[
    ("info", Kind::OutMissingFolder, "prints to stdout"),
    ("info", Kind::OutParentIsFile, "prints to stdout"),
    ("info", Kind::OutReadOnly, "prints to stdout"),
    ("compare", Kind::OutMissingFolder, "prints to stdout"),
    ("compare", Kind::OutParentIsFile, "prints to stdout"),
    ("compare", Kind::OutReadOnly, "prints to stdout"),
    ("adapt", Kind::Missing, "reads no file"),
    ("adapt", Kind::Directory, "reads no file"),
    ("adapt", Kind::Unreadable, "reads no file"),
    ("adapt", Kind::Empty, "reads no file"),
    ("adapt", Kind::OtherFormat, "reads no file"),
    ("adapt", Kind::Truncated, "reads no file"),
    ("adapt", Kind::OutMissingFolder, "creates its --out folder"),
    (
        "sequence",
        Kind::OutMissingFolder,
        "creates its --out folder",
    ),
    ("sweep", Kind::OutMissingFolder, "creates its --out folder"),
    ("run", Kind::OutMissingFolder, "creates its --out folder"),
    (
        "scenes",
        Kind::Directory,
        "reads only its own files (--check)",
    ),
    (
        "scenes",
        Kind::Unreadable,
        "reads only its own files (--check)",
    ),
    (
        "scenes",
        Kind::OtherFormat,
        "reads only its own files (--check)",
    ),
    (
        "scenes",
        Kind::Truncated,
        "reads only its own files (--check)",
    ),
    ("scenes", Kind::OutMissingFolder, "creates its --out folder"),
    (
        "merge",
        Kind::BadValue,
        "takes only paths (parts of another render: tests/shards.rs)",
    ),
];

/// One bad invocation and what its error line must show.
struct Row {
    command: &'static str,
    kind: Kind,
    args: Vec<String>,
    /// The file (or option and value) the line must name.
    names: Vec<String>,
    /// The cause, which the line must hold exactly once.
    cause: String,
    /// Paths that must not exist after the run.
    untouched: Vec<PathBuf>,
}

/// The files the rows read, in a scratch folder of this process.
struct Fixtures {
    dir: PathBuf,
    /// A valid 8×8 OpenEXR image.
    exr: PathBuf,
    /// A regular text file: an output under it is under a file.
    plain: PathBuf,
    gltf: PathBuf,
    ron: PathBuf,
    /// A valid partial reference render (`eyelight merge` input).
    part: PathBuf,
}

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("eyelight-errors-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The fixtures, made once per process (both tests read them).
fn fixtures() -> &'static Fixtures {
    static F: std::sync::OnceLock<Fixtures> = std::sync::OnceLock::new();
    F.get_or_init(Fixtures::new)
}

impl Fixtures {
    fn new() -> Fixtures {
        let dir = scratch();
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let exr = dir.join("small.exr");
        let pixels = (0..64)
            .map(|i| [i as f32 * 0.1, 1.0, 2.0 - i as f32 * 0.01])
            .collect();
        let img = eyelight_hdr::HdrImage::from_pixels(8, 8, pixels);
        eyelight_hdr::write_image(&exr, &img, eyelight_hdr::WriteOptions::default()).unwrap();
        let plain = dir.join("plain.txt");
        std::fs::write(&plain, "a note, not an image\n").unwrap();
        let gltf = root.join("assets/scenes/cornell.gltf");
        let part = dir.join("small.part");
        {
            let scene = eyelight_scene::load_gltf(&gltf, &Default::default())
                .unwrap()
                .scene;
            let mut r = eyelight_reference::Reference::new(
                &scene,
                &scene.lights,
                &scene.cameras[0],
                8,
                8,
                Default::default(),
            )
            .unwrap();
            r.add_samples(1);
            let header = eyelight::partial::Header {
                eyelight: env!("CARGO_PKG_VERSION").into(),
                input: s(&gltf),
                frame: "camera 0".into(),
                width: 8,
                height: 8,
                bounces: "one".into(),
                emitters: "standins".into(),
                seed: 1,
                jitter: true,
                spp: 1,
                first: 0,
                end: 1,
                scene: "0".into(),
            };
            std::fs::write(&part, eyelight::partial::encode(&header, r.accumulation())).unwrap();
        }
        let f = Fixtures {
            gltf,
            ron: root.join("assets/scenarios/cornell.ron"),
            dir,
            exr,
            plain,
            part,
        };
        for ext in ["exr", "gltf", "ron", "part"] {
            std::fs::create_dir_all(f.dir.join(format!("folder.{ext}"))).unwrap();
            std::fs::write(f.dir.join(format!("empty.{ext}")), b"").unwrap();
        }
        std::fs::copy(&f.gltf, f.dir.join("other.ron")).unwrap();
        // The committed scenes, one of them emptied: `scenes --check` input.
        let stale = f.dir.join("stale-scenes");
        std::fs::create_dir_all(&stale).unwrap();
        for e in std::fs::read_dir(root.join("assets/scenes")).unwrap() {
            let p = e.unwrap().path();
            std::fs::copy(&p, stale.join(p.file_name().unwrap())).unwrap();
        }
        std::fs::write(stale.join("cornell.gltf"), b"").unwrap();
        for (from, ext) in [
            (&f.exr, "exr"),
            (&f.gltf, "gltf"),
            (&f.ron, "ron"),
            (&f.part, "part"),
        ] {
            let bytes = std::fs::read(from).unwrap();
            std::fs::write(
                f.dir.join(format!("truncated.{ext}")),
                &bytes[..bytes.len() / 2],
            )
            .unwrap();
        }
        f
    }

    fn at(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

/// A path as the command line gets it.
fn s(p: &Path) -> String {
    p.to_str().unwrap().to_owned()
}

/// The OS's message for opening and reading `p` whole.
fn read_error(p: &Path) -> String {
    std::fs::read(p)
        .expect_err("the fixture must not be readable")
        .to_string()
}

/// The OS's message for creating a file (or, `folder`, a folder) at `p`.
fn create_error(p: &Path, folder: bool) -> String {
    let r = if folder {
        std::fs::create_dir_all(p)
    } else {
        std::fs::File::create(p).map(drop)
    };
    r.expect_err("the fixture must refuse a new file")
        .to_string()
}

const UNREADABLE: &str = "/proc/self/mem";
const READ_ONLY: &str = "/sys";

/// The six input rows of `command` (missing to truncated): `argv(tag, input)`
/// makes its arguments, `ext` picks the fixtures' family ("exr", "gltf" or
/// "ron"), `other` is its file of another format, the `*_cause`s are what its
/// reader says of a damaged file, and `untouched(tag)` its outputs.
#[allow(clippy::too_many_arguments)]
fn input_rows(
    rows: &mut Vec<Row>,
    f: &Fixtures,
    command: &'static str,
    ext: &str,
    argv: impl Fn(&str, &Path) -> Vec<String>,
    other: &Path,
    other_cause: &str,
    empty_cause: &str,
    truncated_cause: &str,
    untouched: impl Fn(&str) -> Vec<PathBuf>,
) {
    let missing = f.at(&format!("missing.{ext}"));
    let folder = f.at(&format!("folder.{ext}"));
    let unreadable = PathBuf::from(UNREADABLE);
    let empty = f.at(&format!("empty.{ext}"));
    let truncated = f.at(&format!("truncated.{ext}"));
    let cases: [(Kind, &Path, String); 6] = [
        (Kind::Missing, &missing, read_error(&missing)),
        (Kind::Directory, &folder, read_error(&folder)),
        (Kind::Unreadable, &unreadable, read_error(&unreadable)),
        (Kind::Empty, &empty, empty_cause.to_owned()),
        (Kind::OtherFormat, other, other_cause.to_owned()),
        (Kind::Truncated, &truncated, truncated_cause.to_owned()),
    ];
    for (kind, path, cause) in cases {
        let tag = format!("{command}-{}-{}", ext, kind as u8);
        rows.push(Row {
            command,
            kind,
            args: argv(&tag, path),
            names: vec![s(path)],
            cause,
            untouched: untouched(&tag),
        });
    }
}

/// Output rows: a missing folder (`file_output`: commands that write a file;
/// folder commands create theirs), a path under a regular file, a read-only
/// folder. `argv` gets the output path.
fn output_rows(
    rows: &mut Vec<Row>,
    f: &Fixtures,
    command: &'static str,
    file_output: Option<&str>,
    argv: impl Fn(&Path) -> Vec<String>,
) {
    let folder = file_output.is_none();
    let name = |tag: &str| match file_output {
        Some(ext) => format!("{command}-{tag}.{ext}"),
        None => format!("{command}-{tag}"),
    };
    let mut cases = vec![
        (
            Kind::OutParentIsFile,
            f.plain.join(name("under-file")),
            f.plain.clone(),
        ),
        (
            Kind::OutReadOnly,
            Path::new(READ_ONLY).join(format!("eyelight-errors-{}", name("ro"))),
            PathBuf::from(READ_ONLY),
        ),
    ];
    if !folder {
        let missing_folder = f.at(&format!("no-such-folder-{command}"));
        cases.insert(
            0,
            (
                Kind::OutMissingFolder,
                missing_folder.join(name("out")),
                missing_folder,
            ),
        );
    }
    for (kind, out, parent) in cases {
        // The OS's answer for the same kind of path (a sibling name, so the
        // probe itself leaves nothing where the row's output goes).
        let probe = out.with_file_name(format!(".probe-{}", name("p")));
        let cause = create_error(&probe, folder);
        rows.push(Row {
            command,
            kind,
            args: argv(&out),
            names: vec![s(&out)],
            cause,
            untouched: std::iter::once(out)
                .chain((kind == Kind::OutMissingFolder).then_some(parent))
                .collect(),
        });
    }
}

/// A bad option value: `names` are the option and the value as the line
/// must show them.
fn bad_value(
    rows: &mut Vec<Row>,
    command: &'static str,
    args: Vec<String>,
    names: &[&str],
    cause: &str,
    untouched: Vec<PathBuf>,
) {
    rows.push(Row {
        command,
        kind: Kind::BadValue,
        args,
        names: names.iter().map(|n| n.to_string()).collect(),
        cause: cause.to_owned(),
        untouched,
    });
}

fn v(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

/// Every row of the catalogue.
fn catalogue_rows(f: &Fixtures) -> Vec<Row> {
    let mut rows = Vec::new();
    let exr = s(&f.exr);
    let gltf = s(&f.gltf);
    let ron = s(&f.ron);
    let out_exr = |tag: &str| f.at(&format!("out-{tag}.exr"));
    let out_dir = |tag: &str| f.at(&format!("out-{tag}"));
    // What the image reader says (systems/hdr).
    let unknown = "unrecognised format: not OpenEXR, Radiance HDR, PNG or JPEG";
    let exr_empty = "empty file";
    let exr_truncated = "invalid reference to missing bytes";
    // What the glTF loader says (systems/scene).
    let gltf_empty = "not a valid glTF 2.0 file";
    let gltf_other = "not a valid glTF 2.0 file";
    let gltf_truncated = "not a valid glTF 2.0 file";
    // What the scenario reader says.
    let ron_empty = "Expected opening `(` for struct `Scenario`";
    let ron_other = ron_empty;
    let ron_truncated = "Expected opening `(`";
    // A file of another format named as a scenario (reference and sweep take
    // a glTF scene or, by its extension, a scenario).
    let other_ron = f.at("other.ron");

    // info FILE
    input_rows(
        &mut rows,
        f,
        "info",
        "exr",
        |_, p| v(&["info", &s(p)]),
        &f.gltf,
        unknown,
        exr_empty,
        exr_truncated,
        |_| vec![],
    );
    bad_value(
        &mut rows,
        "info",
        v(&["info", &exr, "--white", "bluish"]),
        &["--white", "bluish"],
        "unknown",
        vec![],
    );

    // tonemap IN OUT --op reinhard
    input_rows(
        &mut rows,
        f,
        "tonemap",
        "exr",
        |t, p| v(&["tonemap", &s(p), &s(&out_exr(t)), "--op", "reinhard"]),
        &f.gltf,
        unknown,
        exr_empty,
        exr_truncated,
        |t| vec![out_exr(t)],
    );
    output_rows(&mut rows, f, "tonemap", Some("exr"), |o| {
        v(&["tonemap", &exr, &s(o), "--op", "reinhard"])
    });
    let o = out_exr("tonemap-bad");
    bad_value(
        &mut rows,
        "tonemap",
        v(&["tonemap", &exr, &s(&o), "--op", "nope"]),
        &["--op", "nope"],
        "invalid value",
        vec![o.clone()],
    );
    bad_value(
        &mut rows,
        "tonemap",
        v(&[
            "tonemap",
            &exr,
            &s(&o),
            "--op",
            "reinhard",
            "--saturation",
            "2",
        ]),
        &["--saturation", "2"],
        "outside [0, 1]",
        vec![o],
    );

    // compare A B
    input_rows(
        &mut rows,
        f,
        "compare",
        "exr",
        |_, p| v(&["compare", &s(p), &exr]),
        &f.gltf,
        unknown,
        exr_empty,
        exr_truncated,
        |_| vec![],
    );
    let missing_b = f.at("missing-b.exr");
    rows.push(Row {
        command: "compare",
        kind: Kind::Missing,
        args: v(&["compare", &exr, &s(&missing_b)]),
        names: vec![s(&missing_b)],
        cause: read_error(&missing_b),
        untouched: vec![],
    });
    bad_value(
        &mut rows,
        "compare",
        v(&["compare", &exr, &exr, "--space", "cmyk"]),
        &["--space", "cmyk"],
        "invalid value",
        vec![],
    );

    // balance IN OUT --estimator grey-world
    input_rows(
        &mut rows,
        f,
        "balance",
        "exr",
        |t, p| {
            v(&[
                "balance",
                &s(p),
                &s(&out_exr(t)),
                "--estimator",
                "grey-world",
            ])
        },
        &f.gltf,
        unknown,
        exr_empty,
        exr_truncated,
        |t| vec![out_exr(t)],
    );
    output_rows(&mut rows, f, "balance", Some("exr"), |o| {
        v(&["balance", &exr, &s(o), "--estimator", "grey-world"])
    });
    let o = out_exr("balance-bad");
    bad_value(
        &mut rows,
        "balance",
        v(&["balance", &exr, &s(&o), "--cct", "90000"]),
        &["--cct", "90000"],
        "outside",
        vec![o],
    );

    // adapt --stimulus … --model exponential --out DIR
    let adapt = |o: &Path, stimulus: &str| {
        v(&[
            "adapt",
            "--stimulus",
            stimulus,
            "--model",
            "exponential",
            "--out",
            &s(o),
        ])
    };
    output_rows(&mut rows, f, "adapt", None, |o| adapt(o, "0:100,2:0.01"));
    let o = out_dir("adapt-bad");
    bad_value(
        &mut rows,
        "adapt",
        adapt(&o, "0:100,2:dim"),
        &["--stimulus", "2:dim"],
        "luminance must be",
        vec![o],
    );

    // sequence FRAME… --model exponential --op reinhard --out DIR
    let sequence = |frame: &str, o: &Path| {
        v(&[
            "sequence",
            frame,
            "--model",
            "exponential",
            "--op",
            "reinhard",
            "--out",
            &s(o),
        ])
    };
    input_rows(
        &mut rows,
        f,
        "sequence",
        "exr",
        |t, p| sequence(&s(p), &out_dir(t)),
        &f.gltf,
        unknown,
        exr_empty,
        exr_truncated,
        |t| vec![out_dir(t)],
    );
    output_rows(&mut rows, f, "sequence", None, |o| sequence(&exr, o));
    let o = out_dir("sequence-bad");
    let mut args = sequence(&exr, &o);
    args.extend(v(&["--hz", "0"]));
    bad_value(
        &mut rows,
        "sequence",
        args,
        &["--hz 0"],
        "must be a number of ticks per second",
        vec![o],
    );

    // render SCENE OUT --size 16x16 (fails before the device)
    let render = |scene: &str, o: &Path| v(&["render", scene, &s(o), "--size", "16x16"]);
    input_rows(
        &mut rows,
        f,
        "render",
        "gltf",
        |t, p| render(&s(p), &out_exr(t)),
        &f.exr,
        gltf_other,
        gltf_empty,
        gltf_truncated,
        |t| vec![out_exr(t)],
    );
    output_rows(&mut rows, f, "render", Some("exr"), |o| render(&gltf, o));
    // A good output and a bad --indirect: neither is written.
    let o = out_exr("render-indirect");
    let ind = f.at("no-such-folder-indirect/indirect.exr");
    let mut args = render(&gltf, &o);
    args.extend(v(&["--indirect", &s(&ind)]));
    rows.push(Row {
        command: "render",
        kind: Kind::OutMissingFolder,
        args,
        names: vec![s(&ind)],
        cause: create_error(&ind, false),
        untouched: vec![o, ind],
    });
    let o = out_exr("render-bad");
    bad_value(
        &mut rows,
        "render",
        v(&["render", &gltf, &s(&o), "--size", "0x9"]),
        &["--size", "'0x9'"],
        "is not a size of 1 to 16384 pixels",
        vec![o.clone()],
    );
    bad_value(
        &mut rows,
        "render",
        v(&[
            "render",
            &gltf,
            &s(&o),
            "--size",
            "16x16",
            "--lpv-cells",
            "3",
        ]),
        &["--lpv-cells"],
        "resolution",
        vec![o],
    );

    // reference INPUT OUT --spp 1 --size 8x8, a glTF scene and a scenario
    let reference =
        |input: &str, o: &Path| v(&["reference", input, &s(o), "--spp", "1", "--size", "8x8"]);
    input_rows(
        &mut rows,
        f,
        "reference",
        "gltf",
        |t, p| reference(&s(p), &out_exr(t)),
        &f.exr,
        gltf_other,
        gltf_empty,
        gltf_truncated,
        |t| vec![out_exr(t)],
    );
    input_rows(
        &mut rows,
        f,
        "reference",
        "ron",
        |t, p| reference(&s(p), &out_exr(t)),
        &other_ron,
        ron_other,
        ron_empty,
        ron_truncated,
        |t| vec![out_exr(t)],
    );
    output_rows(&mut rows, f, "reference", Some("exr"), |o| {
        reference(&gltf, o)
    });
    let o = out_exr("reference-variance");
    let var = f.at("no-such-folder-variance/variance.exr");
    let mut args = reference(&gltf, &o);
    args.extend(v(&["--variance", &s(&var)]));
    rows.push(Row {
        command: "reference",
        kind: Kind::OutMissingFolder,
        args,
        names: vec![s(&var)],
        cause: create_error(&var, false),
        untouched: vec![o, var],
    });
    let o = out_exr("reference-bad");
    bad_value(
        &mut rows,
        "reference",
        v(&["reference", &gltf, &s(&o), "--spp", "0"]),
        &["--spp", "'0'"],
        "is not in 1..=1000000",
        vec![o.clone()],
    );
    bad_value(
        &mut rows,
        "reference",
        v(&["reference", &gltf, &s(&o), "--camera", "7"]),
        &["--camera 7"],
        "the file has 1 camera(s)",
        vec![o],
    );

    let o = out_exr("reference-samples");
    bad_value(
        &mut rows,
        "reference",
        v(&["reference", &gltf, &s(&o), "--samples", "9..3"]),
        &["--samples", "'9..3'"],
        "is not a sample range",
        vec![o],
    );

    // merge OUT PART
    let part = s(&f.part);
    let not_part = "not an eyelight partial render";
    input_rows(
        &mut rows,
        f,
        "merge",
        "part",
        |t, p| v(&["merge", &s(&out_exr(t)), &s(p)]),
        &f.exr,
        not_part,
        not_part,
        "truncated or damaged",
        |t| vec![out_exr(t)],
    );
    output_rows(&mut rows, f, "merge", Some("exr"), |o| {
        v(&["merge", &s(o), &part])
    });

    // sweep SCENARIO --out DIR (fails before the references and the device)
    let sweep = |input: &str, o: &Path| v(&["sweep", input, "--out", &s(o), "--spp", "1"]);
    input_rows(
        &mut rows,
        f,
        "sweep",
        "ron",
        |t, p| sweep(&s(p), &out_dir(t)),
        &other_ron,
        ron_other,
        ron_empty,
        ron_truncated,
        |t| vec![out_dir(t)],
    );
    output_rows(&mut rows, f, "sweep", None, |o| sweep(&ron, o));
    let o = out_dir("sweep-bad");
    let mut args = sweep(&ron, &o);
    args.extend(v(&["--configs", "nonsense"]));
    bad_value(
        &mut rows,
        "sweep",
        args,
        &["--configs", "'nonsense'"],
        "is not a configuration",
        vec![o],
    );
    let o = out_dir("sweep-shard");
    let mut args = sweep(&ron, &o);
    args.extend(v(&["--shard", "4/4"]));
    bad_value(
        &mut rows,
        "sweep",
        args,
        &["--shard", "'4/4'"],
        "is not a shard",
        vec![o],
    );

    // run SCENARIO --renderer flat --ticks 1 --size 8x8 --out DIR
    let run = |input: &str, o: &Path| {
        v(&[
            "run",
            input,
            "--renderer",
            "flat",
            "--ticks",
            "1",
            "--size",
            "8x8",
            "--out",
            &s(o),
        ])
    };
    input_rows(
        &mut rows,
        f,
        "run",
        "ron",
        |t, p| run(&s(p), &out_dir(t)),
        &f.gltf,
        ron_other,
        ron_empty,
        ron_truncated,
        |t| vec![out_dir(t)],
    );
    // --resume SNAPSHOT: missing, and a file that is not a snapshot.
    for (kind, snap) in [
        (Kind::Missing, f.at("missing.snapshot")),
        (Kind::OtherFormat, f.exr.clone()),
    ] {
        let o = out_dir(&format!("run-resume-{}", kind as u8));
        let cause = match kind {
            Kind::Missing => read_error(&snap),
            _ => "not an eyelight snapshot".to_owned(),
        };
        rows.push(Row {
            command: "run",
            kind,
            args: v(&["run", "--resume", &s(&snap), "--out", &s(&o)]),
            names: vec![s(&snap)],
            cause,
            untouched: vec![o],
        });
    }
    output_rows(&mut rows, f, "run", None, |o| run(&ron, o));
    let o = out_dir("run-bad");
    let mut args = run(&ron, &o);
    args.extend(v(&["--every", "0"]));
    bad_value(
        &mut rows,
        "run",
        args,
        &["--every 0"],
        "write every K-th frame",
        vec![o.clone()],
    );
    bad_value(
        &mut rows,
        "run",
        v(&["run", &ron, "--renderer", "nope", "--out", &s(&o)]),
        &["--renderer", "'nope'"],
        "invalid value",
        vec![o.clone()],
    );
    let mut args = run(&ron, &o);
    args.extend(v(&["--visual", "gpu"]));
    bad_value(
        &mut rows,
        "run",
        args,
        &["--visual gpu"],
        "needs the GPU renderer",
        vec![o],
    );

    // view SCENARIO --size 8x8 --ticks 1: every input and output is refused
    // before a window opens (no display is needed for these rows).
    let view = |input: &str| v(&["view", input, "--size", "8x8", "--ticks", "1"]);
    input_rows(
        &mut rows,
        f,
        "view",
        "ron",
        |_, p| view(&s(p)),
        &other_ron,
        ron_other,
        ron_empty,
        ron_truncated,
        |_| vec![],
    );
    output_rows(&mut rows, f, "view", Some("ron"), |o| {
        let mut a = view(&ron);
        a.extend(v(&["--record", &s(o)]));
        a
    });
    // --input-script: missing, a line that is no event, a tick going back.
    let script = f.at("missing-script.txt");
    let mut args = view(&ron);
    args.extend(v(&["--input-script", &s(&script)]));
    rows.push(Row {
        command: "view",
        kind: Kind::Missing,
        args,
        names: vec![s(&script)],
        cause: read_error(&script),
        untouched: vec![],
    });
    for (name, text, cause) in [
        (
            "bad-event.txt",
            "0 down W\n1 jump\n",
            "line 2: unknown event 'jump'",
        ),
        (
            "back.txt",
            "3 down W\n1 up W\n",
            "line 2: tick 1 comes after tick 3",
        ),
    ] {
        let script = f.at(name);
        std::fs::write(&script, text).unwrap();
        let mut args = view(&ron);
        args.extend(v(&["--input-script", &s(&script)]));
        bad_value(&mut rows, "view", args, &[&s(&script)], cause, vec![]);
    }
    let shot = f.at("view-shot.png");
    let mut args = view(&ron);
    args.extend(v(&["--screenshot-at", "3", &s(&shot)]));
    bad_value(
        &mut rows,
        "view",
        args,
        &["--screenshot-at 3"],
        "the view runs ticks 0 to 0",
        vec![shot],
    );
    bad_value(
        &mut rows,
        "view",
        v(&["view", &ron, "--ticks", "0"]),
        &["--ticks 0"],
        "run at least one tick",
        vec![],
    );

    // scenes --out DIR, and --check: a folder that is missing, and one whose
    // cornell.gltf is empty (a stale file; the others are up to date).
    let missing = f.at("missing-scenes");
    rows.push(Row {
        command: "scenes",
        kind: Kind::Missing,
        args: v(&["scenes", "--check", "--out", &s(&missing)]),
        names: vec![s(&missing)],
        cause: read_error(&missing),
        untouched: vec![missing.clone()],
    });
    let stale = f.at("stale-scenes");
    rows.push(Row {
        command: "scenes",
        kind: Kind::Empty,
        args: v(&["scenes", "--check", "--out", &s(&stale)]),
        names: vec![s(&stale.join("cornell.gltf"))],
        cause: "differs from its builder".to_owned(),
        untouched: vec![],
    });
    output_rows(&mut rows, f, "scenes", None, |o| {
        v(&["scenes", "--out", &s(o)])
    });
    let o = out_dir("scenes-bad");
    bad_value(
        &mut rows,
        "scenes",
        v(&["scenes", "--out", &s(&o), "--check=yes"]),
        &["--check", "yes"],
        "unexpected value",
        vec![o],
    );
    rows
}

/// Runs `row` and returns what is wrong with its error line (empty: right).
fn check(row: &Row, runtime: &Path) -> Vec<String> {
    let o = Command::new(env!("CARGO_BIN_EXE_eyelight"))
        .args(&row.args)
        .env("XDG_RUNTIME_DIR", runtime)
        .output()
        .expect("run eyelight");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let mut wrong = Vec::new();
    if o.status.success() {
        wrong.push("succeeded".to_owned());
    }
    if o.status.code().is_none() {
        wrong.push(format!("died: {}", o.status));
    }
    let lines: Vec<&str> = err.lines().collect();
    if lines.len() != 1 {
        wrong.push(format!("{} lines on stderr", lines.len()));
    }
    if !err.starts_with("error: ") {
        wrong.push("does not start with 'error: '".to_owned());
    }
    for n in &row.names {
        if !err.contains(n.as_str()) {
            wrong.push(format!("does not name {n}"));
        }
    }
    if row.cause.is_empty() {
        wrong.push("the row has no expected cause".to_owned());
    } else {
        let times = err.matches(row.cause.as_str()).count();
        if times != 1 {
            wrong.push(format!("holds its cause '{}' {times} times", row.cause));
        }
    }
    for debug in ["Os {", "kind:", "panicked", "RUST_BACKTRACE"] {
        if err.contains(debug) {
            wrong.push(format!("shows '{debug}'"));
        }
    }
    for p in &row.untouched {
        if p.exists() {
            wrong.push(format!("wrote {}", p.display()));
        }
    }
    if wrong.is_empty() {
        Vec::new()
    } else {
        vec![format!(
            "{} ({}): {}\n    args: {:?}\n    stderr: {}",
            row.command,
            row.kind.title(),
            wrong.join("; "),
            row.args,
            err.trim_end().replace('\n', "\n            ")
        )]
    }
}

/// The subcommands of the binary, in the order `--help` lists them.
fn subcommands() -> Vec<String> {
    eyelight::cli::Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_owned())
        .filter(|n| n != "help")
        .collect()
}

/// The coverage table: commands × kinds, the number of rows in each cell or
/// a dash and a numbered note saying why the kind does not apply.
fn coverage_table(rows: &[Row]) -> String {
    let mut counts: BTreeMap<(&str, Kind), usize> = BTreeMap::new();
    for r in rows {
        *counts.entry((r.command, r.kind)).or_default() += 1;
    }
    let mut notes: Vec<&str> = Vec::new();
    let mut t = String::from("| command |");
    for k in KINDS {
        t += &format!(" {} |", k.title());
    }
    t += "\n|---|";
    for _ in KINDS {
        t += ":-:|";
    }
    t.push('\n');
    for c in subcommands() {
        t += &format!("| `{c}` |");
        for k in KINDS {
            let cell = match counts.get(&(c.as_str(), k)) {
                Some(n) => format!("{n}"),
                None => match NOT_APPLICABLE
                    .iter()
                    .find(|(nc, nk, _)| *nc == c && *nk == k)
                {
                    Some((_, _, why)) => {
                        let i = match notes.iter().position(|w| w == why) {
                            Some(i) => i,
                            None => {
                                notes.push(why);
                                notes.len() - 1
                            }
                        };
                        format!("— ({})", i + 1)
                    }
                    None => "**none**".to_owned(),
                },
            };
            t += &format!(" {cell} |");
        }
        t.push('\n');
    }
    t.push('\n');
    for (i, why) in notes.iter().enumerate() {
        t += &format!("({}) {why}.", i + 1);
        t.push(if i + 1 == notes.len() { '\n' } else { ' ' });
    }
    t
}

#[test]
fn catalogue() {
    let f = fixtures();
    let rows = catalogue_rows(f);
    let commands = subcommands();
    let mut wrong = Vec::new();
    // Every subcommand has rows; every cell has rows or a reason, not both.
    for c in &commands {
        if !rows.iter().any(|r| r.command == c) {
            wrong.push(format!("{c}: a subcommand with no rows in the catalogue"));
        }
        for k in KINDS {
            let has_rows = rows.iter().any(|r| r.command == c && r.kind == k);
            let reason = NOT_APPLICABLE.iter().any(|(nc, nk, _)| nc == c && *nk == k);
            match (has_rows, reason) {
                (false, false) => wrong.push(format!(
                    "{c} ({}): no rows and no reason why it does not apply",
                    k.title()
                )),
                (true, true) => wrong.push(format!(
                    "{c} ({}): rows and a reason why it does not apply",
                    k.title()
                )),
                _ => {}
            }
        }
    }
    for r in &rows {
        assert!(commands.iter().any(|c| c == r.command), "{}", r.command);
    }
    // The read-only folder refuses root too (else its rows test nothing).
    let probe = Path::new(READ_ONLY).join(".eyelight-probe");
    assert!(
        std::fs::File::create(&probe).is_err(),
        "{READ_ONLY} took a new file"
    );
    // Mesa's noise about XDG_RUNTIME_DIR off stderr: a fresh 0700 folder.
    let runtime = f.at("runtime");
    std::fs::create_dir_all(&runtime).unwrap();
    std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    // Rows in parallel: each spawns one short process.
    let next = Mutex::new(0usize);
    let found = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..4 {
            scope.spawn(|| loop {
                let i = {
                    let mut n = next.lock().unwrap();
                    *n += 1;
                    *n - 1
                };
                let Some(row) = rows.get(i) else { break };
                let w = check(row, &runtime);
                found.lock().unwrap().extend(w);
            });
        }
    });
    wrong.extend(found.into_inner().unwrap());
    assert!(
        wrong.is_empty(),
        "{} of {} rows wrong:\n{}",
        wrong.len(),
        rows.len(),
        wrong.join("\n")
    );
}

const DOC: &str = "docs/reliability.md";
const BEGIN: &str = "<!-- catalogue: generated by tests/cli_errors.rs -->";
const END: &str = "<!-- end of catalogue -->";

#[test]
fn the_reliability_doc_lists_the_catalogue() {
    let table = coverage_table(&catalogue_rows(fixtures()));
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(DOC);
    let doc = std::fs::read_to_string(&path).unwrap();
    let (Some(b), Some(e)) = (doc.find(BEGIN), doc.find(END)) else {
        panic!("{DOC} lacks the markers {BEGIN} … {END}");
    };
    let start = b + BEGIN.len();
    let current = doc[start..e].trim();
    if current != table.trim() {
        if std::env::var_os("EYELIGHT_BLESS").is_some() {
            let new = format!("{}\n\n{}\n\n{}", &doc[..start], table.trim(), &doc[e..]);
            std::fs::write(&path, new).unwrap();
        } else {
            panic!(
                "{DOC}'s catalogue table is not the catalogue's; it should read:\n\n{table}\n\
                 (EYELIGHT_BLESS=1 cargo test --test cli_errors rewrites it)"
            );
        }
    }
}

#[test]
fn the_printer_says_each_cause_once() {
    // A dependency's error that shows its cause and returns it as its
    // source (as image::ImageError::Decoding does), under a context layer.
    #[derive(Debug)]
    struct Both(std::io::Error);
    impl std::fmt::Display for Both {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "{}", self.0)
        }
    }
    impl std::error::Error for Both {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }
    let io = std::io::Error::from(std::io::ErrorKind::NotFound);
    let cause = io.to_string();
    let e = anyhow::Error::new(Both(io)).context("a.exr");
    let line = eyelight::cli::error_line(&e);
    assert_eq!(line, format!("a.exr: {cause}"));
    // Line breaks inside a message do not make a second line.
    let e = anyhow::anyhow!("bad header\n  at byte 4\n").context("b.exr");
    assert_eq!(
        eyelight::cli::error_line(&e),
        "b.exr: bad header; at byte 4"
    );
}
