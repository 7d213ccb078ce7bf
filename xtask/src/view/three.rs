//! three.js for the viewer: the npm package pinned by `xtask/viewer/package-lock.json` (with its
//! integrity hash), installed by `npm ci` into `target/viewer-npm/` once and read from there.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The pinned three.js version: the last release whose npm package ships one self-contained,
/// minified ES module (`build/three.module.min.js`, ~0.7 MB); later ones split the library
/// into two unminified files (~2.1 MB), which would put the case study's view over 3 MB.
pub const THREE_VERSION: &str = "0.170.0";
const PACKAGE_JSON: &str = include_str!("../../viewer/package.json");
const PACKAGE_LOCK: &str = include_str!("../../viewer/package-lock.json");

/// The JavaScript a view inlines.
pub struct ThreeJs {
    /// `build/three.module.min.js`.
    pub module: String,
    /// `examples/jsm/controls/OrbitControls.js` (imports `three`).
    pub orbit_controls: String,
}

/// The folder of the installed `three` package: `MODEX_THREE_DIR` if set, else
/// `<workspace>/target/viewer-npm/three-<version>/node_modules/three`.
fn package_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("MODEX_THREE_DIR") {
        return PathBuf::from(dir);
    }
    install_root().join("node_modules/three")
}

fn install_root() -> PathBuf {
    crate::output::workspace_root()
        .join("target/viewer-npm")
        .join(format!("three-{THREE_VERSION}"))
}

/// The installed version, if `dir` holds a `three` package.
fn installed_version(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v.get("version")?.as_str().map(str::to_string)
}

/// Installs the pinned package with `npm ci` (which checks the lockfile's integrity hash) into
/// a fresh folder, then renames it into place, so two processes installing at once cannot
/// leave a half-written package behind.
fn install() -> Result<(), String> {
    let npm_missing = "the 3-D viewer inlines three.js from its npm package, and npm was not found: install Node.js and npm (Debian: apt-get install npm), or set MODEX_THREE_DIR to an unpacked three@0.170.0 package";
    match Command::new("npm").arg("--version").output() {
        Ok(o) if o.status.success() => {}
        _ => return Err(npm_missing.into()),
    }
    let root = install_root();
    let parent = root.parent().ok_or("no target folder")?;
    std::fs::create_dir_all(parent)
        .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let tmp = parent.join(format!(".install-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| format!("cannot create {}: {e}", tmp.display()))?;
    let result = (|| {
        std::fs::write(tmp.join("package.json"), PACKAGE_JSON)
            .and_then(|()| std::fs::write(tmp.join("package-lock.json"), PACKAGE_LOCK))
            .map_err(|e| format!("cannot write into {}: {e}", tmp.display()))?;
        eprintln!("fetching three.js {THREE_VERSION} with npm ci (once, into target/viewer-npm/)");
        let out = Command::new("npm")
            .args([
                "ci",
                "--no-audit",
                "--no-fund",
                "--ignore-scripts",
                "--loglevel=error",
            ])
            .current_dir(&tmp)
            .output()
            .map_err(|e| format!("cannot run npm: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "npm ci of three@{THREE_VERSION} failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        match std::fs::rename(&tmp, &root) {
            Ok(()) => Ok(()),
            // Another process finished first: its copy is the same package.
            Err(_) if installed_version(&root.join("node_modules/three")).is_some() => Ok(()),
            Err(e) => Err(format!(
                "cannot move the package to {}: {e}",
                root.display()
            )),
        }
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

/// Reads the pinned three.js, installing it first if needed.
pub fn load() -> Result<ThreeJs, String> {
    let mut dir = package_dir();
    if installed_version(&dir).is_none() && std::env::var_os("MODEX_THREE_DIR").is_none() {
        install()?;
        dir = package_dir();
    }
    match installed_version(&dir) {
        Some(v) if v == THREE_VERSION => {}
        Some(v) => {
            return Err(format!(
                "{} holds three {v}, not the pinned {THREE_VERSION}",
                dir.display()
            ));
        }
        None => return Err(format!("{} holds no three package", dir.display())),
    }
    let read = |rel: &str| {
        let p = dir.join(rel);
        let text = std::fs::read_to_string(&p)
            .map_err(|e| format!("{}: cannot read: {e}", p.display()))?;
        // The page carries it in a <script> element; this string would end that element early.
        if text.contains("</script") {
            return Err(format!(
                "{} contains `</script` and cannot be inlined",
                p.display()
            ));
        }
        Ok::<_, String>(text)
    };
    Ok(ThreeJs {
        module: read("build/three.module.min.js")?,
        orbit_controls: read("examples/jsm/controls/OrbitControls.js")?,
    })
}
