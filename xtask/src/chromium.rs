//! Headless Chromium, for the PNG stills of the 3-D views and the browser tests: Debian's
//! `chromium` (or `MODEX_CHROMIUM`), started with a fresh profile and no background networking
//! (these machines have no network, and Chromium's attempts would only slow it down).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `MODEX_CHROMIUM`, else the first of chromium, chromium-browser, google-chrome on the PATH.
#[must_use]
pub fn find() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MODEX_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        for dir in std::env::split_paths(&path) {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

/// Loads `page#fragment` headless with `extra` arguments (`--dump-dom`, `--screenshot=…`)
/// in a fresh profile beside the page, and returns what Chromium printed.
pub fn headless(
    chromium: &Path,
    page: &Path,
    fragment: &str,
    window: (u32, u32),
    extra: &[String],
) -> Result<Output, String> {
    let page = page
        .canonicalize()
        .map_err(|e| format!("{}: {e}", page.display()))?;
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let profile =
        std::env::temp_dir().join(format!("modex-chromium-{}-{nanos}", std::process::id()));
    let mut url = format!("file://{}", page.display());
    if !fragment.is_empty() {
        url.push('#');
        url.push_str(fragment);
    }
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--window-size={},{}", window.0, window.1))
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", chromium.display()));
    let _ = std::fs::remove_dir_all(&profile);
    out
}

/// Writes a PNG screenshot of `page#fragment` at `window` pixels to `png`.
pub fn screenshot(
    chromium: &Path,
    page: &Path,
    fragment: &str,
    window: (u32, u32),
    png: &Path,
) -> Result<(), String> {
    let target = std::path::absolute(png).map_err(|e| format!("{}: {e}", png.display()))?;
    let out = headless(
        chromium,
        page,
        fragment,
        window,
        &[format!("--screenshot={}", target.display())],
    )?;
    if !out.status.success() || !target.exists() {
        return Err(format!(
            "Chromium wrote no screenshot of {}: {}",
            page.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(())
}
