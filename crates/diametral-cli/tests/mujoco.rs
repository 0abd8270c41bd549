//! `export mjcf` played back in MuJoCo by `tools/mujoco/replay.py` (needs Python 3 with the
//! `mujoco` and `numpy` of tools/mujoco/requirements.txt; `.ci/run` installs them). Without
//! them each test prints a note and passes, unless DIAMETRAL_REQUIRE_MUJOCO=1, when it
//! fails.
mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{diametral, read_json, workspace_root};
use serde_json::Value;

/// The Python interpreter: $DIAMETRAL_PYTHON, else `python3`.
fn python() -> String {
    std::env::var("DIAMETRAL_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

/// Whether MuJoCo can be imported; panics when it cannot and the CI requires it.
fn mujoco_available(test: &str) -> bool {
    let ok = Command::new(python())
        .args(["-c", "import mujoco, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        if std::env::var("DIAMETRAL_REQUIRE_MUJOCO").as_deref() == Ok("1") {
            panic!(
                "{test}: DIAMETRAL_REQUIRE_MUJOCO=1 but `{} -c 'import mujoco, numpy'` fails",
                python()
            );
        }
        eprintln!(
            "note: {test} skipped: `{}` cannot import mujoco and numpy (pip install -r tools/mujoco/requirements.txt)",
            python()
        );
    }
    ok
}

fn replay_script() -> PathBuf {
    workspace_root().join("tools/mujoco/replay.py")
}

/// Runs the replay on `dir` with `extra` arguments; returns its stdout.
fn replay(dir: &Path, extra: &[&str]) -> String {
    let out = Command::new(python())
        .arg(replay_script())
        .arg(dir)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "replay failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn export(config: &Path, out: &Path, cycles: u32, extra: &[&str]) {
    diametral()
        .args(["export", "mjcf"])
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(["--cycles", &cycles.to_string()])
        .args(extra)
        .assert()
        .success();
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn example_text() -> String {
    fs::read_to_string(workspace_root().join("docs/examples/feasible-72.toml")).unwrap()
}

fn set(text: &str, key: &str, value: &str) -> String {
    let prefix = format!("\n{key} = ");
    let at = text.find(&prefix).unwrap_or_else(|| panic!("no {key}"));
    let end = at + 1 + text[at + 1..].find('\n').unwrap();
    let mut t = text.to_string();
    t.replace_range(at..end, &format!("\n{key} = {value}"));
    t
}

/// The export loads in MuJoCo without warnings for N = 2..8 (and steps without any).
#[test]
fn export_loads_without_warnings_for_two_to_eight_legs() {
    if !mujoco_available("export_loads_without_warnings_for_two_to_eight_legs") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    for legs in 2u32..=8 {
        let lo = 90.0 - 90.0 / f64::from(legs);
        let theta0 = lo + 0.6 * (90.0 - lo);
        let mut text = set(&example_text(), "legs", &legs.to_string());
        text = set(&text, "theta0_deg", &format!("{theta0:?}"));
        text = set(&text, "leg_length_m", "1.2");
        let cfg = tmp.path().join(format!("n{legs}.toml"));
        fs::write(&cfg, text).unwrap();
        let dir = tmp.path().join(format!("n{legs}"));
        export(&cfg, &dir, 1, &[]);
        let xml = fs::read_to_string(dir.join("robot.xml")).unwrap();
        assert_eq!(xml.matches("<body name=\"leg").count(), legs as usize);
        assert_eq!(xml.matches("class=\"tip\" pos=").count(), 2 * legs as usize);
        let out = replay(&dir, &["--load-only"]);
        let v: Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["warnings"], serde_json::json!({}), "N = {legs}: {out}");
        assert_eq!(v["nu"], 2 * legs, "N = {legs}: {out}");
        assert_eq!(v["nsensor"], 2 * legs + 1, "N = {legs}: {out}");
    }
}

/// docs/examples/feasible-72.toml over 3 cycles: MuJoCo ends within 0.1 % of the project's
/// final position, with no contact the project did not schedule and no lift-off.
///
/// MuJoCo's contacts get friction 1.0 here, as in the replay: with the config's 0.8
/// the landing end slips about 1.7 mm at every touchdown (0.4 % off after 3 cycles), because
/// the compliant contacts share the touchdown's tangential impulse unevenly, while the
/// rigid-body check asks only for some split within the cone (0.682 needed at both ends
/// in the least-friction split).
#[test]
fn feasible_72_replays_as_predicted() {
    if !mujoco_available("feasible_72_replays_as_predicted") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("f72");
    export(
        &workspace_root().join("docs/examples/feasible-72.toml"),
        &dir,
        3,
        &["--friction", "1.0"],
    );
    let expected = read_json(&dir.join("expected.json"));
    assert_eq!(expected["feasible"], true);
    let printed = replay(&dir, &[]);
    let c = read_json(&dir.join("mujoco_compare.json"));
    eprintln!("{printed}");
    assert_eq!(c["warnings"], serde_json::json!({}));
    let rel = f(&c["final"]["relative_to_travel"]);
    assert!(
        rel < 1e-3,
        "final position off by {rel} of the travel: {printed}"
    );
    assert!(f(&c["final"]["relative_to_position"]) < 1e-3);
    for key in ["unscheduled_contacts", "lift_offs", "missing_contacts"] {
        assert_eq!(c["summary"][key], 0, "{key}: {:#}", c[key]);
    }
    let cycles = c["cycles"].as_array().unwrap();
    assert_eq!(cycles.len(), 3);
    for cy in cycles {
        let dv = f(&cy["speed_before_braking_mps"]) - f(&cy["expected_speed_before_braking_mps"]);
        assert!(dv.abs() < 2e-3, "{cy:#}");
        assert!(f(&cy["touchdown_error_s"]).abs() < 2e-3, "{cy:#}");
        assert!(f(&cy["center_at_phase1_end_error_m"]) < 2e-3, "{cy:#}");
    }
    assert!(f(&c["max_center_deviation"]["value_m"]) < 2e-3, "{printed}");
    assert!(f(&c["summary"]["max_slip_m"]) < 2e-4, "{printed}");
    for name in ["mujoco_trajectory.csv", "mujoco_compare.svg"] {
        assert!(dir.join(name).is_file(), "{name}");
    }
}

/// A design the touchdown impulse check rejects (four-legs at 0.145 m/s: the rear contact
/// would need -0.6 N s) lifts its rear end off after the touchdown in MuJoCo.
#[test]
fn impulse_rejected_design_lifts_off_in_mujoco() {
    if !mujoco_available("impulse_rejected_design_lifts_off_in_mujoco") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let shown = diametral()
        .args(["show-config", "--preset", "four-legs"])
        .output()
        .unwrap();
    let text = set(
        &String::from_utf8(shown.stdout).unwrap(),
        "rate_mps",
        "0.145",
    );
    let cfg = tmp.path().join("four.toml");
    fs::write(&cfg, text).unwrap();
    let dir = tmp.path().join("four");
    export(&cfg, &dir, 2, &[]);
    let expected = read_json(&dir.join("expected.json"));
    assert_eq!(expected["feasible"], false);
    let failed: Vec<&str> = expected["failed_checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(failed, ["touchdown_impulse"]);
    let touchdown = f(&expected["cycles"][0]["touchdown_s"]);
    let until = format!("{:?}", touchdown + 0.15);
    let printed = replay(&dir, &["--until", &until]);
    let c = read_json(&dir.join("mujoco_compare.json"));
    let lifts = c["lift_offs"].as_array().unwrap();
    assert!(!lifts.is_empty(), "no lift-off: {printed}");
    // The first one is the rear contact of the second Phase I (end 2), just after the
    // touchdown that the check rejects.
    let first = &lifts[0];
    assert_eq!(first["end"], 2, "{lifts:#?}");
    let t = f(&first["t_start_s"]);
    assert!(t > touchdown - 2e-3 && t < touchdown + 0.05, "{first:#}");
}
