//! `design scheme1|scheme2|limits|periodic` and `sweep`: values against closed forms,
//! brute force and single `simulate` runs; bad flags.

mod common;

use std::fs;
use std::path::Path;

use common::{Csv, diametral, f, listing, read_json};
use serde_json::Value;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn json(args: &[&str]) -> Value {
    let out = diametral().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: {e}: {}", String::from_utf8_lossy(&out.stdout)))
}

/// Departures per unit r + r10 at theta0 [rad], computed here (docs/model.md).
fn departures(n: f64, t: f64) -> (f64, f64) {
    let phi = std::f64::consts::PI / n;
    (
        (1.0 + phi.cos()) / (2.0 * (phi + t).sin()) - t.sin(),
        1.0 - t.sin(),
    )
}

/// Minimiser of `obj` over (lo, 90] deg by brute force: a 1e-4 deg grid, then 1e-7 deg
/// around its best point.
fn brute_force(lo: f64, obj: impl Fn(f64) -> f64) -> f64 {
    let search = |a: f64, b: f64, h: f64| {
        let n = ((b - a) / h) as usize;
        (0..=n)
            .map(|i| (a + h * i as f64).min(90.0))
            .filter(|t| *t > lo)
            .min_by(|x, y| obj(*x).total_cmp(&obj(*y)))
            .unwrap()
    };
    let coarse = search(lo, 90.0, 1e-4);
    search(coarse - 2e-4, coarse + 2e-4, 1e-7)
}

#[test]
fn schemes_match_the_closed_form_and_brute_force_for_n_2_to_6() {
    for n in 2..=6 {
        let nf = f64::from(n);
        let lo = 90.0 - 90.0 / nf;
        let legs = n.to_string();
        // Scheme 1: theta0 = 180 - 180/N - asin(cos^2(90/N)).
        let s1 = json(&["design", "scheme1", "--legs", &legs, "--json"]);
        let closed = 180.0 - 180.0 / nf - ((90.0 / nf) * DEG).cos().powi(2).asin() / DEG;
        let t1 = f(&s1["theta0_deg"], "theta0");
        assert_eq!(s1["legs"], n);
        assert!((t1 - closed).abs() < 1e-9, "N = {n}: {t1} vs {closed}");
        let (q1, q2) = departures(nf, t1 * DEG);
        assert!((f(&s1["q_max1_m_per_m"], "q1") - q1).abs() < 1e-12);
        assert!((f(&s1["q_max2_m_per_m"], "q2") - q2).abs() < 1e-12);
        assert!((q1 - q2).abs() < 1e-12, "Scheme 1 balances the departures");
        let brute = brute_force(lo, |t| {
            let (a, b) = departures(nf, t * DEG);
            a.max(b)
        });
        assert!(
            (t1 - brute).abs() < 1e-5,
            "N = {n}: {t1} vs brute force {brute}"
        );
        assert!((f(&s1["numerical_theta0_deg"], "num") - closed).abs() < 1e-6);

        // Scheme 2: minimum of q1 + q2.
        let s2 = json(&["design", "scheme2", "--legs", &legs, "--json"]);
        let t2 = f(&s2["theta0_deg"], "theta0");
        let sum = |t: f64| {
            let (a, b) = departures(nf, t * DEG);
            a + b
        };
        let brute = brute_force(lo, sum);
        assert!(
            (t2 - brute).abs() < 1e-4,
            "N = {n}: {t2} vs brute force {brute}"
        );
        assert!(sum(t2) <= sum(brute) + 1e-13);
        let (q1, q2) = departures(nf, t2 * DEG);
        assert!((f(&s2["q_max1_m_per_m"], "q1") - q1).abs() < 1e-12);
        assert!((f(&s2["q_max2_m_per_m"], "q2") - q2).abs() < 1e-12);
        assert!((f(&s2["numerical_theta0_deg"], "num") - t2).abs() < 1e-4);
        if n == 3 {
            // The paper's Eqs. (8) and (14).
            assert_eq!(format!("{t1:.2}"), "71.41");
            assert_eq!(format!("{t2:.2}"), "68.08");
        }
    }
}

#[test]
fn scheme_text_output() {
    let out = diametral().args(["design", "scheme1"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("N = 3") && text.contains("71.4096 deg"),
        "{text}"
    );
}

/// `show-config` of a preset with some `key = value` lines replaced, written to `path`.
fn config_with(dir: &Path, name: &str, preset: &str, set: &[(&str, String)]) -> std::path::PathBuf {
    let out = diametral()
        .args(["show-config", "--preset", preset])
        .output()
        .unwrap();
    let mut text = String::from_utf8(out.stdout).unwrap();
    for (key, value) in set {
        let prefix = format!("\n{key} = ");
        let at = text.find(&prefix).unwrap_or_else(|| panic!("no {key}"));
        let end = at + 1 + text[at + 1..].find('\n').unwrap();
        text.replace_range(at..end, &format!("\n{key} = {value}"));
    }
    let path = dir.join(name);
    fs::write(&path, text).unwrap();
    path
}

/// Runs `simulate` on `config` and returns its summary.json.
fn simulate(config: &Path, out: &Path) -> Value {
    diametral()
        .arg("simulate")
        .arg(config)
        .arg("--out")
        .arg(out)
        .assert()
        .success();
    read_json(&out.join("summary.json"))
}

fn first_failed(s: &Value) -> Option<(String, f64)> {
    s["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["ok"] == false)
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                f(&c["margin"], "margin"),
            )
        })
}

#[test]
fn limits_are_bracketed_by_simulations() {
    let tmp = tempfile::tempdir().unwrap();
    // feasible-72: Phase II energy bounds the rate from below, friction from above.
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/feasible-72.toml");
    let example_text = fs::read_to_string(&example).unwrap();
    for preset in ["feasible-72"] {
        let lim = json(&["design", "limits", example.to_str().unwrap(), "--json"]);
        assert_eq!(lim["parameter"], "gait.profile.rate_mps");
        assert_eq!(lim["unit"], "m/s");
        assert_eq!(lim["feasible"], true);
        for (bound, inside, outside, check) in [
            ("lower", 1.0 + 2e-6, 1.0 - 2e-6, "phase2_energy"),
            ("upper", 1.0 - 2e-6, 1.0 + 2e-6, "friction"),
        ] {
            let value = f(&lim[bound]["value"], bound);
            assert_eq!(lim[bound]["check"], check, "{preset} {bound}");
            for (factor, feasible) in [(inside, true), (outside, false)] {
                let rate = value * factor;
                let name = format!("{preset}-{bound}-{factor}");
                let cfg = tmp.path().join(format!("{name}.toml"));
                fs::write(
                    &cfg,
                    example_text
                        .replace("\nrate_mps = 0.22\n", &format!("\nrate_mps = {rate:?}\n")),
                )
                .unwrap();
                let s = simulate(&cfg, &tmp.path().join(&name));
                assert_eq!(s["feasible"], feasible, "{preset} at rate {rate}");
                if !feasible {
                    assert_eq!(first_failed(&s).unwrap().0, check, "{preset} at {rate}");
                }
            }
        }
    }
    // four-legs has no feasible constant rate: below 0.1262 m/s Phase II stalls, above it
    // the touchdown needs the ground to pull at the rear contact.
    let four = json(&["design", "limits", "--preset", "four-legs", "--json"]);
    assert_eq!(four["feasible"], false);
    // paper-sim1 has no feasible rate: below 0.2508 m/s Phase II stalls, above it the
    // paper's particle forces need more friction than the 0.8 available.
    let sim1 = json(&["design", "limits", "--preset", "paper-sim1", "--json"]);
    assert_eq!(sim1["feasible"], false);
    // A design no rate rescues: a result, not an error.
    let none = json(&["design", "limits", "--preset", "paper-sim2", "--json"]);
    assert_eq!(none["feasible"], false);
    assert!(none["lower"].is_null() && none["upper"].is_null());
    assert!(none["reason"].as_str().unwrap().contains("leg_travel"));
}

#[test]
fn sweep_rows_equal_single_simulate_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let csv_path = tmp.path().join("grid.csv");
    diametral()
        .args([
            "sweep",
            "--preset",
            "paper-sim1",
            "--vary",
            "gait.theta0_deg=60:80:5",
            "--vary",
            "gait.profile.rate_mps=0.1:0.5:0.2",
            "--out",
        ])
        .arg(&csv_path)
        .assert()
        .success();
    let csv = Csv::read(&csv_path);
    assert_eq!(
        csv.header[..2],
        ["gait.theta0_deg", "gait.profile.rate_mps"]
    );
    assert_eq!(csv.rows.len(), 5 * 3);
    // Row order: the first key varies slowest; values are exact decimals.
    let theta: Vec<&str> = csv.rows.iter().map(|r| r[0].as_str()).collect();
    let rate: Vec<&str> = csv.rows.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(theta[..4], ["60", "60", "60", "65"]);
    assert_eq!(rate[..4], ["0.1", "0.3", "0.5", "0.1"]);
    let status = csv.col("status");
    assert_eq!(
        csv.rows[0][status], "invalid",
        "theta0 = 60 is outside (60, 90]"
    );
    assert!(csv.rows[0][csv.col("reason")].contains("gait.theta0_deg = 60 is invalid"));
    // One row of each kind: stalled, completed, not started.
    let pick = |s: &str| {
        csv.rows
            .iter()
            .find(|r| r[status] == s)
            .unwrap_or_else(|| panic!("no {s} row"))
            .clone()
    };
    for row in [pick("stalled"), pick("completed"), pick("not_started")] {
        let cell = |name: &str| row[csv.col(name)].clone();
        let cfg = config_with(
            tmp.path(),
            "one.toml",
            "paper-sim1",
            &[("theta0_deg", row[0].clone()), ("rate_mps", row[1].clone())],
        );
        let s = simulate(&cfg, &tmp.path().join(format!("run-{}-{}", row[0], row[1])));
        let ctx = format!("row {row:?}");
        assert_eq!(cell("feasible"), s["feasible"].to_string(), "{ctx}");
        assert_eq!(
            cell("status"),
            s["outcome"]["status"].as_str().unwrap(),
            "{ctx}"
        );
        match first_failed(&s) {
            Some((name, margin)) => {
                assert_eq!(cell("first_failed_check"), name, "{ctx}");
                assert_eq!(
                    cell("first_failed_margin").parse::<f64>().unwrap(),
                    margin,
                    "{ctx}"
                );
            }
            None => assert_eq!(cell("first_failed_check"), "", "{ctx}"),
        }
        let step = f(&s["geometry"]["step_length_m"], "step");
        assert_eq!(cell("step_length_m").parse::<f64>().unwrap(), step, "{ctx}");
        let c0 = &s["cycles"][0];
        match c0["phase2_end_s"].as_f64() {
            Some(end) => {
                let period = end - f(&c0["phase1_start_s"], "start");
                assert_eq!(cell("period_s").parse::<f64>().unwrap(), period, "{ctx}");
                assert_eq!(
                    cell("average_speed_mps").parse::<f64>().unwrap(),
                    step / period,
                    "{ctx}"
                );
            }
            None => {
                assert_eq!(cell("period_s"), "", "{ctx}");
                assert_eq!(cell("average_speed_mps"), "", "{ctx}");
            }
        }
        // The force columns are the run's peaks from the summary, equal to rounding: the
        // verdict refines only the brackets that can hold the worst value, the outputs every
        // bracket, and two brackets around one peak may give it to within an ulp.
        if let Some(forces) = s["forces"].as_object() {
            let peak = forces["run"]["all"]["max_actuator_force_n"]["value"].as_f64();
            let got = cell("peak_actuator_force_n").parse::<f64>().ok();
            assert_eq!(got.is_some(), peak.is_some(), "{ctx}");
            if let (Some(a), Some(b)) = (got, peak) {
                assert!((a - b).abs() <= 1e-12 * b.abs(), "{ctx}: {a} vs {b}");
            }
            let mu = forces["run"]["all"]["max_mu_required"]["value"].as_f64();
            let got = cell("max_mu_required").parse::<f64>().ok();
            assert_eq!(got.is_some(), mu.is_some(), "{ctx}");
            if let (Some(a), Some(b)) = (got, mu) {
                assert!((a - b).abs() <= 1e-12 * b.abs(), "{ctx}: {a} vs {b}");
            }
            let cot = forces["energy"]["cost_of_transport"].as_f64();
            assert_eq!(cell("cost_of_transport").parse::<f64>().ok(), cot, "{ctx}");
        } else {
            for col in [
                "peak_actuator_force_n",
                "max_mu_required",
                "cost_of_transport",
            ] {
                assert_eq!(cell(col), "", "{col}: the run did not start");
            }
        }
    }
}

#[test]
fn sweep_is_deterministic_across_thread_counts_and_writes_a_heatmap() {
    let tmp = tempfile::tempdir().unwrap();
    // Around feasible-72 (four-legs has no feasible constant rate: its touchdown needs the
    // ground to pull at the rear contact).
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/feasible-72.toml");
    let run = |name: &str, threads: &str| {
        let out = diametral()
            .arg("sweep")
            .arg(&example)
            .args([
                "--vary",
                "gait.theta0_deg=70:80:2",
                "--vary",
                "gait.profile.rate_mps=0.16:0.24:0.02",
                "--vary",
                "robot.legs=3:4:1",
                "--heatmap",
                "average_speed_mps",
                "--threads",
                threads,
                "--json",
                "--out",
                name,
            ])
            .current_dir(tmp.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<Value>(&out.stdout).unwrap()
    };
    let one = run("one.csv", "1");
    let two = run("two.csv", "2");
    assert_eq!(one["designs"], 6 * 5 * 2);
    assert_eq!(one["feasible"], two["feasible"]);
    assert!(one["feasible"].as_u64().unwrap() > 0);
    assert_eq!(
        fs::read(tmp.path().join("one.csv")).unwrap(),
        fs::read(tmp.path().join("two.csv")).unwrap()
    );
    assert_eq!(
        listing(tmp.path()),
        ["one.csv", "one.svg", "two.csv", "two.svg"]
    );
    let svg = fs::read_to_string(tmp.path().join("one.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
    assert!(svg.contains("gait.theta0_deg") && svg.contains("gait.profile.rate_mps"));
    assert!(
        svg.contains("robot.legs = 3"),
        "the third key is held at its first value"
    );
    // The outline of the feasible region: red cell edges.
    let outline = elements(&svg, "path", "outline");
    assert_eq!(outline.len(), 1, "no outline in the heatmap");
    assert_eq!(outline[0]["stroke"], "#D62728");
    assert!(outline[0]["d"].matches('M').count() >= 2);

    // An explicit --heatmap-out in another directory.
    diametral()
        .args([
            "sweep",
            "--preset",
            "four-legs",
            "--vary",
            "gait.theta0_deg=70:80:5",
            "--vary",
            "gait.r10_m=0.1:0.2:0.05",
            "--heatmap",
            "period_s",
            "--heatmap-out",
            "maps/period.svg",
            "--out",
            "grid.csv",
        ])
        .current_dir(tmp.path())
        .assert()
        .success();
    assert_eq!(listing(&tmp.path().join("maps")), ["period.svg"]);
}

/// The elements `<TAG class="CLASS" ...>` of `svg` (class first), each as its attribute map.
fn elements(svg: &str, tag: &str, class: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let open = format!("<{tag} ");
    let want = format!("class=\"{class}\"");
    svg.split(open.as_str())
        .skip(1)
        .map(|e| &e[..e.find('>').unwrap()])
        .filter(|e| e.starts_with(&want))
        .map(|e| {
            e.trim_end_matches('/')
                .split("\" ")
                .filter_map(|a| {
                    let (k, v) = a.trim().split_once("=\"")?;
                    Some((k.to_string(), v.trim_end_matches('"').to_string()))
                })
                .collect()
        })
        .collect()
}

#[test]
fn sweep_map_colours_every_design_with_a_value_and_names_each_first_failing_check() {
    let tmp = tempfile::tempdir().unwrap();
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/feasible-72.toml");
    // theta0 from 58 deg (invalid below 60 for N = 3) to 80 (leg travel fails): feasible,
    // invalid, not started, stalled and force failures in one map.
    diametral()
        .arg("sweep")
        .arg(&example)
        .args([
            "--vary",
            "gait.theta0_deg=58:80:2",
            "--vary",
            "gait.profile.rate_mps=0.15:0.30:0.01",
            "--heatmap",
            "average_speed_mps",
            "--out",
            "map.csv",
        ])
        .current_dir(tmp.path())
        .assert()
        .success();
    let csv = Csv::read(&tmp.path().join("map.csv"));
    let svg = fs::read_to_string(tmp.path().join("map.svg")).unwrap();
    let (cx, cy) = (csv.col("gait.theta0_deg"), csv.col("gait.profile.rate_mps"));
    let (cfeas, cstat, cfirst, cspeed) = (
        csv.col("feasible"),
        csv.col("status"),
        csv.col("first_failed_check"),
        csv.col("average_speed_mps"),
    );
    let key = |r: &Vec<String>| (r[cx].clone(), r[cy].clone());
    let by_key = |els: Vec<std::collections::BTreeMap<String, String>>| {
        els.into_iter()
            .map(|e| ((e["data-x"].clone(), e["data-y"].clone()), e))
            .collect::<std::collections::BTreeMap<_, _>>()
    };

    // Metric map: a coloured cell for exactly the designs with a finite value, carrying it.
    let with_value: Vec<&Vec<String>> = csv
        .rows
        .iter()
        .filter(|r| r[cspeed].parse::<f64>().is_ok_and(f64::is_finite))
        .collect();
    let coloured = by_key(elements(&svg, "rect", "cell value"));
    let infeasible_with_value = with_value.iter().filter(|r| r[cfeas] == "false").count();
    assert!(
        infeasible_with_value > 20,
        "infeasible designs with a value are coloured too ({infeasible_with_value})"
    );
    assert_eq!(coloured.len(), with_value.len());
    for r in &with_value {
        assert_eq!(coloured[&key(r)]["data-value"], r[cspeed], "{:?}", key(r));
    }
    let grey = elements(&svg, "rect", "cell none");
    assert_eq!(coloured.len() + grey.len(), csv.rows.len());

    // Hatches: exactly the infeasible designs (invalid ones included).
    let hatched = by_key(elements(&svg, "rect", "hatch"));
    let infeasible: Vec<_> = csv
        .rows
        .iter()
        .filter(|r| r[cfeas] == "false")
        .map(key)
        .collect();
    assert_eq!(hatched.len(), infeasible.len());
    assert!(infeasible.iter().all(|k| hatched.contains_key(k)));
    assert!(infeasible.len() < csv.rows.len(), "a feasible design too");
    // The outline: one segment per pair of neighbouring cells of which one is feasible.
    let feasible: std::collections::BTreeSet<_> = csv
        .rows
        .iter()
        .filter(|r| r[cfeas] == "true")
        .map(|r| (r[cx].parse::<f64>().unwrap(), r[cy].parse::<f64>().unwrap()))
        .map(|(x, y)| ((x * 1e6).round() as i64, (y * 1e6).round() as i64))
        .collect();
    let (dx, dy) = (2_000_000, 10_000);
    let (x_end, y_end) = (80_000_000, 300_000);
    let edges: usize = feasible
        .iter()
        .map(|&(x, y)| {
            [(x - dx, y), (x + dx, y), (x, y - dy), (x, y + dy)]
                .into_iter()
                .filter(|&(nx, ny)| {
                    (58_000_000..=x_end).contains(&nx)
                        && (150_000..=y_end).contains(&ny)
                        && !feasible.contains(&(nx, ny))
                })
                .count()
        })
        .sum();
    let outline = elements(&svg, "path", "outline");
    assert_eq!(outline[0]["d"].matches('M').count(), edges);
    assert!(edges > 0);

    // Check map: each cell's category is the CSV's first failing check.
    let cells = by_key(elements(&svg, "rect", "check-cell"));
    assert_eq!(cells.len(), csv.rows.len());
    let mut seen = std::collections::BTreeSet::new();
    for r in &csv.rows {
        let want = match (r[cfeas].as_str(), r[cstat].as_str()) {
            ("true", _) => "feasible",
            (_, "invalid") => "invalid",
            _ => r[cfirst].as_str(),
        };
        assert_eq!(cells[&key(r)]["data-check"], want, "{:?}", key(r));
        seen.insert(want.to_string());
    }
    for c in [
        "feasible",
        "invalid",
        "leg_travel",
        "phase2_energy",
        "touchdown_impulse",
    ] {
        assert!(seen.contains(c), "the grid has {c}: {seen:?}");
    }
    // The legend names each category present once, with its count, in the check order.
    let legend: Vec<String> = elements(&svg, "g", "legend-entry")
        .into_iter()
        .map(|e| e["data-check"].clone())
        .collect();
    assert_eq!(
        legend
            .iter()
            .cloned()
            .collect::<std::collections::BTreeSet<_>>(),
        seen
    );
    assert_eq!(legend.len(), seen.len());
    let order: Vec<&str> = diametral::CheckKind::ALL.iter().map(|k| k.name()).collect();
    let pos: Vec<usize> = legend
        .iter()
        .filter_map(|c| order.iter().position(|o| o == c))
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{legend:?}");
    for c in &seen {
        let n = cells.values().filter(|e| e["data-check"] == *c).count();
        assert!(
            svg.contains(&format!(">{c} ({n})</text>")),
            "legend count of {c}"
        );
    }

    // Axis titles with units from the key table; the config named in the title.
    assert!(svg.contains(">gait.theta0_deg [deg]</text>"));
    assert!(svg.contains(">gait.profile.rate_mps [m/s]</text>"));
    assert!(svg.contains("Sweep of config `feasible-72.toml`"));
    // The same map from the same command, byte for byte.
    let again = tmp.path().join("again");
    fs::create_dir(&again).unwrap();
    diametral()
        .arg("sweep")
        .arg(&example)
        .args([
            "--vary",
            "gait.theta0_deg=58:80:2",
            "--vary",
            "gait.profile.rate_mps=0.15:0.30:0.01",
            "--heatmap",
            "average_speed_mps",
            "--out",
            "map.csv",
        ])
        .current_dir(&again)
        .assert()
        .success();
    assert_eq!(fs::read_to_string(again.join("map.svg")).unwrap(), svg);
}

#[test]
fn periodic_gait_is_the_fixed_point_and_repeats() {
    let tmp = tempfile::tempdir().unwrap();
    let p = json(&["design", "periodic", "--preset", "four-legs", "--json"]);
    assert_eq!(p["found"], true);
    assert_eq!(f(&p["apex_margin"], "X"), 0.2);
    let fp = &p["fixed_point"];
    let start = f(&fp["start_rate_mps"], "start");
    let end = f(&fp["end_rate_mps"], "end");
    assert!(f(&fp["return_map_residual_mps"], "res").abs() < 1e-12 * start);
    assert!(f(&p["return_map_derivative"], "d").abs() < 1e-6);
    assert_eq!(p["stable"], true);
    let conf = &p["confirmation"];
    assert_eq!(conf["cycles"], 50);
    assert_eq!(conf["cycles_completed"], 50);
    assert!(f(&conf["max_cycle_difference"], "diff") <= 1e-9);
    assert!(f(&conf["max_speed_jump_mps"], "jump") < 1e-9);
    assert_eq!(conf["repeats"], true);
    let e = &p["energy_per_cycle"];
    let losses = f(&e["braking_loss_j"], "b") + f(&e["touchdown_loss_j"], "t");
    assert!((f(&e["work_j"], "w") - losses).abs() < 1e-9 * losses);

    // Pasting the printed profile into the config gives a run with no speed jump whose
    // cycles repeat: the start rate is what the touchdown leaves.
    let block = p["profile_toml"].as_str().unwrap();
    assert!(
        block.starts_with("[gait.profile]\nkind = \"smooth\"\n"),
        "{block}"
    );
    let shown = diametral()
        .args(["show-config", "--preset", "four-legs"])
        .output()
        .unwrap();
    let text = String::from_utf8(shown.stdout).unwrap();
    let (head, tail) = text.split_once("[gait.profile]").unwrap();
    let rest = &tail[tail.find("\n[simulation]").unwrap()..];
    let path = tmp.path().join("periodic.toml");
    fs::write(&path, format!("{head}{block}{rest}")).unwrap();
    let s = simulate(&path, &tmp.path().join("periodic"));
    assert_eq!(s["feasible"], true);
    let prof = &s["config"]["gait"]["profile"];
    assert_eq!(f(&prof["start_rate_mps"], "start"), start);
    assert_eq!(f(&prof["end_rate_mps"], "end"), end);
    for c in s["cycles"].as_array().unwrap() {
        assert!(
            f(&c["touchdown_speed_jump_mps"], "jump").abs() < 1e-9,
            "{c}"
        );
        assert!(
            (f(&c["speed_after_touchdown_mps"], "v") - f(&fp["start_speed_mps"], "v0")).abs()
                < 1e-9
        );
    }

    // Text form: the fixed point and the pasteable block.
    let out = diametral()
        .args([
            "design",
            "periodic",
            "--preset",
            "four-legs",
            "--apex-margin",
            "0.5",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("repeats to 1e-9") && text.contains("[gait.profile]"),
        "{text}"
    );

    // No periodic gait on a robot that cannot take the step: a result, not an error.
    let none = json(&["design", "periodic", "--preset", "paper-sim2", "--json"]);
    assert_eq!(none["found"], false);
    assert!(none["reason"].as_str().unwrap().contains("leg_travel"));
}

/// Bad flags: exit 2, one line naming the flag, value and allowed range, no files.
#[test]
fn bad_design_and_sweep_flags_are_rejected_without_files() {
    let v = |s: &str| vec!["--vary".to_string(), s.to_string()];
    let sweep = |extra: &[String]| {
        let mut a: Vec<String> = ["sweep", "--preset", "paper-sim1"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend_from_slice(extra);
        a
    };
    let strs = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let ok2 = [
        v("gait.theta0_deg=70:80:5"),
        v("gait.profile.rate_mps=0.1:0.3:0.1"),
    ]
    .concat();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            strs(&["design", "scheme1", "--legs", "1"]),
            "invalid --legs: `1`: must be an integer in 2..=1000",
        ),
        (
            strs(&["design", "scheme2", "--legs", "abc"]),
            "invalid --legs: `abc`",
        ),
        (
            strs(&["design", "scheme1", "--legs", "1001"]),
            "invalid --legs: `1001`",
        ),
        (
            strs(&["design", "scheme2", "--legs", "-3"]),
            "invalid --legs: `-3`",
        ),
        (
            strs(&[
                "design",
                "periodic",
                "--preset",
                "four-legs",
                "--apex-margin",
                "0",
            ]),
            "invalid --apex-margin: `0`: must be a number > 0",
        ),
        (
            strs(&[
                "design",
                "periodic",
                "--preset",
                "four-legs",
                "--apex-margin",
                "-0.5",
            ]),
            "invalid --apex-margin: `-0.5`",
        ),
        (
            strs(&[
                "design",
                "periodic",
                "--preset",
                "four-legs",
                "--apex-margin",
                "abc",
            ]),
            "invalid --apex-margin: `abc`",
        ),
        (
            strs(&[
                "design",
                "periodic",
                "--preset",
                "four-legs",
                "--apex-margin",
                "inf",
            ]),
            "invalid --apex-margin: `inf`",
        ),
        (
            strs(&["design", "limits", "--preset", "four-legs", "--scan", "5:1"]),
            "invalid --scan: `5:1`",
        ),
        (
            strs(&["design", "limits", "--preset", "four-legs", "--scan", "0:1"]),
            "0 < LO < HI",
        ),
        (
            strs(&["design", "periodic", "--preset", "nope"]),
            "unknown preset `nope`",
        ),
        (sweep(&[]), "give at least one --vary"),
        (
            sweep(&v("robot.wheels=1:2:1")),
            "unknown key `robot.wheels`",
        ),
        (
            sweep(&v("gait.impact_model=1:2:1")),
            "`gait.impact_model` is not numeric",
        ),
        (
            sweep(&v("gait.profile.end_rate_mps=0.1:0.2:0.1")),
            "is not a key of the config's profile kind \"constant_rate\"",
        ),
        (sweep(&v("gait.theta0_deg=70:80:0")), "STEP = 0 must be > 0"),
        (
            sweep(&v("gait.theta0_deg=80:70:-1")),
            "STEP = -1 must be > 0",
        ),
        (
            sweep(&v("gait.theta0_deg=80:70:1")),
            "START = 80 must be <= STOP = 70",
        ),
        (
            sweep(&v("gait.theta0_deg=61:89:0.000001")),
            "more than the limit of 10000000",
        ),
        (
            sweep(&[v("gait.theta0_deg=61:89:0.01"), v("gait.r10_m=0:1:0.0001")].concat()),
            "the grid has 28012801 designs, more than the limit of 10000000",
        ),
        (sweep(&v("robot.legs=2:6:0.5")), "must be a whole number"),
        (
            sweep(&v("robot.legs=-2:6:1")),
            "START = `-2` must be a whole number",
        ),
        (sweep(&v("gait.theta0_deg")), "must be KEY=START:STOP:STEP"),
        (
            sweep(&v("gait.theta0_deg=70:80")),
            "the values must be START:STOP:STEP",
        ),
        (
            sweep(&v("gait.theta0_deg=a:80:1")),
            "START = `a` is not a number",
        ),
        (
            sweep(&v("gait.theta0_deg=70:nan:1")),
            "STOP = `nan` must be finite",
        ),
        (
            sweep(&[v("gait.theta0_deg=70:80:5"), v("gait.theta0_deg=70:80:5")].concat()),
            "varied twice",
        ),
        (
            sweep(&[ok2.clone(), strs(&["--heatmap", "speed"])].concat()),
            "invalid --heatmap `speed`: must be a numeric result column: first_failed_margin",
        ),
        (
            sweep(
                &[
                    v("gait.theta0_deg=70:80:5"),
                    strs(&["--heatmap", "period_s"]),
                ]
                .concat(),
            ),
            "needs at least two --vary keys",
        ),
        (
            sweep(&[ok2.clone(), strs(&["--heatmap-out", "x.svg"])].concat()),
            "--heatmap-out needs --heatmap",
        ),
        (
            sweep(
                &[
                    v("gait.theta0_deg=61:89:0.01"),
                    v("gait.r10_m=0:0.5:0.001"),
                    strs(&["--heatmap", "period_s"]),
                ]
                .concat(),
            ),
            "more than 1000000; use coarser steps",
        ),
        (
            sweep(&[ok2.clone(), strs(&["--threads", "0"])].concat()),
            "invalid --threads: 0",
        ),
        (
            sweep(&[ok2.clone(), strs(&["--out", "dir/"])].concat()),
            "invalid output path `dir/`",
        ),
    ];
    for (args, expected) in cases {
        let tmp = tempfile::tempdir().unwrap();
        let out = diametral()
            .args(&args)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let ctx = format!("{args:?}: stderr = {stderr:?}");
        assert_eq!(out.status.code(), Some(2), "{ctx}");
        assert!(stderr.contains(expected), "expected {expected:?} in {ctx}");
        assert!(stderr.starts_with("error: "), "{ctx}");
        assert_eq!(stderr.lines().count(), 1, "one line: {ctx}");
        assert!(out.stdout.is_empty(), "{ctx}");
        assert_eq!(
            listing(tmp.path()),
            Vec::<String>::new(),
            "{ctx}: files written"
        );
    }
}

/// Every key of every design `--json` object, and every sweep.csv column, is documented in
/// docs/output.md.
#[test]
fn output_doc_lists_every_design_key_and_sweep_column() {
    let text = fs::read_to_string(common::workspace_root().join("docs/output.md")).unwrap();
    let section = text
        .split_once("# Outputs of `diametral design` and `diametral sweep`")
        .expect("design section in docs/output.md")
        .1;
    fn keys(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::Object(o) => {
                for (k, child) in o {
                    out.push(k.clone());
                    // `tool` and `source` are documented with summary.json.
                    if k != "tool" && k != "source" {
                        keys(child, out);
                    }
                }
            }
            Value::Array(a) => a.iter().for_each(|x| keys(x, out)),
            _ => {}
        }
    }
    let tmp = tempfile::tempdir().unwrap();
    let sweep = diametral()
        .args([
            "sweep",
            "--preset",
            "four-legs",
            "--vary",
            "gait.theta0_deg=70:80:5",
            "--json",
        ])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let mut all = Vec::new();
    for v in [
        json(&["design", "scheme1", "--json"]),
        json(&["design", "scheme2", "--legs", "5", "--json"]),
        json(&["design", "limits", "--preset", "four-legs", "--json"]),
        json(&["design", "periodic", "--preset", "four-legs", "--json"]),
        serde_json::from_slice(&sweep.stdout).unwrap(),
    ] {
        keys(&v, &mut all);
    }
    let csv = Csv::read(&tmp.path().join("sweep.csv"));
    all.extend(csv.header[1..].iter().cloned());
    for k in all {
        assert!(
            section.contains(&format!("`{k}`")),
            "`{k}` is not documented in the design section of docs/output.md"
        );
    }
}
