//! The docs document what the tool does: every config key, every output column and key.

mod common;

use std::fs;

use common::{diametral, read_json, workspace_root};
use diametral_cli::schema;
use diametral_cli::tables::TRAJECTORY_COLUMNS;

fn doc(name: &str) -> String {
    fs::read_to_string(workspace_root().join("docs").join(name)).unwrap()
}

const BEGIN: &str = "<!-- BEGIN generated key table `";
const END: &str = "<!-- END generated key table -->";

/// `docs/config.md` with every generated key table replaced by the library's current one.
fn regenerated(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(BEGIN) {
        let (before, from) = rest.split_at(at);
        out.push_str(before);
        let header_end = from.find("-->").expect("generated block header ends") + 3;
        let section = &from[BEGIN.len()..from.find("`:").expect("section name")];
        out.push_str(&from[..header_end]);
        out.push('\n');
        out.push_str(&schema::markdown_table(section));
        let end = from.find(END).expect("generated block has its END marker");
        rest = &from[end..];
    }
    out.push_str(rest);
    out
}

/// The key tables of docs/config.md are the library's key table, verbatim: regenerate
/// them with `DIAMETRAL_BLESS=1 cargo test -p diametral-cli --test docs`.
#[test]
fn config_doc_key_tables_are_generated_and_fresh() {
    let path = workspace_root().join("docs").join("config.md");
    let text = doc("config.md");
    let fresh = regenerated(&text);
    if std::env::var_os("DIAMETRAL_BLESS").is_some() {
        fs::write(&path, &fresh).unwrap();
        return;
    }
    assert!(
        text == fresh,
        "docs/config.md is stale: run `DIAMETRAL_BLESS=1 cargo test -p diametral-cli --test docs`"
    );
    // Every key has its row, every table its heading.
    for spec in schema::KEYS {
        assert!(
            text.lines()
                .any(|l| l.starts_with(&format!("| `{}` |", spec.path))),
            "docs/config.md has no table row for `{}`",
            spec.path
        );
    }
    for section in schema::SECTIONS {
        assert!(
            text.contains(&format!("## `[{}]`", section.path)),
            "{}",
            section.path
        );
        assert!(
            text.contains(&format!("{BEGIN}{}`", section.path)),
            "no generated table for {}",
            section.path
        );
    }
}

/// No key is documented as unused or as a later feature: every key of the table changes
/// a result (the library's `every_result_key_changes_the_evaluation` test proves it) or is
/// marked output-only. Checked in the key table itself, the generated docs, `show-config`,
/// the prose of docs/*.md and the READMEs, and the comments of the example configs.
#[test]
fn no_doc_calls_a_used_key_unused_or_later() {
    const STALE: &[&str] = &[
        "not used",
        "unused",
        "later feature",
        "reserved for",
        "recorded, but",
        "is ignored",
        "treats legs as massless in everything",
    ];
    let show = diametral()
        .args(["show-config", "--preset", "paper-sim1"])
        .output()
        .unwrap();
    let show = String::from_utf8(show.stdout).unwrap();
    let mut texts: Vec<(String, String)> = schema::KEYS
        .iter()
        .map(|k| (k.path.to_string(), format!("{} {}", k.meaning, k.range())))
        .collect();
    for name in [
        "config.md",
        "output.md",
        "model.md",
        "forces.md",
        "performance.md",
    ] {
        texts.push((format!("docs/{name}"), doc(name)));
    }
    let root = workspace_root();
    for readme in ["README.md", "crates/diametral-py/README.md"] {
        texts.push((
            readme.into(),
            fs::read_to_string(root.join(readme)).unwrap(),
        ));
    }
    // The example configs carry show-config's key comments: they must be today's.
    let mut examples: Vec<_> = fs::read_dir(root.join("docs/examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    examples.sort();
    assert!(
        !examples.is_empty(),
        "docs/examples holds the example configs"
    );
    for p in examples {
        texts.push((p.display().to_string(), fs::read_to_string(&p).unwrap()));
    }
    texts.push(("show-config".into(), show));
    for (what, text) in texts {
        let lower = text.to_lowercase();
        for word in STALE {
            assert!(!lower.contains(word), "{what} says `{word}`");
        }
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
