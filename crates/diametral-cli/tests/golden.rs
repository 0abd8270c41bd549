//! Golden outputs: `simulate` and `sweep` re-run on the configs of `tests/golden/` must
//! reproduce the recorded outputs (captured before the library's restructuring): numbers
//! within 1e-9 relative (relative to the larger of the two values and, in a CSV, to the
//! column's largest magnitude), every other field exact (verdicts, statuses, check names,
//! headers, row counts). Numbers printed inside text (check details, reasons) are compared
//! to their printed precision. The tool version is ignored.
//!
//! Regenerate only for a documented correction (`tests/golden/regenerate.sh`), in its own
//! commit with the reason.

mod common;

use std::path::Path;

use common::{Csv, diametral, read_json, tests_dir};
use serde_json::Value;

const REL: f64 = 1e-9;

fn close(a: f64, b: f64, scale: f64) -> bool {
    a == b || (a - b).abs() <= REL * a.abs().max(b.abs()).max(scale) + 1e-300
}

/// Splits text into alternating non-number text and number tokens.
fn tokens(s: &str) -> Vec<(bool, String)> {
    let mut out: Vec<(bool, String)> = Vec::new();
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let start_num = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'+' || b[i] == b'.')
                && i + 1 < b.len()
                && b[i + 1].is_ascii_digit());
        if start_num {
            let mut j = i + 1;
            while j < b.len()
                && (b[j].is_ascii_digit()
                    || b[j] == b'.'
                    || ((b[j] == b'e' || b[j] == b'E')
                        && j + 1 < b.len()
                        && (b[j + 1].is_ascii_digit() || b[j + 1] == b'-')))
            {
                if b[j] == b'e' || b[j] == b'E' {
                    j += 1; // the exponent's sign or digit
                }
                j += 1;
            }
            out.push((true, s[i..j].to_string()));
            i = j;
        } else {
            let mut j = i + 1;
            while j < b.len() && !b[j].is_ascii_digit() && b[j] != b'-' && b[j] != b'+' {
                j += 1;
            }
            match out.last_mut() {
                Some((false, t)) => t.push_str(&s[i..j]),
                _ => out.push((false, s[i..j].to_string())),
            }
            i = j;
        }
    }
    out
}

/// Unit of the last printed digit of a decimal number token.
fn last_digit_unit(t: &str) -> f64 {
    let mant = t.split(['e', 'E']).next().unwrap();
    let exp: i32 = t
        .split(['e', 'E'])
        .nth(1)
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    let decimals = mant.split('.').nth(1).map_or(0, str::len) as i32;
    10f64.powi(exp - decimals)
}

fn same_text(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    let (ta, tb) = (tokens(a), tokens(b));
    ta.len() == tb.len()
        && ta.iter().zip(&tb).all(|((na, sa), (nb, sb))| {
            if na != nb {
                return false;
            }
            if !na {
                return sa == sb;
            }
            match (sa.parse::<f64>(), sb.parse::<f64>()) {
                (Ok(x), Ok(y)) => {
                    let unit = last_digit_unit(sa).max(last_digit_unit(sb));
                    (x - y).abs() <= 1.01 * unit || close(x, y, 0.0)
                }
                _ => sa == sb,
            }
        })
}

fn compare_json(path: &str, got: &Value, want: &Value, errs: &mut Vec<String>) {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            if !close(g, w, 1e-3) {
                errs.push(format!("{path}: {g} != {w}"));
            }
        }
        (Value::String(g), Value::String(w)) if path == "/source/path" => {
            // Where the config was read from: the file name only.
            let name = |s: &str| Path::new(s).file_name().map(|n| n.to_owned());
            if name(g) != name(w) {
                errs.push(format!("{path}: {g:?} != {w:?}"));
            }
        }
        (Value::String(g), Value::String(w)) => {
            if !same_text(g, w) {
                errs.push(format!("{path}: {g:?} != {w:?}"));
            }
        }
        (Value::Array(g), Value::Array(w)) => {
            if g.len() != w.len() {
                errs.push(format!("{path}: length {} != {}", g.len(), w.len()));
                return;
            }
            for (i, (a, b)) in g.iter().zip(w).enumerate() {
                compare_json(&format!("{path}[{i}]"), a, b, errs);
            }
        }
        (Value::Object(g), Value::Object(w)) => {
            let gk: Vec<_> = g.keys().collect();
            let wk: Vec<_> = w.keys().collect();
            if gk != wk {
                errs.push(format!("{path}: keys {gk:?} != {wk:?}"));
                return;
            }
            for (k, b) in w {
                if path.is_empty() && k == "tool" {
                    continue;
                }
                compare_json(&format!("{path}/{k}"), &g[k], b, errs);
            }
        }
        _ => {
            if got != want {
                errs.push(format!("{path}: {got} != {want}"));
            }
        }
    }
}

fn compare_csv(name: &str, got: &Path, want: &Path, errs: &mut Vec<String>) {
    let (g, w) = (Csv::read(got), Csv::read(want));
    if g.header != w.header {
        errs.push(format!("{name}: header {:?} != {:?}", g.header, w.header));
        return;
    }
    if g.rows.len() != w.rows.len() {
        errs.push(format!("{name}: {} rows != {}", g.rows.len(), w.rows.len()));
        return;
    }
    let scale: Vec<f64> = (0..w.header.len())
        .map(|c| {
            w.rows
                .iter()
                .filter_map(|r| r[c].parse::<f64>().ok())
                .fold(0.0_f64, |m, x| m.max(x.abs()))
        })
        .collect();
    for (i, (gr, wr)) in g.rows.iter().zip(&w.rows).enumerate() {
        for (c, (a, b)) in gr.iter().zip(wr).enumerate() {
            let ok = match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(x), Ok(y)) => close(x, y, scale[c]),
                _ => a == b,
            };
            if !ok && errs.len() < 40 {
                errs.push(format!(
                    "{name} row {} column {}: {a} != {b}",
                    i + 1,
                    w.header[c]
                ));
            }
        }
    }
}

fn golden() -> std::path::PathBuf {
    tests_dir().join("golden")
}

#[test]
fn simulate_reproduces_the_golden_outputs() {
    let mut cases: Vec<_> = std::fs::read_dir(golden())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("config.toml").is_file())
        .collect();
    cases.sort();
    assert!(cases.len() >= 10, "golden cases missing: {cases:?}");
    let mut errs = Vec::new();
    for case in &cases {
        let name = case.file_name().unwrap().to_string_lossy().into_owned();
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        diametral()
            .arg("simulate")
            .arg(case.join("config.toml"))
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let mut e = Vec::new();
        compare_json(
            "",
            &read_json(&out.join("summary.json")),
            &read_json(&case.join("summary.json")),
            &mut e,
        );
        for f in ["trajectory.csv", "legs.csv", "forces.csv"] {
            compare_csv(f, &out.join(f), &case.join(f), &mut e);
        }
        errs.extend(e.into_iter().map(|m| format!("{name}: {m}")));
    }
    assert!(
        errs.is_empty(),
        "{} differences:\n{}",
        errs.len(),
        errs.join("\n")
    );
}

#[test]
fn sweep_reproduces_the_golden_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep.csv");
    diametral()
        .args(["sweep", "--preset", "four-legs"])
        .args(["--vary", "gait.theta0_deg=72:80:2"])
        .args(["--vary", "gait.profile.rate_mps=0.1:0.3:0.05"])
        .args(["--threads", "2", "--out"])
        .arg(&out)
        .assert()
        .success();
    let mut errs = Vec::new();
    compare_csv(
        "sweep",
        &out,
        &golden().join("sweep-four-legs.csv"),
        &mut errs,
    );
    assert!(
        errs.is_empty(),
        "{} differences:\n{}",
        errs.len(),
        errs.join("\n")
    );
}

#[test]
fn the_comparison_can_fail() {
    // The oracle itself: a changed digit beyond 1e-9, a changed word, a changed printed digit.
    assert!(close(1.0, 1.0 + 5e-10, 0.0));
    assert!(!close(1.0, 1.0 + 5e-9, 0.0));
    assert!(same_text("margin 0.123456 m", "margin 0.123457 m"));
    assert!(!same_text("margin 0.123456 m", "margin 0.123458 m"));
    assert!(!same_text("phase2_energy failed", "normal_force failed"));
    let mut e = Vec::new();
    compare_json(
        "",
        &serde_json::json!({"ok": true, "x": 1.0}),
        &serde_json::json!({"ok": false, "x": 1.0}),
        &mut e,
    );
    assert_eq!(e.len(), 1);
}
