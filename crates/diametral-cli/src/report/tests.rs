//! Unit tests of the report on the committed fixtures (`tests/fixtures/`): a completing run
//! with forces, the paper's simulation 1 (stalls in its first Phase II) and simulation 2 (not
//! started, empty CSV files, no forces).

use std::path::PathBuf;

use super::data::{Forces, RunData, Trajectory};
use super::{figure_files, gait_svg, plots, render_html, style};

pub(super) fn fixture_dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

pub(super) fn fixture(name: &str) -> RunData {
    RunData::from_dir(&fixture_dir(name)).unwrap()
}

fn read(name: &str, file: &str) -> Vec<u8> {
    std::fs::read(fixture_dir(name).join(file)).unwrap()
}

/// Event instants counted straight from `trajectory.csv`: distinct (time, event) pairs.
fn event_instants(name: &str) -> Vec<(String, String)> {
    let bytes = read(name, "trajectory.csv");
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let headers = reader.headers().unwrap().clone();
    let t = headers.iter().position(|h| h == "t_s").unwrap();
    let ev = headers.iter().position(|h| h == "event").unwrap();
    let mut out: Vec<(String, String)> = Vec::new();
    for rec in reader.records() {
        let rec = rec.unwrap();
        let pair = (rec[t].to_string(), rec[ev].to_string());
        if !pair.1.is_empty() && !out.contains(&pair) {
            out.push(pair);
        }
    }
    out
}

fn count(haystack: &str, needle: &str) -> usize {
    haystack.matches(needle).count()
}

#[test]
fn render_is_deterministic_and_the_same_from_bytes_and_from_dir() {
    for name in ["completed", "stalled", "not_started", "allowed"] {
        let a = render_html(&fixture(name)).unwrap();
        let b = render_html(&fixture(name)).unwrap();
        assert_eq!(a, b, "{name}: two renders differ");
        let forces = fixture_dir(name).join("forces.csv");
        let forces = forces.exists().then(|| std::fs::read(forces).unwrap());
        let from_bytes = RunData::from_bytes(
            &read(name, "summary.json"),
            &read(name, "trajectory.csv"),
            &read(name, "legs.csv"),
            forces.as_deref(),
        )
        .unwrap();
        assert_eq!(
            render_html(&from_bytes).unwrap(),
            a,
            "{name}: bytes and directory differ"
        );
        assert_eq!(super::build_from_dir(&fixture_dir(name)).unwrap(), a);
    }
}

#[test]
fn report_contains_every_section_plot_and_control() {
    let run = fixture("completed");
    let html = render_html(&run).unwrap();
    for id in [
        "id=\"verdict\"",
        "id=\"config-robot\"",
        "id=\"config-gait\"",
        "id=\"config-simulation\"",
        "id=\"geometry-table\"",
        "id=\"checks-table\"",
        "id=\"cycles-table\"",
        "id=\"plot-gait\"",
        "id=\"plot-motion\"",
        "id=\"plot-forces\"",
        "id=\"plot-energy\"",
        "id=\"anim-svg\"",
        "id=\"robot\"",
        "id=\"play\"",
        "id=\"scrub\"",
        "id=\"speed\"",
        "id=\"anim-data\"",
        "window.diametralAnim",
    ] {
        assert!(html.contains(id), "missing {id}");
    }
    assert_eq!(count(&html, "<figure class=\"plot\""), 4);
    // Every figure holds an inline SVG.
    for part in html.split("<figure class=\"plot\"").skip(1) {
        let fig = &part[..part.find("</figure>").unwrap()];
        assert!(fig.contains("<svg") && fig.contains("</svg>"));
    }
    // Tool and version, every check with its margin, every cycle field.
    assert!(html.contains("diametral 0.1.0"));
    assert!(html.contains("FEASIBLE"));
    for c in &run.summary.checks {
        assert!(
            html.contains(&format!("<code>{}</code>", c.name)),
            "{}",
            c.name
        );
        assert!(
            html.contains(&style::signed(c.margin.unwrap_or(f64::NAN))),
            "{}",
            c.name
        );
    }
    for rec in run.summary.document["cycles"].as_array().unwrap() {
        for key in rec.as_object().unwrap().keys() {
            assert!(html.contains(&format!("<code>{key}</code>")), "{key}");
        }
    }
    assert_eq!(count(&html, "<th>cycle "), run.summary.cycles.len());
    // Speeds 0.1x to 2x, true time by default.
    for v in ["0.1", "0.25", "0.5", "1", "2"] {
        assert!(html.contains(&format!("<option value=\"{v}\"")), "{v}");
    }
    assert!(html.contains("<option value=\"1\" selected>"));
}

#[test]
fn report_references_nothing_outside_the_file() {
    for name in ["completed", "stalled", "not_started"] {
        let html = render_html(&fixture(name)).unwrap();
        for scheme in ["http://", "https://"] {
            for (i, _) in html.match_indices(scheme) {
                let rest = &html[i..];
                assert!(
                    rest.starts_with("http://www.w3.org/2000/svg\""),
                    "{name}: external reference {}",
                    &rest[..rest.len().min(60)]
                );
            }
        }
        for bad in [
            "<link",
            " src=",
            "@import",
            "url(http",
            "//cdn",
            "xlink:href",
        ] {
            assert!(!html.contains(bad), "{name}: contains {bad}");
        }
    }
}

#[test]
fn not_started_run_renders_verdict_checks_and_geometry_without_motion() {
    let run = fixture("not_started");
    assert!(!run.has_motion());
    let html = render_html(&run).unwrap();
    assert!(html.contains("INFEASIBLE"));
    assert!(html.contains("data-status=\"not_started\""));
    assert!(html.contains("leg_travel"));
    assert!(html.contains("id=\"geometry-table\""));
    assert!(html.contains("id=\"checks-table\""));
    assert!(html.contains("first Phase I in closed form"));
    assert!(html.contains("no motion to animate"));
    assert_eq!(count(&html, "<figure class=\"plot\""), 2);
    assert!(!html.contains("id=\"anim-data\""));
    assert!(gait_svg(&run).is_err());
    assert!(plots::motion_svg(&run).is_err());
}

#[test]
fn missing_forces_say_so() {
    let name = "completed";
    let run = RunData::from_bytes(
        &read(name, "summary.json"),
        &read(name, "trajectory.csv"),
        &read(name, "legs.csv"),
        None,
    )
    .unwrap();
    let html = render_html(&run).unwrap();
    assert!(html.contains("Forces were not computed"));
    assert!(!html.contains("id=\"plot-forces\""));
    assert_eq!(count(&html, "<figure class=\"plot\""), 3);
}

#[test]
fn gait_diagram_draws_one_robot_per_transition() {
    for name in ["completed", "stalled"] {
        let run = fixture(name);
        let svg = gait_svg(&run).unwrap();
        let instants = event_instants(name);
        assert!(instants.len() >= 4, "{name}: {instants:?}");
        assert_eq!(count(&svg, "<g class=\"robot\""), instants.len(), "{name}");
        assert_eq!(count(&svg, "class=\"core\""), instants.len(), "{name}");
        // All 2N ends of every robot.
        let ends = 2 * run.summary.config.robot.legs;
        assert_eq!(count(&svg, "<line class=\"leg"), ends * instants.len());
        // At a transition both the old and the new contacts touch the ground: two points at
        // each (and at the start); at a stall apex the robot stands on its pivot alone.
        let contacts: usize = instants
            .iter()
            .map(|(_, e)| if e == "stall_apex" { 1 } else { 2 })
            .sum();
        assert_eq!(count(&svg, "class=\"contact\""), contacts, "{name}");
        let kinds: Vec<&str> = svg
            .match_indices("data-event=\"")
            .map(|(i, m)| {
                let rest = &svg[i + m.len()..];
                &rest[..rest.find('"').unwrap()]
            })
            .collect();
        let expected: Vec<&str> = instants.iter().map(|(_, e)| e.as_str()).collect();
        assert_eq!(kinds, expected);
        // Contact points lie on the ground: the ground line's pixel row.
        let gy = svg
            .split("class=\"ground\"")
            .nth(1)
            .and_then(|s| s.split("y1=\"").nth(1))
            .and_then(|s| s.split('"').next())
            .unwrap()
            .to_string();
        for part in svg.split("class=\"contact\"").skip(1) {
            let cy = part
                .split("cy=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            let d: f64 = cy.parse::<f64>().unwrap() - gy.parse::<f64>().unwrap();
            assert!(d.abs() < 0.6, "{name}: contact {cy} off the ground {gy}");
        }
    }
    let completed = event_instants("completed");
    let kinds: Vec<&str> = completed.iter().map(|(_, e)| e.as_str()).collect();
    assert_eq!(
        kinds,
        [
            "start",
            "braking",
            "touchdown",
            "braking",
            "touchdown",
            "braking",
            "end"
        ]
    );
}

#[test]
fn events_and_segments_follow_the_file() {
    let run = fixture("stalled");
    let ev: Vec<String> = run
        .trajectory
        .events()
        .iter()
        .map(|e| e.kind.clone())
        .collect();
    assert_eq!(ev, ["start", "braking", "stall_apex", "fall_back"]);
    let seg = run.trajectory.segments();
    assert_eq!(seg.len(), 2);
    assert_eq!((seg[0].phase, seg[1].phase), (1, 2));
    assert_eq!(seg[0].t1, seg[1].t0);
    let run = fixture("completed");
    let seg = run.trajectory.segments();
    assert_eq!(seg.len(), 6);
    for w in seg.windows(2) {
        assert_eq!(w[0].t1, w[1].t0, "phases must tile the time axis");
    }
}

#[test]
fn csv_files_are_read_by_column_name() {
    // Reverse the column order of trajectory.csv and add an unknown column.
    let bytes = read("completed", "trajectory.csv");
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let headers: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut h2: Vec<&str> = headers.iter().rev().map(String::as_str).collect();
    h2.push("extra_column");
    w.write_record(&h2).unwrap();
    for rec in reader.records() {
        let rec = rec.unwrap();
        let mut r: Vec<&str> = rec.iter().rev().collect();
        r.push("42");
        w.write_record(&r).unwrap();
    }
    let shuffled = w.into_inner().unwrap();
    let a = Trajectory::parse(&bytes).unwrap();
    let b = Trajectory::parse(&shuffled).unwrap();
    assert_eq!(a.t, b.t);
    assert_eq!(a.event, b.event);
    assert_eq!(a.z, b.z);
    assert_eq!(a.core_angle_deg, b.core_angle_deg);
    // A missing column is an error naming it.
    let err = Trajectory::parse(b"t_s,phase,cycle,event\n0,1,0,start\n").unwrap_err();
    assert!(format!("{err:#}").contains("center_z_m"), "{err:#}");
}

#[test]
fn summary_tolerates_extra_and_missing_optional_fields() {
    let mut v: serde_json::Value =
        serde_json::from_slice(&read("completed", "summary.json")).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.insert("something_new".into(), serde_json::json!({"x": [1, 2]}));
    obj.remove("model");
    obj.remove("source");
    obj["cycles"][0]
        .as_object_mut()
        .unwrap()
        .insert("new_field_j".into(), serde_json::json!(1.5));
    obj["checks"][0]["margin"] = serde_json::Value::Null;
    let summary = serde_json::to_vec(&v).unwrap();
    let run = RunData::from_bytes(
        &summary,
        &read("completed", "trajectory.csv"),
        &read("completed", "legs.csv"),
        None,
    )
    .unwrap();
    let html = render_html(&run).unwrap();
    assert!(html.contains("<code>new_field_j</code>"));
    assert!(html.contains("Gait report: run"));
    // Rows of legs.csv must match trajectory.csv.
    let err = RunData::from_bytes(
        &summary,
        &read("completed", "trajectory.csv"),
        &read("not_started", "legs.csv"),
        None,
    )
    .unwrap_err();
    assert!(format!("{err:#}").contains("rows"), "{err:#}");
}

#[test]
fn forces_are_parsed_by_prefix_with_gaps_and_infinities() {
    let csv = b"t_s,phase,cycle,leg1_force_N,leg2_force_N,contact1_tangential_N,contact1_normal_N,\
contact1_mu_required,contact2_tangential_N,contact2_normal_N,contact2_mu_required,contact2_mu_signed,note\n\
0,1,0,1.5,2,3,4,0.75,,,,,x\n0.1,2,0,1,-2,-3,0,inf,1,2,0.5,0.5,y\n";
    let f = Forces::parse(csv).unwrap();
    assert_eq!(f.t, [0.0, 0.1]);
    assert_eq!(f.legs.len(), 2);
    assert_eq!(f.legs[1].1, [2.0, -2.0]);
    assert_eq!(f.contacts.len(), 2);
    assert!(f.contacts[0].mu_required[1].is_infinite());
    assert!(f.contacts[1].normal[0].is_nan());
    assert_eq!(f.contacts[1].mu_required[1], 0.5);
}

#[test]
fn plots_have_units_shaded_phases_and_every_switch_marked() {
    let run = fixture("completed");
    let motion = plots::motion_svg(&run).unwrap();
    for label in [
        "angle [deg]",
        "extension [m]",
        "centre height y_C [m]",
        "forward position z_C [m]",
        "time t [s]",
    ] {
        assert!(motion.contains(label), "{label}");
    }
    // Switch labels: B0, T0, B1, T1, B2 (the last touchdown is the run's end).
    for label in ["B0", "T0", "B1", "T1", "B2"] {
        assert!(
            motion.contains(&format!(">\n{label}\n<")) || motion.contains(&format!(">{label}<")),
            "{label}"
        );
    }
    // Phase bands in both colours.
    for band in [style::PHASE1_BAND, style::PHASE2_BAND] {
        let fill = format!("fill=\"{}\"", band.hex().to_uppercase());
        assert!(motion.contains(&fill), "{fill}");
    }
    let forces = plots::forces_svg(&run).unwrap().unwrap();
    for label in [
        "actuator force [N]",
        "F_m1 (rear end P)",
        "F_m2 (front end Q)",
        "ground force [N]",
        "friction ratio T / N",
        "\u{3bc}1 (rear)",
        "\u{3bc}2 (front)",
        "\u{b1} available \u{3bc} = 0.8",
    ] {
        assert!(forces.contains(label), "{label}");
    }
    // A feasible run: no interval where a force check fails (the `allowed` run has them:
    // `failing_force_intervals_cover_exactly_the_failing_samples`).
    assert!(run.summary.feasible);
    assert!(!forces.contains("a force check fails"));
    let energy = plots::energy_svg(&run).unwrap();
    for label in [
        "energy [J]",
        "Energy per cycle",
        "braking loss",
        "touchdown loss",
        "Phase I energy gain",
    ] {
        assert!(energy.contains(label), "{label}");
    }
    let stalled = fixture("stalled");
    let motion = plots::motion_svg(&stalled).unwrap();
    assert!(motion.contains("stall") && motion.contains("fall back"));
}

#[test]
fn energy_flows_balance_over_each_completed_cycle() {
    // The total energy at the start of cycle c + 1 is that of cycle c plus the cycle's net
    // change: the per-cycle bars add up.
    let run = fixture("completed");
    let total = run.trajectory.total_energy();
    let flows = plots::cycle_energies(&run);
    assert_eq!(flows.len(), 3);
    let starts: Vec<usize> = (0..run.trajectory.len())
        .filter(|&i| i == 0 || run.trajectory.cycle[i] != run.trajectory.cycle[i - 1])
        .collect();
    for c in 0..2 {
        let de = total[starts[c + 1]] - total[starts[c]];
        assert!(
            (de - flows[c].net_j()).abs() < 1e-6,
            "cycle {c}: {de} vs {}",
            flows[c].net_j()
        );
        assert!(flows[c].phase1_gain_j > 0.0);
    }
}

#[test]
fn animation_data_is_valid_json_with_every_sample() {
    let run = fixture("stalled");
    let html = render_html(&run).unwrap();
    let start = html.find("id=\"anim-data\">").unwrap() + "id=\"anim-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    let v: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
    let n = run.trajectory.len();
    for key in ["t", "z", "y", "angle", "theta", "beta", "phase", "cycle"] {
        assert_eq!(v[key].as_array().unwrap().len(), n, "{key}");
    }
    assert_eq!(
        v["ends"].as_array().unwrap().len(),
        run.summary.config.robot.legs
    );
    let kinds: Vec<&str> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["start", "braking", "stall_apex", "fall_back"]);
    let apex = &v["events"][2]["beta"];
    assert!((apex.as_f64().unwrap() - 88.406).abs() < 0.01, "{apex}");
    assert_eq!(v["status"], "stalled");
}

#[test]
fn numbers_are_formatted_in_one_style() {
    assert_eq!(style::num(0.285317), "0.285317");
    assert_eq!(style::num(50.0), "50");
    assert_eq!(style::num(-0.00235696), "-0.00235696");
    assert_eq!(style::num(1.2e-9), "1.20000e-9");
    assert_eq!(style::num(f64::NAN), "\u{2013}");
    assert_eq!(style::signed(0.5), "+0.5");
    assert_eq!(style::signed(-0.5), "-0.5");
    let ticks: Vec<String> = style::ticks(0.0, 1.0, 5)
        .into_iter()
        .map(style::num)
        .collect();
    assert_eq!(ticks, ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
    assert_eq!(style::unit_of("speed_jump_angular_impulse_nms"), "N m s");
    assert_eq!(style::unit_of("phase1_end_s"), "s");
    assert_eq!(style::unit_of("core_inertia_kgm2"), "kg m\u{b2}");
    assert_eq!(style::esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
}

#[test]
fn figure_files_are_the_page_figures_with_a_run_label_and_a_png_each() {
    let run = fixture("completed");
    let html = render_html(&run).unwrap();
    let files = figure_files(&run).unwrap();
    let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names,
        [
            "gait.svg",
            "gait.png",
            "motion.svg",
            "motion.png",
            "forces.svg",
            "forces.png",
            "energy.svg",
            "energy.png"
        ]
    );
    let label = super::html::run_label(&run);
    assert!(
        label.contains("configs/completed.toml") && label.contains("diametral 0.1.0"),
        "{label}"
    );
    let page_svgs = [
        gait_svg(&run).unwrap(),
        plots::motion_svg(&run).unwrap(),
        plots::forces_svg(&run).unwrap().unwrap(),
        plots::energy_svg(&run).unwrap(),
    ];
    for (k, pair) in files.chunks(2).enumerate() {
        let (name, svg) = (&pair[0].0, std::str::from_utf8(&pair[0].1).unwrap());
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}"
        );
        // The page's drawing, whole, plus the run label under it.
        assert!(
            html.contains(page_svgs[k].trim()),
            "{name} differs from the page's figure"
        );
        assert!(svg.contains(page_svgs[k].trim()), "{name}");
        assert!(svg.contains("class=\"run-label\""), "{name}");
        for part in label.split(" \u{b7} ") {
            assert!(svg.contains(&style::esc(part)), "{name}: {part}");
        }
        // The PNG: a valid image of the SVG's size (times PNG_SCALE), not blank.
        let (pname, png) = (&pair[1].0, &pair[1].1);
        assert_eq!(*pname, name.replace(".svg", ".png"));
        let (w, h) = svg_size(svg);
        let img = decode_png(png);
        assert_eq!(
            (img.0, img.1),
            (w * super::png::PNG_SCALE, h * super::png::PNG_SCALE),
            "{pname}"
        );
        let dark = img
            .2
            .chunks(4)
            .filter(|p| p[0] < 100 && p[1] < 100 && p[2] < 100)
            .count();
        assert!(dark > 2000, "{pname}: {dark} dark pixels");
    }
    assert!(figure_files(&fixture("not_started")).unwrap().is_empty());
    assert_eq!(super::figure_names(true, true), names);
    let no_forces = RunData {
        forces: None,
        ..run
    };
    let names: Vec<&str> = figure_files(&no_forces)
        .unwrap()
        .iter()
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(names, super::figure_names(true, false));
}

/// Width and height of an SVG document's root.
fn svg_size(svg: &str) -> (u32, u32) {
    let head = &svg[..svg.find('>').unwrap()];
    let get = |k: &str| -> u32 {
        let i = head.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
        head[i..i + head[i..].find('"').unwrap()].parse().unwrap()
    };
    (get("width"), get("height"))
}

/// Width, height and RGBA pixels of a PNG.
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut data = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut data).unwrap();
    data.truncate(info.buffer_size());
    assert_eq!(info.color_type, png::ColorType::Rgba);
    (info.width, info.height, data)
}

#[test]
fn many_cycles_get_one_table_row_each() {
    let mut v: serde_json::Value =
        serde_json::from_slice(&read("completed", "summary.json")).unwrap();
    let first = v["cycles"][0].clone();
    let many: Vec<serde_json::Value> = (0..12)
        .map(|i| {
            let mut c = first.clone();
            c["index"] = serde_json::json!(i);
            c
        })
        .collect();
    v["cycles"] = serde_json::Value::Array(many);
    let run = RunData::from_bytes(
        &serde_json::to_vec(&v).unwrap(),
        &read("completed", "trajectory.csv"),
        &read("completed", "legs.csv"),
        None,
    )
    .unwrap();
    let html = render_html(&run).unwrap();
    assert_eq!(count(&html, "<tr class=\"cycle-row\">"), 12);
    assert!(html.contains("<th><code>braking_loss_j</code> [J]</th>"));
}

#[test]
fn force_analysis_of_the_summary_is_shown() {
    let run = fixture("completed");
    assert_eq!(run.summary.force_model(), Some("min_norm"));
    let html = render_html(&run).unwrap();
    for id in [
        "id=\"force-models\"",
        "id=\"force-peaks\"",
        "id=\"force-energy\"",
    ] {
        assert!(html.contains(id), "{id}");
    }
    for model in ["particle", "min_norm", "min_friction"] {
        assert!(
            html.contains(&format!("<td><code>{model}</code>")),
            "{model}"
        );
    }
    assert!(html.contains("(decides the checks; plotted)"));
    assert!(html.contains("cost_of_transport"));
    // The per-cycle actuator input joins the energy bars.
    let flows = plots::cycle_energies(&run);
    assert!(
        flows
            .iter()
            .all(|c| c.actuator_input_j.is_finite() && c.actuator_input_j > 0.0)
    );
    assert!(plots::energy_svg(&run).unwrap().contains("actuator input"));
    // An older summary naming the model as a string.
    let mut v: serde_json::Value =
        serde_json::from_slice(&read("completed", "summary.json")).unwrap();
    v["forces"] = serde_json::json!({"model": "particle"});
    let run = RunData::from_bytes(
        &serde_json::to_vec(&v).unwrap(),
        &read("completed", "trajectory.csv"),
        &read("completed", "legs.csv"),
        Some(&read("completed", "forces.csv")),
    )
    .unwrap();
    assert_eq!(run.summary.force_model(), Some("particle"));
    assert!(!plots::energy_svg(&run).unwrap().contains("actuator input"));
    render_html(&run).unwrap();
}

#[test]
fn the_first_screen_is_the_verdict_with_every_failed_check_then_the_figures() {
    // The completed fixture is feasible: its verdict box has no failed check.
    let html = render_html(&fixture("completed")).unwrap();
    assert!(html.contains("FEASIBLE") && !html.contains("INFEASIBLE"));
    assert_eq!(count(&html, "<li class=\"failed-check\""), 0);
    for name in ["stalled", "not_started", "allowed"] {
        let run = fixture(name);
        let html = render_html(&run).unwrap();
        let verdict = html.find("id=\"verdict\"").unwrap();
        let verdict_end = verdict + html[verdict..].find("\n</div>\n").unwrap();
        let boxed = &html[verdict..verdict_end];
        // Every failed check has its own line in the verdict box, with its margin and detail.
        let failed: Vec<_> = run.summary.checks.iter().filter(|c| !c.ok).collect();
        assert!(!failed.is_empty(), "{name}");
        assert_eq!(
            count(boxed, "<li class=\"failed-check\""),
            failed.len(),
            "{name}"
        );
        for c in &failed {
            let line = boxed
                .split("<li class=\"failed-check\"")
                .find(|l| l.contains(&format!("data-check=\"{}\"", c.name)))
                .unwrap_or_else(|| panic!("{name}: no line for {}", c.name));
            assert!(
                line.contains(&format!("fails by {}", style::num(c.margin.unwrap().abs()))),
                "{line}"
            );
            assert!(line.contains(&style::esc(&c.detail)), "{line}");
        }
        // Figures before the tables; the parameter and geometry tables fold and start closed.
        let first_table = html.find("id=\"checks\"").unwrap();
        assert!(verdict < html.find("id=\"plots\"").unwrap(), "{name}");
        assert!(html.find("id=\"plots\"").unwrap() < first_table, "{name}");
        if let Some(fig) = html.find("<figure class=\"plot\"") {
            assert!(fig < first_table, "{name}");
        }
        for id in ["parameters", "geometry"] {
            assert!(
                html.contains(&format!("<details id=\"{id}\" class=\"section\"><summary>")),
                "{name}: {id}"
            );
        }
        assert!(html.contains("<details id=\"checks\" class=\"section\" open>"));
    }
    // The failed static check of the paper's Simulation 2 comes with its smallest changes.
    let html = render_html(&fixture("not_started")).unwrap();
    assert!(html.contains("id=\"suggestions\""));
    assert!(
        html.contains("robot.leg_length_m \u{2265} 0.609627 m (now 0.6 m)"),
        "suggestion"
    );
    assert!(html.contains("gait.r10_m \u{2264} 0.143716 m"));
    // A feasible run has no failed-check list.
    let mut v: serde_json::Value =
        serde_json::from_slice(&read("completed", "summary.json")).unwrap();
    v["feasible"] = serde_json::json!(true);
    for c in v["checks"].as_array_mut().unwrap() {
        c["ok"] = serde_json::json!(true);
    }
    let run = RunData::from_bytes(
        &serde_json::to_vec(&v).unwrap(),
        &read("completed", "trajectory.csv"),
        &read("completed", "legs.csv"),
        None,
    )
    .unwrap();
    let html = render_html(&run).unwrap();
    assert!(html.contains("FEASIBLE</span> \u{2014} all"));
    assert!(!html.contains("class=\"failed-check\""));
}

#[test]
fn an_allowed_run_draws_the_paper_sim2_motion_and_marks_the_allowance() {
    let run = fixture("allowed");
    assert!(run.has_motion());
    let html = render_html(&run).unwrap();
    assert!(html.contains("INFEASIBLE"));
    assert!(html.contains("[allowed: the motion was simulated anyway]"));
    assert_eq!(count(&html, "<figure class=\"plot\""), 4);
    assert_eq!(run.summary.allowed_checks, ["leg_travel"]);
    // Phase I starts at theta0 = 80 deg (the paper's Simulation 2, Fig. 9).
    assert!((run.trajectory.theta_deg[0] - 80.0).abs() < 1e-9);
}

#[test]
fn fig7_has_the_speed_panel_with_the_eq5_thresholds_and_the_90_degree_line() {
    let run = fixture("stalled");
    let svg = plots::motion_svg(&run).unwrap();
    assert!(svg.contains("speed |v_C| [m/s]"));
    assert!(svg.contains("\u{3b2} = 90\u{b0} (Phase II apex)"));
    let (before, after) = plots::eq5_thresholds(&run);
    let (before, after) = (before.unwrap(), after.unwrap());
    // Independent: the printed numbers of the energy check and of the stall's reason.
    let detail = &run
        .summary
        .checks
        .iter()
        .find(|c| c.name == "phase2_energy")
        .unwrap()
        .detail;
    let printed = |text: &str, after_word: &str| -> f64 {
        let i = text.find(after_word).unwrap() + after_word.len();
        text[i..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(
        (before - printed(detail, "must exceed ")).abs() < 1e-6,
        "{before} vs {detail}"
    );
    // Phase II: v = rho beta-dot, so the least speed after braking is the speed after
    // braking times needed / actual beta-dot.
    let reason = &run.summary.outcome.reason;
    let (have, need) = (
        printed(reason, "after braking "),
        printed(reason, "needs > "),
    );
    let v_after = run.summary.document["cycles"][0]["speed_after_braking_mps"]
        .as_f64()
        .unwrap();
    assert!(
        (after - v_after * need / have).abs() < 1e-5,
        "{after} vs {reason}"
    );
    assert!(svg.contains(&format!("{before:.3} m/s at B")));
    // The speed is |v_C| of the file: it drops at braking (the impulsive loss).
    let tr = &run.trajectory;
    let b = tr
        .events()
        .into_iter()
        .find(|e| e.kind == "braking")
        .unwrap();
    assert!(tr.speed[b.last_row] < tr.speed[b.first_row] - 0.1);
    let v0 = run.summary.document["cycles"][0]["speed_before_braking_mps"]
        .as_f64()
        .unwrap();
    assert!((tr.speed[b.first_row] - v0).abs() < 1e-6);
}

#[test]
fn fig8_forces_are_the_contact_end_forces_of_the_paper() {
    // Massless legs: the ground force on a contact end has, along the leg (from the end to
    // C), exactly the actuator force pushing that end out. In Phase I the rear leg points
    // at theta from the ground (C = P + (r + r1)(cos, sin) theta), the front leg at beta
    // from the other side (C = Q + (r + r2)(-cos, sin) beta).
    for name in ["completed", "stalled", "allowed"] {
        let run = fixture(name);
        let f = run.forces.as_ref().unwrap();
        let tr = &run.trajectory;
        let rear = super::data::contact_end_force(&run, 1).unwrap();
        let front = super::data::contact_end_force(&run, 2).unwrap();
        let (mut checked, mut scale) = (0, 0.0f64);
        for i in 0..tr.len() {
            let (th, be) = (tr.theta_deg[i].to_radians(), tr.beta_deg[i].to_radians());
            let c1 = &f.contacts[0];
            let c2 = &f.contacts[1];
            if tr.phase[i] == 1 && tr.event[i].is_empty() {
                let along1 = c1.tangential[i] * th.cos() + c1.normal[i] * th.sin();
                let along2 = -c2.tangential[i] * be.cos() + c2.normal[i] * be.sin();
                scale = scale.max(along1.abs()).max(along2.abs());
                assert!(
                    (rear[i] - along1).abs() < 1e-6 * (1.0 + along1.abs()),
                    "{name} row {i}: {} vs {along1}",
                    rear[i]
                );
                assert!(
                    (front[i] - along2).abs() < 1e-6 * (1.0 + along2.abs()),
                    "{name} row {i}: {} vs {along2}",
                    front[i]
                );
                checked += 1;
            }
            if tr.phase[i] == 2 {
                assert!(rear[i].is_nan(), "{name}: no rear contact in Phase II");
                assert!(front[i].is_finite());
            }
        }
        assert!(checked > 10 && scale > 1.0, "{name}: {checked}");
    }
}

#[test]
fn failing_force_intervals_cover_exactly_the_failing_samples() {
    let run = fixture("allowed");
    let f = run.forces.as_ref().unwrap();
    let mu = run.summary.config.robot.friction_coefficient;
    let spans = super::data::force_failures(f, mu);
    assert!(!spans.is_empty());
    let inside = |t: f64| spans.iter().any(|&(a, b, _)| t >= a && t <= b);
    let mut failing = 0;
    for i in 0..f.t.len() {
        let fails = f
            .contacts
            .iter()
            .any(|c| c.normal[i] < 0.0 || (c.normal[i] > 0.0 && c.mu_required[i] > mu.unwrap()));
        if fails {
            failing += 1;
            assert!(
                inside(f.t[i]),
                "failing sample at t = {} not shaded",
                f.t[i]
            );
        } else if !spans.iter().any(|&(a, b, _)| f.t[i] > a && f.t[i] < b) {
            continue;
        } else {
            // A passing sample strictly inside a span can only be one of two rows at an
            // event instant (the same time as a failing row).
            assert!(
                f.t.iter().enumerate().any(|(j, &t)| j != i && t == f.t[i]),
                "t = {}",
                f.t[i]
            );
        }
    }
    assert!(failing > 10);
    // The animation gets the same intervals.
    let html = render_html(&run).unwrap();
    assert!(html.contains("\"fails\":[{\"t0\":"));
    assert!(
        plots::forces_svg(&run)
            .unwrap()
            .unwrap()
            .contains("a force check fails")
    );
}

#[test]
fn plots_use_fractional_coordinates_and_no_tick_reads_minus_zero_point_something_e16() {
    assert_eq!(style::tick(-1.1102230246251565e-16, (-0.6, 1.1)), "0");
    assert_eq!(style::tick(0.2, (-0.6, 1.1)), "0.2");
    for name in ["completed", "stalled", "allowed"] {
        let run = fixture(name);
        let svgs = [
            plots::motion_svg(&run).unwrap(),
            plots::forces_svg(&run).unwrap().unwrap(),
            plots::energy_svg(&run).unwrap(),
        ];
        for svg in &svgs {
            // No tick label printed in scientific notation near zero.
            for bad in ["e-16<", "e-17<", "e-15<", "e-18<"] {
                assert!(!svg.contains(bad), "{name}: {bad}");
            }
            // Series are polylines with fractional pixel coordinates.
            let line = svg
                .split("<polyline class=\"series\"")
                .nth(1)
                .expect("a series");
            let pts = line.split("points=\"").nth(1).unwrap();
            let pts = &pts[..pts.find('"').unwrap()];
            let fractional = pts.split([' ', ',']).filter(|v| v.contains('.')).count();
            assert!(
                fractional * 2 > pts.split([' ', ',']).count(),
                "{name}: {}",
                &pts[..80.min(pts.len())]
            );
        }
    }
}

#[test]
fn a_stall_is_drawn_distinguishably_in_the_gait_diagram() {
    let run = fixture("stalled");
    let svg = gait_svg(&run).unwrap();
    // The fall back (onto the braking pose) is dashed and unfilled, in its own colour.
    let fall = svg.split("data-event=\"fall_back\"").nth(1).unwrap();
    let fall = &fall[..fall.find("</g>").unwrap()];
    assert!(fall.contains("stroke-dasharray") && fall.contains("fill-opacity=\"0\""));
    assert!(fall.contains(&style::FALL_BACK.hex()));
    assert_ne!(
        style::event_mark("fall_back").unwrap().colour,
        style::event_mark("stall_apex").unwrap().colour
    );
    // The Phase II path is drawn once, up to the apex: it ends at the stall apex's centre.
    let path = svg.split("class=\"center-path phase2\"").nth(1).unwrap();
    let d = path.split("d=\"").nth(1).unwrap();
    let d = &d[..d.find('"').unwrap()];
    let last = d.rsplit('L').next().unwrap();
    let apex = run
        .trajectory
        .events()
        .into_iter()
        .find(|e| e.kind == "stall_apex")
        .unwrap();
    let start = run
        .trajectory
        .events()
        .into_iter()
        .find(|e| e.kind == "braking")
        .unwrap();
    let xs: Vec<f64> = d
        .split(['M', 'L'])
        .filter(|p| !p.is_empty())
        .map(|p| p.split(' ').next().unwrap().parse().unwrap())
        .collect();
    // Monotone forward (the return along the same arc is not drawn again).
    assert!(xs.windows(2).all(|w| w[1] >= w[0] - 1e-9), "{last}");
    assert!(run.trajectory.z[apex.first_row] > run.trajectory.z[start.first_row]);
}

#[test]
fn a_run_that_did_not_start_draws_its_closed_form_phase_one_with_the_exceedance_marked() {
    // paper-sim2: leg_travel fails by 9.6 mm, the run does not start.
    let run = fixture("not_started");
    let sm = &run.summary;
    let g = |k: &str| sm.document["geometry"][k].as_f64().unwrap();
    let margin = sm
        .checks
        .iter()
        .find(|c| c.name == "leg_travel")
        .and_then(|c| c.margin)
        .unwrap();
    assert!(margin < 0.0);
    let p1 = super::preview::phase_one(&run).unwrap().unwrap();
    let tr = &p1.trajectory;
    assert!(tr.len() > 300);
    // From the start to the braking instant, Phase I of cycle 0 only.
    assert_eq!(tr.t[0], 0.0);
    assert!((tr.t[tr.len() - 1] - g("phase1_duration_s")).abs() < 1e-12);
    assert!(tr.phase.iter().all(|&p| p == 1) && tr.cycle.iter().all(|&c| c == 0));
    assert_eq!(tr.event[0], "start");
    assert_eq!(tr.event[tr.len() - 1], "braking");
    // The closed form: the rear leg stands at theta on the ground, y_C = (r + r1) sin theta,
    // and the largest protrusion is 2R sin theta0 - r (Eq. 2), beyond the travel by -margin.
    let r = sm.config.robot.core_radius_m;
    for i in 0..tr.len() {
        let y = (r + tr.r1[i]) * tr.theta_deg[i].to_radians().sin();
        assert!((y - tr.y[i]).abs() < 1e-9, "row {i}: {y} vs {}", tr.y[i]);
    }
    let top = tr.r1.iter().chain(&tr.r2).fold(f64::MIN, |a, b| a.max(*b));
    assert!((top - g("max_extension_m")).abs() < 1e-9);
    let v = plots::travel_violation(&p1);
    assert!((v.over_m + margin).abs() < 1e-9, "{} vs {margin}", v.over_m);
    assert!(v.under_m <= 0.0);
    assert!(!v.over_spans.is_empty());
    // The figures: the start and braking poses, the profiles with the exceedance shaded and
    // named.
    let gait = gait_svg(&p1).unwrap();
    assert_eq!(count(&gait, "<g class=\"robot\""), 2);
    let prof = plots::phase1_profile_svg(&p1).unwrap();
    let mm = style::num(-1e3 * margin);
    assert_eq!(mm, "9.62667");
    assert!(prof.contains(&format!("beyond by {mm} mm")), "{mm}");
    assert!(prof.contains("available travel 0.3 m"));
    let html = render_html(&run).unwrap();
    assert!(html.contains("id=\"plot-gait\"") && html.contains("id=\"plot-phase1\""));
    assert!(html.contains(&format!("must protrude {mm} mm more")));
    assert!(html.contains("simulate --allow leg_travel"));
    // Rebuilt from the same files, the same bytes.
    assert_eq!(render_html(&fixture("not_started")).unwrap(), html);
}

/// The completed fixture with a distinct sentinel value in every summary field the report
/// reads by name (each differs from every other number and from the field of the same name
/// elsewhere in the document, e.g. `geometry.theta0_deg` stays 72 while `config.gait`'s is
/// 72.123), rendered: each value must show where that field belongs.
#[test]
fn every_summary_field_shows_where_it_belongs() {
    let mut v: serde_json::Value =
        serde_json::from_slice(&read("completed", "summary.json")).unwrap();
    v["tool"] = serde_json::json!({"name": "toolname-S1", "version": "ver-S2"});
    v["source"] = serde_json::json!({"kind": "file", "path": "cfg-S3.toml"});
    let robot = &mut v["config"]["robot"];
    robot["core_radius_m"] = serde_json::json!(0.1512);
    robot["leg_length_m"] = serde_json::json!(0.6013);
    robot["core_mass_kg"] = serde_json::json!(5.111);
    robot["core_inertia_kgm2"] = serde_json::Value::Null;
    robot["min_protrusion_m"] = serde_json::json!(0.0123);
    robot["friction_coefficient"] = serde_json::json!(0.777);
    let gait = &mut v["config"]["gait"];
    gait["theta0_deg"] = serde_json::json!(72.123);
    gait["r10_m"] = serde_json::json!(0.1471);
    gait["profile"] = serde_json::json!({"kind": "kind_s4", "rate_mps": 0.2233});
    gait["impact_model"] = serde_json::json!("impact_s5");
    v["config"]["simulation"]["cycles"] = serde_json::json!(7);
    v["config"]["simulation"]["sample_rate_hz"] = serde_json::json!(55.5);
    v["feasible"] = serde_json::json!(false);
    v["outcome"] =
        serde_json::json!({"status": "stalled", "reason": "reason-S6", "cycles_completed": 5});
    v["geometry"]["transition_height_m"] = serde_json::json!(0.2777);
    v["geometry"]["pivot_radius_m"] = serde_json::json!(0.5);
    v["model"]["required_beta_rate_radps"] = serde_json::json!(3.0);
    v["model"]["max_protrusion_m"] = serde_json::json!(0.2);
    v["checks"][0] = serde_json::json!({"name": "check_s7", "ok": false, "margin": -0.0456,
        "unit": "unit_s8", "detail": "detail-S9", "worst_time_s": 0.4321});
    let energy_check = v["checks"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| c["name"] == "phase2_energy")
        .unwrap();
    energy_check["margin"] = serde_json::json!(0.2);
    v["allowed_checks"] = serde_json::json!(["check_s7"]);
    v["suggestions"] = serde_json::json!([{"check": "check_s7", "key": "gait.key_s10",
        "unit": "mm_s", "current": 1.25, "value": 2.5, "side": "at_least",
        "passes_all_static": true}]);
    v["forces"]["config"]["model"] = serde_json::json!("model_s11");
    v["forces"]["models"][0] = serde_json::json!({"model": "fm_s12", "chosen": true,
        "max_mu_required": {"value": 0.6543, "time_s": 0.321, "index": 2},
        "min_normal_force_n": {"value": -1.75, "time_s": 0.123, "index": 1},
        "max_actuator_force_n": {"value": 98.5, "time_s": 0.0625, "index": 3},
        "normal_ok": false, "friction_ok": true, "nonpositive_normal_instants": 17});
    let cycle0 = &mut v["cycles"][0];
    cycle0["speed_before_braking_mps"] = serde_json::json!(0.9);
    cycle0["braking_loss_j"] = serde_json::json!(0.0301);
    cycle0["touchdown_loss_j"] = serde_json::json!(0.0402);
    cycle0["speed_jump_energy_j"] = serde_json::json!(0.0503);
    // The per-cycle actuator inputs in reverse order: they are matched by index.
    let energy = v["forces"]["energy"]["cycles"].as_array_mut().unwrap();
    energy.reverse();
    for c in energy.iter_mut() {
        let i = c["index"].as_f64().unwrap();
        c["input_j"] = serde_json::json!(11.5 + i);
    }
    let run = RunData::from_bytes(
        &serde_json::to_vec(&v).unwrap(),
        &read("completed", "trajectory.csv"),
        &read("completed", "legs.csv"),
        Some(&read("completed", "forces.csv")),
    )
    .unwrap();
    let html = render_html(&run).unwrap();
    let has = |needle: &str| assert!(html.contains(needle), "no `{needle}`");
    has("<title>diametral report: cfg-S3.toml</title>");
    has("<h1>Gait report: cfg-S3.toml</h1>");
    has(
        "<p class=\"sub\">toolname-S1 ver-S2 \u{b7} N = 3 legs, r = 0.1512 m, L = 0.6013 m, \
         M_d = 5.111 kg, \u{3b8}0 = 72.123 deg, r1,0 = 0.1471 m, profile kind s4, impact s5 \
         impacts, 7 cycles at 55.5 Hz</p>",
    );
    has("<footer>Made by toolname-S1 ver-S2 from");
    has("data-feasible=\"false\" data-status=\"stalled\"><span class=\"big\">INFEASIBLE</span>");
    has("outcome <b>stalled</b>, 5 cycle(s) completed.");
    has("<div id=\"outcome\" class=\"outcome\">Outcome: reason-S6</div>");
    has(
        "<li class=\"failed-check\" data-check=\"check_s7\"><b><code>check_s7</code> fails by \
         0.0456 unit_s8</b> <span class=\"allowed\">[allowed: the motion was simulated \
         anyway]</span>: detail-S9 <span class=\"when\">(worst at t = 0.4321 s)</span></li>",
    );
    has(
        "<tr class=\"fail\"><td><code>check_s7</code></td><td class=\"fail\">\u{2717} FAIL</td>\
         <td class=\"num\">-0.0456</td><td>unit_s8</td><td>detail-S9</td>\
         <td class=\"num\">0.4321</td></tr>",
    );
    has(
        "<li><code>check_s7</code>: <code>gait.key_s10 \u{2265} 2.5 mm_s (now 1.25 mm_s); \
         every static check then passes</code></li>",
    );
    has("core_inertia_kgm2 \u{2013}: the default 1/2 M_d r\u{b2}");
    has(
        "<tr><td><code>fm_s12</code> (decides the checks; plotted)</td>\
         <td class=\"num\">0.6543 at t = 0.321 s (contact 2)</td>\
         <td class=\"num\">-1.75 at t = 0.123 s (contact 1)</td>\
         <td class=\"num\">98.5 at t = 0.0625 s (leg 3)</td>\
         <td class=\"fail\">\u{2717} no</td><td class=\"pass\">\u{2713} yes</td>\
         <td class=\"num\">17</td></tr>",
    );
    // The figures: h, the Eq. 5 thresholds, the force model and the available friction.
    let motion = plots::motion_svg(&run).unwrap();
    assert!(motion.contains("h = 0.2777 m"));
    assert!(gait_svg(&run).unwrap().contains("h = 0.2777 m</text>"));
    let (before, after) = plots::eq5_thresholds(&run);
    assert!((before.unwrap() - (0.9 - 0.2)).abs() < 1e-15, "{before:?}");
    assert!((after.unwrap() - 3.0 * 0.5).abs() < 1e-15, "{after:?}");
    let forces = plots::forces_svg(&run).unwrap().unwrap();
    assert!(forces.contains("Forces and friction (model: model_s11)"));
    assert!(forces.contains("available \u{3bc} = 0.777"));
    // The energy flows of each cycle, its actuator input found by index.
    let flows = plots::cycle_energies(&run);
    assert_eq!(flows.len(), 3);
    assert_eq!(
        (
            flows[0].braking_loss_j,
            flows[0].touchdown_loss_j,
            flows[0].speed_jump_j
        ),
        (0.0301, 0.0402, 0.0503)
    );
    for c in &flows {
        assert_eq!(
            c.actuator_input_j,
            11.5 + f64::from(c.index),
            "cycle {}",
            c.index
        );
    }
    // The travel limits: the largest protrusion over `model.max_protrusion_m`, the least
    // under `config.robot.min_protrusion_m`, computed from the file's r1 and r2.
    let tr = &run.trajectory;
    let top = tr
        .r1
        .iter()
        .zip(&tr.r2)
        .map(|(a, b)| a.max(*b))
        .fold(f64::MIN, f64::max);
    let low = tr
        .r1
        .iter()
        .zip(&tr.r2)
        .map(|(a, b)| a.min(*b))
        .fold(f64::MAX, f64::min);
    let tv = plots::travel_violation(&run);
    assert_eq!(tv.over_m, top - 0.2);
    assert_eq!(tv.under_m, 0.0123 - low);
    // The label of the standalone figures.
    assert_eq!(
        super::html::run_label(&run),
        "cfg-S3.toml \u{b7} N = 3, r = 0.1512 m, L = 0.6013 m, \u{3b8}0 = 72.123 deg, \
         r1,0 = 0.1471 m, kind s4 0.2233 m/s, impact s5 impacts \u{b7} allowed: check_s7 \
         \u{b7} infeasible \u{b7} toolname-S1 ver-S2"
    );
}

/// A summary without a required field is one error naming it.
#[test]
fn a_missing_required_summary_field_is_an_error_naming_it() {
    let v: serde_json::Value = serde_json::from_slice(&read("completed", "summary.json")).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit); 5] = [
        ("`outcome`", |v| {
            v.as_object_mut().unwrap().remove("outcome");
        }),
        ("`status`", |v| {
            v["outcome"].as_object_mut().unwrap().remove("status");
        }),
        ("`config`", |v| {
            v.as_object_mut().unwrap().remove("config");
        }),
        ("`legs`", |v| {
            v["config"]["robot"].as_object_mut().unwrap().remove("legs");
        }),
        ("`config.robot.legs` = 1", |v| {
            v["config"]["robot"]["legs"] = serde_json::json!(1)
        }),
    ];
    for (want, edit) in cases {
        let mut s = v.clone();
        edit(&mut s);
        let err = RunData::from_bytes(
            &serde_json::to_vec(&s).unwrap(),
            &read("completed", "trajectory.csv"),
            &read("completed", "legs.csv"),
            None,
        )
        .unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains(want) && msg.contains("summary.json"),
            "{want}: {msg}"
        );
    }
}
