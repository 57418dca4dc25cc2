//! Checkpoints and restart of the axisymmetric (r–z) impact: a run stopped and continued
//! from its checkpoint ends bit for bit as an uninterrupted one with the same outputs in
//! its folder; damaged, truncated and foreign checkpoints are refused with one clear error.
//! The case is small (6 cells per diameter, 14 ns) so that the file runs in seconds.

use std::collections::BTreeMap;
use std::path::Path;

use coldspray::checkpoint::{self, Resumed, RunState};
use coldspray::impact_run::{ImpactRun, RunOptions, run_impact_with};
use coldspray::rz_impact_run::{RzImpactRun, RzImpactSummary, run_rz_impact, run_rz_impact_with};
use coldspray::{Case, DriverError, Progress, ProgressInfo, RunStatus, Silent};

/// The default case in r–z at 6 cells per diameter for 14 ns, outputs every 2 ns with the
/// ParaView frames.
fn small() -> Case {
    let mut c = Case {
        name: "rz_small".into(),
        ..Case::default()
    };
    for kv in [
        "mesh.symmetry=axisymmetric",
        "mesh.cells_per_diameter=6",
        "end_time_ns=14",
        "output.interval_ns=2",
        "output.paraview=true",
    ] {
        c.set(kv).unwrap();
    }
    c
}

/// Stops the run once the simulated time passes `at` (s), as Ctrl-C does.
struct StopAt(f64);

impl Progress for StopAt {
    fn update(&mut self, p: &ProgressInfo) -> bool {
        p.time < self.0
    }
}

/// The summary without the facts of the machine (wall time, rates, threads).
fn physics(mut s: RzImpactSummary) -> RzImpactSummary {
    s.impact.wall_s = 0.0;
    s.impact.element_cycles_per_s = 0.0;
    s.impact.cell_cycles_per_s = 0.0;
    s.impact.threads = 0;
    s
}

/// The model's state as checkpoint bytes.
fn state_bytes(run: &RzImpactRun) -> Vec<u8> {
    postcard::to_stdvec(&run.model.state().unwrap()).unwrap()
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

/// (a) Stopped after 6 ns (checkpoints every 3 ns) and continued from the newest checkpoint,
/// the r–z run ends in the same state to the bit as the uninterrupted one, with the same
/// summary, history rows, `history.csv`, `.pvd` series and ParaView frames in its folder;
/// continued from the older checkpoint on one thread, the same again.
#[test]
fn a_restarted_rz_run_ends_bit_for_bit_as_an_uninterrupted_one() {
    let case = small();
    let dir = tempfile::tempdir().unwrap();
    let (a_dir, b_dir) = (dir.path().join("a"), dir.path().join("b"));
    let (a, a_run) = run_rz_impact(
        RzImpactRun::build(&case).unwrap(),
        Some(&a_dir),
        &mut Silent,
    )
    .unwrap();
    assert_eq!(a.summary.impact.status, RunStatus::Completed);
    assert!(
        !a_dir.join(checkpoint::FILES[0]).exists(),
        "no checkpoint unless asked for or stopped"
    );

    let stopped = run_rz_impact_with(
        RzImpactRun::build(&case).unwrap(),
        Some(&b_dir),
        &mut StopAt(6e-9),
        Some(3e-9),
        None,
    );
    let Err(DriverError::Stopped { time_ns }) = stopped else {
        panic!("the run should have stopped");
    };
    assert!((6.0..7.0).contains(&time_ns), "{time_ns}");
    let text = std::fs::read_to_string(b_dir.join("summary.json")).unwrap();
    assert!(text.contains("\"status\": \"stopped\""), "{text}");
    assert!(text.contains("\"model\": \"axisymmetric\""), "{text}");
    for f in checkpoint::FILES {
        assert!(b_dir.join(f).exists(), "{f} missing");
    }

    let (_, header, ck) = checkpoint::read_latest(&b_dir).unwrap();
    assert!(header.time >= 6e-9, "the stop wrote the newest checkpoint");
    assert_eq!(header.time * 1e9, time_ns);
    // The r–z kind of run is the third variant of the checkpoint's model enum.
    assert_eq!(postcard::to_stdvec(&ck.state).unwrap()[0], 2);
    let (run, st, every) = checkpoint::resume_rz_impact(ck).unwrap();
    assert_eq!(every, Some(3e-9));
    let (b, b_run) = run_rz_impact_with(run, Some(&b_dir), &mut Silent, every, Some(st)).unwrap();
    assert_eq!(b.summary.impact.status, RunStatus::Completed);
    assert_eq!(physics(a.summary.clone()), physics(b.summary.clone()));
    assert_eq!(a.history, b.history);
    assert_eq!(state_bytes(&a_run), state_bytes(&b_run));
    assert_eq!(summary_numbers(&a_dir), summary_numbers(&b_dir));
    // Every output file the same bytes, the folder holding the checkpoints besides.
    let (fa, mut fb) = (files(&a_dir), files(&b_dir));
    for f in checkpoint::FILES {
        assert!(fb.remove(f).is_some(), "{f}");
    }
    let (mut sa, mut sb) = (fa.clone(), fb.clone());
    sa.remove("summary.json");
    sb.remove("summary.json");
    assert_eq!(sa.keys().collect::<Vec<_>>(), sb.keys().collect::<Vec<_>>());
    for (name, bytes) in &sa {
        assert!(sb[name] == *bytes, "{name} differs");
    }
    assert!(fa.contains_key("particle_00007.vtu") && fa.contains_key("substrate.pvd"));

    // The newest checkpoint damaged: the older one is used, and on one thread (the solvers
    // do not depend on the thread count) still gives the same end.
    let (newest, newest_header, _) = checkpoint::read_latest(&b_dir).unwrap();
    let mut bytes = std::fs::read(&newest).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(&newest, &bytes).unwrap();
    let (older, h2, ck) = checkpoint::read_latest(&b_dir).unwrap();
    assert_ne!(older, newest);
    assert!(h2.time < newest_header.time, "{h2:?} {newest_header:?}");
    let (run, st, every) = checkpoint::resume_rz_impact(ck).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (c, c_run) =
        pool.install(|| run_rz_impact_with(run, None, &mut Silent, every, Some(st)).unwrap());
    assert_eq!(c.summary.impact.threads, 1);
    assert_eq!(physics(a.summary), physics(c.summary));
    assert_eq!(a.history, c.history);
    assert_eq!(state_bytes(&a_run), state_bytes(&c_run));
}

/// (b) A truncated or damaged r–z checkpoint is refused with the reason, never a panic, and
/// a folder with no usable one gives one error naming each file.
#[test]
fn damaged_and_truncated_rz_checkpoints_are_refused_clearly() {
    let mut case = small();
    case.set("end_time_ns=4").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let stopped = run_rz_impact_with(
        RzImpactRun::build(&case).unwrap(),
        Some(dir.path()),
        &mut StopAt(1e-9),
        None,
        None,
    );
    assert!(matches!(stopped, Err(DriverError::Stopped { .. })));
    let path = dir.path().join(checkpoint::FILES[0]);
    let bytes = std::fs::read(&path).unwrap();
    assert!(checkpoint::decode(&bytes).is_ok());
    for cut in [0, 7, 20, 40, bytes.len() / 3, bytes.len() - 1] {
        let e = checkpoint::decode(&bytes[..cut]).unwrap_err();
        assert!(
            e.contains("truncated") || e.contains("incomplete"),
            "{cut}: {e}"
        );
    }
    let mut damaged = bytes.clone();
    let at = bytes.len() - 100;
    damaged[at] ^= 0x01;
    let e = checkpoint::decode(&damaged).unwrap_err();
    assert!(e.contains("checksum"), "{e}");

    // Slot A truncated, slot B damaged: no usable checkpoint, each file with its reason.
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(dir.path().join(checkpoint::FILES[1]), &damaged).unwrap();
    let e = checkpoint::read_latest(dir.path()).unwrap_err().to_string();
    assert!(e.contains("no usable checkpoint"), "{e}");
    assert!(
        e.contains("checkpoint_A.bin") && e.contains("incomplete"),
        "{e}"
    );
    assert!(
        e.contains("checkpoint_B.bin") && e.contains("checksum"),
        "{e}"
    );
}

/// (c) Each model refuses the other's checkpoint by name: the 3D and the r–z resume, a
/// checkpoint whose case builds the other model, and an r–z snapshot of another mesh; the
/// general resume gives each checkpoint its own model.
#[test]
fn a_checkpoint_of_one_model_is_refused_by_the_other() {
    let dir = tempfile::tempdir().unwrap();
    let (rz_dir, d3_dir) = (dir.path().join("rz"), dir.path().join("3d"));
    let mut rz = small();
    rz.set("end_time_ns=4").unwrap();
    rz.set("output.paraview=false").unwrap();
    let stopped = run_rz_impact_with(
        RzImpactRun::build(&rz).unwrap(),
        Some(&rz_dir),
        &mut StopAt(1e-9),
        None,
        None,
    );
    assert!(matches!(stopped, Err(DriverError::Stopped { .. })));
    let mut d3 = Case::default();
    for kv in [
        "mesh.cells_per_diameter=4",
        "end_time_ns=4",
        "output.interval_ns=2",
        "output.paraview=false",
    ] {
        d3.set(kv).unwrap();
    }
    let options = RunOptions {
        checkpoint_every: None,
        resume: None,
    };
    let stopped = run_impact_with(
        ImpactRun::build(&d3).unwrap(),
        Some(&d3_dir),
        &mut StopAt(1e-9),
        options,
    );
    assert!(matches!(stopped, Err(DriverError::Stopped { .. })));
    let rz_ck = || checkpoint::read_latest(&rz_dir).unwrap().2;
    let d3_ck = || checkpoint::read_latest(&d3_dir).unwrap().2;

    let e = checkpoint::resume_impact(rz_ck())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("axisymmetric (r–z) impact, not a 3D impact"),
        "{e}"
    );
    let e = checkpoint::resume_rz_impact(d3_ck())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("holds a 3D impact, not an axisymmetric"), "{e}");
    let (resumed, _) = checkpoint::resume(rz_ck()).unwrap();
    assert!(
        matches!(resumed, Resumed::RzImpact(..)),
        "{}",
        resumed.kind()
    );
    let (resumed, _) = checkpoint::resume(d3_ck()).unwrap();
    assert!(matches!(resumed, Resumed::Impact(..)), "{}", resumed.kind());

    // A snapshot under the other model's case: that model's builder refuses the case.
    let mut forged = rz_ck();
    forged.case_ron = d3_ck().case_ron;
    let e = checkpoint::resume(forged).err().unwrap().to_string();
    assert!(e.contains("mesh.symmetry"), "{e}");
    let mut forged = d3_ck();
    forged.case_ron = rz_ck().case_ron;
    let e = checkpoint::resume(forged).err().unwrap().to_string();
    assert!(e.contains("symmetry axisymmetric has no 3D mesh"), "{e}");

    // An r–z snapshot of 6 cells per diameter does not fit the model of 7.
    let mut other = rz.clone();
    other.set("mesh.cells_per_diameter=7").unwrap();
    let mut run7 = RzImpactRun::build(&other).unwrap();
    let RunState::RzImpact { model, .. } = rz_ck().state else {
        panic!("an r–z checkpoint")
    };
    let e = run7.model.restore(*model).unwrap_err().to_string();
    assert!(e.contains("snapshot"), "{e}");
}

/// The coupled r–z run with its cooling phase, stopped after 6 ns and continued from its
/// checkpoint, ends as the uninterrupted one to the bit: the heat account, the melt watch
/// and the conduction's stable step travel in the checkpoint.
#[test]
fn a_restarted_coupled_rz_run_with_cooling_ends_bit_for_bit() {
    let mut case = small();
    for kv in [
        "thermal.mode=coupled",
        "thermal.cooling_time_us=0.5",
        "output.paraview=false",
    ] {
        case.set(kv).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let (a, a_run) = run_rz_impact(RzImpactRun::build(&case).unwrap(), None, &mut Silent).unwrap();
    assert!(a.summary.impact.heat.gap_to_particle_j != 0.0);
    assert!(a.summary.impact.cooling.is_some());
    let stopped = run_rz_impact_with(
        RzImpactRun::build(&case).unwrap(),
        Some(dir.path()),
        &mut StopAt(6e-9),
        Some(3e-9),
        None,
    );
    assert!(matches!(stopped, Err(DriverError::Stopped { .. })));
    let (_, _, ck) = checkpoint::read_latest(dir.path()).unwrap();
    let (run, st, every) = checkpoint::resume_rz_impact(ck).unwrap();
    let (b, b_run) = run_rz_impact_with(run, None, &mut Silent, every, Some(st)).unwrap();
    let strip = |mut s: RzImpactSummary| {
        if let Some(c) = s.impact.cooling.as_mut() {
            c.wall_s = 0.0;
        }
        physics(s)
    };
    assert_eq!(strip(a.summary), strip(b.summary));
    assert_eq!(a.history, b.history);
    assert_eq!(state_bytes(&a_run), state_bytes(&b_run));
}
