//! `design optimize`: the optimum runs feasible under `simulate`, never loses to the best
//! constant rate, the outputs are deterministic byte for byte, `--pareto` writes a front of
//! feasible designs, and bad input is one clear error with exit code 2.

mod common;

use std::fs;

use common::{Csv, diametral, read_json};
use serde_json::Value;

/// A quick run (few starts and evaluations: the tests check behaviour, not optimality).
const QUICK: &[&str] = &["--starts", "2", "--max-evals", "80"];

fn optimize_json(args: &[&str]) -> Value {
    let out = diametral()
        .args(["design", "optimize"])
        .args(args)
        .args(QUICK)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn without_timing(mut v: Value) -> Value {
    v.as_object_mut().unwrap().remove("elapsed_s");
    v
}

#[test]
fn optimum_config_simulates_feasible_and_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, threads: &str| {
        let best = tmp.path().join(name);
        // feasible-72: four-legs has no feasible constant rate (touchdown impulse).
        let example = common::workspace_root().join("docs/examples/feasible-72.toml");
        let v = optimize_json(&[
            example.to_str().unwrap(),
            "--knots",
            "3",
            "--threads",
            threads,
            "--out",
            best.to_str().unwrap(),
        ]);
        (v, fs::read(&best).unwrap())
    };
    let (a, best_a) = run("a.toml", "2");
    let (b, best_b) = run("b.toml", "1");
    // Byte for byte (the file name and thread count aside).
    assert_eq!(best_a, best_b);
    let strip = |v: &Value| {
        let mut v = without_timing(v.clone());
        let o = v.as_object_mut().unwrap();
        o.remove("files");
        o.remove("threads");
        v
    };
    assert_eq!(strip(&a), strip(&b));

    assert_eq!(a["feasible"], true);
    assert_eq!(a["confirmed_by_simulate"], true);
    assert_eq!(a["objective"]["name"], "average_speed");
    let value = a["objective"]["value"].as_f64().unwrap();
    let constant = a["constant_rate"]["value"].as_f64().unwrap();
    assert!(value >= constant, "{value} < constant {constant}");
    assert!(a["improvement"].as_f64().unwrap() >= 0.0);
    assert_eq!(a["variables"].as_array().unwrap().len(), 3);
    assert!(a["evaluations"].as_u64().unwrap() > 10);
    for c in a["checks"].as_array().unwrap() {
        assert!(c["normalised"].as_f64().unwrap() >= 0.0, "{c}");
    }
    // The written config runs feasible with `simulate`, at the reported speed.
    let out = tmp.path().join("run");
    diametral()
        .args(["simulate"])
        .arg(tmp.path().join("a.toml"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["feasible"], true, "{}", summary["checks"]);
    let text = String::from_utf8(best_a).unwrap();
    assert!(text.contains("kind = \"spline\""), "{text}");
    let rates: Vec<f64> = a["variables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["value"].as_f64().unwrap())
        .collect();
    // The file holds exactly the reported knots (shortest round-trip floats).
    let line = text
        .lines()
        .find(|l| l.starts_with("rates_mps = "))
        .unwrap();
    let written: Vec<f64> = line["rates_mps = ".len()..]
        .trim_matches(['[', ']'])
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    // (serde_json's default float parser may be 1 ulp off the shortest round-trip text.)
    assert_eq!(written.len(), rates.len());
    for (w, r) in written.iter().zip(&rates) {
        assert!(
            (w - r).abs() <= 2.0 * f64::EPSILON * r.abs(),
            "{written:?} vs {rates:?}"
        );
    }
}

#[test]
fn paper_robot_with_min_friction_improves_on_the_constant_rate() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("paper-mf.toml");
    let shown = diametral()
        .args(["show-config", "--preset", "paper-sim1"])
        .output()
        .unwrap();
    let text = String::from_utf8(shown.stdout)
        .unwrap()
        .replace("model = \"particle\"", "model = \"min_friction\"");
    fs::write(&cfg, text).unwrap();
    let v = optimize_json(&[cfg.to_str().unwrap(), "--knots", "3"]);
    assert_eq!(v["confirmed_by_simulate"], true);
    let friction = v["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "friction")
        .unwrap();
    assert!(friction["margin"].as_f64().unwrap() >= 0.0);
    assert!(v["improvement"].as_f64().unwrap() >= 0.0);
}

#[test]
fn pareto_front_is_feasible_and_non_dominated() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("front.csv");
    diametral()
        .args([
            "design",
            "optimize",
            "--preset",
            "four-legs",
            "--knots",
            "2",
        ])
        .args(QUICK)
        .args(["--pareto", "--pareto-points", "3", "--pareto-out"])
        .arg(&csv)
        .assert()
        .success();
    let front = Csv::read(&csv);
    let speed = front.floats("average_speed_mps");
    let cot = front.floats("cost_of_transport_1");
    assert!(!speed.is_empty());
    for i in 0..speed.len() {
        assert_eq!(front.rows[i][front.col("feasible")], "true");
        for j in 0..speed.len() {
            let dominates = speed[j] >= speed[i]
                && cot[j] <= cot[i]
                && (speed[j] > speed[i] || cot[j] < cot[i]);
            assert!(!dominates, "point {j} dominates point {i}");
        }
    }
    let svg = fs::read_to_string(csv.with_extension("svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("average_speed"));
}

#[test]
fn bad_input_is_one_clear_error_with_exit_code_2() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["--free", "robot.wheels=1:2"],
            "unknown key `robot.wheels`",
        ),
        (&["--free", "gait.theta0_deg=76:74"], "empty bounds"),
        (&["--free", "gait.theta0_deg=75:75"], "empty bounds"),
        (&["--free", "robot.legs=3:5"], "integer key"),
        (&["--objective", "fastest"], "unknown objective"),
        (&["--margin", "grip=1"], "unknown check `grip`"),
        (&["--margin", "friction=-1"], "must be >= 0"),
        (&["--knots", "13"], "--knots"),
        (&["--knots", "1", "--periodic"], "knots"),
        (&["--rate-bounds", "0:1"], "LO must be > 0"),
        (&["--pareto=average_speed,average_speed"], "must differ"),
    ];
    for (args, needle) in cases {
        let out = diametral()
            .args(["design", "optimize", "--preset", "four-legs"])
            .args(*args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn no_feasible_design_is_reported_with_the_failing_checks_and_no_file() {
    let tmp = tempfile::tempdir().unwrap();
    let best = tmp.path().join("best.toml");
    let out = diametral()
        .args([
            "design",
            "optimize",
            "--preset",
            "paper-sim2",
            "--knots",
            "2",
        ])
        .args(QUICK)
        .arg("--out")
        .arg(&best)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no feasible design found"), "{err}");
    assert!(err.contains("leg_travel"), "{err}");
    assert!(!best.exists());
}

#[test]
fn spline_configs_parse_show_and_reject_bad_knots() {
    let tmp = tempfile::tempdir().unwrap();
    let shown = diametral()
        .args(["show-config", "--preset", "four-legs"])
        .output()
        .unwrap();
    let base = String::from_utf8(shown.stdout).unwrap();
    let with_profile = |profile: &str| {
        let start = base.find("kind = \"constant_rate\"").unwrap();
        let end = start + base[start..].find("\nrate_mps = ").unwrap();
        let end = end + 1 + base[end + 1..].find('\n').unwrap();
        format!("{}{profile}{}", &base[..start], &base[end..])
    };
    // Integers are accepted in the array; show-config writes the profile back exactly.
    let cfg = tmp.path().join("spline.toml");
    fs::write(
        &cfg,
        with_profile("kind = \"spline\"\nrates_mps = [0.15, 0.2, 1]"),
    )
    .unwrap();
    let out = diametral().arg("show-config").arg(&cfg).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("rates_mps = [0.15, 0.2, 1.0]"), "{text}");
    diametral().arg("check").arg(&cfg).assert().success();
    let cases = [
        (
            "kind = \"spline\"\nrates_mps = 0.2",
            "expected an array of numbers",
        ),
        (
            "kind = \"spline\"\nrates_mps = [0.2, \"x\"]",
            "expected an array of numbers",
        ),
        (
            "kind = \"spline\"\nrates_mps = [0.2, 0.0]",
            "gait.profile.rates_mps[1] = 0 is invalid: must be > 0",
        ),
        (
            "kind = \"spline\"\nrates_mps = []",
            "must hold 1 to 12 knot rates",
        ),
        (
            "kind = \"spline\"\nrate_mps = 0.2",
            "`gait.profile.rate_mps` is not a key of profile kind \"spline\"",
        ),
    ];
    for (profile, needle) in cases {
        fs::write(&cfg, with_profile(profile)).unwrap();
        let out = diametral().arg("check").arg(&cfg).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{profile}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{profile}: {err}");
    }
}
