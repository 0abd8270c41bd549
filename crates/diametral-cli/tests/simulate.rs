//! `diametral simulate`: files, JSON contract, CSV layout, reproducibility.

mod common;

use std::fs;

use common::{Csv, diametral, f, listing, read_json};
use predicates::prelude::*;

const DEG: f64 = std::f64::consts::PI / 180.0;

#[test]
fn default_run_writes_paper_sim1_into_out() {
    let tmp = tempfile::tempdir().unwrap();
    let assert = diametral()
        .arg("simulate")
        .current_dir(tmp.path())
        .assert()
        .success();
    let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
    let out = tmp.path().join("out");
    assert_eq!(
        listing(&out),
        [
            "energy.png",
            "energy.svg",
            "forces.csv",
            "forces.png",
            "forces.svg",
            "gait.png",
            "gait.svg",
            "legs.csv",
            "motion.png",
            "motion.svg",
            "report.html",
            "summary.json",
            "trajectory.csv"
        ]
    );

    // Human summary: verdict, outcome, the failed check with signed margin and unit.
    assert!(stdout.contains("verdict: infeasible"), "{stdout}");
    assert!(stdout.contains("outcome: stalled"), "{stdout}");
    assert!(
        stdout.contains("phase2_energy: margin -0.00235"),
        "{stdout}"
    );
    assert!(stdout.contains(" m/s"), "{stdout}");
    for key in [
        "R (Phase I circle radius)",
        "step length",
        "transition height h",
        "beta0",
        "max extension",
        "Phase I duration",
        "speed before braking",
        "speed after braking",
        "touchdown speed jump",
    ] {
        assert!(stdout.contains(key), "missing {key}: {stdout}");
    }
    let s = read_json(&out.join("summary.json"));
    let checks = s["checks"].as_array().unwrap();
    let failed: Vec<&str> = checks
        .iter()
        .filter(|c| c["ok"] == false)
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert!(
        stdout.contains(&format!(
            "failed checks ({} of {})",
            failed.len(),
            checks.len()
        )),
        "{stdout}"
    );
    // The model's verdict on the paper's simulation 1: Phase II is short of energy.
    assert!(failed.contains(&"phase2_energy"), "{failed:?}");
    for name in &failed {
        assert!(stdout.contains(&format!("  {name}: margin -")), "{stdout}");
    }

    assert_eq!(s["tool"]["name"], "diametral");
    assert_eq!(s["tool"]["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(s["source"]["kind"], "preset");
    assert_eq!(s["source"]["name"], "paper-sim1");
    assert_eq!(s["feasible"], false);
    assert_eq!(s["outcome"]["status"], "stalled");
    assert_eq!(s["outcome"]["cycles_completed"], 0);
    assert!(s["outcome"]["reason"].as_str().unwrap().contains("stalled"));

    // The full effective config is recorded.
    let c = &s["config"];
    assert_eq!(f(&c["robot"]["core_radius_m"], "r"), 0.15);
    assert_eq!(c["robot"]["legs"], 3);
    assert_eq!(f(&c["robot"]["leg_length_m"], "L"), 0.6);
    assert_eq!(f(&c["robot"]["core_mass_kg"], "M_d"), 5.0);
    assert_eq!(f(&c["robot"]["core_inertia_kgm2"], "I_c"), 0.0562);
    assert_eq!(f(&c["robot"]["gravity_mps2"], "g"), 9.81);
    assert_eq!(f(&c["robot"]["leg_mass_kg"], "M_r"), 0.0);
    assert_eq!(f(&c["gait"]["theta0_deg"], "theta0"), 70.0);
    assert_eq!(f(&c["gait"]["r10_m"], "r10"), 0.15);
    assert_eq!(c["gait"]["profile"]["kind"], "constant_rate");
    assert_eq!(f(&c["gait"]["profile"]["rate_mps"], "rate"), 0.25);
    assert_eq!(c["gait"]["impact_model"], "paper");
    assert_eq!(c["simulation"]["cycles"], 3);
    assert_eq!(f(&c["simulation"]["sample_rate_hz"], "rate"), 1000.0);

    // Geometry against the closed forms, computed here.
    let (r, r10, theta0, n) = (0.15_f64, 0.15_f64, 70.0_f64, 3.0_f64);
    let g = &s["geometry"];
    let h = (r + r10) * (theta0 * DEG).sin();
    let beta0 = 180.0 - 180.0 / n - theta0;
    let big_r = (r + r10) / (2.0 * ((180.0 / n + theta0) * DEG).sin());
    assert!((f(&g["transition_height_m"], "h") - h).abs() < 1e-12);
    assert!((f(&g["transition_height_m"], "h") - 0.282).abs() < 1e-3);
    assert!((f(&g["beta0_deg"], "beta0") - beta0).abs() < 1e-9);
    assert!((f(&g["beta0_deg"], "beta0") - 50.0).abs() < 1e-9);
    assert!((f(&g["R_m"], "R") - big_r).abs() < 1e-12);
    assert!(
        (f(&g["step_length_m"], "a") - 3f64.sqrt() * big_r).abs() < 1e-12,
        "Eq. 2: a = sqrt(3) R"
    );
    assert!(
        (f(&g["max_extension_m"], "max") - (2.0 * big_r * (theta0 * DEG).sin() - r)).abs() < 1e-12
    );
    assert!((f(&g["phi_deg"], "phi") - 60.0).abs() < 1e-9);
    let t1 = (f(&g["max_extension_m"], "max") - r10) / 0.25;
    assert!((f(&g["phase1_duration_s"], "T1") - t1).abs() < 1e-12);
    assert_eq!(g["theta0_range_deg"][0].as_f64(), Some(60.0));
    assert_eq!(g["theta0_range_deg"][1].as_f64(), Some(90.0));
    for k in [
        "pivot_radius_m",
        "phase1_rotation_deg",
        "phase2_rotation_deg",
        "velocity_factor",
    ] {
        assert!(g[k].is_number(), "geometry.{k}");
    }

    // Checks: the library's verdict, phase2_energy failing by about -0.0024 m/s.
    let checks = s["checks"].as_array().unwrap();
    let energy = checks
        .iter()
        .find(|c| c["name"] == "phase2_energy")
        .unwrap();
    assert_eq!(energy["ok"], false);
    assert_eq!(energy["unit"], "m/s");
    let m = f(&energy["margin"], "margin");
    assert!((-0.003..-0.002).contains(&m), "{m}");
    assert!(
        energy["detail"]
            .as_str()
            .unwrap()
            .contains("speed before braking")
    );
    assert!(energy.get("worst_time_s").is_some());
    let failed: Vec<_> = checks
        .iter()
        .filter(|c| c["ok"] == false)
        .map(|c| c["name"].clone())
        .collect();
    // Phase II is short of energy, and the paper's particle forces need more friction at
    // the front contact (0.839) than the default 0.8 available.
    assert_eq!(failed, ["phase2_energy", "friction"]);

    // The stalled cycle.
    let cycles = s["cycles"].as_array().unwrap();
    assert_eq!(cycles.len(), 1);
    let c0 = &cycles[0];
    assert_eq!(c0["index"], 0);
    assert_eq!(c0["rear_end"], 1);
    assert_eq!(c0["front_end"], 2);
    assert!(c0["phase2_end_s"].is_null());
    assert!(c0["touchdown_speed_jump_mps"].is_null());
    assert!(f(&c0["phase2_apex_deg"], "apex") < 90.0);
    assert!((f(&c0["phase1_end_s"], "t1e") - t1).abs() < 1e-12);
    let before = f(&c0["speed_before_braking_mps"], "v-");
    let after = f(&c0["speed_after_braking_mps"], "v+");
    // Eq. 4: v+ = cos(theta0 - 30 deg) v- for the paper's impact model.
    assert!(
        (after - ((theta0 - 30.0) * DEG).cos() * before).abs() < 1e-9,
        "{before} {after}"
    );
    for k in [
        "phase1_start_s",
        "braking_loss_j",
        "phase2_apex_s",
        "speed_before_touchdown_mps",
        "speed_after_touchdown_mps",
        "touchdown_loss_j",
        "profile_start_speed_mps",
        "speed_jump_impulse_ns",
        "speed_jump_angular_impulse_nms",
        "speed_jump_energy_j",
        "start_z_m",
        "end_z_m",
    ] {
        assert!(c0.get(k).is_some(), "cycles[0].{k}");
    }
    assert_eq!(
        s["samples"].as_u64().unwrap() as usize,
        Csv::read(&out.join("trajectory.csv")).rows.len()
    );
}

#[test]
fn trajectory_and_legs_follow_the_documented_layout() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args(["simulate", "--preset", "four-legs", "--out"])
        .arg(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("summary.json"));
    assert_eq!(s["outcome"]["status"], "completed");
    // The verdict is the conjunction of the checks (four-legs completes its cycles but its
    // front leg would lift off in Phase I: the force checks fail).
    let all_ok = s["checks"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["ok"] == true);
    assert_eq!(s["feasible"], all_ok);
    let traj = Csv::read(&tmp.path().join("trajectory.csv"));
    assert_eq!(
        traj.header,
        [
            "t_s",
            "phase",
            "cycle",
            "event",
            "center_z_m",
            "center_y_m",
            "center_vz_mps",
            "center_vy_mps",
            "center_az_mps2",
            "center_ay_mps2",
            "core_angle_deg",
            "core_spin_dps",
            "theta_deg",
            "theta_rate_dps",
            "beta_deg",
            "beta_rate_dps",
            "r1_m",
            "r2_m",
            "kinetic_j",
            "potential_j"
        ]
    );
    let legs = Csv::read(&tmp.path().join("legs.csv"));
    assert_eq!(
        legs.header,
        [
            "t_s",
            "phase",
            "cycle",
            "leg1_m",
            "leg2_m",
            "leg3_m",
            "leg4_m",
            "leg1_rate_mps",
            "leg2_rate_mps",
            "leg3_rate_mps",
            "leg4_rate_mps"
        ]
    );
    assert_eq!(traj.rows.len(), legs.rows.len());
    let t = traj.floats("t_s");
    assert!(t.windows(2).all(|w| w[0] <= w[1]), "time is non-decreasing");
    assert_eq!(legs.floats("t_s"), t);

    // Events: start once, then every transition twice (end of old mode, start of new).
    let ev = traj.col("event");
    let events: Vec<(&str, f64)> = traj
        .rows
        .iter()
        .zip(&t)
        .filter(|(r, _)| !r[ev].is_empty())
        .map(|(r, t)| (r[ev].as_str(), *t))
        .collect();
    let names: Vec<&str> = events.iter().map(|e| e.0).collect();
    assert_eq!(
        names,
        [
            "start",
            "braking",
            "braking",
            "touchdown",
            "touchdown",
            "braking",
            "braking",
            "touchdown",
            "touchdown",
            "braking",
            "braking",
            "end"
        ]
    );
    for pair in [(1, 2), (3, 4), (5, 6), (7, 8), (9, 10)] {
        assert_eq!(
            events[pair.0].1, events[pair.1].1,
            "an event instant appears twice"
        );
    }
    let phase = traj.col("phase");
    let at_first_braking: Vec<_> = traj
        .rows
        .iter()
        .filter(|r| r[ev] == "braking")
        .map(|r| r[phase].clone())
        .collect();
    assert_eq!(&at_first_braking[..2], ["1", "2"]);

    // Height of C at the transitions is h; forward progress per cycle is the step length.
    let g = &s["geometry"];
    let h = f(&g["transition_height_m"], "h");
    let y = traj.floats("center_y_m");
    for (i, r) in traj.rows.iter().enumerate() {
        if !r[ev].is_empty() {
            assert!((y[i] - h).abs() < 1e-9, "row {i}: y = {} vs h = {h}", y[i]);
        }
    }
    let z = traj.floats("center_z_m");
    let a = f(&g["step_length_m"], "a");
    assert!((z[z.len() - 1] - z[0] - 3.0 * a).abs() < 1e-9);

    // End numbering: at t = 0 end 1 (leg 1) is the rear contact at r10 and end 2 (leg 2) the
    // front contact; their protrusions are the trajectory's r1 and r2.
    let r1 = traj.floats("r1_m");
    let r2 = traj.floats("r2_m");
    let l1 = legs.floats("leg1_m");
    let l2 = legs.floats("leg2_m");
    assert_eq!(l1[0], 0.15);
    assert_eq!(l1[0], r1[0]);
    assert_eq!(l2[0], r2[0]);
    // Every protrusion of a leg's reference end lies in [0, L - 2r].
    for k in 1..=4 {
        for p in legs.floats(&format!("leg{k}_m")) {
            assert!((-1e-12..=0.3 + 1e-12).contains(&p), "leg{k}: {p}");
        }
    }
    // Completed cycles report a touchdown and the speed jump.
    let cycles = s["cycles"].as_array().unwrap();
    assert_eq!(cycles.len(), 3);
    for (i, c) in cycles.iter().enumerate() {
        assert_eq!(c["index"], i);
        assert!(c["phase2_end_s"].is_number());
        assert!(c["touchdown_speed_jump_mps"].is_number());
        assert_eq!(c["rear_end"], i + 1);
        assert_eq!(c["front_end"], i + 2);
    }
}

#[test]
fn same_input_gives_identical_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for dir in [&a, &b] {
        diametral()
            .args([
                "simulate",
                "--preset",
                "four-legs",
                "--cycles",
                "2",
                "--out",
            ])
            .arg(dir)
            .assert()
            .success();
    }
    for name in ["summary.json", "trajectory.csv", "legs.csv"] {
        let (x, y) = (
            fs::read(a.join(name)).unwrap(),
            fs::read(b.join(name)).unwrap(),
        );
        assert!(!x.is_empty());
        assert!(x == y, "{name} differs between two identical runs");
    }
}

#[test]
fn floats_are_written_at_full_precision() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args(["simulate", "--preset", "paper-sim1", "--out"])
        .arg(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("summary.json"));
    let traj = Csv::read(&tmp.path().join("trajectory.csv"));
    // The start row's height is h itself, to the last bit (Rust `{}` is shortest round-trip).
    let y0: f64 = traj.rows[0][traj.col("center_y_m")].parse().unwrap();
    let h = f(&s["geometry"]["transition_height_m"], "h");
    assert!((y0 - h).abs() < 1e-15, "{y0} vs {h}");
    let t = &traj.rows[1][traj.col("t_s")];
    assert_eq!(t, "0.001");
}

#[test]
fn not_started_still_writes_summary_and_header_only_csvs() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args(["simulate", "--preset", "paper-sim2", "--out"])
        .arg(tmp.path())
        .assert()
        .success()
        .stdout(predicate::str::contains("verdict: infeasible"))
        .stdout(predicate::str::contains("outcome: not_started"))
        .stdout(predicate::str::contains("leg_travel: margin -0.00962"));
    let s = read_json(&tmp.path().join("summary.json"));
    assert_eq!(s["outcome"]["status"], "not_started");
    assert_eq!(s["feasible"], false);
    assert_eq!(s["cycles"].as_array().unwrap().len(), 0);
    assert_eq!(s["samples"], 0);
    let lt = s["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "leg_travel")
        .unwrap()
        .clone();
    assert_eq!(lt["ok"], false);
    let m = f(&lt["margin"], "margin");
    assert!((-0.0097..-0.0095).contains(&m), "{m}");
    assert!((f(&s["geometry"]["beta0_deg"], "beta0") - 40.0).abs() < 1e-9);
    let traj = fs::read_to_string(tmp.path().join("trajectory.csv")).unwrap();
    assert_eq!(traj.lines().count(), 1);
    assert!(traj.starts_with("t_s,phase,cycle,event,center_z_m,center_y_m,"));
    let legs = fs::read_to_string(tmp.path().join("legs.csv")).unwrap();
    assert_eq!(
        legs,
        "t_s,phase,cycle,leg1_m,leg2_m,leg3_m,leg1_rate_mps,leg2_rate_mps,leg3_rate_mps\n"
    );
}

#[test]
fn cycles_flag_overrides_config_and_is_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args([
            "simulate",
            "--preset",
            "four-legs",
            "--cycles",
            "5",
            "--out",
        ])
        .arg(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("summary.json"));
    assert_eq!(s["config"]["simulation"]["cycles"], 5);
    assert_eq!(s["cycles"].as_array().unwrap().len(), 5);
    assert_eq!(s["outcome"]["cycles_completed"], 5);
}

#[test]
fn rigid_body_preset_records_its_impact_model() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args(["simulate", "--preset", "rigid-sim1", "--out"])
        .arg(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("summary.json"));
    assert_eq!(s["config"]["gait"]["impact_model"], "rigid_body");
    let detail = s["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "phase2_energy")
        .unwrap()["detail"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(detail.contains("rigid_body"), "{detail}");
}

#[test]
fn config_file_runs_and_records_its_path() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("mine.toml");
    fs::write(
        &cfg,
        "[robot]\ncore_radius_m = 0.15\nlegs = 4\nleg_length_m = 0.6\ncore_mass_kg = 5\n\n\
         [gait]\ntheta0_deg = 75\nr10_m = 0.15\n\n[gait.profile]\nkind = \"smooth\"\nstart_rate_mps = 0.2\nend_rate_mps = 0.3\n\n\
         [simulation]\ncycles = 1\nsample_rate_hz = 0\n",
    )
    .unwrap();
    let out = tmp.path().join("nested/out");
    diametral()
        .arg("simulate")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["source"]["kind"], "file");
    assert!(s["source"]["path"].as_str().unwrap().ends_with("mine.toml"));
    // Defaults filled in; a left-out inertia is recorded as null (1/2 M_d r^2 is used).
    assert!(s["config"]["robot"]["core_inertia_kgm2"].is_null());
    assert!((f(&s["model"]["core_inertia_kgm2"], "I_c") - 0.5 * 5.0 * 0.15 * 0.15).abs() < 1e-15);
    assert_eq!(f(&s["config"]["robot"]["gravity_mps2"], "g"), 9.81);
    assert!(s["config"]["gait"]["profile"]["duration_s"].is_null());
    // sample_rate_hz = 0: only the event rows.
    let traj = Csv::read(&out.join("trajectory.csv"));
    let ev = traj.col("event");
    assert!(traj.rows.iter().all(|r| !r[ev].is_empty()));
    assert_eq!(traj.rows.len(), 4);
}

#[test]
fn forces_csv_matches_the_samples_and_the_model_flag() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args([
            "simulate",
            "--preset",
            "four-legs",
            "--cycles",
            "1",
            "--forces",
            "min-friction",
            "--out",
        ])
        .arg(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("summary.json"));
    assert_eq!(s["forces"]["config"]["model"], "min_friction");
    assert_eq!(s["config"]["forces"]["model"], "min_friction");
    let models = s["forces"]["models"].as_array().unwrap();
    assert_eq!(models.len(), 3);
    let need = |name: &str| {
        models.iter().find(|m| m["model"] == name).unwrap()["max_mu_required"]["value"]
            .as_f64()
            .unwrap()
    };
    assert!(need("min_friction") <= need("min_norm") + 1e-12);
    let forces = Csv::read(&tmp.path().join("forces.csv"));
    let traj = Csv::read(&tmp.path().join("trajectory.csv"));
    assert_eq!(forces.rows.len(), traj.rows.len());
    for col in [
        "t_s",
        "leg1_force_N",
        "leg4_force_N",
        "contact1_normal_N",
        "contact2_mu_required",
    ] {
        assert!(forces.header.iter().any(|h| h == col), "{col}");
    }
    // same instants as the trajectory; contact 1 is empty in Phase II
    let (ft, tt, tp) = (forces.col("t_s"), traj.col("t_s"), traj.col("phase"));
    let c1 = forces.col("contact1_normal_N");
    for (i, row) in forces.rows.iter().enumerate() {
        assert_eq!(row[ft], traj.rows[i][tt]);
        assert_eq!(row[c1].is_empty(), traj.rows[i][tp] == "2");
    }
    // actuator power = force x extension rate, the rate taken from legs.csv
    let legs = Csv::read(&tmp.path().join("legs.csv"));
    for k in 1..=4 {
        let (fc, pc) = (
            forces.col(&format!("leg{k}_force_N")),
            forces.col(&format!("leg{k}_power_W")),
        );
        let rc = legs.col(&format!("leg{k}_rate_mps"));
        for (i, row) in forces.rows.iter().enumerate() {
            let force: f64 = row[fc].parse().unwrap();
            let power: f64 = row[pc].parse().unwrap();
            let rate: f64 = legs.rows[i][rc].parse().unwrap();
            assert!(
                (power - force * rate).abs() <= 1e-9 * (1.0 + power.abs()),
                "leg {k} row {i}"
            );
        }
    }
    // a bad model name is invalid input
    let bad = tempfile::tempdir().unwrap();
    diametral()
        .args([
            "simulate",
            "--preset",
            "four-legs",
            "--forces",
            "rigid",
            "--out",
        ])
        .arg(bad.path().join("o"))
        .assert()
        .code(2);
    assert!(!bad.path().join("o").exists());
}

#[test]
fn report_dir_rebuilds_the_same_report() {
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args([
            "simulate",
            "--preset",
            "paper-sim1",
            "--cycles",
            "1",
            "--out",
        ])
        .arg(tmp.path())
        .assert()
        .success();
    let first = fs::read(tmp.path().join("report.html")).unwrap();
    let gait = fs::read(tmp.path().join("gait.svg")).unwrap();
    let png = fs::read(tmp.path().join("forces.png")).unwrap();
    fs::remove_file(tmp.path().join("report.html")).unwrap();
    fs::remove_file(tmp.path().join("forces.png")).unwrap();
    diametral().arg("report").arg(tmp.path()).assert().success();
    assert_eq!(fs::read(tmp.path().join("report.html")).unwrap(), first);
    assert_eq!(fs::read(tmp.path().join("gait.svg")).unwrap(), gait);
    // The PNGs are rendered in Rust, the same bytes from `simulate` and from `report`.
    assert_eq!(fs::read(tmp.path().join("forces.png")).unwrap(), png);
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // a directory that is not a run is invalid input
    let empty = tempfile::tempdir().unwrap();
    diametral()
        .arg("report")
        .arg(empty.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not a diametral run"));
    assert_eq!(listing(empty.path()).len(), 0);
}

#[test]
fn allow_runs_paper_sim2_past_its_leg_travel_and_stays_infeasible() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // Without the allowance the paper's Simulation 2 does not start.
    diametral()
        .args(["simulate", "--preset", "paper-sim2", "--out"])
        .arg(&out)
        .assert()
        .success();
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["outcome"]["status"], "not_started");
    assert_eq!(s["allowed_checks"], serde_json::json!([]));
    // The smallest change: the least leg length, 2r + largest extension (+ least protrusion 0).
    let l = s["suggestions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["check"] == "leg_travel" && c["key"] == "robot.leg_length_m")
        .unwrap()
        .clone();
    let want = 2.0 * 0.15 + f(&s["geometry"]["max_extension_m"], "max_extension_m");
    assert!((f(&l["value"], "value") - want).abs() < 1e-9, "{l}");
    assert_eq!(l["side"], "at_least");
    // With it: the motion runs and is written; the verdict stays infeasible.
    let assert = diametral()
        .args([
            "simulate",
            "--preset",
            "paper-sim2",
            "--allow",
            "leg-travel",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
    assert!(stdout.contains("verdict: infeasible"), "{stdout}");
    assert!(
        stdout.contains("(allowed: the motion was simulated anyway)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("robot.leg_length_m >= 0.609627 m"),
        "{stdout}"
    );
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["feasible"], false);
    assert_ne!(s["outcome"]["status"], "not_started");
    assert_eq!(s["allowed_checks"], serde_json::json!(["leg_travel"]));
    assert!(s["samples"].as_u64().unwrap() > 100);
    let leg = s["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "leg_travel")
        .unwrap();
    assert_eq!(leg["ok"], false);
    let traj = Csv::read(&out.join("trajectory.csv"));
    assert_eq!(traj.rows.len() as u64, s["samples"].as_u64().unwrap());
    // Phase I from theta0 = 80 deg: the first sample's theta.
    let theta0 = traj.floats("theta_deg")[0];
    assert!((theta0 - 80.0).abs() < 1e-9, "{theta0}");
    for file in [
        "gait.svg",
        "motion.svg",
        "forces.svg",
        "energy.svg",
        "gait.png",
        "motion.png",
        "forces.png",
        "energy.png",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let html = fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("id=\"plot-motion\""));
    assert!(html.contains("[allowed: the motion was simulated anyway]"));
}

#[test]
fn allow_refuses_checks_that_do_not_stop_a_run() {
    for (arg, says) in [
        ("phase2_energy", "does not stop a run"),
        ("no_such_check", "unknown check"),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        diametral()
            .args([
                "simulate",
                "--preset",
                "paper-sim2",
                "--allow",
                arg,
                "--out",
            ])
            .arg(tmp.path().join("out"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(says).and(predicate::str::contains("leg_travel")));
        assert!(!tmp.path().join("out").exists());
    }
}
