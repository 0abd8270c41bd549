//! `compare RUN_DIR RUN_DIR...`: the table against each run's summary.json, one overlaid
//! curve per run, and bad input refused with nothing written.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{diametral, listing, read_json, workspace_root};
use serde_json::Value;

/// Runs `simulate` with `args` into `dir`.
fn simulate(dir: &Path, args: &[&str]) {
    diametral()
        .arg("simulate")
        .args(args)
        .arg("--out")
        .arg(dir)
        .assert()
        .success();
}

/// The three runs of the issue: paper-sim1, rigid-sim1 and the feasible example.
fn three_runs(tmp: &Path) -> Vec<PathBuf> {
    let example = workspace_root().join("docs/examples/feasible-72.toml");
    let dirs = vec![tmp.join("sim1"), tmp.join("rigid1"), tmp.join("feasible")];
    simulate(&dirs[0], &["--preset", "paper-sim1"]);
    simulate(&dirs[1], &["--preset", "rigid-sim1"]);
    simulate(&dirs[2], &[example.to_str().unwrap()]);
    dirs
}

/// The cells of the table row `data-row="ID"`.
fn row(html: &str, id: &str) -> Vec<String> {
    let start = html
        .find(&format!("<tr data-row=\"{id}\""))
        .unwrap_or_else(|| panic!("no row {id}"));
    let tr = &html[start..start + html[start..].find("</tr>").unwrap()];
    tr.split("<td")
        .skip(1)
        .map(|c| {
            let c = &c[c.find('>').unwrap() + 1..];
            c[..c.find("</td>").unwrap()].to_string()
        })
        .collect()
}

/// The number in a cell such as `FAIL -12.3` or `0.5` (the report writes a minus as `-`).
fn number(cell: &str) -> f64 {
    let t = cell.rsplit(' ').next().unwrap().trim_start_matches('+');
    t.parse()
        .unwrap_or_else(|_| panic!("`{cell}` has no number"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-5 * b.abs().max(1e-9)
}

/// The `d` of every `<path class="curve" ...>` in the panel `data-panel="NAME"`.
fn curves(html: &str, panel: &str) -> Vec<String> {
    let start = html
        .find(&format!("data-panel=\"{panel}\""))
        .unwrap_or_else(|| panic!("no panel {panel}"));
    let g = &html[start..start + html[start..].find("</g>\n").unwrap()];
    g.split("<path class=\"curve\"")
        .skip(1)
        .map(|p| p[..p.find("/>").unwrap()].to_string())
        .collect()
}

#[test]
fn compare_table_equals_each_summary_and_overlays_one_curve_per_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dirs = three_runs(tmp.path());
    let out = tmp.path().join("cmp.html");
    let assert = diametral()
        .arg("compare")
        .args(&dirs)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
    assert!(stdout.contains("compared 3 runs"), "{stdout}");
    let html = fs::read_to_string(&out).unwrap();
    let sums: Vec<Value> = dirs
        .iter()
        .map(|d| read_json(&d.join("summary.json")))
        .collect();

    // The verdict, outcome and every check margin, per run, as in its summary.json.
    let verdict = row(&html, "verdict");
    let outcome = row(&html, "outcome");
    assert_eq!(verdict.len(), 3);
    for (k, s) in sums.iter().enumerate() {
        let feasible = s["feasible"].as_bool().unwrap();
        assert_eq!(verdict[k], if feasible { "feasible" } else { "infeasible" });
        assert_eq!(outcome[k], s["outcome"]["status"].as_str().unwrap());
        for c in s["checks"].as_array().unwrap() {
            let name = c["name"].as_str().unwrap();
            let cell = &row(&html, &format!("check:{name}"))[k];
            let ok = c["ok"].as_bool().unwrap();
            assert!(
                cell.starts_with(if ok { "pass " } else { "FAIL " }),
                "{name}: {cell}"
            );
            if let Some(m) = c["margin"].as_f64() {
                assert!(close(number(cell), m), "{name} of run {k}: {cell} vs {m}");
            }
        }
        let step = s["geometry"]["step_length_m"].as_f64().unwrap();
        assert!(close(number(&row(&html, "step_length_m")[k]), step));
        let v1 = s["cycles"][0]["speed_before_braking_mps"].as_f64().unwrap();
        assert!(close(
            number(&row(&html, "speed_before_braking_mps")[k]),
            v1
        ));
        let peak = s["forces"]["run"]["all"]["max_actuator_force_n"]["value"]
            .as_f64()
            .unwrap();
        assert!(close(number(&row(&html, "max_actuator_force_n")[k]), peak));
        match s["forces"]["energy"]["total_input_j"].as_f64() {
            Some(e) => assert!(close(number(&row(&html, "total_input_j")[k]), e)),
            None => assert_eq!(row(&html, "total_input_j")[k], "\u{2013}"),
        }
        // The average speed over the completed cycles, from the cycle records.
        let done: Vec<&Value> = s["cycles"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["phase2_end_s"].is_f64())
            .collect();
        let cell = &row(&html, "average_speed_mps")[k];
        if done.is_empty() {
            assert_eq!(cell, "\u{2013}");
        } else {
            let (a, b) = (done[0], done[done.len() - 1]);
            let v = (b["end_z_m"].as_f64().unwrap() - a["start_z_m"].as_f64().unwrap())
                / (b["phase2_end_s"].as_f64().unwrap() - a["phase1_start_s"].as_f64().unwrap());
            assert!(close(number(cell), v), "{cell} vs {v}");
        }
    }
    // The three differ in verdict (sim1 and rigid1 infeasible, the example feasible).
    assert_eq!(verdict, ["infeasible", "infeasible", "feasible"]);
    assert!(html.contains("<tr data-row=\"verdict\" class=\"differs\">"));

    // One curve per run in every overlaid panel; each run's colour in the legend.
    for panel in ["beta", "speed", "fm1", "fm2", "mu1", "mu2"] {
        let c = curves(&html, panel);
        assert_eq!(c.len(), 3, "panel {panel}");
        for (k, p) in c.iter().enumerate() {
            assert!(p.contains(&format!("data-run=\"{k}\"")), "{panel}: {p:.60}");
            assert!(p.matches('L').count() > 50, "{panel}: run {k} has a curve");
        }
    }
    for name in ["sim1", "rigid1", "feasible"] {
        assert!(
            html.contains(&format!(">{name}</text></g>")),
            "legend names {name}"
        );
    }
    assert!(html.contains("90 deg: Phase II apex"));
    assert!(html.contains("+\u{3bc} = 0.8"));

    // The same page again, byte for byte.
    let again = tmp.path().join("again.html");
    diametral()
        .arg("compare")
        .args(&dirs)
        .arg("--out")
        .arg(&again)
        .assert()
        .success();
    assert_eq!(fs::read_to_string(&again).unwrap(), html);
}

#[test]
fn compare_refuses_bad_input_with_one_error_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    simulate(&a, &["--preset", "four-legs", "--cycles", "1"]);
    simulate(&b, &["--preset", "paper-sim2"]);
    let out_dir = tmp.path().join("out");
    fs::create_dir(&out_dir).unwrap();
    let empty = tmp.path().join("empty");
    fs::create_dir(&empty).unwrap();
    // Another version: the same run with its tool version changed.
    let old = tmp.path().join("old");
    fs::create_dir(&old).unwrap();
    for f in listing(&a) {
        fs::copy(a.join(&f), old.join(&f)).unwrap();
    }
    let mut s = read_json(&old.join("summary.json"));
    s["tool"]["version"] = "0.0.1".into();
    fs::write(old.join("summary.json"), serde_json::to_string(&s).unwrap()).unwrap();
    let missing = tmp.path().join("missing");

    let cases: Vec<(Vec<&Path>, &str)> = vec![
        (vec![&a], "needs at least two run directories, 1 given"),
        (vec![&a, &missing], "missing: no such directory"),
        (vec![&a, &empty], "empty: not a diametral run directory"),
        (
            vec![&old, &a],
            "written by diametral 0.0.1, this is diametral",
        ),
    ];
    for (dirs, want) in cases {
        let out = diametral()
            .arg("compare")
            .args(&dirs)
            .arg("--out")
            .arg(out_dir.join("c.html"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{dirs:?}: {err}");
        assert!(err.contains(want), "{dirs:?}: {err}");
        assert_eq!(err.lines().count(), 1, "one error line: {err}");
        assert!(listing(&out_dir).is_empty(), "{:?}", listing(&out_dir));
    }
    // A run that did not start is compared (no curve for it), and the page written.
    diametral()
        .arg("compare")
        .args([&a, &b])
        .arg("--out")
        .arg(out_dir.join("c.html"))
        .assert()
        .success();
    let html = fs::read_to_string(out_dir.join("c.html")).unwrap();
    assert_eq!(curves(&html, "beta").len(), 1);
    assert!(html.contains("b (did not start: no curve)"));
    assert_eq!(row(&html, "outcome"), ["completed", "not_started"]);
    assert_eq!(listing(&out_dir), ["c.html"]);
}
