//! The `coldspray` binary: run, example and check, and its error messages.

mod common;
use common::coldspray;

#[test]
fn example_prints_a_case_that_check_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, text, _) = coldspray(&["example", "taylor"], dir.path());
    assert!(ok);
    assert!(text.contains("velocity_m_s"));
    std::fs::write(dir.path().join("taylor.ron"), &text).unwrap();
    let (ok, out, err) = coldspray(&["check", "taylor.ron"], dir.path());
    assert!(ok, "{err}");
    assert!(
        out.contains("elements") && out.contains("time step") && out.contains("memory"),
        "{out}"
    );
}

#[test]
fn a_short_run_writes_its_results() {
    let dir = tempfile::tempdir().unwrap();
    let (_, text, _) = coldspray(&["example", "taylor"], dir.path());
    std::fs::write(dir.path().join("taylor.ron"), &text).unwrap();
    let (ok, out, err) = coldspray(
        &[
            "run",
            "taylor.ron",
            "--out",
            "res",
            "--set",
            "mesh.cells_per_diameter=3",
            "--set",
            "end_time_ns=2000",
            "--set",
            "output.interval_ns=1000",
        ],
        dir.path(),
    );
    assert!(ok, "{err}");
    assert!(out.contains("final length"), "{out}");
    for f in [
        "summary.json",
        "history.csv",
        "particle.pvd",
        "particle_00000.vtu",
    ] {
        assert!(dir.path().join("res").join(f).exists(), "{f} missing");
    }
}

#[test]
fn bad_input_is_one_clear_error_and_a_failure_code() {
    let dir = tempfile::tempdir().unwrap();
    let (_, text, _) = coldspray(&["example", "taylor"], dir.path());
    std::fs::write(
        dir.path().join("unknown.ron"),
        text.replace("velocity_m_s:", "speed_m_s:"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("range.ron"),
        text.replace("velocity_m_s: 190.0", "velocity_m_s: -5.0"),
    )
    .unwrap();
    for (args, expect) in [
        (vec!["check", "unknown.ron"], "speed_m_s"),
        (vec!["check", "range.ron"], "particle.velocity_m_s"),
        (vec!["check", "missing.ron"], "cannot read case file"),
        (
            vec!["run", "--set", "particle.velocity=3"],
            "particle.velocity_m_s",
        ),
        (vec!["run", "--set", "particle.velocity_m_s=fast"], "fast"),
        (
            vec!["run", "--set", "mesh.cells_per_diameter=1"],
            "mesh.cells_per_diameter",
        ),
        (vec!["example", "nothing"], "taylor"),
    ] {
        let (ok, _, err) = coldspray(&args, dir.path());
        assert!(!ok, "{args:?} should fail");
        assert!(
            err.contains("error:") && err.contains(expect),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(
        !dir.path().join("out").exists(),
        "a failed run leaves no output"
    );
}

/// The default case (the paper's baseline impact), coarse and short: every output of an
/// impact is written, pictures included.
#[test]
fn the_default_impact_writes_its_results_and_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, out, err) = coldspray(
        &[
            "run",
            "--out",
            "res",
            "--set",
            "mesh.cells_per_diameter=4",
            "--set",
            "end_time_ns=40",
            "--set",
            "output.interval_ns=20",
        ],
        dir.path(),
    );
    assert!(ok, "{err}");
    assert!(out.contains("crater depth"), "{out}");
    for f in [
        "summary.json",
        "history.csv",
        "particle.pvd",
        "substrate.pvd",
        "particle_00000.vtu",
        "substrate_00000.vtr",
        "crater_depth.png",
        "section_volume_fraction.png",
        "section_plastic_strain.png",
        "section_temperature.png",
    ] {
        assert!(dir.path().join("res").join(f).exists(), "{f} missing");
    }
    let summary = std::fs::read_to_string(dir.path().join("res/summary.json")).unwrap();
    for key in [
        "crater_depth_um",
        "max_penetration_um",
        "rebound_velocity_m_s",
        "outcome",
        "energy_error",
    ] {
        assert!(summary.contains(key), "{key} missing from summary.json");
    }
    let (_, text, _) = coldspray(&["example", "baseline"], dir.path());
    std::fs::write(dir.path().join("baseline.ron"), &text).unwrap();
    let (ok, out, err) = coldspray(&["check", "baseline.ron"], dir.path());
    assert!(ok, "{err}");
    assert!(
        out.contains("cells") && out.contains("coupling points"),
        "{out}"
    );
}
