//! `check`, `presets`, `show-config`, and the command-line contract (exit codes, errors).

mod common;

use std::fs;

use common::{diametral, listing, read_json};
use predicates::prelude::*;

#[test]
fn check_reports_geometry_and_static_checks_without_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = diametral()
        .args(["check", "--preset", "paper-sim2"])
        .current_dir(tmp.path())
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let out = String::from_utf8(out).unwrap();
    assert!(out.contains("transition height h"), "{out}");
    assert!(
        out.contains("beta0                              40 deg"),
        "{out}"
    );
    assert!(
        out.lines()
            .any(|l| l.contains("FAIL") && l.contains("leg_travel") && l.contains("-0.00962")),
        "{out}"
    );
    assert!(
        out.lines()
            .any(|l| l.trim_start().starts_with("ok") && l.contains("phase2_energy")),
        "{out}"
    );
    assert!(
        out.contains("result: 1 of 5 static checks fail: leg_travel"),
        "{out}"
    );
    // The run does not start: no checks of a run, the verdict says so; no files.
    assert!(!out.contains("free_end_clearance"), "{out}");
    assert!(
        out.contains("checks of the run: none, the run does not start"),
        "{out}"
    );
    assert!(
        out.contains("verdict: infeasible (1 of 5 checks fail: leg_travel)"),
        "{out}"
    );
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
}

#[test]
fn check_reports_the_force_checks_and_agrees_with_simulate() {
    // four-legs passes every static check but fails the touchdown impulse and normal-force
    // checks of the run.
    let tmp = tempfile::tempdir().unwrap();
    let out = diametral()
        .args(["check", "--preset", "four-legs"])
        .current_dir(tmp.path())
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let out = String::from_utf8(out).unwrap();
    assert!(out.contains("result: all 5 static checks pass"), "{out}");
    assert!(
        out.lines()
            .any(|l| l.contains("FAIL") && l.contains("normal_force") && l.contains("-42.3366")),
        "{out}"
    );
    assert!(
        out.contains("verdict: infeasible (2 of 13 checks fail: touchdown_impulse, normal_force)"),
        "{out}"
    );
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
    // The same checks, each passing or failing as in simulate's summary.json.
    diametral()
        .args(["simulate", "--preset", "four-legs", "--out", "o"])
        .current_dir(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("o/summary.json"));
    let checks = s["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 13);
    for c in checks {
        let name = c["name"].as_str().unwrap();
        let line = out
            .lines()
            .find(|l| l.split_whitespace().nth(1) == Some(name))
            .unwrap_or_else(|| panic!("check {name} not reported: {out}"));
        let ok = c["ok"].as_bool().unwrap();
        assert_eq!(line.trim_start().starts_with("ok"), ok, "{line}");
    }
}

#[test]
fn every_command_defaults_to_paper_sim1() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [
        vec!["check"],
        vec!["show-config"],
        vec!["design", "limits", "--json"],
        vec!["design", "periodic", "--json"],
    ] {
        let with = diametral()
            .args(&args)
            .args(["--preset", "paper-sim1"])
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let without = diametral()
            .args(&args)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        assert!(with.status.success(), "{args:?}");
        assert_eq!(with.stdout, without.stdout, "{args:?}");
    }
    diametral()
        .args([
            "sweep",
            "--vary",
            "gait.theta0_deg=70:71:1",
            "--out",
            "s.csv",
        ])
        .current_dir(tmp.path())
        .assert()
        .success()
        .stdout(predicate::str::contains("preset `paper-sim1`"));
}

#[test]
fn config_and_preset_are_exclusive() {
    let tmp = tempfile::tempdir().unwrap();
    for cmd in ["simulate", "check", "show-config"] {
        diametral()
            .args([cmd, "some.toml", "--preset", "paper-sim1"])
            .current_dir(tmp.path())
            .assert()
            .code(2)
            .stderr(predicate::str::contains("cannot be used with"));
    }
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
}

#[test]
fn unknown_preset_lists_the_available_ones() {
    let tmp = tempfile::tempdir().unwrap();
    for cmd in ["simulate", "check", "show-config"] {
        diametral()
            .args([cmd, "--preset", "paper-sim3"])
            .current_dir(tmp.path())
            .assert()
            .code(2)
            .stderr(predicate::str::contains("unknown preset `paper-sim3`"))
            .stderr(predicate::str::contains(
                "paper-sim1, paper-sim2, rigid-sim1, four-legs",
            ));
    }
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
}

#[test]
fn unreadable_configs_are_invalid_input() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args(["simulate", "does-not-exist.toml"])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "cannot read config `does-not-exist.toml`",
        ))
        .stderr(predicate::str::contains("panicked").not());
    fs::create_dir(tmp.path().join("dir.toml")).unwrap();
    diametral()
        .args(["check", "dir.toml"])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot read config `dir.toml`"));
    assert_eq!(listing(tmp.path()), ["dir.toml"]);
}

#[test]
fn bad_cycles_flag_is_invalid_input_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args(["simulate", "--cycles", "0", "--out", "o"])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "invalid --cycles: simulation.cycles = 0",
        ));
    diametral()
        .args(["simulate", "--cycles", "-1", "--out", "o"])
        .current_dir(tmp.path())
        .assert()
        .code(2);
    assert_eq!(listing(tmp.path()), Vec::<String>::new());
}

#[test]
fn an_out_that_is_a_file_is_invalid_input() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(tmp.path().join("taken"), "a file, not a directory").unwrap();
    diametral()
        .args(["simulate", "--out", "taken"])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "invalid --out `taken`: it exists and is not a directory",
        ));
    assert_eq!(
        fs::read_to_string(tmp.path().join("taken")).unwrap(),
        "a file, not a directory"
    );
    diametral()
        .args(["simulate", "--out", "taken/sub/deeper"])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`taken` is not a directory"));
    assert_eq!(listing(tmp.path()), ["taken"]);
}

#[test]
fn write_failures_exit_1_before_the_run() {
    // A directory nobody may create (even root): the failure comes before any work.
    diametral()
        .args(["simulate", "--out", "/sys/diametral-test/out"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "cannot create directory `/sys/diametral-test`",
        ));
}

#[test]
fn presets_lists_one_line_each() {
    let out = diametral()
        .arg("presets")
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let out = String::from_utf8(out).unwrap();
    let names: Vec<&str> = out
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(
        names,
        ["paper-sim1", "paper-sim2", "rigid-sim1", "four-legs"]
    );
    let sim1 = out.lines().next().unwrap();
    assert!(
        sim1.contains("0.0562") && sim1.contains("1/2 M_d r^2"),
        "{sim1}"
    );
}

#[test]
fn show_config_is_commented_toml() {
    let out = diametral()
        .args(["show-config", "--preset", "paper-sim1"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    let parsed: toml::Table = text.parse().unwrap();
    assert_eq!(parsed["robot"]["legs"].as_integer(), Some(3));
    assert_eq!(parsed["gait"]["theta0_deg"].as_float(), Some(70.0));
    assert_eq!(
        parsed["robot"]["core_inertia_kgm2"].as_float(),
        Some(0.0562)
    );
    // Every key line is preceded by a comment with unit, default and range.
    let lines: Vec<&str> = text.lines().collect();
    let mut keys = 0;
    for (i, l) in lines.iter().enumerate() {
        if l.contains(" = ") && !l.starts_with('#') {
            keys += 1;
            let comment: Vec<&str> = lines[..i]
                .iter()
                .rev()
                .take_while(|c| c.starts_with('#'))
                .copied()
                .collect();
            let comment = comment.join(" ");
            assert!(
                comment.contains('[') && comment.contains("Range:"),
                "{l}: {comment}"
            );
            assert!(
                comment.contains("Default:") || comment.contains("Required."),
                "{l}: {comment}"
            );
        }
    }
    assert_eq!(
        keys,
        9 + 3 + 2 + 3 + 1,
        "robot 9, gait 3, profile 2, simulation 3, forces 1 (the two limits are left out)"
    );
    assert!(
        text.contains("the paper's text writes I_c = M_d r^2"),
        "{text}"
    );
}

/// The round trip: `show-config --preset X` parses back to exactly preset X, checked by
/// running both and comparing the recorded effective configs and every output byte.
#[test]
fn show_config_round_trips_every_preset() {
    let tmp = tempfile::tempdir().unwrap();
    for preset in ["paper-sim1", "paper-sim2", "rigid-sim1", "four-legs"] {
        let shown = diametral()
            .args(["show-config", "--preset", preset])
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let file = tmp.path().join(format!("{preset}.toml"));
        fs::write(&file, &shown).unwrap();
        // Showing the shown file again gives the same TOML body (only the header differs).
        let again = diametral()
            .arg("show-config")
            .arg(&file)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let body = |t: &[u8]| {
            String::from_utf8(t.to_vec())
                .unwrap()
                .split_once("\n\n")
                .unwrap()
                .1
                .to_string()
        };
        assert_eq!(body(&shown), body(&again), "{preset}");

        let (a, b) = (
            tmp.path().join(format!("{preset}-preset")),
            tmp.path().join(format!("{preset}-file")),
        );
        diametral()
            .args(["simulate", "--preset", preset, "--cycles", "1", "--out"])
            .arg(&a)
            .assert()
            .success();
        diametral()
            .arg("simulate")
            .arg(&file)
            .args(["--cycles", "1", "--out"])
            .arg(&b)
            .assert()
            .success();
        let (sa, sb) = (
            read_json(&a.join("summary.json")),
            read_json(&b.join("summary.json")),
        );
        assert_eq!(sa["config"], sb["config"], "{preset}");
        assert_eq!(sa["checks"], sb["checks"], "{preset}");
        for name in ["trajectory.csv", "legs.csv"] {
            assert!(
                fs::read(a.join(name)).unwrap() == fs::read(b.join(name)).unwrap(),
                "{preset} {name}"
            );
        }
    }
}

#[test]
fn version_and_help() {
    diametral()
        .arg("--version")
        .assert()
        .success()
        .stdout(predicate::str::contains(env!("CARGO_PKG_VERSION")));
    diametral()
        .arg("--help")
        .assert()
        .success()
        .stdout(predicate::str::contains("simulate"))
        .stdout(predicate::str::contains("show-config"));
    diametral().arg("frobnicate").assert().code(2);
}
