//! A run killed (SIGKILL) at random moments, many times over, leaves only whole files: every
//! checkpoint loads, `summary.json` and `history.csv` parse, every `.vtu`, `.vtr` and `.pvd`
//! is well-formed XML; and the run continued from the checkpoints after every kill ends
//! exactly as an uninterrupted run.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_coldspray");

/// The baseline impact, tiny: 4 cells per diameter, 40 ns, outputs every 2 ns with ParaView.
fn case_text() -> String {
    coldspray::case::example("baseline")
        .unwrap()
        .replace("cells_per_diameter: 10", "cells_per_diameter: 4")
        .replace("end_time_ns: 300.0", "end_time_ns: 40.0")
        .replace("interval_ns: 5.0", "interval_ns: 2.0")
        .replace("name: \"baseline\"", "name: \"killed\"")
}

/// A small deterministic generator (the test needs no random crate).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
}

fn run(args: &[&str]) -> std::process::Child {
    Command::new(BIN)
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the coldspray binary starts")
}

/// Every file present is whole; returns how many files were checked.
fn check_outputs(dir: &Path) -> usize {
    let mut checked = 0;
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.contains(".tmp") {
            // A temporary of a write that was cut short: never an output.
            continue;
        }
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        match ext.as_deref() {
            Some("bin") => {
                coldspray::checkpoint::read(&path)
                    .unwrap_or_else(|e| panic!("{name} does not load: {e}"));
            }
            Some("json") => {
                let text = std::fs::read_to_string(&path).unwrap();
                let v: serde_json::Value = serde_json::from_str(&text)
                    .unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
                assert!(v["status"].is_string(), "{name}: no status");
            }
            Some("csv") => {
                let mut r = csv::Reader::from_path(&path).unwrap();
                let width = r.headers().unwrap().len();
                assert!(width > 10, "{name}: header of {width} columns");
                for row in r.records() {
                    let row = row.unwrap_or_else(|e| panic!("{name}: {e}"));
                    assert_eq!(row.len(), width, "{name}: short row");
                    for f in row.iter() {
                        f.parse::<f64>()
                            .unwrap_or_else(|_| panic!("{name}: '{f}' is not a number"));
                    }
                }
            }
            Some("vtu" | "vtr" | "pvd") => {
                let text = std::fs::read_to_string(&path).unwrap();
                let doc = roxmltree::Document::parse(&text)
                    .unwrap_or_else(|e| panic!("{name} is not well-formed XML: {e}"));
                assert_eq!(doc.root_element().tag_name().name(), "VTKFile", "{name}");
            }
            _ => continue,
        }
        checked += 1;
    }
    checked
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in ["wall_s", "element_cycles_per_s", "cell_cycles_per_s"] {
        v[k] = serde_json::Value::Null;
    }
    v
}

#[test]
fn a_run_killed_many_times_leaves_whole_files_and_continues_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("killed.ron");
    std::fs::write(&case, case_text()).unwrap();
    let case = case.to_str().unwrap();
    let reference = tmp.path().join("reference");
    let out = tmp.path().join("out");

    let started = Instant::now();
    let status = run(&["run", case, "--out", reference.to_str().unwrap()])
        .wait()
        .unwrap();
    assert!(status.success());
    let full = started.elapsed();

    let mut rng = Lcg(0x5eed_c0de);
    let out_s = out.to_str().unwrap();
    let kills = 15;
    let mut checked = 0;
    let mut restarts = 0;
    for _ in 0..kills {
        let resumable = coldspray::checkpoint::read_latest(&out).is_ok();
        let mut child = if resumable {
            restarts += 1;
            run(&["run", "--restart", out_s])
        } else {
            run(&["run", case, "--out", out_s, "--checkpoint-every-ns", "3"])
        };
        // Somewhere within the length of a whole run.
        let ms = rng.next() % (full.as_millis() as u64).max(50);
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        checked += check_outputs(&out);
    }
    // Finish from wherever the last kill left it.
    let resumable = coldspray::checkpoint::read_latest(&out).is_ok();
    let status = if resumable {
        run(&["run", "--restart", out_s])
    } else {
        run(&["run", case, "--out", out_s, "--checkpoint-every-ns", "3"])
    }
    .wait()
    .unwrap();
    assert!(status.success());
    checked += check_outputs(&out);
    println!(
        "{kills} kills, {restarts} restarts, {checked} files checked; an uninterrupted run took {:.1} s",
        full.as_secs_f64()
    );
    assert_eq!(summary(&reference), summary(&out));
    assert_eq!(
        std::fs::read(reference.join("history.csv")).unwrap(),
        std::fs::read(out.join("history.csv")).unwrap()
    );
}
