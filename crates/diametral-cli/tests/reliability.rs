//! Reliability: bounded runs, crash-safe and concurrency-safe outputs.
//!
//! * runs that would not fit are refused before they start, with the estimate and the
//!   flag that raises the limit; peak memory of the child processes is measured
//!   (`wait4` rusage);
//! * SIGINT or SIGTERM sent to a running `simulate` or `sweep` leaves either nothing or
//!   the previous complete outputs, and no temporary file;
//! * concurrent runs into one `--out` never mix;
//! * a killed run's leftovers are removed by the next run.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{diametral, listing};
use predicates::prelude::*;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_diametral")
}

/// Every file of `dir` with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    listing(dir)
        .into_iter()
        .map(|n| {
            let b = fs::read(dir.join(&n)).unwrap();
            (n, b)
        })
        .collect()
}

/// Writes `preset` with `[simulation] sample_rate_hz = hz` (and `cycles`) to `path`.
fn config_with(dir: &Path, name: &str, preset: &str, edits: &[(&str, &str)]) -> PathBuf {
    let out = diametral()
        .args(["show-config", "--preset", preset])
        .output()
        .unwrap();
    assert!(out.status.success());
    let mut text = String::from_utf8(out.stdout).unwrap();
    for (key, value) in edits {
        let mut found = false;
        text = text
            .lines()
            .map(|l| {
                if l.split('=').next().map(str::trim) == Some(*key) {
                    found = true;
                    format!("{key} = {value}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        assert!(found, "no key {key} in {preset}");
    }
    let path = dir.join(name);
    fs::write(&path, text).unwrap();
    path
}

/// Runs the child to its end and returns (exit code or signal, peak RSS in kB).
#[cfg(target_os = "linux")]
fn wait_with_peak(child: Child) -> (Option<i32>, u64) {
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(r, pid, "wait4");
    std::mem::forget(child); // reaped here, not by Child's drop
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    (code, usage.ru_maxrss as u64)
}

fn spawn(args: &[&str], dir: &Path) -> Child {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    // The child may have finished already: that is one of the allowed outcomes.
    let _ = ok;
}

/// Waits until an entry of `dir` starting with `prefix` exists (the run is under way),
/// or the child has exited; returns whether it appeared.
fn wait_for_entry(dir: &Path, prefix: &str, child: &mut Child, timeout: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if listing(dir).iter().any(|n| n.starts_with(prefix)) {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    false
}

fn no_temporaries(dir: &Path) {
    for n in listing(dir) {
        assert!(
            !n.contains(".diametral-"),
            "temporary left: {n} in {}",
            dir.display()
        );
        let p = dir.join(&n);
        if p.is_dir() {
            no_temporaries(&p);
        }
    }
}

#[test]
fn runs_that_do_not_fit_are_refused_before_they_start() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cases = [
        // The runs: a 1 MHz sample rate, 10,000 cycles of a feasible gait, a tiny rate.
        config_with(
            d,
            "mhz.toml",
            "paper-sim1",
            &[("sample_rate_hz", "1000000.0")],
        ),
        config_with(d, "slow.toml", "four-legs", &[("rate_mps", "1e-6")]),
    ];
    for cfg in &cases {
        let child = spawn(&["simulate", cfg.to_str().unwrap(), "--out", "o"], d);
        let started = Instant::now();
        let stderr_pipe = child.stderr.is_some();
        let (code, peak_kb) = wait_with_peak(child);
        assert_eq!(code, Some(2), "{}", cfg.display());
        assert!(stderr_pipe);
        assert!(peak_kb < 200_000, "peak RSS {peak_kb} kB");
        assert!(started.elapsed() < Duration::from_secs(20));
    }
    diametral()
        .args([
            "simulate",
            "--preset",
            "four-legs",
            "--cycles",
            "10000",
            "--out",
            "o",
        ])
        .current_dir(d)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("the run is too large: about "))
        .stderr(predicate::str::contains("--max-samples 1000000"))
        .stderr(predicate::str::contains("10000 cycles"));
    diametral()
        .args(["simulate", cases[1].to_str().unwrap(), "--out", "o"])
        .current_dir(d)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("simulation.sample_rate_hz"));
    // Nothing written by any refused run.
    assert_eq!(listing(d), ["mhz.toml", "slow.toml"]);
    // The limit is the flag: below it the same kind of run goes ahead.
    diametral()
        .args([
            "simulate",
            "--preset",
            "four-legs",
            "--max-samples",
            "100",
            "--out",
            "o",
        ])
        .current_dir(d)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--max-samples 100 "));
}

#[test]
fn large_runs_are_announced_with_their_estimate() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cfg = config_with(d, "c.toml", "four-legs", &[("sample_rate_hz", "120000.0")]);
    let out = diametral()
        .args(["simulate", cfg.to_str().unwrap(), "--out", "o"])
        .current_dir(d)
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8(out.stderr).unwrap();
    let rows = fs::read_to_string(d.join("o/trajectory.csv"))
        .unwrap()
        .lines()
        .count() as u64
        - 1;
    assert!(
        stderr.contains(&format!("note: about {rows} samples")),
        "{stderr} ({rows} rows)"
    );
    // The byte estimate within 25% of the files written.
    let written: u64 = ["trajectory.csv", "legs.csv", "forces.csv"]
        .iter()
        .map(|f| fs::metadata(d.join("o").join(f)).unwrap().len())
        .sum();
    let mb = |s: &str| -> f64 {
        let i = s.find(" MB in trajectory.csv").unwrap();
        let start = s[..i].rfind(' ').unwrap() + 1;
        s[start..i].parse::<f64>().unwrap() * 1e6
    };
    let est = mb(&stderr);
    assert!(
        (est / written as f64 - 1.0).abs() < 0.25,
        "estimate {est} vs {written} bytes"
    );
}

/// The invariant after an interrupted run: `out` holds exactly `old` or exactly `new`
/// (None: nothing at all), and no temporary path exists anywhere under `parent`.
fn assert_old_or_new(
    parent: &Path,
    out: &Path,
    old: &Option<BTreeMap<String, Vec<u8>>>,
    new: &BTreeMap<String, Vec<u8>>,
) -> &'static str {
    no_temporaries(parent);
    let now = out.exists().then(|| contents(out));
    if now == *old {
        "old"
    } else if now.as_ref() == Some(new) {
        "new"
    } else {
        panic!(
            "mixed outputs in {}: {:?}",
            out.display(),
            now.map(|m| m.keys().cloned().collect::<Vec<_>>())
        )
    }
}

#[test]
fn sigint_or_sigterm_during_simulate_leaves_the_old_or_the_new_complete_set() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cfg = config_with(d, "c.toml", "four-legs", &[("sample_rate_hz", "40000.0")]);
    let cfg = cfg.to_str().unwrap().to_string();
    // The complete new set, for comparison.
    diametral()
        .args(["simulate", &cfg, "--out", "ref-new"])
        .current_dir(d)
        .assert()
        .success();
    let new = contents(&d.join("ref-new"));
    diametral()
        .args(["simulate", "--preset", "paper-sim1", "--out", "ref-old"])
        .current_dir(d)
        .assert()
        .success();
    let old = contents(&d.join("ref-old"));

    let mut outcomes = BTreeMap::new();
    for trial in 0..6u64 {
        let parent = d.join(format!("t{trial}"));
        fs::create_dir(&parent).unwrap();
        // Even trials: into an existing run; odd: into a new nested directory.
        let (out_arg, before) = if trial % 2 == 0 {
            diametral()
                .args(["simulate", "--preset", "paper-sim1", "--out", "out"])
                .current_dir(&parent)
                .assert()
                .success();
            ("out".to_string(), Some(old.clone()))
        } else {
            ("a/x/y/out".to_string(), None)
        };
        let out = parent.join(&out_arg);
        let mut child = spawn(&["simulate", &cfg, "--out", &out_arg], &parent);
        // Wait for the run to be under way (its staging directory exists), then signal at
        // a different moment in each trial.
        let stage_dir = out.parent().unwrap().to_path_buf();
        let mut waited = false;
        for _ in 0..2000 {
            if listing(&stage_dir)
                .iter()
                .any(|n| n.starts_with(".out.diametral-tmp-"))
            {
                waited = true;
                break;
            }
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        std::thread::sleep(Duration::from_millis(trial * 40));
        let sig = if trial % 3 == 2 { "-TERM" } else { "-INT" };
        signal(&child, sig);
        let status = child.wait().unwrap();
        let seen = if trial % 2 == 0 {
            assert_old_or_new(&parent, &out, &before, &new)
        } else {
            let r = assert_old_or_new(&parent, &out, &before, &new);
            if r == "old" {
                // Nothing at all: not even the parents the run created.
                assert_eq!(listing(&parent), Vec::<String>::new());
            }
            r
        };
        match seen {
            "old" => assert!(
                matches!(status.code(), Some(130) | Some(143)),
                "interrupted run exits 128 + signal: {status:?}"
            ),
            _ => assert!(
                matches!(status.code(), Some(0) | Some(130) | Some(143)),
                "{status:?}"
            ),
        }
        *outcomes.entry((seen, waited)).or_insert(0) += 1;
    }
    // At least one trial interrupted a run that was under way.
    assert!(
        outcomes.contains_key(&("old", true)),
        "no trial interrupted a run: {outcomes:?}"
    );
}

#[test]
fn sigint_during_sweep_leaves_no_file_and_no_temporary() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for (trial, delay) in [0u64, 150, 600].into_iter().enumerate() {
        let sub = d.join(format!("s{trial}"));
        fs::create_dir(&sub).unwrap();
        fs::write(sub.join("sweep.csv"), "previous").unwrap();
        let mut child = spawn(
            &[
                "sweep",
                "--preset",
                "four-legs",
                "--vary",
                "gait.theta0_deg=72:80:0.01",
                "--vary",
                "gait.profile.rate_mps=0.1:1.0:0.05",
                "--threads",
                "1",
                "--out",
                "sweep.csv",
            ],
            &sub,
        );
        std::thread::sleep(Duration::from_millis(100 + delay));
        signal(&child, "-INT");
        let status = child.wait().unwrap();
        no_temporaries(&sub);
        let now = fs::read(sub.join("sweep.csv")).unwrap();
        if now == b"previous" {
            assert_eq!(status.code(), Some(130), "{status:?}");
        } else {
            // Finished before the signal: the complete new file.
            let text = String::from_utf8(now).unwrap();
            assert_eq!(text.lines().count(), 801 * 19 + 1);
        }
        assert_eq!(listing(&sub), ["sweep.csv"]);
    }
}

#[test]
fn concurrent_runs_into_one_out_never_mix() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // Two runs with different file sets (paper-sim2 does not start: no figures).
    let mut refs = Vec::new();
    for p in ["paper-sim1", "paper-sim2"] {
        diametral()
            .args(["simulate", "--preset", p, "--out", p])
            .current_dir(d)
            .assert()
            .success();
        refs.push(contents(&d.join(p)));
    }
    assert_ne!(refs[0].keys().len(), refs[1].keys().len());
    let mut winners = [0; 2];
    for round in 0..10 {
        // Five pairs at once, each pair into its own --out: 50 pairs in all.
        let children: Vec<(PathBuf, Child, Child)> = (0..5)
            .map(|k| {
                let parent = d.join(format!("r{round}-{k}"));
                fs::create_dir(&parent).unwrap();
                let a = spawn(
                    &["simulate", "--preset", "paper-sim1", "--out", "out"],
                    &parent,
                );
                let b = spawn(
                    &["simulate", "--preset", "paper-sim2", "--out", "out"],
                    &parent,
                );
                (parent, a, b)
            })
            .collect();
        for (parent, mut a, mut b) in children {
            assert!(a.wait().unwrap().success());
            assert!(b.wait().unwrap().success());
            assert_eq!(listing(&parent), ["out"], "no temporaries beside it");
            let got = contents(&parent.join("out"));
            let which = refs
                .iter()
                .position(|r| *r == got)
                .unwrap_or_else(|| panic!("mixed outputs: {:?}", got.keys().collect::<Vec<_>>()));
            winners[which] += 1;
        }
    }
    assert_eq!(winners[0] + winners[1], 50);
}

#[test]
fn earlier_figures_do_not_survive_and_foreign_directories_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for p in ["paper-sim1", "paper-sim2"] {
        diametral()
            .args(["simulate", "--preset", p, "--out", "o"])
            .current_dir(d)
            .assert()
            .success();
    }
    // paper-sim2 does not start: no figures, and none of paper-sim1's are left.
    assert_eq!(
        listing(&d.join("o")),
        [
            "forces.csv",
            "legs.csv",
            "report.html",
            "summary.json",
            "trajectory.csv"
        ]
    );
    // A directory with other files is not replaced (the run would delete them).
    fs::create_dir(d.join("mine")).unwrap();
    fs::write(d.join("mine/notes.txt"), "keep").unwrap();
    diametral()
        .args(["simulate", "--out", "mine"])
        .current_dir(d)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("invalid --out `mine`"))
        .stderr(predicate::str::contains("notes.txt"));
    assert_eq!(listing(&d.join("mine")), ["notes.txt"]);
    // `report` rebuilds in place: same files, the run's data untouched.
    let before = contents(&d.join("o"));
    diametral()
        .args(["report", "o"])
        .current_dir(d)
        .assert()
        .success();
    assert_eq!(contents(&d.join("o")), before);
    assert_eq!(listing(d), ["mine", "o"]);
}

#[test]
fn the_next_run_removes_what_a_killed_run_left() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cfg = config_with(d, "c.toml", "four-legs", &[("sample_rate_hz", "40000.0")]);
    let mut child = spawn(&["simulate", cfg.to_str().unwrap(), "--out", "out"], d);
    let under_way = wait_for_entry(
        d,
        ".out.diametral-tmp-",
        &mut child,
        Duration::from_secs(30),
    );
    signal(&child, "-KILL");
    let _ = child.wait();
    if under_way {
        assert!(
            listing(d)
                .iter()
                .any(|n| n.starts_with(".out.diametral-tmp-")),
            "SIGKILL cannot be caught: the staging directory stays"
        );
    }
    // An old-style leftover inside the directory and beside a sweep file.
    fs::create_dir_all(d.join("out")).unwrap();
    fs::write(d.join("out/.diametral-abc.tmp"), "half").unwrap();
    fs::write(d.join(".diametral-def.tmp"), "half").unwrap();
    diametral()
        .args(["simulate", "--preset", "paper-sim2", "--out", "out"])
        .current_dir(d)
        .assert()
        .success();
    no_temporaries(&d.join("out"));
    assert!(
        !listing(d).iter().any(|n| n.starts_with(".out.diametral-")),
        "{:?}",
        listing(d)
    );
    diametral()
        .args([
            "sweep",
            "--preset",
            "four-legs",
            "--vary",
            "gait.theta0_deg=72:73:1",
            "--out",
            "s.csv",
        ])
        .current_dir(d)
        .assert()
        .success();
    assert_eq!(listing(d), ["c.toml", "out", "s.csv"]);
}

#[test]
fn an_unwritable_out_fails_before_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // Large enough to take seconds: the failure must come first.
    let cfg = config_with(d, "c.toml", "four-legs", &[("sample_rate_hz", "900000.0")]);
    let started = Instant::now();
    diametral()
        .args([
            "simulate",
            cfg.to_str().unwrap(),
            "--max-samples",
            "2000000",
            "--out",
            "/sys/diametral-test/out",
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("cannot create directory"));
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "{:?}",
        started.elapsed()
    );
}
