//! Ctrl-C (SIGINT) stops a run at the end of its step with whole outputs: the impact writes
//! a checkpoint and says how to continue; the Eulerian rod, which takes no checkpoints, says
//! where its outputs are. Each run is long enough that the signal arrives mid-run.

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_coldspray");

/// Start `coldspray ARGS`, wait for `ready` to exist (the run is under way), send SIGINT and
/// wait for the end: (success, stdout).
fn interrupt(args: &[&str], ready: &Path) -> (bool, String) {
    let mut child = Command::new(BIN)
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    let start = Instant::now();
    while !ready.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run never wrote {}",
            ready.display()
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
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

#[test]
fn ctrl_c_stops_an_impact_with_a_checkpoint_and_says_how_to_continue() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("impact");
    let out_s = out.to_str().unwrap();
    let (ok, stdout) = interrupt(
        &[
            "run",
            "--out",
            out_s,
            "--set",
            "mesh.cells_per_diameter=6",
            "--set",
            "end_time_ns=100000",
            "--set",
            "output.paraview=false",
        ],
        &out.join("history.csv"),
    );
    assert!(!ok, "a stopped run is not a success");
    assert!(stdout.contains("stopped at t = "), "{stdout}");
    assert!(
        stdout.contains(&format!("coldspray run --restart {out_s}")),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "stopped", "{summary}");
    let checkpoints = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with("checkpoint_")
        })
        .count();
    assert!(checkpoints >= 1, "no checkpoint in {out_s}");
}

#[test]
fn ctrl_c_stops_the_eulerian_rod_and_says_it_takes_no_checkpoints() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("taylor.ron");
    std::fs::write(&case, coldspray::case::example("taylor").unwrap()).unwrap();
    let out = tmp.path().join("rod");
    let out_s = out.to_str().unwrap();
    let (ok, stdout) = interrupt(
        &[
            "run",
            case.to_str().unwrap(),
            "--out",
            out_s,
            "--set",
            "particle.formulation=eulerian",
            "--set",
            "mesh.cells_per_diameter=8",
            "--set",
            "end_time_ns=1e7",
            "--set",
            "output.paraview=false",
        ],
        &out.join("history.csv"),
    );
    assert!(!ok, "a stopped run is not a success");
    assert!(stdout.contains("stopped at t = "), "{stdout}");
    assert!(stdout.contains("takes no checkpoints"), "{stdout}");
    assert!(!stdout.contains("--restart"), "{stdout}");
    // What was written is whole.
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let columns = history.lines().next().unwrap().split(',').count();
    assert!(history.lines().all(|l| l.split(',').count() == columns));
}
