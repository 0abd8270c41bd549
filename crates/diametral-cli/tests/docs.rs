//! The docs document what the tool does: every config key, every output column and key.

mod common;

use std::fs;

use common::{diametral, read_json, workspace_root};
use diametral_cli::schema;
use diametral_cli::tables::TRAJECTORY_COLUMNS;

fn doc(name: &str) -> String {
    fs::read_to_string(workspace_root().join("docs").join(name)).unwrap()
}

#[test]
fn config_doc_lists_every_key_with_its_default_and_range() {
    let text = doc("config.md");
    for spec in schema::KEYS {
        let row = text
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", spec.path)))
            .unwrap_or_else(|| panic!("docs/config.md has no table row for `{}`", spec.path));
        assert!(
            row.contains(&format!("| {} |", spec.unit)),
            "{}: unit {}: {row}",
            spec.path,
            spec.unit
        );
        let default = spec.default.split(' ').next().unwrap().trim_matches('"');
        assert!(
            row.contains(default),
            "{}: default {}: {row}",
            spec.path,
            spec.default
        );
    }
    for section in schema::SECTIONS {
        assert!(
            text.contains(&format!("## `[{}]`", section.path)),
            "{}",
            section.path
        );
    }
}

#[test]
fn config_doc_examples_are_valid() {
    let text = doc("config.md");
    let tmp = tempfile::tempdir().unwrap();
    let mut n = 0;
    for block in text.split("```toml\n").skip(1) {
        let body = block.split("```").next().unwrap();
        if !body.starts_with("[robot]") {
            continue; // a profile fragment
        }
        n += 1;
        let path = tmp.path().join(format!("example{n}.toml"));
        fs::write(&path, body).unwrap();
        diametral().arg("check").arg(&path).assert().success();
    }
    assert_eq!(n, 2, "both full examples were checked");
}

#[test]
fn output_doc_lists_every_column_and_key() {
    let text = doc("output.md");
    for col in TRAJECTORY_COLUMNS {
        assert!(
            text.contains(&format!("| `{col}` |")),
            "trajectory column {col}"
        );
    }
    for col in ["leg1_m", "legN_m", "leg1_rate_mps", "legN_rate_mps"] {
        assert!(text.contains(&format!("`{col}`")), "legs column {col}");
    }
    // Every key a real summary has (outside the config, documented in config.md) is documented.
    let tmp = tempfile::tempdir().unwrap();
    diametral()
        .args([
            "simulate",
            "--preset",
            "four-legs",
            "--cycles",
            "1",
            "--out",
        ])
        .arg(tmp.path())
        .assert()
        .success();
    let s = read_json(&tmp.path().join("summary.json"));
    let mut keys = Vec::new();
    for (k, v) in s.as_object().unwrap() {
        keys.push(k.clone());
        if k == "config" {
            continue;
        }
        let children = match v {
            serde_json::Value::Object(o) => Some(o),
            serde_json::Value::Array(a) => a.first().and_then(|x| x.as_object()),
            _ => None,
        };
        keys.extend(children.into_iter().flat_map(|o| o.keys().cloned()));
    }
    for k in keys {
        assert!(
            text.contains(&format!("| `{k}` |")),
            "summary key {k} is not in docs/output.md"
        );
    }
}
