//! Parameter studies as plain data: the Cartesian product of `--set KEY=V1,V2,...`
//! overrides, the folder of each case, the check that a finished case can be reused, and
//! the tables of a sweep. No runs and no terminal here; `sweep_cmd` and `vint_cmd` wire
//! these to the model.

use std::path::Path;

use anyhow::{Result, bail};
use coldspray::case::Case;
use serde_json::{Value, json};

/// One varied key and its values, in the order given.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted case path (`particle.velocity_m_s`).
    pub key: String,
    /// Values as written (`300`, `450`).
    pub values: Vec<String>,
}

/// One case of a sweep: its place in the product and the complete case.
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    /// Position in the product (0-based), the last axis varying fastest.
    pub index: usize,
    /// The value of each axis, in axis order.
    pub values: Vec<String>,
    /// Folder name inside the sweep folder: `case_NNN_<key=value>_...`.
    pub folder: String,
    /// The case with the fixed and the varied overrides applied (validated).
    pub case: Case,
}

/// A whole sweep: the base case with the fixed overrides, the axes and every case.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The base case with the scalar (fixed) overrides applied.
    pub base: Case,
    /// The varied keys.
    pub axes: Vec<Axis>,
    /// Every case of the product.
    pub cases: Vec<Planned>,
}

/// How one case of a study ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Run now.
    Ran,
    /// Its folder already held the results of an identical case.
    Reused,
    /// It failed; the error.
    Failed(String),
    /// It has not run (yet): its folder holds no results and no error.
    Missing,
}

impl Status {
    /// `ran`, `reused` or `failed`.
    pub fn label(&self) -> &'static str {
        match self {
            Status::Ran => "ran",
            Status::Reused => "reused",
            Status::Failed(_) => "failed",
            Status::Missing => "missing",
        }
    }

    /// True when the case has results (ran or reused).
    pub fn has_results(&self) -> bool {
        matches!(self, Status::Ran | Status::Reused)
    }

    /// The error of a failed case, else empty.
    pub fn error(&self) -> &str {
        match self {
            Status::Failed(e) => e,
            Status::Missing => "no summary.json",
            _ => "",
        }
    }
}

/// What a study keeps of one finished (or failed) case.
#[derive(Clone, Debug, PartialEq)]
pub struct Finished {
    /// `summary.json` as JSON (`Null` when the case failed).
    pub summary: Value,
    /// Crater depth against time (ns, µm) from `history.csv`.
    pub crater_history: Vec<(f64, f64)>,
    /// How it ended.
    pub status: Status,
}

/// Split a value list at commas outside brackets, so that `[10, 20],[30]` is two values.
pub fn split_values(raw: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut cur = String::new();
    for c in raw.chars() {
        match c {
            '[' | '(' | '{' => depth += 1,
            ']' | ')' | '}' => depth -= 1,
            _ => {}
        }
        if c == ',' && depth == 0 {
            out.push(cur.trim().to_string());
            cur.clear();
        } else {
            cur.push(c);
        }
    }
    out.push(cur.trim().to_string());
    out
}

/// Expand `--set` arguments over `base`: `KEY=V` is a fixed override, `KEY=V1,V2,...` an
/// axis of the product. Every value and every combined case is checked before anything
/// runs; an error names the key (and the case) at fault.
pub fn plan(base: &Case, sets: &[String]) -> Result<Plan> {
    let mut fixed_case = base.clone();
    let mut axes: Vec<Axis> = Vec::new();
    for s in sets {
        let Some((key, raw)) = s.split_once('=') else {
            bail!("--set {s}: expected KEY=VALUE or KEY=V1,V2,...");
        };
        let key = key.trim().to_string();
        let values = split_values(raw);
        if let Some(empty) = values.iter().position(|v| v.is_empty()) {
            bail!(
                "--set {s}: value {} of the list for {key} is empty",
                empty + 1
            );
        }
        if axes.iter().any(|a| a.key == key) {
            bail!("--set {key}: the key is given twice");
        }
        // Each value alone must fit the field: the error names the key and the value.
        for v in &values {
            let mut probe = base.clone();
            probe.set(&format!("{key}={v}"))?;
        }
        if values.len() == 1 {
            fixed_case.set(&format!("{key}={}", values[0]))?;
        } else {
            axes.push(Axis { key, values });
        }
    }
    fixed_case.validate()?;
    let total: usize = axes.iter().map(|a| a.values.len()).product();
    let mut cases = Vec::with_capacity(total);
    let mut digits = vec![0usize; axes.len()];
    for index in 0..total {
        let mut case = fixed_case.clone();
        let values: Vec<String> = axes
            .iter()
            .zip(&digits)
            .map(|(a, &d)| a.values[d].clone())
            .collect();
        for (a, v) in axes.iter().zip(&values) {
            case.set(&format!("{}={v}", a.key))?;
        }
        let folder = folder_name(index, &axes, &values);
        case.name = case_name(&fixed_case.name, index);
        if let Err(e) = case.validate() {
            let given: Vec<String> = axes
                .iter()
                .zip(&values)
                .map(|(a, v)| format!("{}={v}", a.key))
                .collect();
            bail!("--set {} (case {folder}): {e}", given.join(" --set "));
        }
        cases.push(Planned {
            index,
            values,
            folder,
            case,
        });
        // Odometer: the last axis fastest.
        for k in (0..axes.len()).rev() {
            digits[k] += 1;
            if digits[k] < axes[k].values.len() {
                break;
            }
            digits[k] = 0;
        }
    }
    Ok(Plan {
        base: fixed_case,
        axes,
        cases,
    })
}

/// `case_NNN_<key=value>_...`, with characters other than letters, digits, `.`, `_`, `-`
/// and `=` replaced by `_`.
pub fn folder_name(index: usize, axes: &[Axis], values: &[String]) -> String {
    let mut name = format!("case_{index:03}");
    for (a, v) in axes.iter().zip(values) {
        name.push('_');
        name.push_str(&a.key);
        name.push('=');
        name.push_str(v);
    }
    let mut clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-' | '=') {
                c
            } else {
                '_'
            }
        })
        .collect();
    // Keep names well inside file-system limits; the index keeps them unique.
    if clean.len() > 150 {
        clean.truncate(150);
    }
    clean
}

/// The name of case `index` of a sweep of `base`: `<base>_NNN` within the 64-character limit.
fn case_name(base: &str, index: usize) -> String {
    let suffix = format!("_{index:03}");
    let keep = 64usize.saturating_sub(suffix.len());
    let head: String = base.chars().take(keep).collect();
    format!("{head}{suffix}")
}

/// The summary of `folder` when it was written for exactly `case` (a `case.ron` that reads
/// as the same case, a field it lacks taking its default, and a readable `summary.json`),
/// else `None`.
pub fn reusable(folder: &Path, case: &Case) -> Option<Value> {
    let ron = std::fs::read_to_string(folder.join("case.ron")).ok()?;
    if Case::from_ron(&ron, "case.ron").ok()? != *case {
        return None;
    }
    let text = std::fs::read_to_string(folder.join("summary.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Crater depth against time (ns, µm) from `folder/history.csv`; empty when unreadable.
pub fn read_crater_history(folder: &Path) -> Vec<(f64, f64)> {
    #[derive(serde::Deserialize)]
    struct Row {
        time_ns: f64,
        crater_depth_um: f64,
    }
    let Ok(mut r) = csv::Reader::from_path(folder.join("history.csv")) else {
        return Vec::new();
    };
    r.deserialize::<Row>()
        .filter_map(|row| row.ok())
        .map(|row| (row.time_ns, row.crater_depth_um))
        .collect()
}

/// The summary values that the sweep table shows, in column order.
pub const RESULT_COLUMNS: [&str; 6] = [
    "crater_depth_um",
    "max_penetration_um",
    "outcome",
    "rebound_velocity_m_s",
    "max_substrate_temperature_c",
    "wall_s",
];

fn cell(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(Value::Number(n)) => match n.as_f64() {
            Some(x) if x.fract() != 0.0 => format!("{x:.4}"),
            _ => n.to_string(),
        },
        Some(other) => other.to_string(),
    }
}

/// `sweep.csv`: one row per case with its folder, the varied values, the results and the
/// status (`ran`, `reused`, `failed`) and error.
pub fn table_csv(plan: &Plan, finished: &[Finished]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<&str> = vec!["case", "folder"];
    header.extend(plan.axes.iter().map(|a| a.key.as_str()));
    header.extend(RESULT_COLUMNS);
    header.extend(["status", "error"]);
    w.write_record(&header)?;
    for (p, f) in plan.cases.iter().zip(finished) {
        let mut row: Vec<String> = vec![p.index.to_string(), p.folder.clone()];
        row.extend(p.values.iter().cloned());
        row.extend(RESULT_COLUMNS.iter().map(|c| cell(f.summary.get(c))));
        row.push(f.status.label().into());
        row.push(f.status.error().into());
        w.write_record(&row)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// `sweep.json`: the index of a sweep (base case, fixed and varied keys, every case with
/// its folder, values, status and summary).
pub fn index_json(plan: &Plan, finished: &[Finished]) -> Value {
    let cases: Vec<Value> = plan
        .cases
        .iter()
        .zip(finished)
        .map(|(p, f)| {
            let values: serde_json::Map<String, Value> = plan
                .axes
                .iter()
                .zip(&p.values)
                .map(|(a, v)| (a.key.clone(), Value::String(v.clone())))
                .collect();
            json!({
                "index": p.index,
                "folder": p.folder,
                "values": values,
                "status": f.status.label(),
                "error": f.status.error(),
                "summary": f.summary,
            })
        })
        .collect();
    let axes: Vec<Value> = plan
        .axes
        .iter()
        .map(|a| json!({"key": a.key, "values": a.values}))
        .collect();
    json!({
        "version": env!("CARGO_PKG_VERSION"),
        "base_case": plan.base.name,
        "axes": axes,
        "cases": cases,
    })
}

/// The axis the sweep plot puts along x: the velocity when it is varied, else the first axis.
pub fn x_axis(plan: &Plan) -> Option<usize> {
    plan.axes
        .iter()
        .position(|a| a.key == "particle.velocity_m_s")
        .or(if plan.axes.is_empty() { None } else { Some(0) })
}

/// A short label of a case's varied values (`velocity_m_s=300, diameter_um=20`).
pub fn label(plan: &Plan, p: &Planned) -> String {
    plan.axes
        .iter()
        .zip(&p.values)
        .map(|(a, v)| format!("{}={v}", a.key.rsplit('.').next().unwrap_or(&a.key)))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sets(s: &[&str]) -> Vec<String> {
        s.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn the_product_varies_the_last_key_fastest_and_applies_fixed_overrides() {
        let p = plan(
            &Case::default(),
            &sets(&[
                "particle.velocity_m_s=300,450",
                "end_time_ns=50",
                "particle.diameter_um=10,20,30",
            ]),
        )
        .unwrap();
        assert_eq!(p.axes.len(), 2);
        assert_eq!(p.cases.len(), 6);
        assert_eq!(p.base.end_time_ns, 50.0);
        let got: Vec<(f64, f64)> = p
            .cases
            .iter()
            .map(|c| (c.case.particle.velocity_m_s, c.case.particle.diameter_um))
            .collect();
        assert_eq!(
            got,
            vec![
                (300.0, 10.0),
                (300.0, 20.0),
                (300.0, 30.0),
                (450.0, 10.0),
                (450.0, 20.0),
                (450.0, 30.0)
            ]
        );
        assert!(p.cases.iter().all(|c| c.case.end_time_ns == 50.0));
        assert_eq!(
            p.cases[4].folder,
            "case_004_particle.velocity_m_s=450_particle.diameter_um=20"
        );
        assert_eq!(p.cases[4].case.name, "baseline_004");
        let names: std::collections::BTreeSet<_> = p.cases.iter().map(|c| &c.folder).collect();
        assert_eq!(names.len(), 6, "folder names are unique");
    }

    #[test]
    fn lists_split_at_top_level_commas_only() {
        assert_eq!(split_values("300, 450 ,600"), vec!["300", "450", "600"]);
        assert_eq!(split_values("[10, 20],[30]"), vec!["[10, 20]", "[30]"]);
        assert_eq!(split_values("5"), vec!["5"]);
    }

    #[test]
    fn bad_keys_and_values_name_the_key() {
        let base = Case::default();
        let e = plan(&base, &sets(&["particle.velocty_m_s=300,400"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("particle.velocty_m_s"), "{e}");
        let e = plan(&base, &sets(&["particle.velocity_m_s=300,fast"]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("particle.velocity_m_s") && e.contains("fast"),
            "{e}"
        );
        let e = plan(&base, &sets(&["particle.velocity_m_s=300,,400"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("empty"), "{e}");
        // A value that parses but is out of range for the combined case.
        let e = plan(&base, &sets(&["particle.velocity_m_s=300,-4"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("particle.velocity_m_s"), "{e}");
        let e = plan(
            &base,
            &sets(&["end_time_ns=20,400", "output.section_times_ns=[100]"]),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("output.section_times_ns") && e.contains("case_000"),
            "{e}"
        );
        assert!(plan(&base, &sets(&["end_time_ns"])).is_err());
    }

    #[test]
    fn a_folder_is_reused_only_for_an_identical_case() {
        let dir = tempfile::tempdir().unwrap();
        let case = Case::default();
        assert!(reusable(dir.path(), &case).is_none());
        std::fs::write(dir.path().join("case.ron"), case.to_ron()).unwrap();
        assert!(reusable(dir.path(), &case).is_none(), "no summary yet");
        std::fs::write(
            dir.path().join("summary.json"),
            r#"{"crater_depth_um": 3.5}"#,
        )
        .unwrap();
        let s = reusable(dir.path(), &case).unwrap();
        assert_eq!(s["crater_depth_um"], 3.5);
        let mut other = case.clone();
        other.particle.velocity_m_s = 401.0;
        assert!(reusable(dir.path(), &other).is_none());
        // A folder written before a field with a default existed is the same case.
        let older: String = case
            .to_ron()
            .lines()
            .filter(|l| !l.contains("particle_elements_per_diameter"))
            .collect::<Vec<_>>()
            .join("\n");
        assert_ne!(older, case.to_ron());
        std::fs::write(dir.path().join("case.ron"), older).unwrap();
        assert!(reusable(dir.path(), &case).is_some());
        let mut finer = case.clone();
        finer.mesh.particle_elements_per_diameter = Some(16);
        assert!(reusable(dir.path(), &finer).is_none());
    }

    #[test]
    fn the_table_has_one_row_per_case_with_values_results_and_status() {
        let p = plan(&Case::default(), &sets(&["particle.velocity_m_s=300,450"])).unwrap();
        let finished = vec![
            Finished {
                summary: json!({"crater_depth_um": 4.25, "outcome": "rebounded", "wall_s": 2.0}),
                crater_history: Vec::new(),
                status: Status::Ran,
            },
            Finished {
                summary: Value::Null,
                crater_history: Vec::new(),
                status: Status::Failed("step 3: boom, twice".into()),
            },
        ];
        let text = table_csv(&p, &finished).unwrap();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header[2], "particle.velocity_m_s");
        assert!(header.contains(&"max_substrate_temperature_c".to_string()));
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(&rows[0][2], "300");
        assert_eq!(&rows[0][3], "4.2500");
        assert_eq!(&rows[0][5], "rebounded");
        assert_eq!(&rows[1][rows[1].len() - 2], "failed");
        assert_eq!(&rows[1][rows[1].len() - 1], "step 3: boom, twice");
        let index = index_json(&p, &finished);
        assert_eq!(index["cases"][1]["status"], "failed");
        assert_eq!(index["cases"][0]["values"]["particle.velocity_m_s"], "300");
    }
}
