//! `coldspray sweep`, `vint` and `report` end to end on tiny impact cases (4 cells per
//! diameter, tens of nanoseconds): results, resume, failures, bad input, plots, report.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

mod common;
use common::coldspray;

/// Overrides that make an impact tiny: coarse, short, no ParaView files.
const TINY: [&str; 8] = [
    "--set",
    "mesh.cells_per_diameter=4",
    "--set",
    "end_time_ns=60",
    "--set",
    "output.interval_ns=5",
    "--set",
    "output.paraview=false",
];

fn rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Width, height and the number of distinct colours of a PNG file.
fn png_facts(path: &Path) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = info.color_type.samples();
    let colours: BTreeSet<&[u8]> = buf[..info.buffer_size()].chunks(px).collect();
    (info.width, info.height, colours.len())
}

fn all_pngs(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            for f in std::fs::read_dir(&p).unwrap() {
                let f = f.unwrap().path();
                if f.extension().is_some_and(|x| x == "png") {
                    out.push(f);
                }
            }
        } else if p.extension().is_some_and(|x| x == "png") {
            out.push(p);
        }
    }
    out
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn a_sweep_of_three_velocities_deepens_the_crater_resumes_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec![
        "sweep",
        "--out",
        "sw",
        "--jobs",
        "2",
        "--set",
        "particle.velocity_m_s=300,450,600",
        "--set",
        "output.section_times_ns=[30]",
    ];
    args.extend(TINY);
    let (ok, out, err) = coldspray(&args, d);
    assert!(ok, "{out}\n{err}");
    let sw = d.join("sw");
    let (header, table) = rows(&sw.join("sweep.csv"));
    assert_eq!(table.len(), 3);
    let (v, depth, status) = (
        column(&header, "particle.velocity_m_s"),
        column(&header, "crater_depth_um"),
        column(&header, "status"),
    );
    for name in [
        "max_penetration_um",
        "outcome",
        "rebound_velocity_m_s",
        "max_substrate_temperature_c",
        "wall_s",
    ] {
        column(&header, name);
    }
    let depths: Vec<f64> = table.iter().map(|r| r[depth].parse().unwrap()).collect();
    assert_eq!(
        table.iter().map(|r| r[v].as_str()).collect::<Vec<_>>(),
        ["300", "450", "600"]
    );
    assert!(
        depths[0] > 0.0 && depths[0] < depths[1] && depths[1] < depths[2],
        "crater depths rise with velocity: {depths:?}"
    );
    assert!(table.iter().all(|r| r[status] == "ran"), "{table:?}");

    let folders: Vec<PathBuf> = table
        .iter()
        .map(|r| sw.join(&r[column(&header, "folder")]))
        .collect();
    assert!(folders[1].ends_with("case_001_particle.velocity_m_s=450"));
    for f in &folders {
        for file in [
            "case.ron",
            "summary.json",
            "history.csv",
            "crater_depth.png",
            "section_temperature.png",
            "section_volume_fraction_30ns.png",
            "section_plastic_strain_30ns.png",
            "section_temperature_30ns.png",
        ] {
            assert!(
                f.join(file).is_file(),
                "{} missing in {}",
                file,
                f.display()
            );
        }
    }
    let ron = std::fs::read_to_string(folders[2].join("case.ron")).unwrap();
    assert!(ron.contains("velocity_m_s: 600.0"), "{ron}");
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sw.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(index["cases"].as_array().unwrap().len(), 3);

    for plot in [
        "sweep_crater_depth.png",
        "sweep_crater_history.png",
        "case_000_particle.velocity_m_s=300/section_plastic_strain_30ns.png",
    ] {
        let (w, h, colours) = png_facts(&sw.join(plot));
        assert_eq!((w, h), (900, 600), "{plot}");
        assert!(colours > 10, "{plot} has only {colours} colours");
    }

    // Interrupted: one case lost its summary. A re-run runs that case only.
    let before: Vec<_> = folders
        .iter()
        .map(|f| mtime(&f.join("summary.json")))
        .collect();
    std::fs::remove_file(folders[1].join("summary.json")).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    let (ok, out, err) = coldspray(&args, d);
    assert!(ok, "{out}\n{err}");
    let (header, table) = rows(&sw.join("sweep.csv"));
    let status = column(&header, "status");
    assert_eq!(
        table.iter().map(|r| r[status].as_str()).collect::<Vec<_>>(),
        ["reused", "ran", "reused"]
    );
    assert_eq!(mtime(&folders[0].join("summary.json")), before[0]);
    assert_eq!(mtime(&folders[2].join("summary.json")), before[2]);
    assert!(folders[1].join("summary.json").is_file());
    let again: Vec<f64> = table
        .iter()
        .map(|r| r[column(&header, "crater_depth_um")].parse().unwrap())
        .collect();
    assert!((again[1] - depths[1]).abs() < 1e-9 * depths[1].abs().max(1.0));

    // A changed fixed value is another case: nothing is reused.
    let mut changed = args.clone();
    changed.extend(["--set", "contact.friction=0.3"]);
    let (ok, _, err) = coldspray(&changed, d);
    assert!(ok, "{err}");
    let (header, table) = rows(&sw.join("sweep.csv"));
    assert!(
        table.iter().all(|r| r[column(&header, "status")] == "ran"),
        "{table:?}"
    );

    // The report embeds and links every picture and holds the table.
    let (ok, _, err) = coldspray(&["report", "sw"], d);
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(sw.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(html.contains("<table>") && html.contains("<th>crater_depth_um</th>"));
    assert!(html.contains("case_002_particle.velocity_m_s=600"));
    let pngs = all_pngs(&sw);
    assert_eq!(pngs.len(), 2 + 3 * 7, "{pngs:?}");
    assert_eq!(html.matches("data:image/png;base64,").count(), pngs.len());
    for p in &pngs {
        let rel = p
            .strip_prefix(&sw)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        assert!(
            html.contains(&format!("href=\"{rel}\"")),
            "{rel} not linked"
        );
    }
    assert!(
        html.contains("cells_per_diameter: 4,"),
        "the base case with the fixed overrides is shown"
    );
}

#[test]
fn a_failing_case_is_recorded_and_does_not_stop_the_others() {
    let dir = tempfile::tempdir().unwrap();
    // Copper melts at 1083 °C: the second case is valid as written but cannot be built.
    let mut args = vec![
        "sweep",
        "--out",
        "sw",
        "--set",
        "particle.temperature_c=150,1200",
        "--set",
        "end_time_ns=20",
    ];
    args.extend(&TINY[..2]);
    args.extend(&TINY[4..]);
    let (ok, out, err) = coldspray(&args, dir.path());
    assert!(!ok, "a sweep with a failed case exits with failure: {out}");
    assert!(err.contains("1 of 2 cases failed"), "{err}");
    let (header, table) = rows(&dir.path().join("sw/sweep.csv"));
    let (status, error) = (column(&header, "status"), column(&header, "error"));
    assert_eq!(table[0][status], "ran");
    assert_eq!(table[1][status], "failed");
    assert!(
        table[1][error].contains("particle.temperature_c"),
        "{table:?}"
    );
    assert!(
        !dir.path()
            .join("sw/case_001_particle.temperature_c=1200/summary.json")
            .exists()
    );
}

#[test]
fn bad_sweep_input_names_the_key_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (set, expect) in [
        ("particle.velocty_m_s=300,400", "particle.velocty_m_s"),
        ("particle.velocity_m_s=300,fast", "fast"),
        ("particle.velocity_m_s=300,-5", "particle.velocity_m_s"),
        ("mesh.cells_per_diameter=4,,6", "empty"),
    ] {
        let (ok, _, err) = coldspray(&["sweep", "--out", "bad", "--set", set], dir.path());
        assert!(!ok, "{set}");
        assert!(err.contains(expect), "{set}: {err}");
        assert!(err.contains("--set"), "{set}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one sentence: {err}");
        assert!(!dir.path().join("bad").exists(), "{set} left output");
    }
    let (ok, _, err) = coldspray(&["vint", "--low", "800", "--high", "300"], dir.path());
    assert!(!ok && err.contains("--low"), "{err}");
    let (ok, _, err) = coldspray(&["report", "nowhere"], dir.path());
    assert!(!ok && err.contains("nowhere"), "{err}");
}

#[test]
fn vint_gives_an_answer_and_a_record_even_when_not_bracketed() {
    let dir = tempfile::tempdir().unwrap();
    // 20 ns at 4 cells per diameter says nothing physical; the search must still end with a
    // clear answer and its record.
    let mut args = vec![
        "vint",
        "--out",
        "vi",
        "--low",
        "300",
        "--high",
        "320",
        "--tolerance",
        "30",
        "--set",
        "end_time_ns=20",
    ];
    args.extend(&TINY[..2]);
    args.extend(&TINY[4..]);
    let (ok, out, err) = coldspray(&args, dir.path());
    assert!(ok, "{out}\n{err}");
    assert!(out.contains("V_int"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("vi/vint.json")).unwrap())
            .unwrap();
    let result = v["result"].as_str().unwrap();
    assert!(
        ["found", "low_anchors", "high_does_not_anchor"].contains(&result),
        "{v}"
    );
    if result != "found" {
        assert!(out.contains("not bracketed"), "{out}");
    }
    let runs = v["runs"].as_array().unwrap();
    assert!(!runs.is_empty());
    for r in runs {
        assert!(r["crater_depth_um"].is_f64() && r["wall_s"].is_f64(), "{r}");
        assert!(
            ["anchored", "rebounded", "undecided"].contains(&r["outcome"].as_str().unwrap()),
            "{r}"
        );
    }
    // Undecided runs were retried with a doubled end time.
    let undecided_20 = runs
        .iter()
        .any(|r| r["outcome"] == "undecided" && r["end_time_ns"] == 20.0);
    if undecided_20 {
        assert!(runs.iter().any(|r| r["end_time_ns"] == 40.0), "{v}");
    }
    let (ok, _, err) = coldspray(&["report", "vi"], dir.path());
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(dir.path().join("vi/report.html")).unwrap();
    assert!(html.contains("<table>") && html.contains("data:image/png;base64,"));
}

/// A sweep of the axisymmetric model runs each case in r–z (the study runner dispatches on
/// `mesh.symmetry`): the faster impact makes the deeper crater, and each summary says it
/// came from the r–z model.
#[test]
fn a_sweep_runs_the_axisymmetric_model() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("rz");
    let mut args = vec![
        "sweep",
        "--set",
        "mesh.symmetry=axisymmetric",
        "--set",
        "particle.velocity_m_s=300,500",
        "--jobs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(TINY);
    let (ok, stdout, stderr) = coldspray(&args, tmp.path());
    assert!(ok, "{stdout}\n{stderr}");
    let (header, table) = rows(&out.join("sweep.csv"));
    assert_eq!(table.len(), 2);
    let status = column(&header, "status");
    let crater = column(&header, "crater_depth_um");
    assert!(table.iter().all(|r| r[status] == "ran"), "{table:?}");
    let depth: Vec<f64> = table.iter().map(|r| r[crater].parse().unwrap()).collect();
    assert!(depth[1] > depth[0] && depth[0] > 0.0, "{depth:?}");
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            let s: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap())
                    .unwrap();
            assert_eq!(s["model"], "axisymmetric", "{}", p.display());
            // Each case draws the r–z run's pictures in its folder.
            for f in ["crater_depth.png", "section_temperature.png"] {
                assert!(p.join(f).exists(), "{} has no {f}", p.display());
            }
        }
    }
}
