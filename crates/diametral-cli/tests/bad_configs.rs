//! The bad-config corpus: every file in tests/bad/ must be rejected with exit code 2, one
//! stderr line naming the expected field, no panic, and no output files.

mod common;

use std::collections::BTreeSet;

use common::{diametral, listing, tests_dir};

/// (file, expected substring) from tests/bad/EXPECTED.tsv.
fn table() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(tests_dir().join("bad/EXPECTED.tsv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (file, expected) = l
                .split_once('\t')
                .unwrap_or_else(|| panic!("bad table line {l:?}"));
            (file.to_string(), expected.to_string())
        })
        .collect()
}

#[test]
fn table_and_directory_agree_and_corpus_is_large_enough() {
    let listed: BTreeSet<String> = table().into_iter().map(|(f, _)| f).collect();
    let on_disk: BTreeSet<String> = listing(&tests_dir().join("bad"))
        .into_iter()
        .filter(|n| n.ends_with(".toml"))
        .collect();
    assert_eq!(listed, on_disk);
    assert!(listed.len() >= 25, "only {} bad configs", listed.len());
}

fn assert_rejected(args: &[&str], file: &str, expected: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let path = tests_dir().join("bad").join(file);
    let output = diametral()
        .args(args)
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let ctx = format!("{} {file}: stderr = {stderr:?}", args.join(" "));
    assert_eq!(output.status.code(), Some(2), "{ctx}");
    assert!(stderr.contains(expected), "expected {expected:?} in {ctx}");
    assert!(!stderr.contains("panicked"), "{ctx}");
    assert_eq!(
        stderr.lines().filter(|l| !l.trim().is_empty()).count(),
        1,
        "one message: {ctx}"
    );
    assert!(stderr.starts_with("error: "), "{ctx}");
    assert!(output.stdout.is_empty(), "{ctx}");
    assert!(!out.exists(), "{ctx}: --out was created");
    assert_eq!(listing(tmp.path()), Vec::<String>::new(), "{ctx}");
}

#[test]
fn simulate_rejects_every_bad_config() {
    for (file, expected) in table() {
        assert_rejected(&["simulate"], &file, &expected);
    }
}

#[test]
fn simulate_into_an_existing_directory_leaves_it_empty() {
    for (file, expected) in table().into_iter().take(8) {
        let tmp = tempfile::tempdir().unwrap();
        let output = diametral()
            .arg("simulate")
            .arg(tests_dir().join("bad").join(&file))
            .arg("--out")
            .arg(tmp.path())
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{file}");
        assert!(
            String::from_utf8_lossy(&output.stderr).contains(&expected),
            "{file}"
        );
        assert_eq!(listing(tmp.path()), Vec::<String>::new(), "{file}");
    }
}

#[test]
fn check_and_show_config_reject_every_bad_config() {
    for (file, expected) in table() {
        for cmd in ["check", "show-config"] {
            let output = diametral()
                .arg(cmd)
                .arg(tests_dir().join("bad").join(&file))
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&output.stderr);
            assert_eq!(output.status.code(), Some(2), "{cmd} {file}: {stderr}");
            assert!(stderr.contains(&expected), "{cmd} {file}: {stderr}");
            assert!(!stderr.contains("panicked"), "{cmd} {file}: {stderr}");
            assert!(output.stdout.is_empty(), "{cmd} {file}");
        }
    }
}

#[test]
fn syntax_errors_report_line_and_column() {
    for (file, _) in table()
        .iter()
        .filter(|(f, _)| f.starts_with("malformed_") || f == "duplicate_key.toml")
    {
        let output = diametral()
            .arg("check")
            .arg(tests_dir().join("bad").join(file))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            stderr.contains(", line ") && stderr.contains(", column "),
            "{file}: {stderr}"
        );
    }
}

#[test]
fn design_and_sweep_reject_every_bad_config() {
    for (file, expected) in table() {
        let path = tests_dir().join("bad").join(&file);
        let commands: [&[&str]; 3] = [
            &["design", "limits"],
            &["design", "periodic"],
            &["sweep", "--vary", "gait.theta0_deg=70:72:1"],
        ];
        for args in commands {
            let tmp = tempfile::tempdir().unwrap();
            let output = diametral()
                .args(args)
                .arg(&path)
                .current_dir(tmp.path())
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&output.stderr);
            let ctx = format!("{} {file}: stderr = {stderr:?}", args.join(" "));
            assert_eq!(output.status.code(), Some(2), "{ctx}");
            assert!(stderr.contains(&expected), "expected {expected:?} in {ctx}");
            assert_eq!(stderr.lines().count(), 1, "{ctx}");
            assert!(output.stdout.is_empty(), "{ctx}");
            assert_eq!(listing(tmp.path()), Vec::<String>::new(), "{ctx}");
        }
    }
}
