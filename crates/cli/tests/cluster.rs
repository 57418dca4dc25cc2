//! `coldspray sweep --plan`, `sweep --case I` and `collect` end to end on tiny impact
//! cases: the same table as the local sweep, the batch scripts, missing cases, repeats.

use std::path::Path;

mod common;
use common::coldspray;

/// Two velocities of a tiny impact: coarse, short, no ParaView files.
const SETS: [&str; 8] = [
    "--set",
    "particle.velocity_m_s=300,450",
    "--set",
    "mesh.cells_per_diameter=4",
    "--set",
    "end_time_ns=40",
    "--set",
    "output.paraview=false",
];

/// Per row: the varied value, the crater depth (as text), the status.
fn table(path: &Path) -> Vec<(String, String, String)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (v, d, s) = (
        col("particle.velocity_m_s"),
        col("crater_depth_um"),
        col("status"),
    );
    r.records()
        .map(|x| {
            let x = x.unwrap();
            (x[v].to_string(), x[d].to_string(), x[s].to_string())
        })
        .collect()
}

fn plan(d: &Path, extra: &[&str]) -> (bool, String, String) {
    let mut args = vec!["sweep", "--plan", "pl"];
    args.extend(SETS);
    args.extend(extra);
    coldspray(&args, d)
}

#[test]
fn plan_cases_and_collect_give_the_local_sweep_table_and_repeat_harmlessly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (ok, out, err) = plan(
        d,
        &[
            "--time",
            "02:30:00",
            "--cpus-per-task",
            "4",
            "--partition",
            "short",
        ],
    );
    assert!(ok, "{out}\n{err}");
    let pl = d.join("pl");
    let array = std::fs::read_to_string(pl.join("sweep.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-1\n",
        "#SBATCH --time=02:30:00\n",
        "#SBATCH --cpus-per-task=4\n",
        "#SBATCH --partition=short\n",
        "sweep --case \"$SLURM_ARRAY_TASK_ID\"",
    ] {
        assert!(array.contains(line), "{line} in\n{array}");
    }
    let exe = std::fs::canonicalize(env!("CARGO_BIN_EXE_coldspray")).unwrap();
    assert!(array.contains(&format!("'{}'", exe.display())), "{array}");
    let collect = std::fs::read_to_string(pl.join("collect.sbatch")).unwrap();
    assert!(collect.contains(" collect '") && collect.contains("--partition=short"));
    let submit = std::fs::read_to_string(pl.join("submit.sh")).unwrap();
    assert!(
        submit.contains("sbatch --parsable sweep.sbatch"),
        "{submit}"
    );
    assert!(
        submit.contains("--dependency=afterany:\"$array\" collect.sbatch"),
        "{submit}"
    );
    for i in ["0", "1", "1"] {
        let (ok, out, err) = coldspray(&["sweep", "--case", i, "pl"], d);
        assert!(ok, "case {i}: {out}\n{err}");
    }
    let (ok, out, err) = coldspray(&["collect", "pl"], d);
    assert!(ok, "{out}\n{err}");
    let first = table(&pl.join("sweep.csv"));
    let (ok, out, err) = coldspray(&["collect", "pl"], d);
    assert!(ok, "{out}\n{err}");
    assert_eq!(table(&pl.join("sweep.csv")), first, "collecting twice");
    for f in ["sweep.json", "sweep_crater_depth.png", "report.html"] {
        assert!(pl.join(f).is_file(), "{f}");
    }

    let mut args = vec!["sweep", "--out", "local", "--jobs", "2"];
    args.extend(SETS);
    let (ok, out, err) = coldspray(&args, d);
    assert!(ok, "{out}\n{err}");
    let local = table(&d.join("local/sweep.csv"));
    assert_eq!(local.len(), 2);
    assert_eq!(first, local, "the cluster table is the local one");
    for (a, b) in std::fs::read_dir(&pl)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| (e.path(), d.join("local").join(e.file_name())))
    {
        assert_eq!(
            std::fs::read_to_string(a.join("case.ron")).unwrap(),
            std::fs::read_to_string(b.join("case.ron")).unwrap()
        );
    }
}

#[test]
fn a_case_not_run_is_reported_missing_and_bad_input_is_one_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (extra, option) in [
        (&["--time", "1:00"][..], "--time"),
        (&["--cpus-per-task", "0"][..], "--cpus-per-task"),
        (&["--partition", "a b"][..], "--partition"),
    ] {
        let (ok, _, err) = plan(d, extra);
        assert!(!ok && err.contains(option), "{option}: {err}");
        assert!(!d.join("pl").exists(), "{option}: nothing written");
    }
    let (ok, out, err) = plan(d, &[]);
    assert!(ok, "{out}\n{err}");
    let (ok, _, err) = coldspray(&["sweep", "--case", "2", "pl"], d);
    assert!(
        !ok && err.contains("--case 2") && err.contains("2 cases"),
        "{err}"
    );
    let (ok, _, err) = coldspray(&["sweep", "--case", "0", "."], d);
    assert!(!ok && err.contains("no plan.json"), "{err}");
    let (ok, _, err) = coldspray(&["collect", "."], d);
    assert!(!ok && err.contains("no plan.json"), "{err}");

    let (ok, out, err) = coldspray(&["sweep", "--case", "1", "pl"], d);
    assert!(ok, "{out}\n{err}");
    let (ok, out, err) = coldspray(&["collect", "pl"], d);
    assert!(!ok, "{out}\n{err}");
    assert!(
        out.contains("case_000_particle.velocity_m_s=300") && out.contains("missing"),
        "{out}"
    );
    assert!(err.contains("1 of 2 cases missing or failed"), "{err}");
    let rows = table(&d.join("pl/sweep.csv"));
    assert_eq!(rows[0].2, "missing");
    assert_eq!(rows[0].1, "");
    assert_eq!(rows[1].2, "ran");
    assert!(!rows[1].1.is_empty());

    // A case that left an error is failed, with its error; running it again clears that.
    let folder = d.join("pl/case_000_particle.velocity_m_s=300");
    std::fs::write(folder.join("error.txt"), "step 7: out of memory\n").unwrap();
    let (ok, out, _) = coldspray(&["collect", "pl"], d);
    assert!(
        !ok && out.contains("failed: step 7: out of memory"),
        "{out}"
    );
    let mut r = csv::Reader::from_path(d.join("pl/sweep.csv")).unwrap();
    let first = r.records().next().unwrap().unwrap();
    assert_eq!(&first[first.len() - 2], "failed");
    assert_eq!(&first[first.len() - 1], "step 7: out of memory");
    let (ok, out, err) = coldspray(&["sweep", "--case", "0", "pl"], d);
    assert!(ok, "{out}\n{err}");
    assert!(!folder.join("error.txt").exists());
    let (ok, out, err) = coldspray(&["collect", "pl"], d);
    assert!(ok, "{out}\n{err}");
    assert!(table(&d.join("pl/sweep.csv")).iter().all(|r| r.2 == "ran"));
}
