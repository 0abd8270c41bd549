//! The gait diagram (the paper's Fig. 4): the ground, the path of the centre C and the robot
//! drawn at every transition instant (start, braking, touchdown, stall apex, fall back, end)
//! with its core, all 2N leg ends at their scheduled protrusions and the contact points.
//!
//! Drawn as plain SVG with equal scales on both axes, so the robot keeps its shape. Each
//! robot is a `<g class="robot">` with one `<circle class="core">`.

use std::fmt::Write as _;

use anyhow::{Result, bail};

use super::data::{Event, RunData, contact_ends};
use super::style::{self, Colour, coord, esc, num};

/// Most cycles drawn; later transitions are left out (and the title says so).
pub const MAX_CYCLES: u32 = 6;

/// A robot pose at one instant, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Centre C (z, y) \[m\].
    pub center: (f64, f64),
    /// Tip of every end (0-based end order) \[m\].
    pub tips: Vec<(f64, f64)>,
    /// Where every end leaves the core surface \[m\].
    pub roots: Vec<(f64, f64)>,
    /// Ends (0-based) on the ground.
    pub contacts: Vec<usize>,
}

/// The pose at row `i` of the run; contacts are those of the rows `i` and `j` (the two rows
/// of an event instant, which share the pose).
pub fn pose(run: &RunData, i: usize, j: usize) -> Pose {
    let tr = &run.trajectory;
    let robot = &run.summary.config.robot;
    let r = robot.core_radius_m;
    let ends = robot.ends();
    let phi = 180.0 / robot.legs as f64;
    let c = (tr.z[i], tr.y[i]);
    let mut tips = Vec::with_capacity(ends);
    let mut roots = Vec::with_capacity(ends);
    for e in 0..ends {
        let a = (tr.core_angle_deg[i] + e as f64 * phi).to_radians();
        let p = run.legs.end_protrusion(robot, e, i).max(0.0);
        roots.push((c.0 + r * a.cos(), c.1 + r * a.sin()));
        tips.push((c.0 + (r + p) * a.cos(), c.1 + (r + p) * a.sin()));
    }
    let mut contacts = contact_ends(tr.phase[i], tr.cycle[i], ends);
    let mut more = contact_ends(tr.phase[j], tr.cycle[j], ends);
    // The instants that end a Phase II on the ground: the last touchdown ("end") lands the
    // next end, a fall back puts the rear end down again.
    if tr.phase[j] == 2 {
        let c = tr.cycle[j] as usize;
        match tr.event[j].as_str() {
            "end" | "touchdown" => more.push((c + 2) % ends),
            "fall_back" => more.push(c % ends),
            _ => {}
        }
    }
    for e in more {
        if !contacts.contains(&e) {
            contacts.push(e);
        }
    }
    contacts.sort_unstable();
    Pose {
        center: c,
        tips,
        roots,
        contacts,
    }
}

/// The transitions the diagram draws (every event instant of the first [`MAX_CYCLES`]
/// cycles) and whether later ones were left out.
pub fn drawn_events(run: &RunData) -> (Vec<Event>, bool) {
    let all = run.trajectory.events();
    let n = all.len();
    let kept: Vec<Event> = all.into_iter().filter(|e| e.cycle < MAX_CYCLES).collect();
    let cut = kept.len() < n;
    (kept, cut)
}

/// Maps metres to pixels with one scale on both axes.
struct View {
    z0: f64,
    y1: f64,
    scale: f64,
    left: f64,
    top: f64,
}

impl View {
    fn x(&self, z: f64) -> String {
        coord(self.left + (z - self.z0) * self.scale, 2)
    }
    fn y(&self, y: f64) -> String {
        coord(self.top + (self.y1 - y) * self.scale, 2)
    }
}

/// The gait diagram as a standalone SVG document.
pub fn gait_svg(run: &RunData) -> Result<String> {
    if !run.has_motion() {
        bail!("the run has no samples: there is no gait to draw");
    }
    let tr = &run.trajectory;
    let robot = &run.summary.config.robot;
    let (events, cut) = drawn_events(run);
    let last_row = events.last().map_or(tr.len() - 1, |e| e.last_row);
    let poses: Vec<(Pose, &Event)> = events
        .iter()
        .map(|e| (pose(run, e.first_row, e.last_row), e))
        .collect();

    // World bounds: every drawn pose and the drawn part of the path, and the ground.
    let (mut z_lo, mut z_hi, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (p, _) in &poses {
        for &(z, y) in p.tips.iter().chain(std::iter::once(&p.center)) {
            z_lo = z_lo.min(z);
            z_hi = z_hi.max(z);
            y_hi = y_hi.max(y);
        }
        z_lo = z_lo.min(p.center.0 - robot.core_radius_m);
        z_hi = z_hi.max(p.center.0 + robot.core_radius_m);
        y_hi = y_hi.max(p.center.1 + robot.core_radius_m);
    }
    for i in 0..=last_row {
        z_lo = z_lo.min(tr.z[i]);
        z_hi = z_hi.max(tr.z[i]);
        y_hi = y_hi.max(tr.y[i]);
    }
    let pad = 0.04 * (z_hi - z_lo).max(y_hi);
    let (z0, z1) = (z_lo - pad, z_hi + pad);
    let (y0, y1) = (-0.12 * y_hi.max(0.1), y_hi + pad);
    let plot_w = f64::from(style::PLOT_WIDTH) - 90.0;
    let scale = plot_w / (z1 - z0);
    let (left, top) = (70.0, 64.0);
    let plot_h = (y1 - y0) * scale;
    let height = (top + plot_h + 56.0).ceil();
    let v = View {
        z0,
        y1,
        scale,
        left,
        top,
    };
    let w = style::PLOT_WIDTH;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg width=\"{w}\" height=\"{height}\" viewBox=\"0 0 {w} {height}\" xmlns=\"http://www.w3.org/2000/svg\" \
         font-family=\"{}\" font-size=\"{}\">",
        esc(style::FONT),
        style::FONT_SIZE
    );
    let _ = writeln!(
        s,
        "<rect width=\"{w}\" height=\"{height}\" fill=\"#ffffff\"/>"
    );
    let title = if cut {
        format!(
            "Gait diagram: centre path and robot at each transition (first {MAX_CYCLES} cycles)"
        )
    } else {
        "Gait diagram: centre path and robot at each transition".to_string()
    };
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"22\" font-size=\"{}\" fill=\"{}\">{}</text>",
        style::TITLE_SIZE,
        style::INK.hex(),
        esc(&title)
    );
    legend(&mut s, &poses);

    // Ground with hatching below it.
    let gy = v.y(0.0);
    let _ = writeln!(
        s,
        "<line class=\"ground\" x1=\"{}\" y1=\"{gy}\" x2=\"{}\" y2=\"{gy}\" stroke=\"{}\" stroke-width=\"2\"/>",
        v.x(z0),
        v.x(z1),
        style::GROUND.hex()
    );
    let hatch = 0.025 * (y1 - y0);
    let mut z = z0 + hatch;
    s.push_str("<path class=\"hatch\" d=\"");
    while z < z1 {
        let _ = write!(s, "M{} {}L{} {}", v.x(z), gy, v.x(z - hatch), v.y(-hatch));
        z += hatch;
    }
    let _ = writeln!(
        s,
        "\" stroke=\"{}\" stroke-width=\"1\" fill=\"none\"/>",
        style::GROUND.hex()
    );

    // Transition height h.
    if let Some(h) = crate::summary::finite(run.summary.geometry.transition_height_m) {
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-dasharray=\"6 4\"/>\
             <text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\">h = {} m</text>",
            v.x(z0),
            v.y(h),
            v.x(z1),
            v.y(h),
            style::MUTED.hex(),
            v.x(z0),
            coord(v.top + (v.y1 - h) * v.scale - 4.0, 2),
            style::SMALL_SIZE,
            style::MUTED.hex(),
            num(h)
        );
    }

    // Axes: z along the bottom, y on the left, both in metres.
    axes(&mut s, &v, (z0, z1), (y0, y1));

    // The robots.
    for (k, (p, e)) in poses.iter().enumerate() {
        robot_group(&mut s, &v, run, p, e, k);
    }

    // The centre path over the drawn cycles: solid in Phase I, dashed in Phase II.
    for seg in tr.segments() {
        let mut rows: Vec<usize> = (0..=last_row)
            .filter(|&i| tr.phase[i] == seg.phase && tr.cycle[i] == seg.cycle)
            .collect();
        // A stalled Phase II falls back along the arc it rose on: drawn once, up to the
        // apex (two dashed strokes over each other would look solid).
        if let Some(k) = rows.iter().position(|&i| tr.event[i] == "stall_apex") {
            rows.truncate(k + 1);
        }
        if rows.len() < 2 {
            continue;
        }
        let mut d = String::new();
        for (k, &i) in rows.iter().enumerate() {
            let _ = write!(
                d,
                "{}{} {}",
                if k == 0 { "M" } else { "L" },
                v.x(tr.z[i]),
                v.y(tr.y[i])
            );
        }
        let dash = if seg.phase == 2 {
            " stroke-dasharray=\"7 4\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "<path class=\"center-path phase{}\" d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.5\"{dash}/>",
            seg.phase,
            style::INK.hex()
        );
    }
    // Centre points, labelled C, C1, C2, ... (poses at one place share a label).
    let mut labels: Vec<((f64, f64), String)> = Vec::new();
    for (k, (p, _)) in poses.iter().enumerate() {
        let name = if k == 0 {
            "C".to_string()
        } else {
            format!("C{k}")
        };
        let close = |c: &(f64, f64)| ((c.0 - p.center.0).hypot(c.1 - p.center.1)) * scale < 6.0;
        match labels.iter_mut().find(|(c, _)| close(c)) {
            Some((_, l)) => {
                l.push_str(" = ");
                l.push_str(&name);
            }
            None => labels.push((p.center, name)),
        }
    }
    for (center, name) in &labels {
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\" fill=\"{}\"/><text x=\"{}\" y=\"{}\" font-size=\"{}\" \
             fill=\"{}\" text-anchor=\"middle\">{name}</text>",
            v.x(center.0),
            v.y(center.1),
            style::INK.hex(),
            v.x(center.0),
            coord(v.top + (v.y1 - center.1) * v.scale - 9.0, 2),
            style::SMALL_SIZE,
            style::INK.hex()
        );
    }
    s.push_str("</svg>\n");
    Ok(s)
}

fn robot_group(s: &mut String, v: &View, run: &RunData, p: &Pose, e: &Event, k: usize) {
    let colour = style::pose_colour(&e.kind);
    // The fall back ends at the braking pose: drawn dashed and unfilled over it, so that both
    // show.
    let fall = e.kind == "fall_back";
    let dash = if fall {
        " stroke-dasharray=\"5 4\""
    } else {
        ""
    };
    let r_px = coord(run.summary.config.robot.core_radius_m * v.scale, 2);
    let _ = writeln!(
        s,
        "<g class=\"robot\" data-event=\"{}\" data-t=\"{}\" data-index=\"{k}\">",
        esc(&e.kind),
        e.t
    );
    for (end, (root, tip)) in p.roots.iter().zip(&p.tips).enumerate() {
        let contact = p.contacts.contains(&end);
        let _ = writeln!(
            s,
            "<line class=\"leg{}\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\" \
             stroke-linecap=\"{}\" opacity=\"{}\"{dash}/>",
            if contact { " contact-leg" } else { "" },
            v.x(root.0),
            v.y(root.1),
            v.x(tip.0),
            v.y(tip.1),
            colour.hex(),
            if contact { 3.5 } else { 2.5 },
            if fall { "butt" } else { "round" },
            if contact { "0.95" } else { "0.6" }
        );
    }
    let _ = writeln!(
        s,
        "<circle class=\"core\" cx=\"{}\" cy=\"{}\" r=\"{r_px}\" fill=\"{}\" fill-opacity=\"{}\" stroke=\"{}\" \
         stroke-width=\"{}\"{dash}/>",
        v.x(p.center.0),
        v.y(p.center.1),
        colour.hex(),
        if fall { "0" } else { "0.10" },
        colour.hex(),
        if fall { "2.2" } else { "1.8" },
    );
    for &end in &p.contacts {
        let tip = p.tips[end];
        let _ = writeln!(
            s,
            "<circle class=\"contact\" cx=\"{}\" cy=\"{}\" r=\"4.5\" fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"1\"/>",
            v.x(tip.0),
            v.y(tip.1),
            colour.hex()
        );
    }
    s.push_str("</g>\n");
}

fn legend(s: &mut String, poses: &[(Pose, &Event)]) {
    let mut kinds: Vec<&str> = Vec::new();
    for (_, e) in poses {
        if !kinds.contains(&e.kind.as_str()) {
            kinds.push(&e.kind);
        }
    }
    let mut x = 10.0;
    let y = 44.0;
    for kind in kinds {
        let c: Colour = style::pose_colour(kind);
        let label = match kind {
            "start" => "start",
            "braking" => "braking (Phase I \u{2192} II)",
            "touchdown" => "touchdown (Phase II \u{2192} I)",
            "stall_apex" => "Phase II stall (apex)",
            "fall_back" => "fall back (dashed)",
            "end" => "end of run",
            other => other,
        };
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"6\" fill=\"{}\" fill-opacity=\"0.2\" stroke=\"{}\"/>\
             <text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\">{}</text>",
            coord(x + 6.0, 1),
            coord(y - 4.0, 1),
            c.hex(),
            c.hex(),
            coord(x + 16.0, 1),
            coord(y, 1),
            style::SMALL_SIZE,
            style::INK.hex(),
            esc(label)
        );
        x += 28.0 + 0.58 * f64::from(style::SMALL_SIZE) * label.chars().count() as f64;
    }
    let ink = style::INK.hex();
    let small = style::SMALL_SIZE;
    for (label, dash) in [
        ("C in Phase I", ""),
        ("C in Phase II", " stroke-dasharray=\"7 4\""),
    ] {
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{ink}\" stroke-width=\"2.5\"{dash}/>\
             <text x=\"{}\" y=\"{}\" font-size=\"{small}\" fill=\"{ink}\">{label}</text>",
            coord(x, 1),
            coord(y - 4.0, 1),
            coord(x + 24.0, 1),
            coord(y - 4.0, 1),
            coord(x + 30.0, 1),
            coord(y, 1),
        );
        x += 44.0 + 0.58 * f64::from(small) * label.chars().count() as f64;
    }
    let _ = writeln!(
        s,
        "<circle cx=\"{}\" cy=\"{}\" r=\"4.5\" fill=\"{}\"/><text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\">\
         contact point</text>",
        coord(x + 6.0, 1),
        coord(y - 4.0, 1),
        style::INK.hex(),
        coord(x + 16.0, 1),
        coord(y, 1),
        style::SMALL_SIZE,
        style::INK.hex()
    );
}

fn axes(s: &mut String, v: &View, (z0, z1): (f64, f64), (y0, y1): (f64, f64)) {
    let ink = style::INK.hex();
    let bottom = v.y(y0);
    let left = v.x(z0);
    let _ = writeln!(
        s,
        "<path class=\"axes\" d=\"M{left} {}L{left} {bottom}L{} {bottom}\" fill=\"none\" stroke=\"{ink}\"/>",
        v.y(y1),
        v.x(z1)
    );
    let small = style::SMALL_SIZE;
    for z in style::ticks(z0, z1, 10) {
        let x = v.x(z);
        let _ = writeln!(
            s,
            "<line x1=\"{x}\" y1=\"{bottom}\" x2=\"{x}\" y2=\"{}\" stroke=\"{ink}\"/>\
             <text x=\"{x}\" y=\"{}\" font-size=\"{small}\" text-anchor=\"middle\" fill=\"{ink}\">{}</text>",
            coord(v.top + (v.y1 - y0) * v.scale + 5.0, 2),
            coord(v.top + (v.y1 - y0) * v.scale + 18.0, 2),
            num(z)
        );
    }
    for y in style::ticks(y0, y1, 5) {
        let py = v.y(y);
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{py}\" x2=\"{left}\" y2=\"{py}\" stroke=\"{ink}\"/>\
             <text x=\"{}\" y=\"{py}\" dy=\"0.35em\" font-size=\"{small}\" text-anchor=\"end\" fill=\"{ink}\">{}</text>",
            coord(v.left - 5.0, 2),
            coord(v.left - 8.0, 2),
            num(y)
        );
    }
    let fs = style::FONT_SIZE;
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" font-size=\"{fs}\" text-anchor=\"middle\" fill=\"{ink}\">forward position z [m]</text>",
        v.x(0.5 * (z0 + z1)),
        coord(v.top + (v.y1 - y0) * v.scale + 38.0, 2),
    );
    let cy = coord(v.top + (v.y1 - 0.5 * (y0 + y1)) * v.scale, 2);
    let _ = writeln!(
        s,
        "<text x=\"18\" y=\"{cy}\" font-size=\"{fs}\" text-anchor=\"middle\" fill=\"{ink}\" \
         transform=\"rotate(-90 18 {cy})\">height y [m]</text>"
    );
}
