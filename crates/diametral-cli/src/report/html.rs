//! The self-contained HTML page: parameters, derived geometry, verdict with every check,
//! the per-cycle table, the plots and the animation, with CSS, scripts and SVG inline and no
//! reference to anything outside the file. The same run data always gives the same bytes.

use std::fmt::Write as _;

use anyhow::Result;
use serde::Deserialize;
use serde_json::{Map, Value};

use super::data::RunData;
use super::style::{self, esc, num, signed, unit_of};
use super::{animation, gait, plots, preview};
use crate::summary::PeakRecord;

const CSS: &str = include_str!("report.css");
const PAGE_JS: &str = include_str!("page.js");

/// Collects script errors and `console.error` calls into `#js-errors` and the root
/// element's `data-errors` attribute (read by the browser test).
const ERROR_HOOK: &str = "(function () {\n\
  'use strict';\n\
  var errors = [];\n\
  window.diametralErrors = errors;\n\
  function record(m) {\n\
    errors.push(String(m));\n\
    document.documentElement.setAttribute('data-errors', String(errors.length));\n\
    var el = document.getElementById('js-errors');\n\
    if (el) { el.textContent = errors.join('\\n'); }\n\
  }\n\
  window.addEventListener('error', function (e) { record('error: ' + e.message); });\n\
  window.addEventListener('unhandledrejection', function (e) { record('unhandled rejection: ' + e.reason); });\n\
  var original = console.error;\n\
  console.error = function () {\n\
    record('console.error: ' + Array.prototype.join.call(arguments, ' '));\n\
    return original.apply(console, arguments);\n\
  };\n\
}());\n";

/// Descriptions of the `geometry` fields, in display order.
const GEOMETRY: &[(&str, &str)] = &[
    (
        "R_m",
        "Radius R of the circle C describes in Phase I (Eq. 2)",
    ),
    (
        "step_length_m",
        "Step length a = 2R sin(180/N): forward travel per cycle",
    ),
    (
        "transition_height_m",
        "Height h of C at every transition (Eq. 9)",
    ),
    (
        "beta0_deg",
        "\u{3b2}0 = 180 \u{2212} 180/N \u{2212} \u{3b8}0",
    ),
    (
        "max_extension_m",
        "Largest protrusion a contact end needs, 2R sin \u{3b8}0 \u{2212} r",
    ),
    (
        "min_extension_m",
        "Least protrusion a contact end needs, r1,0",
    ),
    ("phi_deg", "Angle between neighbouring leg ends, 180/N"),
    ("theta0_deg", "\u{3b8}0"),
    ("pivot_radius_m", "Phase II pivot distance r + r1,0"),
    (
        "phase1_rotation_deg",
        "Core rotation in Phase I, \u{3b8}0 \u{2212} \u{3b2}0",
    ),
    (
        "phase2_rotation_deg",
        "Core rotation in Phase II, 180 \u{2212} 2\u{3b8}0",
    ),
    (
        "velocity_factor",
        "Speed factor of the paper's impact model (Eq. 4)",
    ),
    (
        "phase1_apex_height_m",
        "Highest point of C in Phase I (Eq. 7)",
    ),
    (
        "phase2_apex_height_m",
        "Highest point of C in Phase II (Eq. 7)",
    ),
    ("theta0_range_deg", "Feasible \u{3b8}0 interval (lo, hi]"),
    ("phase1_duration_s", "Duration of each Phase I"),
];

/// The documented fields of a `cycles` record, in display order.
const CYCLE_FIELDS: &[&str] = &[
    "index",
    "rear_end",
    "front_end",
    "phase1_start_s",
    "phase1_end_s",
    "speed_before_braking_mps",
    "speed_after_braking_mps",
    "braking_loss_j",
    "phase2_end_s",
    "phase2_apex_deg",
    "phase2_apex_s",
    "speed_before_touchdown_mps",
    "speed_after_touchdown_mps",
    "touchdown_loss_j",
    "profile_start_speed_mps",
    "touchdown_speed_jump_mps",
    "speed_jump_impulse_ns",
    "speed_jump_angular_impulse_nms",
    "speed_jump_energy_j",
    "start_z_m",
    "end_z_m",
];

/// Up to this many cycles the cycle table has one column per cycle; beyond, one row per
/// cycle.
const TRANSPOSE_CYCLES: usize = 8;

/// A JSON value as table text.
fn value_text(v: &Value) -> String {
    match v {
        Value::Null => "\u{2013}".to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), num),
        Value::String(s) => s.clone(),
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(value_text).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Object(_) => serde_json::to_string(v).unwrap_or_default(),
    }
}

fn is_num(v: &Value) -> bool {
    matches!(v, Value::Number(_) | Value::Null)
}

/// Flattens nested objects into `(dotted key, value)` rows.
fn flatten<'a>(prefix: &str, map: &'a Map<String, Value>, out: &mut Vec<(String, &'a Value)>) {
    for (k, v) in map {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Object(m) => flatten(&key, m, out),
            _ => out.push((key, v)),
        }
    }
}

fn kv_table(s: &mut String, id: &str, rows: &[(String, &Value, &str)]) {
    let _ = writeln!(
        s,
        "<table id=\"{id}\"><thead><tr><th>name</th><th>value</th><th>unit</th></tr></thead><tbody>"
    );
    for (key, v, desc) in rows {
        let title = if desc.is_empty() {
            String::new()
        } else {
            format!("<br><span class=\"sub\">{}</span>", esc(desc))
        };
        let cls = if is_num(v) { " class=\"num\"" } else { "" };
        let _ = writeln!(
            s,
            "<tr><td><code>{}</code>{title}</td><td{cls}>{}</td><td>{}</td></tr>",
            esc(key),
            esc(&value_text(v)),
            esc(unit_of(key))
        );
    }
    s.push_str("</tbody></table>\n");
}

fn parameters(s: &mut String, run: &RunData) {
    s.push_str("<div class=\"cols\">\n");
    let Some(config) = run.summary.section("config") else {
        s.push_str("<p class=\"note\">The summary has no config.</p></div>\n");
        return;
    };
    for (section, v) in config {
        let mut rows = Vec::new();
        match v {
            Value::Object(m) => flatten("", m, &mut rows),
            other => rows.push((section.clone(), other)),
        }
        let rows: Vec<(String, &Value, &str)> = rows.into_iter().map(|(k, v)| (k, v, "")).collect();
        let _ = writeln!(s, "<div><h3><code>{}</code></h3>", esc(section));
        kv_table(s, &format!("config-{}", esc(section)), &rows);
        s.push_str("</div>\n");
    }
    s.push_str("</div>\n");
    if run.summary.config.robot.core_inertia_kgm2 == Some(None) {
        s.push_str(
            "<p class=\"note\">core_inertia_kgm2 \u{2013}: the default 1/2 M_d r\u{b2} (a uniform disc), \
             listed under the derived mass properties.</p>\n",
        );
    }
}

fn geometry(s: &mut String, run: &RunData) {
    let Some(geo) = run.summary.section("geometry") else {
        s.push_str("<p class=\"note\">The summary has no geometry.</p>\n");
        return;
    };
    let mut rows: Vec<(String, &Value, &str)> = Vec::new();
    for (key, desc) in GEOMETRY {
        if let Some(v) = geo.get(*key) {
            rows.push((key.to_string(), v, desc));
        }
    }
    for (key, v) in geo {
        if !GEOMETRY.iter().any(|(k, _)| k == key) {
            rows.push((key.clone(), v, ""));
        }
    }
    s.push_str("<div class=\"cols\"><div>\n");
    kv_table(s, "geometry-table", &rows);
    s.push_str("</div>\n");
    if let Some(model) = run.summary.section("model") {
        let mut flat = Vec::new();
        flatten("", model, &mut flat);
        let rows: Vec<(String, &Value, &str)> = flat.into_iter().map(|(k, v)| (k, v, "")).collect();
        s.push_str("<div><h3>Derived mass properties and limits</h3>\n");
        kv_table(s, "model-table", &rows);
        s.push_str("</div>\n");
    }
    s.push_str("</div>\n");
}

/// The suggestions of `summary.json` (`suggestions`), as `(check, text)` lines.
fn suggestion_texts(run: &RunData) -> Vec<(String, String)> {
    run.summary
        .suggestions
        .iter()
        .filter_map(|c| {
            let value = c.value?;
            let current = c.current.unwrap_or(f64::NAN);
            let up = c.side.as_deref() == Some("at_least");
            let unit = match c.unit.as_deref() {
                Some("-") | None => String::new(),
                Some(u) => format!(" {u}"),
            };
            let all = c.passes_all_static;
            Some((
                c.check.clone(),
                format!(
                    "{} {} {}{unit} (now {}{unit}){}",
                    c.key,
                    if up { "\u{2265}" } else { "\u{2264}" },
                    crate::console::num_toward(value, up),
                    num(current),
                    if all {
                        "; every static check then passes"
                    } else {
                        "; other static checks still fail"
                    }
                ),
            ))
        })
        .collect()
}

/// The first screen: the verdict, every failed check on its own line (what, by how much,
/// where and when), the outcome, and the smallest change passing each failed static check.
fn verdict(s: &mut String, run: &RunData) {
    let sm = &run.summary;
    let failed: Vec<_> = sm.checks.iter().filter(|c| !c.ok).collect();
    let allowed = &sm.allowed_checks;
    let cls = if sm.feasible { "ok" } else { "bad" };
    let word = if sm.feasible {
        "FEASIBLE"
    } else {
        "INFEASIBLE"
    };
    let cycles = sm
        .outcome
        .cycles_completed
        .map_or(String::new(), |c| format!(", {c} cycle(s) completed"));
    let _ = writeln!(
        s,
        "<div id=\"verdict\" class=\"verdict {cls}\" data-feasible=\"{}\" data-status=\"{}\">\
         <span class=\"big\">{word}</span> \u{2014} {}; outcome <b>{}</b>{cycles}.",
        sm.feasible,
        sm.outcome.status.name(),
        if failed.is_empty() {
            format!("all {} checks pass", sm.checks.len())
        } else {
            format!("{} of {} checks failed", failed.len(), sm.checks.len())
        },
        sm.outcome.status.name().replace('_', " "),
    );
    if !failed.is_empty() {
        s.push_str("<ul id=\"failed-checks\">\n");
        for c in &failed {
            let by = match c.margin {
                Some(m) => {
                    let unit = if c.unit == "ratio" || c.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {}", c.unit)
                    };
                    format!(" fails by {}{unit}", num(m.abs()))
                }
                None => " fails".to_string(),
            };
            let when = c.worst_time_s.map_or(String::new(), |t| {
                format!(" <span class=\"when\">(worst at t = {} s)</span>", num(t))
            });
            let allowed_note = if allowed.contains(&c.name) {
                " <span class=\"allowed\">[allowed: the motion was simulated anyway]</span>"
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "<li class=\"failed-check\" data-check=\"{0}\"><b><code>{0}</code>{by}</b>{allowed_note}: {1}{when}</li>",
                esc(&c.name),
                esc(&c.detail),
            );
        }
        s.push_str("</ul>\n");
    }
    let _ = writeln!(
        s,
        "<div id=\"outcome\" class=\"outcome\">Outcome: {}</div>",
        esc(&sm.outcome.reason)
    );
    let suggestions = suggestion_texts(run);
    if !suggestions.is_empty() {
        s.push_str(
            "<div id=\"suggestions\">Smallest single change that passes each failed static check \
             (all other keys unchanged):<ul>\n",
        );
        for (check, text) in &suggestions {
            let _ = writeln!(
                s,
                "<li><code>{}</code>: <code>{}</code></li>",
                esc(check),
                esc(text)
            );
        }
        s.push_str("</ul></div>\n");
    }
    s.push_str("</div>\n");
}

fn checks(s: &mut String, run: &RunData) {
    s.push_str(
        "<div class=\"scroll\"><table id=\"checks-table\"><thead><tr>\
         <th>check</th><th>result</th><th>margin</th><th>unit</th><th>detail</th><th>worst at [s]</th>\
         </tr></thead><tbody>\n",
    );
    for c in &run.summary.checks {
        let _ = writeln!(
            s,
            "<tr class=\"{}\"><td><code>{}</code></td><td class=\"{}\">{}</td><td class=\"num\">{}</td>\
             <td>{}</td><td>{}</td><td class=\"num\">{}</td></tr>",
            if c.ok { "pass" } else { "fail" },
            esc(&c.name),
            if c.ok { "pass" } else { "fail" },
            if c.ok {
                "\u{2713} pass"
            } else {
                "\u{2717} FAIL"
            },
            esc(&signed(c.margin.unwrap_or(f64::NAN))),
            esc(&c.unit),
            esc(&c.detail),
            c.worst_time_s.map_or("\u{2013}".to_string(), num)
        );
    }
    s.push_str(
        "</tbody></table></div>\n<p class=\"note\">Margin: positive passes by that much, negative \
         fails by that much, in the check's unit.</p>\n",
    );
}

fn cycles(s: &mut String, run: &RunData) {
    // Every field of every record as written, the documented ones first.
    let recs: Vec<&Map<String, Value>> = run
        .summary
        .document
        .get("cycles")
        .and_then(Value::as_array)
        .map_or(Vec::new(), |a| {
            a.iter().filter_map(Value::as_object).collect()
        });
    if recs.is_empty() {
        s.push_str("<p class=\"note\">No cycle started.</p>\n");
        return;
    }
    let mut fields: Vec<&str> = CYCLE_FIELDS
        .iter()
        .copied()
        .filter(|f| recs.iter().any(|r| r.contains_key(*f)))
        .collect();
    for r in &recs {
        for k in r.keys() {
            if !fields.contains(&k.as_str()) {
                fields.push(k);
            }
        }
    }
    s.push_str("<div class=\"scroll\"><table id=\"cycles-table\">");
    if recs.len() <= TRANSPOSE_CYCLES {
        // One column per cycle, one row per field: a few cycles read best side by side.
        s.push_str("<thead><tr><th>field</th><th>unit</th>");
        for r in &recs {
            let idx = r.get("index").map_or("?".to_string(), value_text);
            let _ = write!(s, "<th>cycle {}</th>", esc(&idx));
        }
        s.push_str("</tr></thead><tbody>\n");
        for f in fields {
            let _ = write!(
                s,
                "<tr><td><code>{}</code></td><td>{}</td>",
                esc(f),
                esc(unit_of(f))
            );
            for r in &recs {
                let v = r.get(f).unwrap_or(&Value::Null);
                let _ = write!(s, "<td class=\"num\">{}</td>", esc(&value_text(v)));
            }
            s.push_str("</tr>\n");
        }
    } else {
        // Many cycles: one row per cycle, like the JSON records.
        s.push_str("<thead><tr>");
        for f in &fields {
            let unit = unit_of(f);
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" [{unit}]")
            };
            let _ = write!(s, "<th><code>{}</code>{}</th>", esc(f), esc(&unit));
        }
        s.push_str("</tr></thead><tbody>\n");
        for r in &recs {
            s.push_str("<tr class=\"cycle-row\">");
            for f in &fields {
                let v = r.get(*f).unwrap_or(&Value::Null);
                let _ = write!(s, "<td class=\"num\">{}</td>", esc(&value_text(v)));
            }
            s.push_str("</tr>\n");
        }
    }
    s.push_str("</tbody></table></div>\n<p class=\"note\">\u{2013}: no value (the event did not happen).</p>\n");
}

fn figure(s: &mut String, id: &str, svg: &str, caption: &str) {
    let _ = writeln!(s, "<figure class=\"plot\" id=\"{id}\">");
    s.push_str(svg.trim());
    let _ = writeln!(s, "\n<figcaption>{caption}</figcaption>\n</figure>");
}

fn plots_section(s: &mut String, run: &RunData) -> Result<()> {
    if !run.has_motion() {
        return not_started_plots(s, run);
    }
    let (events, cut) = gait::drawn_events(run);
    let names: Vec<String> = events
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let name = if k == 0 {
                "C".to_string()
            } else {
                format!("C{k}")
            };
            format!("{name} {} (t = {} s)", e.kind.replace('_', " "), num(e.t))
        })
        .collect();
    figure(
        s,
        "plot-gait",
        &gait::gait_svg(run)?,
        &format!(
            "Gait diagram (cf. the paper's Fig. 4): path of the centre C (black) and the robot at every \
             transition, equal scales. {}{}",
            esc(&names.join("; ")),
            if cut {
                "; later cycles not drawn."
            } else {
                "."
            }
        ),
    );
    figure(
        s,
        "plot-motion",
        &plots::motion_svg(run)?,
        "Motion trajectories (cf. Figs. 7 and 9). Blue bands: Phase I (two contacts); orange bands: \
         Phase II (one contact). Vertical lines: B = braking (dashed), T = touchdown, red = stall, purple = \
         fall back; the number is the cycle. The angle panel's dashed line is \u{3b2} = 90\u{b0}, the apex Phase II \
         must pass; the speed panel shows |v_C| with its impulsive drops at braking and touchdown, and the \
         speeds the corrected Eq. 5 needs: before braking (red) and after it (pink, \u{3c1} times the least \u{3b2}-dot).",
    );
    match plots::forces_svg(run)? {
        Some(svg) => {
            figure(
                s,
                "plot-forces",
                &svg,
                "Forces and friction in the paper's convention (Fig. 8): the actuator force at the rear \
                 (F_m1, end P) and the front (F_m2, end Q, the Phase II pivot) contact end, positive when it pushes \
                 the end against the ground; the normal and tangential (dashed) ground force of each contact; the \
                 signed friction ratios \u{3bc}1, \u{3bc}2 = tangential / normal with the available friction as \
                 \u{b1}\u{3bc} lines (gaps: no such contact, or beyond the axis where a normal force vanishes). Red \
                 shading: a force check fails there (a normal force below zero, or more friction needed than \
                 available); the animation's status line says so at those times.",
            );
            force_analysis(s, run);
        }
        None => s.push_str(
            "<p class=\"note\" id=\"forces-none\">Forces were not computed for this run (no \
             <code>forces.csv</code>).</p>\n",
        ),
    }
    figure(
        s,
        "plot-energy",
        &plots::energy_svg(run)?,
        "Energy of the core (kinetic, potential M g y, total) and the energy flows of every cycle: the \
         energy Phase I adds (change of total energy), the actuators' input under the force model (when \
         forces were computed), the energy the speed jump at the next Phase I start adds, the kinetic \
         energy lost at braking and at touchdown, and the net change.",
    );
    Ok(())
}

/// The figures of a run that did not start: its first Phase I in closed form (see
/// [`preview::phase_one`]), the gait diagram at the start and at braking and the Phase I
/// profiles with the failing quantity marked.
fn not_started_plots(s: &mut String, run: &RunData) -> Result<()> {
    let reason = esc(&run.summary.outcome.reason);
    let p1 = match preview::phase_one(run) {
        Ok(Some(p1)) => p1,
        Ok(None) => {
            let _ = writeln!(
                s,
                "<p class=\"note\" id=\"plots-none\">The run did not start ({reason}), so there is no motion to plot.</p>"
            );
            return Ok(());
        }
        Err(e) => {
            let _ = writeln!(
                s,
                "<p class=\"note\" id=\"plots-none\">The run did not start ({reason}); its Phase I cannot be drawn either: {}.</p>",
                esc(&format!("{e:#}"))
            );
            return Ok(());
        }
    };
    let failed: Vec<&str> = preview::stopping_failures(run)
        .into_iter()
        .map(|k| k.name())
        .collect();
    let _ = writeln!(
        s,
        "<p class=\"note\" id=\"plots-none\">The run did not start ({reason}). The figures show its first \
         Phase I in closed form, the motion the robot would have to make (what <code>simulate --allow {}</code> \
         runs), with the failing quantity marked; there is no Phase II and no animation.</p>",
        esc(&failed.join(","))
    );
    figure(
        s,
        "plot-gait",
        &gait::gait_svg(&p1)?,
        "Gait diagram of the first Phase I (closed form; the run did not start): the robot at the start \
         (C) and at braking (C1), equal scales.",
    );
    let v = plots::travel_violation(&p1);
    let mut marked = Vec::new();
    if v.over_m > 0.0 {
        marked.push(format!(
            "a contact end must protrude {} mm more than the available travel L \u{2212} 2r \u{2212} least \
             protrusion allows (largest at t = {} s; red shading where it exceeds; the smallest changes that \
             fit are listed under the verdict)",
            num(1e3 * v.over_m),
            num(v.over_t)
        ));
    }
    if v.under_m > 0.0 {
        marked.push(format!(
            "a contact end protrudes {} mm less than the least protrusion (shaded)",
            num(1e3 * v.under_m)
        ));
    }
    figure(
        s,
        "plot-phase1",
        &plots::phase1_profile_svg(&p1)?,
        &format!(
            "Phase I profiles in closed form (cf. Fig. 9): \u{3b8} and \u{3b2}, the protrusions r1 (rear) and r2 \
             (front) of the contact ends against the available travel (red dashed) and the least protrusion, and \
             the height of C against the core radius. {}",
            if marked.is_empty() {
                "No protrusion leaves its range.".to_string()
            } else {
                format!("Marked: {}.", esc(&marked.join("; ")))
            }
        ),
    );
    Ok(())
}

/// A peak of the force analysis as written, `{value, time_s, index}` (see [`peak_text`]), or
/// any other value, as text.
fn extreme_text(v: &Value, index_name: &str) -> String {
    match v {
        Value::Object(m) if m.contains_key("value") => match PeakRecord::deserialize(v) {
            Ok(p) => peak_text(Some(&p), index_name),
            Err(_) => value_text(v),
        },
        other => value_text(other),
    }
}

/// A typed peak of the force analysis as text (as [`extreme_text`]; `\u{2013}` when
/// missing).
fn peak_text(p: Option<&PeakRecord>, index_name: &str) -> String {
    let Some(p) = p else {
        return "\u{2013}".to_string();
    };
    let mut out = p.value.map_or("\u{2013}".to_string(), num);
    if let Some(t) = p.time_s {
        let _ = write!(out, " at t = {} s", num(t));
    }
    if let Some(i) = p.index {
        let _ = write!(out, " ({index_name} {i})");
    }
    out
}

/// Which index an extreme's `index` counts: legs for actuator quantities, contacts for
/// ground quantities.
fn index_name(key: &str) -> &'static str {
    if key.contains("normal") || key.contains("tangential") || key.contains("mu") {
        "contact"
    } else {
        "leg"
    }
}

/// The summary's force analysis (`forces`): what every force model needs, the run's peaks
/// and the energy totals. Nothing when the summary has none.
fn force_analysis(s: &mut String, run: &RunData) {
    let Some(forces) = run.summary.section("forces") else {
        return;
    };
    if let Some(models) = run.summary.forces.as_ref().and_then(|f| f.models.as_ref()) {
        s.push_str(
            "<h3>Force models</h3>\n<div class=\"scroll\"><table id=\"force-models\"><thead><tr><th>model</th>\
             <th>max \u{3bc} required</th><th>min normal force [N]</th><th>max actuator force [N]</th>\
             <th>normal forces \u{2265} 0</th><th>friction within \u{3bc}</th><th>instants with normal \u{2264} 0</th>\
             </tr></thead><tbody>\n",
        );
        for m in models {
            let flag = |ok: Option<bool>| match ok {
                Some(true) => "<td class=\"pass\">\u{2713} yes</td>",
                Some(false) => "<td class=\"fail\">\u{2717} no</td>",
                None => "<td>\u{2013}</td>",
            };
            let _ = writeln!(
                s,
                "<tr><td><code>{}</code>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
                 <td class=\"num\">{}</td>{}{}<td class=\"num\">{}</td></tr>",
                esc(m.model.as_deref().unwrap_or("?")),
                if m.chosen {
                    " (decides the checks; plotted)"
                } else {
                    ""
                },
                esc(&peak_text(m.max_mu_required.as_ref(), "contact")),
                esc(&peak_text(m.min_normal_force_n.as_ref(), "contact")),
                esc(&peak_text(m.max_actuator_force_n.as_ref(), "leg")),
                flag(m.normal_ok),
                flag(m.friction_ok),
                m.nonpositive_normal_instants
                    .map_or("\u{2013}".to_string(), |n| num(n as f64)),
            );
        }
        s.push_str("</tbody></table></div>\n");
    }
    s.push_str("<div class=\"cols\">\n");
    if let Some(peaks) = forces
        .get("run")
        .and_then(|r| r.get("all"))
        .and_then(Value::as_object)
    {
        s.push_str(
            "<div><h3>Peaks over the run</h3>\n<table id=\"force-peaks\"><thead><tr><th>name</th><th>value</th>\
             <th>unit</th></tr></thead><tbody>\n",
        );
        for (key, v) in peaks {
            let _ = writeln!(
                s,
                "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td></tr>",
                esc(key),
                esc(&extreme_text(v, index_name(key))),
                esc(unit_of(key))
            );
        }
        s.push_str("</tbody></table></div>\n");
    }
    if let Some(energy) = forces.get("energy").and_then(Value::as_object) {
        let rows: Vec<(String, &Value, &str)> = energy
            .iter()
            .filter(|(k, v)| *k != "cycles" && !v.is_object() && !v.is_array())
            .map(|(k, v)| (k.clone(), v, ""))
            .collect();
        s.push_str("<div><h3>Energy and cost of transport</h3>\n");
        kv_table(s, "force-energy", &rows);
        s.push_str("</div>\n");
    }
    s.push_str("</div>\n");
}

/// A section that the reader can fold: `<details>` with the heading as its summary.
fn collapsible(s: &mut String, id: &str, title: &str, open: bool, body: impl FnOnce(&mut String)) {
    let _ = writeln!(
        s,
        "<details id=\"{id}\" class=\"section\"{}><summary><h2>{title}</h2></summary>",
        if open { " open" } else { "" }
    );
    body(s);
    s.push_str("</details>\n");
}

/// One line naming the run for a standalone figure: config or preset, key parameters,
/// allowed failures and the tool version.
pub fn run_label(run: &RunData) -> String {
    let sm = &run.summary;
    let gait = &sm.config.gait;
    let allowed = &sm.allowed_checks;
    format!(
        "{} \u{b7} N = {}, r = {} m, L = {} m, \u{3b8}0 = {} deg, r1,0 = {} m, {}, {} impacts{} \u{b7} {} \u{b7} {} {}",
        heading(run),
        sm.config.robot.legs,
        num(sm.config.robot.core_radius_m),
        num(sm.config.robot.leg_length_m),
        number_or_unknown(gait.theta0_deg),
        number_or_unknown(gait.r10_m),
        profile_text(run),
        text_or_unknown(gait.impact_model.as_deref()).replace('_', " "),
        if allowed.is_empty() {
            String::new()
        } else {
            format!(" \u{b7} allowed: {}", allowed.join(", "))
        },
        if sm.feasible {
            "feasible"
        } else {
            "infeasible"
        },
        sm.tool.name,
        sm.tool.version
    )
}

/// A number of the config as text, `?` when the summary has none.
fn number_or_unknown(x: Option<f64>) -> String {
    x.map_or("?".to_string(), num)
}

/// A name of the config, `?` when the summary has none.
fn text_or_unknown(s: Option<&str>) -> &str {
    s.unwrap_or("?")
}

/// The profile in words: its kind and, for a constant rate, the rate.
fn profile_text(run: &RunData) -> String {
    let profile = &run.summary.config.gait.profile;
    let kind = text_or_unknown(profile.kind.as_deref()).replace('_', " ");
    match profile.rate_mps {
        Some(v) => format!("{kind} {} m/s", num(v)),
        None => kind,
    }
}

/// The run's name: `preset NAME`, the config file's path, or `run` when not recorded.
fn heading(run: &RunData) -> String {
    run.summary
        .source
        .as_ref()
        .map_or("run".to_string(), ToString::to_string)
}

/// The start of a page of the report's style, up to its open `<head>`: the doctype, the
/// `title` (escaped here) and the style sheet with the palette as CSS variables, then
/// `extra_css`.
pub(crate) fn page_head(s: &mut String, title: &str, extra_css: &str) {
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    s.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(s, "<title>{}</title>", esc(title));
    let _ = writeln!(
        s,
        "<style>\n:root {{ --ink: {}; --muted: {}; --line: {}; --good: {}; --alert: {}; --p1: {}; --p2: {}; \
         --font: {}; }}\n{CSS}{extra_css}</style>",
        style::INK.hex(),
        style::MUTED.hex(),
        style::GRID.hex(),
        style::GOOD.hex(),
        style::ALERT.hex(),
        style::PHASE1_BAND.hex(),
        style::PHASE2_BAND.hex(),
        style::FONT
    );
}

/// Renders the whole report page.
pub fn render_html(run: &RunData) -> Result<String> {
    let sm = &run.summary;
    let config = &sm.config;
    let label = heading(run);
    let mut s = String::with_capacity(256 * 1024);
    page_head(&mut s, &format!("diametral report: {label}"), "");
    let _ = writeln!(s, "<script>\n{ERROR_HOOK}</script>\n</head>\n<body>");
    let _ = writeln!(s, "<h1>Gait report: {}</h1>", esc(&label));
    let _ = writeln!(
        s,
        "<p class=\"sub\">{} {} \u{b7} N = {} legs, r = {} m, L = {} m, M_d = {} kg, \u{3b8}0 = {} deg, r1,0 = {} m, \
         profile {}, {} impacts, {} cycles at {} Hz</p>",
        esc(&sm.tool.name),
        esc(&sm.tool.version),
        config.robot.legs,
        num(config.robot.core_radius_m),
        num(config.robot.leg_length_m),
        esc(&number_or_unknown(config.robot.core_mass_kg)),
        esc(&number_or_unknown(config.gait.theta0_deg)),
        esc(&number_or_unknown(config.gait.r10_m)),
        esc(&text_or_unknown(config.gait.profile.kind.as_deref()).replace('_', " ")),
        esc(&text_or_unknown(config.gait.impact_model.as_deref()).replace('_', " ")),
        esc(&number_or_unknown(config.simulation.cycles.map(f64::from))),
        esc(&number_or_unknown(config.simulation.sample_rate_hz)),
    );
    s.push_str("<pre id=\"js-errors\"></pre>\n");
    verdict(&mut s, run);
    s.push_str(
        "<nav><a href=\"#plots\">plots</a><a href=\"#animation\">animation</a>\
         <a href=\"#checks\">checks</a><a href=\"#cycles\">cycles</a>\
         <a href=\"#parameters\">parameters</a><a href=\"#geometry\">geometry</a></nav>\n",
    );
    // The figures first, then the tables (collapsible; the parameters and the geometry
    // start closed).
    s.push_str("<h2 id=\"plots\">Plots</h2>\n");
    plots_section(&mut s, run)?;
    s.push_str("<h2 id=\"animation\">Animation</h2>\n");
    s.push_str(&animation::section(run));
    collapsible(&mut s, "checks", "Checks", true, |s| checks(s, run));
    collapsible(&mut s, "cycles", "Cycles", true, |s| cycles(s, run));
    collapsible(&mut s, "parameters", "Parameters", false, |s| {
        parameters(s, run)
    });
    collapsible(&mut s, "geometry", "Derived geometry", false, |s| {
        geometry(s, run)
    });
    let files = if run.forces.is_some() {
        "summary.json, trajectory.csv, legs.csv and forces.csv"
    } else {
        "summary.json, trajectory.csv and legs.csv"
    };
    let _ = writeln!(
        s,
        "<footer>Made by {} {} from {files}; <code>diametral report DIR</code> rebuilds it from those \
         files.</footer>",
        esc(&sm.tool.name),
        esc(&sm.tool.version)
    );
    if run.has_motion() {
        let _ = writeln!(s, "<script>\n{}</script>", animation::SCRIPT);
    }
    let _ = writeln!(s, "<script>\n{PAGE_JS}</script>\n</body>\n</html>");
    Ok(s)
}
