//! Fuzzing the config loader and a 1-cycle run (a proptest over mutated TOML; cargo-fuzz
//! needs a nightly toolchain and sanitizers this project does not depend on).
//!
//! Each case starts from a real config (every preset's `show-config` text and every
//! example), applies 1 to 4 mutations (a value replaced by an extreme or ill-typed one, a
//! key removed, an unknown key added, the text truncated or a byte inserted), and runs
//! `check` and `simulate --cycles 1 --max-samples 20000` in-process on it, as the binary
//! does. It asserts:
//!
//! * no panic;
//! * the outcome is success (exit 0) or invalid input (exit 2): nothing else is possible
//!   when the output directory is writable;
//! * invalid input writes nothing and its message is one line;
//! * no non-finite number in any output: none in the printed text, `trajectory.csv` or
//!   `legs.csv`; in `forces.csv` only the friction ratios may be infinite (documented: the
//!   ratio needed where the normal force is <= 0), never NaN; `summary.json` parses.
//!   (Error messages may quote a non-finite value of the input.)
//!
//! Cases: `DIAMETRAL_FUZZ_CASES` (default 48, for CI) with seed `DIAMETRAL_FUZZ_SEED`
//! (default 0: the CI runs the same cases each time); a case without a result in 60 s
//! fails as a hang. The README states a long run and what it found.

use std::fs;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use diametral_cli::cli::{Command, ConfigArgs, ConfigSource, SimulateArgs};
use diametral_cli::commands;
use diametral_cli::error::{EXIT_INVALID_INPUT, EXIT_OK, exit_code};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestRng, TestRunner};

/// The configs mutations start from.
fn bases() -> Vec<String> {
    let mut v = Vec::new();
    for p in diametral_cli::presets::PRESETS {
        let cmd = Command::ShowConfig(ConfigArgs {
            source: ConfigSource {
                config: None,
                preset: Some(p.name.to_string()),
            },
        });
        v.push(commands::run(&cmd).unwrap());
    }
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples");
    let mut names: Vec<_> = fs::read_dir(examples)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    for p in names {
        v.push(fs::read_to_string(p).unwrap());
    }
    v
}

/// Dotted paths of every leaf value and every table of `t`.
fn paths(t: &toml::Table, prefix: &str, leaves: &mut Vec<String>, tables: &mut Vec<String>) {
    for (k, v) in t {
        let p = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) => {
                tables.push(p.clone());
                paths(sub, &p, leaves, tables);
            }
            _ => leaves.push(p),
        }
    }
}

fn table_at<'a>(t: &'a mut toml::Table, path: &str) -> Option<&'a mut toml::Table> {
    let mut cur = t;
    if path.is_empty() {
        return Some(cur);
    }
    for part in path.split('.') {
        cur = cur.get_mut(part)?.as_table_mut()?;
    }
    Some(cur)
}

fn split_last(path: &str) -> (&str, &str) {
    match path.rfind('.') {
        Some(i) => (&path[..i], &path[i + 1..]),
        None => ("", path),
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Set(usize, toml::Value),
    Remove(usize),
    AddUnknown(usize, String),
    Truncate(f64),
    InsertByte(f64, u8),
}

fn value() -> impl Strategy<Value = toml::Value> {
    let special = prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(1e-320),
        Just(f64::MIN_POSITIVE),
        Just(1e-6),
        Just(1e-12),
        Just(89.95),
        Just(90.0),
        Just(90.0000001),
        Just(1e155),
        Just(1e300),
        Just(-1e300),
        Just(f64::MAX),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.5),
        Just(2.0),
        Just(1e6),
    ];
    prop_oneof![
        4 => special.prop_map(toml::Value::Float),
        2 => any::<f64>().prop_map(toml::Value::Float),
        2 => (-1.0e4f64..1.0e4).prop_map(toml::Value::Float),
        2 => prop_oneof![
            Just(0i64),
            Just(-1),
            Just(1),
            Just(2),
            Just(1000),
            Just(1001),
            Just(i64::from(u32::MAX) + 1),
            Just(i64::MAX),
            Just(i64::MIN)
        ]
        .prop_map(toml::Value::Integer),
        1 => "[a-z_]{0,12}".prop_map(toml::Value::String),
        1 => any::<bool>().prop_map(toml::Value::Boolean),
        1 => Just(toml::Value::Array(vec![])),
        1 => Just(toml::Value::Table(toml::Table::new())),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<usize>(), value()).prop_map(|(i, v)| Mutation::Set(i, v)),
        2 => any::<usize>().prop_map(Mutation::Remove),
        1 => (any::<usize>(), "[a-z]{1,8}").prop_map(|(i, k)| Mutation::AddUnknown(i, k)),
        1 => (0.0f64..1.0).prop_map(Mutation::Truncate),
        1 => (0.0f64..1.0, any::<u8>()).prop_map(|(p, b)| Mutation::InsertByte(p, b)),
    ]
}

fn apply(base: &str, muts: &[Mutation]) -> Vec<u8> {
    let mut table: toml::Table = base.parse().unwrap();
    let mut text_muts = Vec::new();
    for m in muts {
        let (mut leaves, mut tables) = (Vec::new(), vec![String::new()]);
        paths(&table, "", &mut leaves, &mut tables);
        match m {
            Mutation::Set(i, v) if !leaves.is_empty() => {
                let p = leaves[i % leaves.len()].clone();
                let (t, k) = split_last(&p);
                if let Some(t) = table_at(&mut table, t) {
                    t.insert(k.to_string(), v.clone());
                }
            }
            Mutation::Remove(i) if !leaves.is_empty() => {
                let p = leaves[i % leaves.len()].clone();
                let (t, k) = split_last(&p);
                if let Some(t) = table_at(&mut table, t) {
                    t.remove(k);
                }
            }
            Mutation::AddUnknown(i, k) => {
                let p = tables[i % tables.len()].clone();
                if let Some(t) = table_at(&mut table, &p) {
                    t.insert(k.clone(), toml::Value::Float(1.0));
                }
            }
            other => text_muts.push(other.clone()),
        }
    }
    let mut bytes = toml::to_string(&table).unwrap().into_bytes();
    for m in text_muts {
        match m {
            Mutation::Truncate(f) => {
                let n = (bytes.len() as f64 * f) as usize;
                bytes.truncate(n);
            }
            Mutation::InsertByte(f, b) => {
                let n = (bytes.len() as f64 * f) as usize;
                bytes.insert(n.min(bytes.len()), b);
            }
            _ => {}
        }
    }
    bytes
}

fn non_finite_word(text: &str) -> Option<&str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .find(|w| {
            let w = w.trim_start_matches(['+', '-']);
            w.eq_ignore_ascii_case("nan") || w.eq_ignore_ascii_case("inf")
        })
}

fn check_csv(path: &Path, infinite_ok: impl Fn(&str) -> bool) -> Result<(), String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
        for (j, field) in rec.iter().enumerate() {
            if let Ok(x) = field.parse::<f64>()
                && !x.is_finite()
                && !(x.is_infinite() && infinite_ok(&header[j]))
            {
                return Err(format!(
                    "{}: row {} column {} is {field}",
                    path.display(),
                    i + 1,
                    header[j]
                ));
            }
        }
    }
    Ok(())
}

/// Runs `command` as the binary would: returns the exit code and the stdout text or the
/// error message; a panic fails the case.
fn run(command: &Command) -> Result<(u8, String), String> {
    match catch_unwind(AssertUnwindSafe(|| commands::run(command))) {
        Err(p) => Err(format!(
            "panic: {}",
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
        Ok(Ok(text)) => Ok((EXIT_OK, text)),
        Ok(Err(e)) => Ok((exit_code(&e), format!("{e:#}"))),
    }
}

fn one_case(dir: &Path, text: &[u8]) -> Result<(), String> {
    let cfg = dir.join("c.toml");
    fs::write(&cfg, text).unwrap();
    let source = || ConfigSource {
        config: Some(cfg.clone()),
        preset: None,
    };
    let (code, out) = run(&Command::Check(ConfigArgs { source: source() }))?;
    let check_out = out.clone();
    let check_valid = match code {
        EXIT_OK => true,
        EXIT_INVALID_INPUT => false,
        c => return Err(format!("check exited {c}: {out}")),
    };
    if code == EXIT_INVALID_INPUT && out.contains('\n') {
        return Err(format!("multi-line error: {out}"));
    }
    // (An error message may quote the input's `nan`; a report may not print one.)
    if check_valid && let Some(w) = non_finite_word(&out) {
        return Err(format!("check printed `{w}`: {out}"));
    }
    let out_dir = dir.join("out");
    let (code, out) = run(&Command::Simulate(SimulateArgs {
        source: source(),
        cycles: Some(1),
        out: out_dir.clone(),
        forces: None,
        max_samples: 20_000,
        allow: Vec::new(),
    }))?;
    match code {
        EXIT_OK => {
            // (`--cycles 1` overrides an invalid `simulation.cycles` that `check` rejects.)
            if !check_valid && !check_out.contains("simulation.cycles") {
                return Err(format!(
                    "check rejected a config that simulate accepted: {check_out}"
                ));
            }
            if let Some(w) = non_finite_word(&out) {
                return Err(format!("simulate printed `{w}`: {out}"));
            }
            check_csv(&out_dir.join("trajectory.csv"), |_| false)?;
            check_csv(&out_dir.join("legs.csv"), |_| false)?;
            check_csv(&out_dir.join("forces.csv"), |c| c.contains("_mu_"))?;
            let s: serde_json::Value =
                serde_json::from_slice(&fs::read(out_dir.join("summary.json")).unwrap())
                    .map_err(|e| format!("summary.json: {e}"))?;
            if !s.is_object() {
                return Err("summary.json is not an object".into());
            }
            fs::remove_dir_all(&out_dir).unwrap();
        }
        EXIT_INVALID_INPUT => {
            if out.contains('\n') {
                return Err(format!("multi-line error: {out}"));
            }
            if out_dir.exists() {
                return Err(format!("invalid input wrote {}", out_dir.display()));
            }
            // A run refused for its size is valid input for `check`; anything else `check`
            // accepted must not be rejected by `simulate`.
            if check_valid && !out.contains("--max-samples") {
                return Err(format!("check accepted what simulate rejected: {out}"));
            }
        }
        c => return Err(format!("simulate exited {c}: {out}")),
    }
    let left: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "c.toml")
        .collect();
    if !left.is_empty() {
        return Err(format!("left behind: {left:?}"));
    }
    Ok(())
}

/// Runs one case on its own thread: a case without a result after `CASE_TIMEOUT` is a
/// failure (a hang), not a stuck test.
fn one_case_in_time(dir: &Path, text: &[u8]) -> Result<(), String> {
    let (tx, rx) = std::sync::mpsc::channel();
    let dir = dir.to_path_buf();
    let text = text.to_vec();
    std::thread::spawn(move || {
        let _ = tx.send(one_case(&dir, &text));
    });
    rx.recv_timeout(CASE_TIMEOUT).unwrap_or_else(|_| {
        Err(format!(
            "no result after {} s (a hang)",
            CASE_TIMEOUT.as_secs()
        ))
    })
}

const CASE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

#[test]
fn mutated_configs_never_panic_or_print_non_finite_numbers() {
    let env = |k: &str| std::env::var(k).ok().and_then(|s| s.parse::<u64>().ok());
    let cases = env("DIAMETRAL_FUZZ_CASES").unwrap_or(48);
    // Deterministic by default (the CI runs the same cases every time); set
    // DIAMETRAL_FUZZ_SEED for others.
    let seed = env("DIAMETRAL_FUZZ_SEED").unwrap_or(0);
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes);
    let mut runner = TestRunner::new_with_rng(PtConfig::default(), rng);
    let bases = bases();
    let strategy = (0..bases.len(), prop::collection::vec(mutation(), 1..5));
    let started = std::time::Instant::now();
    let mut failures: Vec<String> = Vec::new();
    for case in 0..cases {
        // A fresh directory per case: a hung case's thread keeps its own.
        let tmp = tempfile::tempdir().unwrap();
        let (b, muts) = strategy.new_tree(&mut runner).unwrap().current();
        let text = apply(&bases[b], &muts);
        if let Err(e) = one_case_in_time(tmp.path(), &text) {
            eprintln!(
                "fuzz case {case} (seed {seed}) failed: {e}\n--- config ---\n{}",
                String::from_utf8_lossy(&text)
            );
            failures.push(e.lines().next().unwrap_or("").chars().take(120).collect());
            if e.contains("a hang") {
                std::mem::forget(tmp);
            }
        }
    }
    eprintln!(
        "fuzz: {cases} cases (seed {seed}) in {:.1} s, {} failed",
        started.elapsed().as_secs_f64(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} failing cases: {failures:#?}",
        failures.len()
    );
}

#[test]
fn the_oracle_sees_non_finite_words() {
    assert_eq!(non_finite_word("margin NaN m"), Some("NaN"));
    assert_eq!(non_finite_word("speed -inf m/s"), Some("-inf"));
    assert_eq!(non_finite_word("infeasible: info, 1e-9"), None);
}
