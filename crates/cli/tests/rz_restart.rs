//! `coldspray run` of the axisymmetric (r–z) model with checkpoints: `--checkpoint-every-ns`
//! writes them, Ctrl-C (SIGINT) stops the run with one and says how to continue, `--restart
//! DIR` continues it in the r–z model to the same end as an uninterrupted run, and damaged
//! checkpoints are refused with one error that leaves the folder as it was.

mod common;

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::coldspray;

const BIN: &str = env!("CARGO_BIN_EXE_coldspray");

/// The r–z overrides of the default case at `cells` per diameter for `end_ns`, no ParaView.
fn rz_args(cells: u32, end_ns: f64) -> Vec<String> {
    [
        "mesh.symmetry=axisymmetric".to_string(),
        format!("mesh.cells_per_diameter={cells}"),
        format!("end_time_ns={end_ns}"),
        "output.paraview=false".to_string(),
    ]
    .into_iter()
    .flat_map(|kv| ["--set".to_string(), kv])
    .collect()
}

/// Every file of a folder by name, with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).unwrap())
        })
        .collect()
}

/// `summary.json` without the facts of the machine.
fn summary_numbers(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in [
        "wall_s",
        "element_cycles_per_s",
        "cell_cycles_per_s",
        "threads",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

/// Start `coldspray ARGS` in `dir`, wait until `ready` holds two history rows (the run is
/// under way), send SIGINT and wait for the end: (success, stdout).
fn interrupt(args: &[String], dir: &Path, ready: &Path) -> (bool, String) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    let start = Instant::now();
    let rows = || std::fs::read_to_string(ready).map_or(0, |t| t.lines().count());
    while rows() < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run never wrote {}",
            ready.display()
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < deadline, "the run did not stop on SIGINT");
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stdout = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    (status.success(), stdout)
}

/// Ctrl-C stops an r–z run with a checkpoint and the command to continue; `--restart`
/// continues it in the r–z model and ends with the uninterrupted run's `history.csv` (to
/// the byte) and summary numbers. 8 cells per diameter for 200 ns: a few seconds per run.
#[test]
fn ctrl_c_stops_an_rz_run_with_a_checkpoint_and_the_restart_ends_as_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let args = rz_args(8, 200.0);
    let mut whole = vec!["run".to_string(), "--out".into(), "whole".into()];
    whole.extend(args.iter().cloned());
    let whole_args: Vec<&str> = whole.iter().map(String::as_str).collect();
    let (ok, _, err) = coldspray(&whole_args, tmp.path());
    assert!(ok, "{err}");

    let mut cut = vec!["run".to_string(), "--out".into(), "cut".into()];
    cut.extend(args);
    let out = tmp.path().join("cut");
    let (ok, stdout) = interrupt(&cut, tmp.path(), &out.join("history.csv"));
    assert!(!ok, "a stopped run is not a success");
    assert!(stdout.contains("stopped at t = "), "{stdout}");
    assert!(stdout.contains("coldspray run --restart cut"), "{stdout}");
    assert!(!stdout.contains("no checkpoints"), "{stdout}");
    let summary = summary_numbers(&out);
    assert_eq!(summary["status"], "stopped", "{summary}");
    assert_eq!(summary["model"], "axisymmetric", "{summary}");
    let (_, header, _) = coldspray::checkpoint::read_latest(&out).unwrap();
    assert!(header.time > 0.0 && header.time < 200e-9, "{}", header.time);

    let (ok, stdout, err) = coldspray(&["run", "--restart", "cut"], tmp.path());
    assert!(ok, "{err}");
    assert!(stdout.contains("results in"), "{stdout}");
    let whole = tmp.path().join("whole");
    assert_eq!(summary_numbers(&out)["status"], "completed");
    assert_eq!(summary_numbers(&whole), summary_numbers(&out));
    assert!(
        std::fs::read(whole.join("history.csv")).unwrap()
            == std::fs::read(out.join("history.csv")).unwrap(),
        "history.csv differs"
    );
}

/// `--checkpoint-every-ns` on an r–z run writes both slots; with both damaged (one
/// truncated, one with a flipped byte), `--restart` fails with one error naming each file
/// and why, and leaves every file of the folder as it was.
#[test]
fn a_restart_from_damaged_rz_checkpoints_fails_once_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let mut run = vec![
        "run".to_string(),
        "--out".into(),
        "rz".into(),
        "--checkpoint-every-ns".into(),
        "2".into(),
    ];
    run.extend(rz_args(6, 7.0));
    let run: Vec<&str> = run.iter().map(String::as_str).collect();
    let (ok, _, err) = coldspray(&run, tmp.path());
    assert!(ok, "{err}");
    let out = tmp.path().join("rz");
    let [a, b] = coldspray::checkpoint::FILES.map(|f| out.join(f));
    let (ha, _) = coldspray::checkpoint::read(&a).unwrap();
    let (hb, _) = coldspray::checkpoint::read(&b).unwrap();
    // Checkpoints at 2, 4 and 6 ns: the two newest remain.
    let mut times = [ha.time * 1e9, hb.time * 1e9];
    times.sort_by(f64::total_cmp);
    assert!(times[0] >= 4.0 && times[0] < 5.0, "{times:?}");
    assert!(times[1] >= 6.0 && times[1] < 7.0, "{times:?}");

    let bytes = std::fs::read(&a).unwrap();
    std::fs::write(&a, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let mut bytes = std::fs::read(&b).unwrap();
    let at = bytes.len() - 50;
    bytes[at] ^= 0x10;
    std::fs::write(&b, &bytes).unwrap();
    let before = files(&out);
    let (ok, stdout, err) = coldspray(&["run", "--restart", "rz"], tmp.path());
    assert!(!ok, "a damaged restart is not a success");
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    let e = errors[0];
    assert!(e.contains("no usable checkpoint"), "{e}");
    assert!(
        e.contains("checkpoint_A.bin") && e.contains("incomplete"),
        "{e}"
    );
    assert!(
        e.contains("checkpoint_B.bin") && e.contains("checksum"),
        "{e}"
    );
    assert!(!stdout.contains("results in"), "{stdout}");
    assert!(files(&out) == before, "the restart changed the folder");
}
