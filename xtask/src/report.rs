//! `target/reproduce/index.html`: one self-contained page (no network) over every experiment
//! folder present — its claims with verdicts, its report, its figures (SVG files beside the
//! page, referenced relatively) — and an errata section gathering every `errata` entry.

use crate::output::write_atomic;
use crate::reproduce::EXPERIMENTS;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// Facts about the run printed in the page header.
pub struct RunInfo {
    /// Full or quick (`--quick`: a smoke run, flagged on the page).
    pub budget: crate::reproduce::Budget,
    /// `git describe` (or "unknown").
    pub revision: String,
    /// Wall time of this run (s).
    pub seconds: f64,
    /// The experiments run this time (others on the page come from earlier runs).
    pub ran: Vec<String>,
}

/// HTML-escapes text.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Inline Markdown: `code` and **bold**, escaped.
fn inline(s: &str) -> String {
    let mut out = String::new();
    let mut code = false;
    let mut bold = false;
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        if rest.starts_with("**") {
            out.push_str(if bold { "</b>" } else { "<b>" });
            bold = !bold;
            rest = &rest[2..];
        } else if c == '`' {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = &rest[1..];
        } else {
            out.push_str(&escape(&c.to_string()));
            rest = &rest[c.len_utf8()..];
        }
    }
    if code {
        out.push_str("</code>");
    }
    if bold {
        out.push_str("</b>");
    }
    out
}

/// The Markdown our experiments write (headings, paragraphs, pipe tables) as HTML.
pub fn markdown(md: &str) -> String {
    let mut html = String::new();
    let mut lines = md.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(h) = t.strip_prefix("## ") {
            let _ = writeln!(html, "<h4>{}</h4>", inline(h));
        } else if let Some(h) = t.strip_prefix("# ") {
            let _ = writeln!(html, "<h3>{}</h3>", inline(h));
        } else if t.starts_with('|') {
            let mut rows = vec![t.to_string()];
            while let Some(next) = lines.peek() {
                if next.trim().starts_with('|') {
                    rows.push(next.trim().to_string());
                    lines.next();
                } else {
                    break;
                }
            }
            html.push_str("<table>\n");
            for (k, row) in rows.iter().enumerate() {
                let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
                if cells
                    .iter()
                    .all(|c| c.chars().all(|ch| ch == '-' || ch == ':'))
                {
                    continue;
                }
                let tag = if k == 0 { "th" } else { "td" };
                html.push_str("<tr>");
                for c in cells {
                    let _ = write!(html, "<{tag}>{}</{tag}>", inline(c));
                }
                html.push_str("</tr>\n");
            }
            html.push_str("</table>\n");
        } else {
            let mut para = t.to_string();
            while let Some(next) = lines.peek() {
                let n = next.trim();
                if n.is_empty() || n.starts_with('|') || n.starts_with('#') {
                    break;
                }
                para.push(' ');
                para.push_str(n);
                lines.next();
            }
            let _ = writeln!(html, "<p>{}</p>", inline(&para));
        }
    }
    html
}

fn verdict_class(v: &str) -> &'static str {
    match v {
        "reproduced" => "ok",
        "reproduced under stated assumptions" => "partial",
        _ => "no",
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:14px}td,th{border:1px solid #bbb;padding:4px 8px;vertical-align:top}\
th{background:#eee}.quick{background:#fff3c4;padding:.5em 1em;border:1px solid #d9b400}.ok{background:#d9f2d9}.partial{background:#fff3c4}.no{background:#f8d4d4}\
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}img.still{max-width:640px}figcaption{font-size:13px;color:#555}\
code{background:#f3f3f3;padding:0 3px}.meta{color:#555;font-size:14px}";

/// Marks the page once every figure settled: `data-figures-ok` (loaded, non-zero size) and
/// `data-figures-broken` (names) on <body>, which the browser test reads from the DOM.
const CHECK_SCRIPT: &str = "window.addEventListener('load',function(){var ok=0,bad=[];\
document.querySelectorAll('img.figure').forEach(function(i){if(i.complete&&i.naturalWidth>0){ok++}else{bad.push(i.getAttribute('src'))}});\
document.body.setAttribute('data-figures-ok',String(ok));document.body.setAttribute('data-figures-broken',bad.join(' '));\
document.body.setAttribute('data-figures-total',String(document.querySelectorAll('img.figure').length));});";

/// Writes `out/index.html` from the experiment folders in `out`; returns the number of
/// experiments and figures on the page.
pub fn write_index(out: &Path, info: &RunInfo) -> Result<(usize, usize), String> {
    let mut body = String::new();
    let mut claims_html = String::new();
    let mut errata_html = String::new();
    let mut toc = String::new();
    let (mut experiments, mut figures) = (0, 0);
    // The 3-D views (`view/index.json`, written by reproduce when three.js is at hand).
    let view_index: Value = std::fs::read_to_string(out.join("view/index.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let views: Vec<Value> = view_index["views"].as_array().cloned().unwrap_or_default();
    let views_note = match view_index["skipped"].as_str() {
        Some(why) => format!(
            "<p class=\"quick\">The 3-D views were skipped: {}</p>\n",
            escape(why)
        ),
        None => String::new(),
    };
    for (name, description) in EXPERIMENTS {
        let dir = out.join(name);
        let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
            continue;
        };
        let summary: Value = serde_json::from_str(&text)
            .map_err(|e| format!("{}: {e}", dir.join("summary.json").display()))?;
        experiments += 1;
        let _ = writeln!(
            toc,
            "<li><a href=\"#{name}\">{name}</a>: {}</li>",
            escape(description)
        );
        for c in summary["claims"].as_array().into_iter().flatten() {
            let verdict = c["verdict"].as_str().unwrap_or("not reproduced");
            let _ = writeln!(
                claims_html,
                "<tr class=\"{}\"><td><a href=\"#{name}\">{name}</a></td><td>{}</td><td>{}</td><td><b>{}</b></td><td>{}</td></tr>",
                verdict_class(verdict),
                escape(c["id"].as_str().unwrap_or("")),
                escape(c["claim"].as_str().unwrap_or("")),
                escape(verdict),
                escape(c["evidence"].as_str().unwrap_or(""))
            );
        }
        for e in summary["errata"].as_array().into_iter().flatten() {
            let field = |k: &str| escape(e[k].as_str().unwrap_or(""));
            let _ = writeln!(
                errata_html,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td><a href=\"#{name}\">{name}</a></td></tr>",
                field("id"),
                field("equation"),
                field("printed"),
                field("corrected"),
                field("evidence")
            );
        }
        let seed = match &summary["seed"] {
            Value::Null => "none (deterministic)".to_string(),
            v => v.to_string(),
        };
        let _ = writeln!(
            body,
            "<section id=\"{name}\"><h2>{name}</h2><p class=\"meta\">{} — seed {}{}</p>",
            escape(description),
            escape(&seed),
            if info.ran.iter().any(|r| r == name) {
                ""
            } else {
                " — from an earlier run"
            }
        );
        if let Ok(md) = std::fs::read_to_string(dir.join("report.md")) {
            body.push_str(&markdown(&md));
        }
        let mut svgs: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .filter_map(Result::ok)
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|f| f.ends_with(".svg"))
            .collect();
        svgs.sort();
        for f in svgs {
            figures += 1;
            let _ = writeln!(
                body,
                "<figure><img class=\"figure\" src=\"{name}/{f}\" alt=\"{name}: {f}\"><figcaption>{name}/{f}</figcaption></figure>"
            );
        }
        for v in views.iter().filter(|v| v["experiment"] == *name) {
            let file = escape(v["file"].as_str().unwrap_or(""));
            let caption = escape(v["caption"].as_str().unwrap_or(""));
            let still = v["still"].as_str().map_or(String::new(), |s| {
                format!(
                    "<img class=\"still\" src=\"view/{}\" alt=\"a still of the 3-D view\"><br>",
                    escape(s)
                )
            });
            let _ = writeln!(
                body,
                "<figure><a href=\"view/{file}\">{still}</a><figcaption>3-D view <a href=\"view/{file}\">view/{file}</a> (one HTML file, opens offline): {caption}</figcaption></figure>"
            );
        }
        body.push_str("</section>\n");
    }
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>modex — reproduction report</title><style>{STYLE}</style></head><body>\n\
         <h1>modex — reproduction of the dissertation</h1>\n\
         <p class=\"meta\">git revision <code>{}</code>; modex {}; this run: {} in {:.1} s. Regenerate with <code>cargo xtask reproduce</code>.</p>\n\
         {}{views_note}<ul>{toc}</ul>\n<h2 id=\"claims\">Claims</h2>\n<table><tr><th>experiment</th><th>id</th><th>claim</th><th>verdict</th><th>evidence</th></tr>\n{claims_html}</table>\n\
         <h2 id=\"errata\">Errata</h2>\n<p>Equations and tables of the dissertation shown wrong, with the computation that shows it (SPEC Appendix B).</p>\n\
         <table><tr><th>id</th><th>equation</th><th>printed</th><th>corrected</th><th>evidence</th><th>experiment</th></tr>\n{errata_html}</table>\n{body}<script>{CHECK_SCRIPT}</script></body></html>\n",
        escape(&info.revision),
        env!("CARGO_PKG_VERSION"),
        escape(&info.ran.join(", ")),
        info.seconds,
        match info.budget {
            crate::reproduce::Budget::Full => "",
            crate::reproduce::Budget::Quick =>
                "<p class=\"quick\"><b>Quick smoke run</b> (<code>--quick</code>): small sample counts; the verdicts and numbers below exercise the code, they are not evidence. Run <code>cargo xtask reproduce</code> for the results.</p>\n",
        }
    );
    write_atomic(&out.join("index.html"), html.as_bytes())?;
    Ok((experiments, figures))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_tables_and_inline_code() {
        let html =
            markdown("# Title\n\nSome `x < y` and **bold**.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n");
        assert!(html.contains("<h3>Title</h3>"));
        assert!(html.contains("<code>x &lt; y</code>"));
        assert!(html.contains("<b>bold</b>"));
        assert!(html.contains("<tr><th>a</th><th>b</th></tr>"));
        assert!(html.contains("<tr><td>1</td><td>2</td></tr>"));
        assert!(!html.contains("---"));
    }
}
