//! `coldspray report DIR`: one self-contained HTML page of a run, a sweep or a `V_int`
//! search: the case (RON), the results table and every PNG of the folder and of its case
//! folders, embedded as base64 data URIs (and linked to the files).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use base64::Engine as _;
use clap::Args;
use coldspray::output::write_atomic;
use serde_json::Value;

/// Arguments of `coldspray report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Output folder of `run`, `sweep` or `vint`.
    dir: PathBuf,
}

/// `coldspray report`.
pub fn run(args: ReportArgs) -> Result<()> {
    let path = write(&args.dir)?;
    println!("report in {}", path.display());
    Ok(())
}

/// Write `dir/report.html`; its path.
pub fn write(dir: &Path) -> Result<PathBuf> {
    let html = build(dir)?;
    let path = dir.join("report.html");
    write_atomic(&path, html.as_bytes())?;
    Ok(path)
}

/// Text escaped for HTML.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn table(out: &mut String, header: &[String], rows: &[Vec<String>]) {
    out.push_str("<table>\n<thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", esc(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        out.push_str("<tr>");
        for c in r {
            let _ = write!(out, "<td>{}</td>", esc(c));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}

/// Leaves of a JSON object as `(dotted key, value)`, in the object's order.
fn flatten(v: &Value, prefix: &str, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(child, &key, out);
            }
        }
        Value::String(s) => out.push(vec![prefix.into(), s.clone()]),
        other => out.push(vec![prefix.into(), other.to_string()]),
    }
}

fn read_json(path: &Path) -> Result<Value> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not valid JSON", path.display()))
}

fn csv_table(out: &mut String, path: &Path) -> Result<()> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let header: Vec<String> = r.headers()?.iter().map(String::from).collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.with_context(|| format!("{} is not valid CSV", path.display()))?;
        rows.push(rec.iter().map(String::from).collect());
    }
    table(out, &header, &rows);
    Ok(())
}

fn vint_section(out: &mut String, v: &Value) {
    let f = |k: &str| v[k].as_f64().map_or("–".to_string(), |x| format!("{x:.1}"));
    let verdict = match v["result"].as_str() {
        Some("found") => format!(
            "V<sub>int</sub> = {} m/s: not anchored at {} m/s, anchored at {} m/s.",
            f("v_int_m_s"),
            f("bracket_rebounds_m_s"),
            f("bracket_anchors_m_s")
        ),
        Some("low_anchors") => format!(
            "Not bracketed: the particle anchors already at the low end, {} m/s.",
            f("low_m_s")
        ),
        Some("high_does_not_anchor") => format!(
            "Not bracketed: the particle does not anchor even at the high end, {} m/s.",
            f("high_m_s")
        ),
        _ => "vint.json holds no result.".into(),
    };
    let _ = writeln!(out, "<p class=\"verdict\">{verdict}</p>");
    let header: Vec<String> = [
        "velocity_m_s",
        "end_time_ns",
        "outcome",
        "crater_depth_um",
        "wall_s",
        "status",
        "folder",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows: Vec<Vec<String>> = v["runs"]
        .as_array()
        .map(|a| a.as_slice())
        .unwrap_or_default()
        .iter()
        .map(|r| {
            header
                .iter()
                .map(|h| match &r[h.as_str()] {
                    Value::String(s) => s.clone(),
                    Value::Null => String::new(),
                    Value::Number(n) => n
                        .as_f64()
                        .map_or(n.to_string(), |x| format!("{}", (x * 1e3).round() / 1e3)),
                    o => o.to_string(),
                })
                .collect()
        })
        .collect();
    table(out, &header, &rows);
}

/// PNG files of `dir` and of its sub-folders (one level), as paths relative to `dir`, sorted.
pub fn pngs(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let list = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .with_context(|| format!("cannot read the folder {}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        v.sort();
        Ok(v)
    };
    let is_png = |p: &Path| p.is_file() && p.extension().is_some_and(|e| e == "png");
    let top = list(dir)?;
    for p in top.iter().filter(|p| is_png(p)) {
        found.push(p.strip_prefix(dir).unwrap_or(p).to_path_buf());
    }
    for sub in top.iter().filter(|p| p.is_dir()) {
        for p in list(sub)?.iter().filter(|p| is_png(p)) {
            found.push(p.strip_prefix(dir).unwrap_or(p).to_path_buf());
        }
    }
    Ok(found)
}

/// The HTML page of the output folder `dir`.
pub fn build(dir: &Path) -> Result<String> {
    let (kind, results) = if dir.join("vint.json").is_file() {
        ("V_int search", dir.join("vint.json"))
    } else if dir.join("sweep.csv").is_file() {
        ("sweep", dir.join("sweep.csv"))
    } else if dir.join("summary.json").is_file() {
        ("run", dir.join("summary.json"))
    } else {
        bail!(
            "{} holds no summary.json, sweep.csv or vint.json: not an output folder of run, sweep or vint",
            dir.display()
        );
    };
    let title = format!(
        "coldspray {kind}: {}",
        dir.file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into())
    );
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
         <style>\nbody {{ font-family: sans-serif; margin: 2em; max-width: 1400px; }}\n\
         table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}\n\
         th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; }}\n\
         th {{ background: #eee; }}\npre {{ background: #f6f6f6; padding: 1em; overflow: auto; }}\n\
         figure {{ display: inline-block; margin: 0.5em; vertical-align: top; }}\n\
         img {{ max-width: 680px; border: 1px solid #ddd; }}\n.verdict {{ font-size: 1.2em; }}\n\
         </style>\n</head>\n<body>\n<h1>{}</h1>\n",
        esc(&title),
        esc(&title)
    );
    out.push_str("<h2>Results</h2>\n");
    match kind {
        "run" => {
            let mut rows = Vec::new();
            flatten(&read_json(&results)?, "", &mut rows);
            table(&mut out, &["quantity".into(), "value".into()], &rows);
        }
        "sweep" => csv_table(&mut out, &results)?,
        _ => vint_section(&mut out, &read_json(&results)?),
    }
    out.push_str("<h2>Case</h2>\n");
    match std::fs::read_to_string(dir.join("case.ron")) {
        Ok(ron) => {
            let _ = writeln!(out, "<pre>{}</pre>", esc(&ron));
        }
        Err(_) => out.push_str("<p>No case.ron in this folder.</p>\n"),
    }
    out.push_str("<h2>Pictures</h2>\n");
    let images = pngs(dir)?;
    if images.is_empty() {
        out.push_str("<p>No PNG pictures in this folder.</p>\n");
    }
    let b64 = base64::engine::general_purpose::STANDARD;
    for rel in &images {
        let bytes = std::fs::read(dir.join(rel))
            .with_context(|| format!("cannot read {}", dir.join(rel).display()))?;
        let name = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join("/");
        let _ = writeln!(
            out,
            "<figure><a href=\"{n}\"><img src=\"data:image/png;base64,{}\" alt=\"{n}\"></a><figcaption>{n}</figcaption></figure>",
            b64.encode(&bytes),
            n = esc(&name)
        );
    }
    out.push_str("</body>\n</html>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_folder_gives_a_page_with_its_table_case_and_embedded_pictures() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(
            d.join("summary.json"),
            r#"{"crater_depth_um": 4.5, "outcome": "rebounded", "energies": {"contact_j": 1e-9}}"#,
        )
        .unwrap();
        std::fs::write(d.join("case.ron"), "Case(name: \"a<b\")").unwrap();
        std::fs::write(d.join("b.png"), b"\x89PNG fake b").unwrap();
        std::fs::create_dir(d.join("case_000")).unwrap();
        std::fs::write(d.join("case_000/a.png"), b"\x89PNG fake a").unwrap();
        std::fs::write(d.join("notes.txt"), b"not a picture").unwrap();
        let html = build(d).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
        assert!(
            html.contains("<td>crater_depth_um</td><td>4.5</td>"),
            "{html}"
        );
        assert!(html.contains("<td>energies.contact_j</td>"), "{html}");
        assert!(html.contains("Case(name: &quot;a&lt;b&quot;)"), "{html}");
        let b64 = base64::engine::general_purpose::STANDARD;
        for (rel, bytes) in [
            ("b.png", &b"\x89PNG fake b"[..]),
            ("case_000/a.png", &b"\x89PNG fake a"[..]),
        ] {
            assert!(html.contains(&format!("href=\"{rel}\"")), "{rel}");
            assert!(
                html.contains(&format!("data:image/png;base64,{}", b64.encode(bytes))),
                "{rel}"
            );
        }
        assert_eq!(html.matches("data:image/png;base64,").count(), 2);
        assert!(!html.contains("notes.txt"));
    }

    #[test]
    fn a_folder_without_results_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let e = build(dir.path()).unwrap_err().to_string();
        assert!(e.contains("summary.json, sweep.csv or vint.json"), "{e}");
    }
}
