//! The animation: an inline SVG stage (ground, centre trace, core, all 2N leg ends, contact
//! markers) that the inline script `animation.js` moves through the run at true time scale,
//! from the samples embedded as compact JSON in `<script type="application/json"
//! id="anim-data">`.
//!
//! Controls: `#play` (play/pause), `#scrub` (time), `#speed` (0.1x to 2x). The page's URL
//! hash `#t=0.3` sets the time to 0.3 s and pauses, `#play` starts playing; scripts can use
//! `window.diametralAnim = { setTime(t), play(), pause(), t }`.

use std::fmt::Write as _;

use super::data::RunData;
use super::style::{self, coord, esc};

/// The animation's script.
pub const SCRIPT: &str = include_str!("animation.js");

/// Largest number of samples embedded (longer runs are thinned, keeping every event row).
const MAX_FRAMES: usize = 20_000;

/// Width of the stage \[px\].
const STAGE_WIDTH: f64 = 920.0;
/// Largest stage height \[px\].
const STAGE_MAX_HEIGHT: f64 = 460.0;
/// Margin around the world \[px\].
const MARGIN: f64 = 16.0;

/// Playback speeds offered, as (value, label); the default is true time (1x).
pub const SPEEDS: [(&str, &str); 5] = [
    ("0.1", "0.1\u{d7}"),
    ("0.25", "0.25\u{d7}"),
    ("0.5", "0.5\u{d7}"),
    ("1", "1\u{d7} (true time)"),
    ("2", "2\u{d7}"),
];

fn array(s: &mut String, name: &str, xs: impl Iterator<Item = f64>, decimals: usize) {
    let _ = write!(s, "\"{name}\":[");
    for (k, x) in xs.enumerate() {
        if k > 0 {
            s.push(',');
        }
        if x.is_finite() {
            s.push_str(&coord(x, decimals));
        } else {
            s.push_str("null");
        }
    }
    s.push_str("],");
}

/// JSON text safe inside a `<script>` element.
fn json_str(v: &str) -> String {
    serde_json::to_string(v)
        .unwrap_or_else(|_| "\"\"".to_string())
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

/// The stage's mapping from metres to pixels.
struct Stage {
    scale: f64,
    z_min: f64,
    /// Pixel column of `z_min`.
    left: f64,
    base_y: f64,
    world_width: f64,
    height: f64,
}

fn stage(run: &RunData) -> Stage {
    let tr = &run.trajectory;
    let robot = &run.summary.config.robot;
    let reach = robot.leg_length_m - robot.core_radius_m;
    let (mut z_lo, mut z_hi, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for i in 0..tr.len() {
        z_lo = z_lo.min(tr.z[i]);
        z_hi = z_hi.max(tr.z[i]);
        y_hi = y_hi.max(tr.y[i]);
    }
    let (z_min, z_max) = (z_lo - reach, z_hi + reach);
    let (y_min, y_max) = (-0.06 * reach, y_hi + reach);
    let full = z_max - z_min;
    // At most about three robots wide in view; a longer run scrolls with the robot.
    let window = full.min(7.0 * reach);
    let view_w = STAGE_WIDTH - 2.0 * MARGIN;
    let scale = (view_w / window).min((STAGE_MAX_HEIGHT - 2.0 * MARGIN) / (y_max - y_min));
    // A world narrower than the stage is centred in it.
    let content = full * scale + 2.0 * MARGIN;
    let world_width = content.max(STAGE_WIDTH);
    Stage {
        scale,
        z_min,
        left: MARGIN + 0.5 * (world_width - content),
        base_y: MARGIN + y_max * scale,
        world_width,
        height: ((y_max - y_min) * scale + 2.0 * MARGIN).ceil(),
    }
}

/// The animation section (stage, controls, status line and data), or a note when the run
/// has no motion.
pub fn section(run: &RunData) -> String {
    let mut s = String::new();
    if !run.has_motion() {
        s.push_str(
            "<p class=\"note\" id=\"anim-none\">The run did not start, so there is no motion to \
             animate.</p>\n",
        );
        return s;
    }
    let tr = &run.trajectory;
    let robot = &run.summary.config.robot;
    let st = stage(run);
    let ends = robot.ends();
    let (t0, t1) = tr.span();
    let w = STAGE_WIDTH;
    let h = st.height;
    let x = |z: f64| coord(st.left + (z - st.z_min) * st.scale, 2);
    let y = |y: f64| coord(st.base_y - y * st.scale, 2);
    // Controls.
    let _ = writeln!(
        s,
        "<div class=\"controls\">\n<button id=\"play\" type=\"button\">Play</button>\n\
         <input id=\"scrub\" type=\"range\" min=\"{}\" max=\"{}\" step=\"any\" value=\"{}\" aria-label=\"time\" \
         list=\"anim-events\">\n\
         <span id=\"time\" class=\"mono\">t = {} s</span>\n<label>speed <select id=\"speed\">",
        t0,
        t1,
        t0,
        coord(t0, 3)
    );
    for (value, label) in SPEEDS {
        let sel = if value == "1" { " selected" } else { "" };
        let _ = writeln!(s, "<option value=\"{value}\"{sel}>{label}</option>");
    }
    s.push_str("</select></label>\n</div>\n");
    // Every switch as a tick on the time slider.
    s.push_str("<datalist id=\"anim-events\">");
    for e in tr.events() {
        let _ = write!(
            s,
            "<option value=\"{}\" label=\"{}\"></option>",
            e.t,
            esc(&e.kind.replace('_', " "))
        );
    }
    s.push_str("</datalist>\n");
    let _ = writeln!(
        s,
        "<p id=\"status\" class=\"status\">t = {} s</p>",
        coord(t0, 3)
    );
    // Stage: a world group the script scrolls, holding ground, trace and robot.
    let _ = writeln!(
        s,
        "<svg id=\"anim-svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         xmlns=\"http://www.w3.org/2000/svg\" font-family=\"{}\" data-t=\"{}\">",
        esc(style::FONT),
        t0
    );
    let _ = writeln!(s, "<rect width=\"{w}\" height=\"{h}\" fill=\"#fbfbf8\"/>");
    s.push_str("<g id=\"world\">\n");
    let gz0 = st.z_min - (st.left - 4.0) / st.scale;
    let gz1 = st.z_min + (st.world_width - st.left - 4.0) / st.scale;
    let _ = writeln!(
        s,
        "<rect x=\"0\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"0.15\"/>\
         <line id=\"ground\" x1=\"0\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"2\"/>",
        y(0.0),
        coord(st.world_width, 1),
        coord(h, 1),
        style::GROUND.hex(),
        y(0.0),
        coord(st.world_width, 1),
        y(0.0),
        style::GROUND.hex()
    );
    // Distance marks every 0.1 m (or coarser) along the ground.
    let marks = style::ticks(gz0, gz1, ((gz1 - gz0) / 0.1).clamp(4.0, 400.0) as usize);
    for z in marks {
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\"/><text x=\"{}\" y=\"{}\" \
             font-size=\"10\" text-anchor=\"middle\" fill=\"{}\">{}</text>",
            x(z),
            y(0.0),
            x(z),
            coord(st.base_y + 6.0, 2),
            style::GROUND.hex(),
            x(z),
            coord(st.base_y + 15.0, 2),
            style::MUTED.hex(),
            style::num(z)
        );
    }
    if let Some(hh) = crate::summary::finite(run.summary.geometry.transition_height_m) {
        let _ = writeln!(
            s,
            "<line x1=\"0\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-dasharray=\"6 4\" opacity=\"0.6\"/>",
            y(hh),
            coord(st.world_width, 1),
            y(hh),
            style::MUTED.hex()
        );
    }
    let _ = writeln!(
        s,
        "<polyline id=\"trace\" points=\"\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\" opacity=\"0.8\"/>",
        style::INK.hex()
    );
    let _ = writeln!(s, "<g id=\"robot\">");
    for e in 0..ends {
        let _ = writeln!(
            s,
            "<line id=\"end-{}\" class=\"leg\" x1=\"0\" y1=\"0\" x2=\"0\" y2=\"0\" stroke=\"{}\" stroke-width=\"4\" \
             stroke-linecap=\"round\"/>",
            e + 1,
            style::series(0).hex()
        );
    }
    let _ = writeln!(
        s,
        "<circle id=\"core\" cx=\"0\" cy=\"0\" r=\"{}\" fill=\"{}\" fill-opacity=\"0.18\" stroke=\"{}\" stroke-width=\"2\"/>",
        coord(robot.core_radius_m * st.scale, 2),
        style::series(0).hex(),
        style::series(0).hex()
    );
    let _ = writeln!(
        s,
        "<line id=\"end1-mark\" x1=\"0\" y1=\"0\" x2=\"0\" y2=\"0\" stroke=\"{}\" stroke-width=\"2\"/>",
        style::INK.hex()
    );
    let _ = writeln!(
        s,
        "<circle id=\"center\" cx=\"0\" cy=\"0\" r=\"3\" fill=\"{}\"/>",
        style::INK.hex()
    );
    for k in 0..2 {
        let _ = writeln!(
            s,
            "<circle id=\"contact-{k}\" class=\"contact\" cx=\"0\" cy=\"0\" r=\"6\" fill=\"{}\" stroke=\"#ffffff\" \
             stroke-width=\"1.5\" visibility=\"hidden\"/>",
            style::series(1).hex()
        );
    }
    s.push_str("</g>\n</g>\n</svg>\n");
    let _ = writeln!(
        s,
        "<p class=\"note\">Core and all {ends} leg ends at their scheduled protrusions; the thick ends and \
         orange dots are the ground contacts; the black tick marks end 1; the line is the path of the centre \
         so far. Dashed: the transition height h.</p>"
    );
    s.push_str("<script type=\"application/json\" id=\"anim-data\">");
    s.push_str(&data_json(run, &st));
    s.push_str("</script>\n");
    s
}

/// The embedded samples and stage constants.
fn data_json(run: &RunData, st: &Stage) -> String {
    let tr = &run.trajectory;
    let robot = &run.summary.config.robot;
    let n = tr.len();
    let step = n.div_ceil(MAX_FRAMES).max(1);
    let rows: Vec<usize> = (0..n)
        .filter(|&i| i % step == 0 || i + 1 == n || !tr.event[i].is_empty())
        .collect();
    let mut s = String::from("{");
    let _ = write!(
        s,
        "\"r\":{},\"legs\":{},\"travel\":{},\"scale\":{},\"zMin\":{},\"baseY\":{},\"margin\":{},\
         \"worldWidth\":{},\"viewWidth\":{},\"status\":{},",
        robot.core_radius_m,
        robot.legs,
        robot.leg_travel_m(),
        coord(st.scale, 6),
        coord(st.z_min, 6),
        coord(st.base_y, 3),
        coord(st.left, 3),
        coord(st.world_width, 2),
        STAGE_WIDTH,
        json_str(run.summary.outcome.status.name())
    );
    array(&mut s, "t", rows.iter().map(|&i| tr.t[i]), 7);
    array(&mut s, "z", rows.iter().map(|&i| tr.z[i]), 6);
    array(&mut s, "y", rows.iter().map(|&i| tr.y[i]), 6);
    array(
        &mut s,
        "angle",
        rows.iter().map(|&i| tr.core_angle_deg[i]),
        4,
    );
    array(&mut s, "theta", rows.iter().map(|&i| tr.theta_deg[i]), 3);
    array(&mut s, "beta", rows.iter().map(|&i| tr.beta_deg[i]), 3);
    array(
        &mut s,
        "phase",
        rows.iter().map(|&i| f64::from(tr.phase[i])),
        0,
    );
    array(
        &mut s,
        "cycle",
        rows.iter().map(|&i| f64::from(tr.cycle[i])),
        0,
    );
    s.push_str("\"ends\":[");
    for (k, leg) in run.legs.protrusion.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        s.push('[');
        for (j, &i) in rows.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            s.push_str(&coord(leg[i], 6));
        }
        s.push(']');
    }
    s.push_str("],\"events\":[");
    for (k, e) in tr.events().iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        let _ = write!(
            s,
            "{{\"t\":{},\"kind\":{},\"cycle\":{},\"beta\":{}}}",
            coord(e.t, 7),
            json_str(&e.kind),
            e.cycle,
            coord(tr.beta_deg[e.first_row], 3)
        );
    }
    // The intervals where a force check fails at the samples (as the force plot shades
    // them): the status line says so while the time is inside one.
    s.push_str("],\"fails\":[");
    if let Some(f) = &run.forces {
        let spans = super::data::force_failures(f, robot.friction_coefficient);
        for (k, (t0, t1, what)) in spans.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let _ = write!(
                s,
                "{{\"t0\":{},\"t1\":{},\"what\":{}}}",
                coord(*t0, 7),
                coord(*t1, 7),
                json_str(what)
            );
        }
    }
    s.push_str("]}");
    s
}
