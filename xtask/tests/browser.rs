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
