//! Contract: every `eyelight run` folder and every `eyelight sweep` folder
//! has a `report.html` that is well-formed (parsed by roxmltree, a strict
//! XML parser: the page is polyglot XHTML5), has no script and no address
//! outside its folder (every image and link names a file that is there),
//! embeds the plots as SVG (each itself well-formed, of the size the page
//! gives it) and says what the run was (the scenario's own description,
//! the ticks, the final digests of `stats.csv`). And Debian's Chromium,
//! headless, renders the run's page with its images loaded: the screenshot
//! has the window's size and shows the contact sheet's dark background and
//! the adaptation plot's cone line. A machine without `chromium` fails
//! this test (`.ci/run` installs it); it never skips.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A page's `src` and `href` targets, with an image's width and height.
type Targets = Vec<(String, Option<(u32, u32)>)>;

/// The page's text and its targets, after the strict checks.
fn check_page(dir: &Path) -> (String, Targets) {
    let path = dir.join("report.html");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        text.starts_with("<!DOCTYPE html>\n"),
        "{}",
        &text[..40.min(text.len())]
    );
    let opt = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(&text, opt)
        .unwrap_or_else(|e| panic!("{}: not well-formed: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "html");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/1999/xhtml")
    );
    let mut targets = Vec::new();
    let mut ids = BTreeSet::new();
    for n in doc.descendants().filter(|n| n.is_element()) {
        let tag = n.tag_name().name();
        assert!(
            !["script", "iframe", "object", "embed", "link"].contains(&tag),
            "<{tag}> in the page"
        );
        for a in n.attributes() {
            assert!(!a.name().starts_with("on"), "an event handler {}", a.name());
        }
        if let Some(id) = n.attribute("id") {
            ids.insert(id.to_owned());
        }
        let size = match (n.attribute("width"), n.attribute("height")) {
            (Some(w), Some(h)) => Some((w.parse().unwrap(), h.parse().unwrap())),
            _ => None,
        };
        for attr in ["src", "href"] {
            if let Some(t) = n.attribute(attr) {
                targets.push((t.to_owned(), if tag == "img" { size } else { None }));
            }
        }
        if tag == "img" {
            assert!(
                n.attribute("alt").is_some_and(|a| !a.is_empty()),
                "an image without alt"
            );
            assert!(size.is_some(), "an image without its size");
        }
    }
    for (t, _) in &targets {
        if let Some(anchor) = t.strip_prefix('#') {
            assert!(ids.contains(anchor), "link to #{anchor}: no such id");
            continue;
        }
        assert!(
            !t.contains(':') && !t.starts_with('/') && !t.contains(".."),
            "{t}: not a file beside the page"
        );
        assert!(
            dir.join(t).is_file(),
            "{t}: linked, not in {}",
            dir.display()
        );
    }
    (text, targets)
}

/// Every SVG the page shows is well-formed SVG of the size the page gives.
/// (With `data`: each draws a line or a mark.)
fn check_svgs(dir: &Path, targets: &[(String, Option<(u32, u32)>)], data: bool) -> usize {
    let mut n = 0;
    for (t, size) in targets
        .iter()
        .filter(|(t, s)| t.ends_with(".svg") && s.is_some())
    {
        let text = std::fs::read_to_string(dir.join(t)).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{t}: {e}"));
        let svg = doc.root_element();
        assert_eq!(svg.tag_name().name(), "svg", "{t}");
        let (w, h) = size.unwrap();
        assert_eq!(svg.attribute("width"), Some(w.to_string().as_str()), "{t}");
        assert_eq!(svg.attribute("height"), Some(h.to_string().as_str()), "{t}");
        // Text, lines and the font the page's style names.
        assert!(
            doc.descendants().any(|e| e.has_tag_name("text")),
            "{t}: no text"
        );
        assert!(
            !data
                || doc
                    .descendants()
                    .any(|e| e.has_tag_name("polyline") || e.has_tag_name("circle")),
            "{t}: no data"
        );
        n += 1;
    }
    n
}

/// A run of the Cornell scenario on the flat renderer, small and short.
fn run_folder() -> PathBuf {
    static RUN: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    RUN.get_or_init(make_run).clone()
}

fn make_run() -> PathBuf {
    let out = common::tmp("report", "run");
    let o = common::eyelight(&[
        "run",
        "assets/scenarios/cornell.ron",
        "--renderer",
        "flat",
        "--size",
        "64x36",
        "--ticks",
        "24",
        "--every",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("report.html"));
    out
}

#[test]
fn a_run_report_is_well_formed_complete_and_links_only_its_folder() {
    let dir = run_folder();
    let (text, targets) = check_page(&dir);
    let srcs: BTreeSet<&str> = targets
        .iter()
        .filter(|t| t.1.is_some())
        .map(|t| t.0.as_str())
        .collect();
    for f in [
        "preview.png",
        "contact.png",
        "adaptation.svg",
        "white.svg",
        "clipped.svg",
        "frame_times.svg",
    ] {
        assert!(srcs.contains(f), "{f} not shown: {srcs:?}");
    }
    assert_eq!(check_svgs(&dir, &targets, true), 4);
    let links: BTreeSet<&str> = targets.iter().map(|t| t.0.as_str()).collect();
    for f in [
        "stats.csv",
        "timings.csv",
        "frame_00000.png",
        "frame_00000.exr",
        "frame_00023.exr",
        "adaptation.png",
    ] {
        assert!(links.contains(f), "{f} not linked");
    }
    // The scenario's description, from the scenario file itself.
    let ron = std::fs::read_to_string("assets/scenarios/cornell.ron").unwrap();
    let desc = ron
        .split("description: \"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    assert!(text.contains(desc), "the description is missing");
    assert!(
        text.contains("<td>24 (0 to 23)</td>"),
        "the ticks are missing"
    );
    // The final digests are the last row's of stats.csv.
    let stats = std::fs::read_to_string(dir.join("stats.csv")).unwrap();
    let head: Vec<&str> = stats.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = stats.lines().last().unwrap().split(',').collect();
    for c in ["sim_digest", "world_digest"] {
        let v = last[head.iter().position(|h| *h == c).unwrap()];
        assert!(
            text.contains(&format!("<td>{v}</td>")),
            "{c} {v} is not in the page"
        );
    }
}

#[test]
fn a_one_tick_run_has_its_plots_and_report_too() {
    let out = common::tmp("report", "one-tick");
    let o = common::eyelight(&[
        "run",
        "assets/scenarios/cornell.ron",
        "--renderer",
        "flat",
        "--size",
        "16x9",
        "--ticks",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, targets) = check_page(&out);
    assert_eq!(check_svgs(&out, &targets, false), 4);
}

#[test]
fn a_sweep_report_is_well_formed_and_lists_every_configuration() {
    let dir = common::tmp("report", "sweep");
    let o = common::eyelight(&[
        "sweep",
        "assets/scenes/cornell.gltf",
        "--size",
        "32x18",
        "--spp",
        "4",
        "--repeats",
        "1",
        "--configs",
        "off,g16c1i4",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (text, targets) = check_page(&dir);
    assert_eq!(check_svgs(&dir, &targets, true), 1);
    for f in ["sweep.csv", "sweep.md", "sweep.png"] {
        assert!(targets.iter().any(|t| t.0 == f), "{f} not linked");
    }
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    for config in ["off", "g16c1i4"] {
        assert!(csv.lines().any(|l| l.starts_with(&format!("{config},"))));
        assert!(
            text.contains(&format!("<tr><td>{config}</td>")),
            "{config} is not in the table"
        );
    }
}

/// Runs `cmd` for at most `limit`, killing it then.
fn run_with_limit(cmd: &mut Command, limit: Duration) -> std::process::ExitStatus {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| {
            panic!(
                "chromium: {e}: install Debian's chromium (apt-get install chromium; .ci/run does)"
            )
        });
    let t0 = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("chromium did not finish in {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn chromium_renders_the_run_report_with_its_images() {
    let dir = std::fs::canonicalize(run_folder()).unwrap();
    let shot = common::tmp("report", "screenshot.png");
    let profile = common::tmp("report", "chromium-profile");
    let _ = std::fs::remove_dir_all(&profile);
    let _ = std::fs::remove_file(&shot);
    std::fs::create_dir_all(&profile).unwrap();
    let (w, h) = (1200u32, 2400u32);
    let status = run_with_limit(
        Command::new("chromium").args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            &format!("--user-data-dir={}", profile.display()),
            &format!("--window-size={w},{h}"),
            &format!("--screenshot={}", shot.display()),
            &format!("file://{}", dir.join("report.html").display()),
        ]),
        Duration::from_secs(90),
    );
    assert!(status.success(), "chromium: {status}");
    let img = image::open(&shot).unwrap().to_rgb8();
    assert_eq!(
        img.dimensions(),
        (w, h),
        "the screenshot is not the window's size"
    );
    let near = |p: &image::Rgb<u8>, c: [u8; 3], tol: i32| {
        (0..3).all(|k| (p.0[k] as i32 - c[k] as i32).abs() <= tol)
    };
    let colours: BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() > 100,
        "a blank page: {} colours",
        colours.len()
    );
    // The contact sheet (a PNG) is on the page: its dark background, 6 px
    // gaps and caption rows, thousands of pixels (a broken image is an icon
    // and its alt text).
    let dark = img.pixels().filter(|p| near(p, [24, 24, 24], 2)).count();
    assert!(
        dark > 5000,
        "the contact sheet did not load: {dark} dark pixels"
    );
    // The adaptation plot (an SVG) is on the page: its cone line.
    let cone = img.pixels().filter(|p| near(p, [230, 159, 0], 16)).count();
    assert!(
        cone > 300,
        "the plots did not load: {cone} pixels of the cone line"
    );
}
