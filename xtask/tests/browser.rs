//! The report in a real browser: headless Chromium loads `index.html` from disk (no network),
//! and every figure must load with a non-zero size; a deleted figure must be reported broken;
//! the screenshot must not be blank. Needs Chromium (`MODEX_CHROMIUM`, or `chromium` on the
//! PATH): `.ci/run` installs Debian's package and runs this test with `--ignored`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("MODEX_CHROMIUM") {
        return PathBuf::from(p);
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        let found = Command::new("sh")
            .args(["-c", &format!("command -v {name}")])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
        if let Some(p) = found.filter(|p| !p.is_empty()) {
            return PathBuf::from(p);
        }
    }
    panic!(
        "no Chromium: install Debian's `chromium` (apt-get install chromium) or set MODEX_CHROMIUM"
    );
}

fn headless(chromium: &Path, extra: &[String], page: &Path) -> std::process::Output {
    let profile = page.with_file_name("chromium-profile");
    Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--virtual-time-budget=15000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("Chromium runs")
}

fn attribute(dom: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let start = dom.find(&key)? + key.len();
    let end = dom[start..].find('"')? + start;
    Some(dom[start..end].to_string())
}

#[test]
#[ignore = "needs Chromium; .ci/run installs it and runs this test with --ignored"]
fn the_report_renders_in_chromium_with_every_figure() {
    let chromium = chromium();
    let out = std::env::temp_dir().join(format!("modex-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args([
            "reproduce",
            "kinematics",
            "dynamics",
            "singularity",
            "manipulability",
            "workspace",
            "--out",
        ])
        .arg(&out)
        .status()
        .expect("xtask runs");
    assert!(status.success());
    let page = out.join("index.html");
    let dom = headless(&chromium, &["--dump-dom".into()], &page);
    assert!(
        dom.status.success(),
        "{}",
        String::from_utf8_lossy(&dom.stderr)
    );
    let dom = String::from_utf8_lossy(&dom.stdout).to_string();
    assert!(
        dom.contains("<h2 id=\"claims\">Claims</h2>"),
        "the page is blank or not ours"
    );
    let total: usize = attribute(&dom, "data-figures-total")
        .expect("the check script ran")
        .parse()
        .expect("a count");
    let ok: usize = attribute(&dom, "data-figures-ok")
        .expect("the check script ran")
        .parse()
        .expect("a count");
    // Every SVG the experiments wrote is on the page.
    let svgs: usize = std::fs::read_dir(&out)
        .expect("the output folder")
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .flat_map(|e| std::fs::read_dir(e.path()).expect("an experiment folder"))
        .filter_map(Result::ok)
        .filter(|e| e.path().extension().is_some_and(|x| x == "svg"))
        .count();
    assert!(svgs >= 8, "only {svgs} figures written");
    assert_eq!(total, svgs, "figures on the page vs written");
    assert_eq!(
        ok,
        total,
        "broken: {}",
        attribute(&dom, "data-figures-broken").unwrap_or_default()
    );
    // The 3-D views the workspace experiment wrote are linked from its section.
    for view in ["view/workspace--arms.html", "view/workspace--module.html"] {
        assert!(dom.contains(view), "{view} is not linked from the report");
        assert!(out.join(view).exists(), "{view} was not written");
    }
    // Not blank: a rendered page of text, tables and figures compresses far worse than white.
    let shot = out.join("screenshot.png");
    let s = headless(
        &chromium,
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1280,4000".into(),
        ],
        &page,
    );
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let size = std::fs::metadata(&shot).expect("a screenshot").len();
    assert!(size > 50_000, "screenshot of {size} bytes: blank page?");
    // The check can fail: a missing figure is reported broken.
    std::fs::remove_file(out.join("workspace/fig20_projections.svg")).expect("remove a figure");
    let dom = headless(&chromium, &["--dump-dom".into()], &page);
    let dom = String::from_utf8_lossy(&dom.stdout).to_string();
    let broken = attribute(&dom, "data-figures-broken").expect("the check script ran");
    assert!(
        broken.contains("workspace/fig20_projections.svg"),
        "{broken}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// An RGB(A) screenshot: width, height, channels, pixels.
struct Image {
    width: usize,
    height: usize,
    channels: usize,
    pixels: Vec<u8>,
}

impl Image {
    fn read(path: &Path) -> Image {
        let file = std::io::BufReader::new(std::fs::File::open(path).expect("a screenshot"));
        let mut decoder = png::Decoder::new(file);
        decoder.set_transformations(png::Transformations::EXPAND);
        let mut reader = decoder.read_info().expect("a PNG");
        let mut pixels = vec![0; reader.output_buffer_size().expect("a size")];
        let info = reader.next_frame(&mut pixels).expect("a frame");
        Image {
            width: info.width as usize,
            height: info.height as usize,
            channels: info.color_type.samples(),
            pixels,
        }
    }
    fn rgb(&self, x: usize, y: usize) -> [u8; 3] {
        let o = (y * self.width + x) * self.channels;
        [self.pixels[o], self.pixels[o + 1], self.pixels[o + 2]]
    }
    /// Pixels of the canvas (the top `height` rows) that differ from `background`.
    fn not_background(&self, height: usize, background: [u8; 3]) -> usize {
        let mut count = 0;
        for y in 0..height.min(self.height) {
            for x in 0..self.width {
                let p = self.rgb(x, y);
                if p.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 8) {
                    count += 1;
                }
            }
        }
        count
    }
}

/// The `data-*` attributes of the page's `<output id="state">` after it rendered.
fn page_state(
    chromium: &Path,
    page: &Path,
    fragment: &str,
) -> std::collections::HashMap<String, String> {
    let out = xtask::chromium::headless(
        chromium,
        page,
        fragment,
        (1280, 800),
        &["--dump-dom".into()],
    )
    .expect("Chromium runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dom = String::from_utf8_lossy(&out.stdout).to_string();
    let start = dom.find("<output id=\"state\"").expect("the state element");
    let end = start + dom[start..].find('>').expect("its end");
    let tag = &dom[start..end];
    let mut map = std::collections::HashMap::new();
    let mut rest = tag;
    while let Some(i) = rest.find(" data-") {
        rest = &rest[i + 6..];
        let eq = rest.find("=\"").expect("an attribute value");
        let name = rest[..eq].to_string();
        let value_end = rest[eq + 2..].find('"').expect("a closed value") + eq + 2;
        map.insert(name, rest[eq + 2..value_end].replace("&amp;", "&"));
        rest = &rest[value_end..];
    }
    map
}

fn numbers(s: &str) -> Vec<f64> {
    s.split(',').map(|x| x.parse().expect("a number")).collect()
}

#[test]
#[ignore = "needs Chromium and npm (three.js); .ci/run installs Chromium and runs this test with --ignored"]
fn the_viewer_shows_the_case_study_in_chromium() {
    use modex_kinematics::scene::capsule_segment;
    let chromium = chromium();
    let dir = std::env::temp_dir().join(format!("modex-viewer-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a folder");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/case-study.toml");
    let run = dir.join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("run")
        .arg(&scenario)
        .args(["--quick", "--out"])
        .arg(&run)
        .status()
        .expect("xtask runs");
    assert!(status.success());
    let page = dir.join("case-study.html");
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .env("MODEX_CHROMIUM", &chromium)
        .args(["view", "dissertation-7dof", "--mission", "0", "--run"])
        .arg(&run)
        .arg("-o")
        .arg(&page)
        .output()
        .expect("xtask runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The PNG still beside the page (for the report, where WebGL is unavailable).
    let still = Image::read(&page.with_extension("png"));
    assert_eq!((still.width, still.height), (1280, 800));

    // Loads with no error and no console error; the canvas is not blank.
    let first = page_state(&chromium, &page, "");
    assert_eq!(
        first.get("ready").map(String::as_str),
        Some("1"),
        "{first:?}"
    );
    assert!(!first.contains_key("error"), "{:?}", first.get("error"));
    assert!(
        !first.contains_key("console-errors"),
        "{:?}",
        first.get("last-console-error")
    );
    // The canvas of a 1280 × 800 screenshot: the window above the 64-pixel controls bar.
    let (width, height) = (1280_usize, 736_usize);
    let shot = |fragment: &str, name: &str| {
        let png = dir.join(name);
        xtask::chromium::screenshot(&chromium, &page, fragment, (1280, 800), &png)
            .expect("a screenshot");
        Image::read(&png)
    };
    let start = shot("", "start.png");
    let background = [0xf4, 0xf5, 0xf7];
    let drawn = start.not_background(height, background);
    assert!(
        drawn > 20_000,
        "only {drawn} pixels of the canvas are drawn"
    );
    // The slider at t = end shows another image.
    let end = shot("t=end", "end.png");
    let changed = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .filter(|&(x, y)| start.rgb(x, y) != end.rgb(x, y))
        .count();
    assert!(changed > 500, "t = end changed only {changed} pixels");

    // The tool position the page shows at t = end is tool_pose of the run's q there.
    let state = page_state(&chromium, &page, "t=end");
    let frame_time: f64 = state["frame-time"].parse().expect("a time");
    let shown = numbers(&state["tool"]);
    let file = modex_sim::load_mission_file(&scenario).expect("the scenario");
    let mission = &file.missions[0];
    let model = mission.executed_model().expect("the plant model");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run.join("summary.json")).expect("a summary"),
    )
    .expect("JSON");
    let steps = std::fs::read_to_string(
        run.join(summary["runs"][0]["folder"].as_str().expect("a folder"))
            .join("steps.csv"),
    )
    .expect("steps.csv");
    let mut lines = steps.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let row: Vec<f64> = lines
        .map(|l| {
            l.split(',')
                .map(|f| f.parse().unwrap_or(f64::NAN))
                .collect::<Vec<f64>>()
        })
        .find(|r| r[0] == frame_time)
        .expect("the frame's row");
    let q: Vec<f64> = (0..model.nq())
        .map(|j| {
            row[header
                .iter()
                .position(|h| *h == format!("q_{j}"))
                .expect("a q column")]
        })
        .collect();
    let tool = modex_kinematics::tool_pose(&model, &q)
        .expect("FK")
        .translation;
    for i in 0..3 {
        assert!(
            (shown[i] - tool[i]).abs() <= 1e-9,
            "tool {i}: page {} vs Rust {}",
            shown[i],
            tool[i]
        );
    }

    // Pick mode: each object drawn in the flat colour that names it. Project known points with
    // the page's camera; the pixel there must be that object's.
    // The screenshot's viewport is not --dump-dom's: the canvas size is fixed for both.
    let fragment = format!("t=end&pick&size={width}x{height}");
    let picked = page_state(&chromium, &page, &fragment);
    assert_eq!(picked["width"], width.to_string());
    assert_eq!(picked["height"], height.to_string());
    let camera = numbers(&picked["camera"]);
    let image = shot(&fragment, "pick.png");
    let project = |p: glam::DVec3| {
        let c =
            |r: usize| camera[r] * p.x + camera[4 + r] * p.y + camera[8 + r] * p.z + camera[12 + r];
        let w = c(3);
        let (x, y) = (c(0) / w, c(1) / w);
        (
            ((x + 1.0) / 2.0 * width as f64) as usize,
            ((1.0 - y) / 2.0 * height as f64) as usize,
        )
    };
    let id = |p: glam::DVec3| {
        let (x, y) = project(p);
        assert!(
            x < width && y < height,
            "{p} projects off the canvas to ({x}, {y})"
        );
        let [r, g, b] = image.rgb(x, y);
        (r / 40, r % 40, usize::from(g) * 256 + usize::from(b))
    };
    let mut data = model.create_data();
    modex_kinematics::forward_kinematics(&model, &mut data, &q).expect("FK");
    let (a, b) = capsule_segment(&model, &data, 0).expect("capsule 0");
    // A quarter of the way up its axis (its middle is where a joint pin pokes out of it).
    assert_eq!(
        id(a + (b - a) * 0.25),
        (2, 0, 0),
        "link capsule 0 on its axis"
    );
    // The tool marker is a ball about the tool point, larger than the last capsule.
    assert_eq!(id(tool), (4, 0, 0), "the tool marker at the tool point");
    let o2 = &file.scenario.world.scene.obstacles[1];
    assert_eq!(o2.name, "O2");
    let centre = o2.world_from_obstacle.translation;
    assert_eq!(
        id(centre),
        (1, 0, 1),
        "obstacle O2 at its centre {centre}, pixel {:?}",
        project(centre)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
