//! Time plots as SVG (plotters' SVG backend), in the shared style: the motion trajectories
//! (the paper's Figs. 7 and 9), the forces and required friction (Fig. 8) and the energy.
//!
//! Every time panel shades Phase I and Phase II in the background and marks every switch
//! (braking, touchdown, stall apex, fall back) with a vertical line; the header strip names
//! the switches above their lines and keys the shading.

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{Event, RunData, Segment};
use super::style::{self, Colour};
use crate::summary::finite;

/// Largest number of points drawn per series (longer runs are thinned, keeping every event
/// row).
const MAX_POINTS: usize = 2500;

/// Most switch lines drawn per panel (see [`draw_switches`]).
const MAX_SWITCH_LINES: usize = 120;

/// One data series of a panel.
struct Series {
    label: String,
    colour: Colour,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Glyph {
    Line,
    Dashed,
    Bar,
}

impl Glyph {
    fn line(dashed: bool) -> Self {
        if dashed { Glyph::Dashed } else { Glyph::Line }
    }
}

/// A horizontal reference line (dashed; no legend entry when `label` is empty).
struct HLine {
    label: String,
    y: f64,
    colour: Colour,
}

impl HLine {
    fn new(label: impl Into<String>, y: f64) -> Self {
        Self {
            label: label.into(),
            y,
            colour: style::MUTED,
        }
    }
}

/// One panel of a time plot.
struct Panel {
    y_desc: String,
    series: Vec<Series>,
    hlines: Vec<HLine>,
    /// Fixed y range; `None` fits the data.
    y_range: Option<(f64, f64)>,
    /// Time intervals shaded as failing (a force check fails there), with the legend text.
    shade: Option<(Vec<(f64, f64)>, String)>,
}

impl Panel {
    fn new(y_desc: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            y_desc: y_desc.into(),
            series,
            hlines: Vec::new(),
            y_range: None,
            shade: None,
        }
    }
}

/// Time-plot context: the mode stretches and switches of the run.
struct Timeline {
    span: (f64, f64),
    segments: Vec<Segment>,
    events: Vec<Event>,
}

impl Timeline {
    fn of(run: &RunData) -> Self {
        let traj = &run.trajectory;
        let mut span = traj.span();
        if span.1 <= span.0 {
            span.1 = span.0 + 1.0;
        }
        Self {
            span,
            segments: traj.segments(),
            events: traj.events(),
        }
    }

    fn marked_events(&self) -> impl Iterator<Item = (&Event, style::EventMark)> {
        self.events
            .iter()
            .filter_map(|e| style::event_mark(&e.kind).map(|m| (e, m)))
    }
}

/// The shared font at `size` px (plotters' SVG backend writes 1/1.24 of the size it is
/// given, so the size is scaled up to come out as `size`).
fn font(size: u32) -> FontDesc<'static> {
    FontDesc::new(
        FontFamily::Name(style::FONT),
        f64::from(size) * 1.24,
        FontStyle::Normal,
    )
}

fn text_style(size: u32, colour: Colour) -> TextStyle<'static> {
    TextStyle {
        font: font(size),
        color: colour.rgb().to_backend_color(),
        pos: Pos::new(HPos::Left, VPos::Top),
    }
}

/// Rows of the trajectory to plot: all of them, or every k-th plus every event row.
fn plot_rows(run: &RunData) -> Vec<usize> {
    let n = run.trajectory.len();
    let step = n.div_ceil(MAX_POINTS).max(1);
    (0..n)
        .filter(|&i| i % step == 0 || i + 1 == n || !run.trajectory.event[i].is_empty())
        .collect()
}

fn series_of(run: &RunData, rows: &[usize], label: &str, i: usize, ys: &[f64]) -> Series {
    Series {
        label: label.to_string(),
        colour: style::series(i),
        dashed: false,
        points: rows.iter().map(|&r| (run.trajectory.t[r], ys[r])).collect(),
    }
}

/// Range of the finite values of a panel, padded; a flat range is widened.
fn fit_range(panel: &Panel) -> (f64, f64) {
    if let Some(r) = panel.y_range {
        return r;
    }
    let values = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(panel.hlines.iter().map(|h| h.y))
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 * (1.0 + lo.abs()) {
        let w = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - w, hi + w);
    }
    let pad = 0.08 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Splits points into runs of finite values inside `\[lo, hi\]` (outside values are gaps).
fn finite_runs(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur = Vec::new();
    for &(x, y) in points {
        if y.is_finite() && y >= lo && y <= hi {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the phase bands and switch lines of `tl` over the y range of `chart`.
fn draw_timeline(chart: &mut Chart<'_, '_>, tl: &Timeline, (y0, y1): (f64, f64)) -> Result<()> {
    chart.draw_series(tl.segments.iter().filter(|s| s.t1 > s.t0).map(|s| {
        let band = if s.phase == 2 {
            style::PHASE2_BAND
        } else {
            style::PHASE1_BAND
        };
        Rectangle::new([(s.t0, y0), (s.t1, y1)], band.rgb().filled())
    }))?;
    Ok(())
}

/// Draws a vertical line at every switch. In long runs, with more than
/// [`MAX_SWITCH_LINES`] switches, the lines would merge into a grey wash: only stalls are
/// drawn then, and the phase bands alone show the switches.
fn draw_switches(chart: &mut Chart<'_, '_>, tl: &Timeline, (y0, y1): (f64, f64)) -> Result<()> {
    let crowded = tl.marked_events().count() > MAX_SWITCH_LINES;
    for (e, mark) in tl.marked_events() {
        if crowded && !matches!(e.kind.as_str(), "stall_apex" | "fall_back") {
            continue;
        }
        let st = ShapeStyle::from(&mark.colour.rgb()).stroke_width(1);
        let line = vec![(e.t, y0), (e.t, y1)];
        if mark.dashed {
            chart.draw_series(std::iter::once(DashedPathElement::new(line, 5, 4, st)))?;
        } else {
            chart.draw_series(std::iter::once(PathElement::new(line, st)))?;
        }
    }
    Ok(())
}

/// The map from data to pixel coordinates of `chart`, in fractions of a pixel (plotters
/// rounds to whole pixels; its plotting area spans `x0 ..= x1 - 1` and `y1 - 1 ..= y0`).
fn pixel_map(
    chart: &Chart<'_, '_>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> impl Fn(f64, f64) -> (f64, f64) + use<> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (bx0, bx1) = (f64::from(xr.start), f64::from(xr.end - 1));
    let (by0, by1) = (f64::from(yr.end - 1), f64::from(yr.start));
    move |x, y| {
        (
            bx0 + (bx1 - bx0) * (x - x0) / (x1 - x0),
            by0 + (by1 - by0) * (y - y0) / (y1 - y0),
        )
    }
}

/// One series as SVG polylines with fractional coordinates (gaps where values are missing
/// or out of range), for [`splice`].
fn series_svg(chart: &Chart<'_, '_>, s: &Series, xr: (f64, f64), yr: (f64, f64)) -> String {
    let map = pixel_map(chart, xr, yr);
    let mut out = String::new();
    for run in finite_runs(&s.points, yr.0, yr.1) {
        let mut pts = String::new();
        for (k, &(x, y)) in run.iter().enumerate() {
            let (px, py) = map(x, y);
            if k > 0 {
                pts.push(' ');
            }
            pts.push_str(&format!("{},{}", style::coord(px, 2), style::coord(py, 2)));
        }
        out.push_str(&format!(
            "<polyline class=\"series\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" \
             stroke-linejoin=\"round\" stroke-linecap=\"round\"{} points=\"{pts}\"/>\n",
            s.colour.hex(),
            style::SERIES_WIDTH,
            if s.dashed {
                " stroke-dasharray=\"7 5\""
            } else {
                ""
            }
        ));
    }
    out
}

/// Inserts `extra` (SVG elements) before the closing tag of `svg`.
fn splice(svg: &mut String, extra: &str) {
    if let Some(i) = svg.rfind("</svg>") {
        svg.insert_str(i, extra);
    }
}

/// The legend of a panel, in the column right of it (`x` = left edge of that column).
fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    x: i32,
    entries: &[(String, Colour, Glyph)],
) -> Result<()> {
    for (k, (label, colour, glyph)) in entries.iter().enumerate() {
        let y = 22 + 18 * k as i32;
        let st = ShapeStyle::from(&colour.rgb()).stroke_width(style::SERIES_WIDTH);
        let line = vec![(x, y), (x + 22, y)];
        match glyph {
            Glyph::Line => area.draw(&PathElement::new(line, st))?,
            Glyph::Dashed => area.draw(&DashedPathElement::new(line, 5, 3, st))?,
            Glyph::Bar => area.draw(&Rectangle::new(
                [(x + 4, y - 6), (x + 18, y + 6)],
                colour.rgb().filled(),
            ))?,
        }
        area.draw(&Text::new(
            label.clone(),
            (x + 28, y),
            text_style(style::SMALL_SIZE, style::INK).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// Draws the header strip: title, shading key and the labels of the switches at the pixel
/// columns `xs` of the top panel.
fn draw_header(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    tl: Option<(&Timeline, &[i32])>,
) -> Result<()> {
    area.draw(&Text::new(
        title.to_string(),
        (10, 8),
        text_style(style::TITLE_SIZE, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
    ))?;
    let Some((tl, xs)) = tl else {
        return Ok(());
    };
    // Key: shading of the two phases and the switch line styles, left to right after the
    // title (text widths estimated from the character count).
    let mut key: Vec<(String, Colour, u8)> = vec![
        ("Phase I (2 contacts)".into(), style::PHASE1_BAND, 0),
        ("Phase II (1 contact)".into(), style::PHASE2_BAND, 0),
    ];
    let mut kinds: Vec<&str> = Vec::new();
    for (e, _) in tl.marked_events() {
        if !kinds.contains(&e.kind.as_str()) {
            kinds.push(&e.kind);
        }
    }
    for k in &kinds {
        if let Some(m) = style::event_mark(k) {
            key.push((m.name.to_string(), m.colour, if m.dashed { 2 } else { 1 }));
        }
    }
    let ts = text_style(style::SMALL_SIZE, style::INK).pos(Pos::new(HPos::Left, VPos::Center));
    let char_w = 0.58 * f64::from(style::SMALL_SIZE);
    let mut x =
        10 + (title.chars().count() as f64 * 0.6 * f64::from(style::TITLE_SIZE)) as i32 + 24;
    let mut row_y = 15;
    for (label, colour, kind) in &key {
        let width = (label.chars().count() as f64 * char_w) as i32;
        if x + 22 + width > style::PLOT_WIDTH as i32 - 4 {
            if row_y > 15 {
                break;
            }
            // Wrap once onto a second row, under the title.
            row_y = 31;
            x = 10;
        }
        match kind {
            0 => area.draw(&Rectangle::new(
                [(x, row_y - 6), (x + 16, row_y + 6)],
                ShapeStyle::from(&colour.rgb()).filled(),
            ))?,
            1 => area.draw(&PathElement::new(
                vec![(x + 8, row_y - 7), (x + 8, row_y + 7)],
                ShapeStyle::from(&colour.rgb()).stroke_width(1),
            ))?,
            _ => area.draw(&DashedPathElement::new(
                vec![(x + 8, row_y - 7), (x + 8, row_y + 7)],
                3,
                2,
                ShapeStyle::from(&colour.rgb()).stroke_width(1),
            ))?,
        }
        area.draw(&Text::new(label.clone(), (x + 21, row_y), ts.clone()))?;
        x += 21 + width + 16;
    }
    // Labels of the switches, above their lines (B0 = braking of cycle 0, ...).
    let mut last_x = i32::MIN;
    for ((e, m), &px) in tl.marked_events().zip(xs) {
        if px.saturating_sub(last_x) < 22 {
            continue;
        }
        let label = match e.kind.as_str() {
            "braking" | "touchdown" => format!("{}{}", m.label, e.cycle),
            _ => m.label.to_string(),
        };
        let colour = if matches!(e.kind.as_str(), "stall_apex" | "fall_back") {
            m.colour
        } else {
            style::MUTED
        };
        area.draw(&Text::new(
            label,
            (px, style::HEADER_HEIGHT as i32 - 2),
            text_style(style::SMALL_SIZE, colour).pos(Pos::new(HPos::Center, VPos::Bottom)),
        ))?;
        last_x = px;
    }
    Ok(())
}

/// Renders stacked time panels sharing the time axis.
fn time_plot(title: &str, tl: &Timeline, panels: &[Panel], x_desc: &str) -> Result<String> {
    if panels.is_empty() {
        bail!("a plot needs at least one panel");
    }
    let height = style::HEADER_HEIGHT + style::PANEL_HEIGHT * panels.len() as u32 + 20;
    let mut buf = String::new();
    let mut overlay = String::new();
    {
        let root =
            SVGBackend::with_string(&mut buf, (style::PLOT_WIDTH, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (header, body) = root.split_vertically(style::HEADER_HEIGHT);
        let (body, _) = body.split_vertically(style::PANEL_HEIGHT * panels.len() as u32);
        let areas = body.split_evenly((panels.len(), 1));
        let mut switch_px = Vec::new();
        let last = panels.len() - 1;
        for (k, (area, panel)) in areas.iter().zip(panels).enumerate() {
            let (plot_area, legend_area) =
                area.split_horizontally(style::PLOT_WIDTH - style::LEGEND_WIDTH);
            let yr = fit_range(panel);
            let mut chart = ChartBuilder::on(&plot_area)
                .margin_top(6)
                .margin_right(8)
                .x_label_area_size(if k == last { 40 } else { 22 })
                .y_label_area_size(style::Y_LABEL_WIDTH)
                .build_cartesian_2d(tl.span.0..tl.span.1, yr.0..yr.1)?;
            draw_timeline(&mut chart, tl, yr)?;
            if let Some((spans, _)) = &panel.shade {
                chart.draw_series(spans.iter().map(|&(t0, t1)| {
                    Rectangle::new(
                        [(t0, yr.0), (t1, yr.1)],
                        style::ALERT.rgb().mix(0.22).filled(),
                    )
                }))?;
            }
            let (span, yr_) = (tl.span, yr);
            let x_fmt = move |x: &f64| style::tick(*x, span);
            let y_fmt = move |y: &f64| style::tick(*y, yr_);
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(TRANSPARENT)
                .bold_line_style(style::GRID.rgb().mix(0.8))
                .axis_style(style::INK.rgb())
                .label_style(text_style(style::SMALL_SIZE, style::INK))
                .axis_desc_style(text_style(style::FONT_SIZE, style::INK))
                .y_desc(panel.y_desc.clone())
                .x_labels(10)
                .y_labels(6)
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt);
            if k == last {
                mesh.x_desc(x_desc);
            }
            mesh.draw()?;
            draw_switches(&mut chart, tl, yr)?;
            let mut legend = Vec::new();
            let mut lines = 0;
            for h in &panel.hlines {
                if !(h.y >= yr.0 && h.y <= yr.1) {
                    continue;
                }
                let st = ShapeStyle::from(&h.colour.rgb()).stroke_width(1);
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    vec![(tl.span.0, h.y), (tl.span.1, h.y)],
                    6,
                    4,
                    st,
                )))?;
                if !h.label.is_empty() {
                    legend.push((h.label.clone(), h.colour, Glyph::Dashed));
                    lines += 1;
                }
            }
            for s in &panel.series {
                overlay.push_str(&series_svg(&chart, s, tl.span, yr));
                legend.push((s.label.clone(), s.colour, Glyph::line(s.dashed)));
            }
            legend.rotate_left(lines);
            if let Some((spans, label)) = &panel.shade
                && !spans.is_empty()
            {
                legend.push((label.clone(), style::ALERT_SHADE, Glyph::Bar));
            }
            if k == 0 {
                switch_px = tl
                    .marked_events()
                    .map(|(e, _)| chart.backend_coord(&(e.t, yr.1)).0)
                    .collect();
            }
            draw_legend(&legend_area, 6, &legend)?;
        }
        draw_header(&header, title, Some((tl, &switch_px)))?;
        root.present()?;
    }
    splice(&mut buf, &overlay);
    Ok(buf)
}

/// The speeds the corrected Eq. 5 asks for, from the summary: the least speed of C before
/// braking (the static `phase2_energy` check: the first cycle's speed before braking minus
/// the check's margin) and the least speed after braking, rho times the least beta-dot
/// (`model.required_beta_rate_radps` times `geometry.pivot_radius_m`).
pub fn eq5_thresholds(run: &RunData) -> (Option<f64>, Option<f64>) {
    let sm = &run.summary;
    let before = sm
        .checks
        .iter()
        .find(|c| c.name == "phase2_energy")
        .and_then(|c| {
            let v = sm.cycles.first()?.speed_before_braking_mps?;
            Some(v - c.margin?)
        });
    let after = match (
        finite(sm.model.required_beta_rate_radps),
        finite(sm.geometry.pivot_radius_m),
    ) {
        (Some(w), Some(rho)) => Some(w * rho),
        _ => None,
    };
    (before, after)
}

/// The motion trajectories against time (the paper's Figs. 7 and 9): theta and beta \[deg\]
/// with the 90 deg line (the Phase II apex beta must pass), r1 and r2 \[m\], the height of the
/// centre \[m\] (with h), its forward position \[m\] and its speed \[m/s\] with the Eq. 5
/// thresholds (the impulsive drops at braking and touchdown are the vertical steps).
pub fn motion_svg(run: &RunData) -> Result<String> {
    if !run.has_motion() {
        bail!("the run has no samples to plot");
    }
    let tr = &run.trajectory;
    let rows = plot_rows(run);
    let tl = Timeline::of(run);
    let mut angle = Panel::new(
        "angle [deg]",
        vec![
            series_of(run, &rows, "\u{3b8} (rear leg)", 0, &tr.theta_deg),
            series_of(run, &rows, "\u{3b2} (front leg)", 1, &tr.beta_deg),
        ],
    );
    angle
        .hlines
        .push(HLine::new("\u{3b2} = 90\u{b0} (Phase II apex)", 90.0));
    let mut height = Panel::new(
        "centre height y_C [m]",
        vec![series_of(run, &rows, "y_C", 0, &tr.y)],
    );
    if let Some(h) = finite(run.summary.geometry.transition_height_m) {
        height
            .hlines
            .push(HLine::new(format!("h = {} m", style::num(h)), h));
    }
    let mut panels = vec![
        angle,
        Panel::new(
            "extension [m]",
            vec![
                series_of(run, &rows, "r1 (rear end)", 0, &tr.r1),
                series_of(run, &rows, "r2 (front end)", 1, &tr.r2),
            ],
        ),
        height,
        Panel::new(
            "forward position z_C [m]",
            vec![series_of(run, &rows, "z_C", 2, &tr.z)],
        ),
    ];
    if tr.speed.iter().any(|v| v.is_finite()) {
        let mut speed = Panel::new(
            "speed |v_C| [m/s]",
            vec![series_of(run, &rows, "|v_C|", 6, &tr.speed)],
        );
        let (before, after) = eq5_thresholds(run);
        if let Some(v) = before {
            speed.hlines.push(HLine {
                label: format!("Eq. 5: > {v:.3} m/s at B"),
                y: v,
                colour: style::ALERT,
            });
        }
        if let Some(v) = after {
            speed.hlines.push(HLine {
                label: format!("> {v:.3} m/s after B"),
                y: v,
                colour: style::series(3),
            });
        }
        panels.push(speed);
    }
    time_plot("Motion trajectories", &tl, &panels, "time t [s]")
}

/// The forces and required friction in the paper's convention (Fig. 8): the actuator force
/// at the rear and the front contact end (F_m1, F_m2, positive when it pushes that end
/// outwards against the ground) \[N\], the tangential and normal ground force of both
/// contacts \[N\], and the signed friction ratios mu_1, mu_2 = tangential / normal with the
/// available friction as +-mu lines; where a force check fails at the samples (a normal
/// force below zero, or more friction needed than available) the time is shaded. `None` if
/// the run has no `forces.csv`.
pub fn forces_svg(run: &RunData) -> Result<Option<String>> {
    let Some(f) = &run.forces else {
        return Ok(None);
    };
    if f.t.is_empty() || !run.has_motion() {
        return Ok(None);
    }
    let n = f.t.len();
    let step = n.div_ceil(MAX_POINTS).max(1);
    // Every sample next to a sign change stays, so that thinning does not move a shaded edge.
    let rows: Vec<usize> = (0..n).filter(|&i| i % step == 0 || i + 1 == n).collect();
    let pts = |ys: &[f64]| rows.iter().map(|&i| (f.t[i], ys[i])).collect::<Vec<_>>();
    let tl = Timeline::of(run);
    let mu_avail = run.summary.config.robot.friction_coefficient;
    let failures = super::data::force_failures(f, mu_avail);
    let shade = || {
        Some((
            failures.iter().map(|&(a, b, _)| (a, b)).collect::<Vec<_>>(),
            "a force check fails".to_string(),
        ))
    };
    let name = |j: usize| match j {
        1 => "rear".to_string(),
        2 => "front".to_string(),
        j => format!("contact {j}"),
    };
    // Actuator forces: at the contact ends when the files allow it, else per leg.
    let mut actuators = match (
        super::data::contact_end_force(run, 1),
        super::data::contact_end_force(run, 2),
    ) {
        (Some(rear), Some(front)) => Panel::new(
            "actuator force [N]",
            vec![
                Series {
                    label: "F_m1 (rear end P)".into(),
                    colour: style::series(0),
                    dashed: false,
                    points: pts(&rear),
                },
                Series {
                    label: "F_m2 (front end Q)".into(),
                    colour: style::series(1),
                    dashed: false,
                    points: pts(&front),
                },
            ],
        ),
        _ => Panel::new(
            "actuator force [N]",
            f.legs
                .iter()
                .enumerate()
                .map(|(i, (k, ys))| Series {
                    label: format!("leg {k}"),
                    colour: style::series(i),
                    dashed: false,
                    points: pts(ys),
                })
                .collect(),
        ),
    };
    actuators.shade = shade();
    let mut contact_series = Vec::new();
    for (i, c) in f.contacts.iter().enumerate() {
        contact_series.push(Series {
            label: format!("{}: normal", name(c.index)),
            colour: style::series(i),
            dashed: false,
            points: pts(&c.normal),
        });
        contact_series.push(Series {
            label: format!("{}: tangential", name(c.index)),
            colour: style::series(i),
            dashed: true,
            points: pts(&c.tangential),
        });
    }
    let mut contacts = Panel::new("ground force [N]", contact_series);
    contacts.hlines.push(HLine::new("", 0.0));
    contacts.shade = shade();
    // Signed friction ratios (the paper's mu_1, mu_2); older files without them: |mu|.
    let signed = f
        .contacts
        .iter()
        .any(|c| c.mu_signed.iter().any(|v| v.is_finite()));
    let values = |c: &super::data::ContactForces| {
        if signed {
            c.mu_signed.clone()
        } else {
            c.mu_required.clone()
        }
    };
    let mut top: f64 = mu_avail.map_or(1.0, |m| m * 1.15);
    for c in &f.contacts {
        for m in values(c) {
            if m.is_finite() {
                top = top.max(m.abs() * 1.08);
            }
        }
    }
    // The ratio grows without bound as a normal force vanishes: cap the axis.
    let cap = mu_avail.map_or(3.0, |m| (3.0 * m).max(1.0));
    let top = top.min(cap);
    let mut mu = Panel::new(
        if signed {
            "friction ratio T / N"
        } else {
            "friction required |\u{3bc}|"
        },
        f.contacts
            .iter()
            .enumerate()
            .map(|(i, c)| Series {
                label: format!("\u{3bc}{} ({})", c.index, name(c.index)),
                colour: style::series(i),
                dashed: false,
                points: pts(&values(c)),
            })
            .collect(),
    );
    if let Some(m) = mu_avail {
        mu.hlines.push(HLine::new(
            format!("\u{b1} available \u{3bc} = {}", style::num(m)),
            m,
        ));
        if signed {
            mu.hlines.push(HLine::new("", -m));
        }
    }
    mu.y_range = Some(if signed { (-top, top) } else { (0.0, top) });
    mu.shade = shade();
    let title = match run.summary.force_model() {
        Some(m) => format!("Forces and friction (model: {m})"),
        None => "Forces and friction".to_string(),
    };
    time_plot(&title, &tl, &[actuators, contacts, mu], "time t [s]").map(Some)
}

/// Energy flows of one cycle \[J\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleEnergy {
    /// Cycle index.
    pub index: u32,
    /// Change of kinetic plus potential energy over Phase I (the actuators' net work on the
    /// core).
    pub phase1_gain_j: f64,
    /// Kinetic energy lost at braking (from the summary).
    pub braking_loss_j: f64,
    /// Kinetic energy lost at touchdown (from the summary; 0 when it did not happen).
    pub touchdown_loss_j: f64,
    /// Kinetic energy the speed jump at the start of the next Phase I adds (0 if none).
    pub speed_jump_j: f64,
    /// Actuator input of the cycle under the force model (`forces.energy.cycles[].input_j`
    /// of the summary; NaN without a force analysis).
    pub actuator_input_j: f64,
}

impl CycleEnergy {
    /// Net change of the robot's energy over the cycle.
    pub fn net_j(&self) -> f64 {
        self.phase1_gain_j + self.speed_jump_j - self.braking_loss_j - self.touchdown_loss_j
    }
}

/// The energy flows of every cycle with Phase I samples.
pub fn cycle_energies(run: &RunData) -> Vec<CycleEnergy> {
    let tr = &run.trajectory;
    let total = tr.total_energy();
    let mut out = Vec::new();
    let energy_cycles = run
        .summary
        .forces
        .as_ref()
        .and_then(|f| f.energy.as_ref())
        .map_or(&[][..], |e| &e.cycles[..]);
    for rec in &run.summary.cycles {
        let Some(index) = rec.index else {
            continue;
        };
        let rows: Vec<usize> = (0..tr.len())
            .filter(|&i| tr.cycle[i] == index && tr.phase[i] == 1)
            .collect();
        let (Some(&first), Some(&last)) = (rows.first(), rows.last()) else {
            continue;
        };
        let input = energy_cycles
            .iter()
            .find(|c| c.index == Some(index))
            .and_then(|c| c.input_j)
            .unwrap_or(f64::NAN);
        out.push(CycleEnergy {
            actuator_input_j: input,
            index,
            phase1_gain_j: total[last] - total[first],
            braking_loss_j: rec.braking_loss_j.unwrap_or(0.0),
            touchdown_loss_j: rec.touchdown_loss_j.unwrap_or(0.0),
            speed_jump_j: rec.speed_jump_energy_j.unwrap_or(0.0),
        });
    }
    out
}

/// Energy: kinetic, potential and total against time, and the energy flows of every cycle
/// (Phase I energy gain, actuator input under the force model when there is one, speed-jump
/// energy, braking and touchdown losses, net change) as bars.
pub fn energy_svg(run: &RunData) -> Result<String> {
    if !run.has_motion() {
        bail!("the run has no samples to plot");
    }
    let tr = &run.trajectory;
    let rows = plot_rows(run);
    let tl = Timeline::of(run);
    let total = tr.total_energy();
    let panel = Panel::new(
        "energy [J]",
        vec![
            series_of(run, &rows, "kinetic", 0, &tr.kinetic),
            series_of(run, &rows, "potential M g y_C", 1, &tr.potential),
            series_of(run, &rows, "total", 6, &total),
        ],
    );
    let mut top = time_plot("Energy", &tl, &[panel], "time t [s]")?;
    let bars = cycle_bars(&cycle_energies(run))?;
    // Stack the two SVGs into one document.
    let (w, h1) = (style::PLOT_WIDTH, svg_height(&top));
    let h2 = svg_height(&bars);
    let inner_top = svg_inner(&top);
    let inner_bars = svg_inner(&bars);
    top = format!(
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\">\n\
         {inner_top}<g transform=\"translate(0,{h1})\">\n{inner_bars}</g>\n</svg>\n",
        h = h1 + h2
    );
    Ok(top)
}

fn svg_height(svg: &str) -> u32 {
    svg.split_once("height=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .and_then(|(h, _)| h.parse().ok())
        .unwrap_or(0)
}

fn svg_inner(svg: &str) -> &str {
    let start = svg.find('>').map_or(0, |i| i + 1);
    let end = svg.rfind("</svg>").unwrap_or(svg.len());
    &svg[start..end]
}

/// One energy flow of a cycle, signed (+ into the robot).
type EnergyOf = fn(&CycleEnergy) -> f64;

/// Grouped bars of the per-cycle energy flows.
fn cycle_bars(cycles: &[CycleEnergy]) -> Result<String> {
    let height = 300;
    let mut buf = String::new();
    {
        let root =
            SVGBackend::with_string(&mut buf, (style::PLOT_WIDTH, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (header, body) = root.split_vertically(34);
        draw_header(&header, "Energy per cycle", None)?;
        let (plot_area, legend_area) =
            body.split_horizontally(style::PLOT_WIDTH - style::LEGEND_WIDTH);
        let mut kinds: Vec<(&str, Colour, EnergyOf)> = vec![
            ("Phase I energy gain", style::series(2), |c| c.phase1_gain_j),
            ("actuator input", style::series(5), |c| c.actuator_input_j),
            ("speed-jump energy", style::series(3), |c| c.speed_jump_j),
            ("braking loss", style::series(1), |c| -c.braking_loss_j),
            ("touchdown loss", style::series(4), |c| -c.touchdown_loss_j),
            ("net change", style::series(6), CycleEnergy::net_j),
        ];
        if cycles.iter().all(|c| !c.actuator_input_j.is_finite()) {
            kinds.remove(1);
        }
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for c in cycles {
            for (_, _, f) in &kinds {
                let v = f(c);
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        if hi - lo < 1e-12 {
            hi = lo + 1.0;
        }
        let pad = 0.1 * (hi - lo);
        let k = cycles.len().max(1) as f64;
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_top(6)
            .margin_right(8)
            .x_label_area_size(40)
            .y_label_area_size(style::Y_LABEL_WIDTH)
            .build_cartesian_2d(-0.5..k - 0.5, (lo - pad)..(hi + pad))?;
        let first = cycles.first().map_or(0, |c| c.index);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(TRANSPARENT)
            .bold_line_style(style::GRID.rgb().mix(0.8))
            .axis_style(style::INK.rgb())
            .label_style(text_style(style::SMALL_SIZE, style::INK))
            .axis_desc_style(text_style(style::FONT_SIZE, style::INK))
            .y_desc("energy per cycle [J]")
            .x_desc("cycle (signed: + into the robot, \u{2212} lost)")
            .x_labels((2 * cycles.len() + 1).min(21))
            .x_label_formatter(&|x| {
                if (x - x.round()).abs() < 1e-6 && *x >= -1e-6 {
                    format!("{}", first + x.round() as u32)
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|y| style::tick(*y, (lo - pad, hi + pad)))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, 0.0), (k - 0.5, 0.0)],
            ShapeStyle::from(&style::INK.rgb()).stroke_width(1),
        )))?;
        let width = 0.8 / (kinds.len() - 1) as f64;
        for (j, (_, colour, f)) in kinds.iter().take(kinds.len() - 1).enumerate() {
            chart.draw_series(cycles.iter().enumerate().filter_map(|(i, c)| {
                let v = f(c);
                v.is_finite().then(|| {
                    let x0 = i as f64 - 0.4 + j as f64 * width;
                    Rectangle::new(
                        [(x0 + 0.1 * width, 0.0), (x0 + 0.9 * width, v)],
                        colour.rgb().filled(),
                    )
                })
            }))?;
        }
        // The net change is a black level across its cycle's bars (it is near zero for a
        // periodic gait, where a bar would vanish).
        chart.draw_series(
            cycles
                .iter()
                .enumerate()
                .filter(|(_, c)| c.net_j().is_finite())
                .map(|(i, c)| {
                    PathElement::new(
                        vec![(i as f64 - 0.42, c.net_j()), (i as f64 + 0.42, c.net_j())],
                        ShapeStyle::from(&style::INK.rgb()).stroke_width(3),
                    )
                }),
        )?;
        let legend: Vec<_> = kinds
            .iter()
            .enumerate()
            .map(|(j, (l, c, _))| {
                let glyph = if j + 1 == kinds.len() {
                    Glyph::Line
                } else {
                    Glyph::Bar
                };
                (l.to_string(), *c, glyph)
            })
            .collect();
        draw_legend(&legend_area, 6, &legend)?;
        root.present()?;
    }
    Ok(buf)
}

/// How far the contact-end protrusions of `preview` go beyond the available travel (max
/// protrusion) and below the least protrusion, and where: `(exceedance [m], time [s],
/// shaded intervals)` of each side, for the Phase I profiles of a run that did not start.
pub struct TravelViolation {
    /// Largest protrusion minus the most an end may protrude \[m\] (> 0: `leg_travel` fails).
    pub over_m: f64,
    /// When it is largest \[s\].
    pub over_t: f64,
    /// The least protrusion minus the smallest protrusion \[m\] (> 0: below the least).
    pub under_m: f64,
    /// Intervals where an end protrudes more than it may.
    pub over_spans: Vec<(f64, f64)>,
    /// Intervals where an end protrudes less than the least protrusion.
    pub under_spans: Vec<(f64, f64)>,
}

/// Intervals of `t` where `bad(i)` holds (an isolated sample gets half the intervals to its
/// neighbours).
fn spans_where(t: &[f64], bad: impl Fn(usize) -> bool) -> Vec<(f64, f64)> {
    let n = t.len();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if !bad(i) {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < n && bad(i + 1) {
            i += 1;
        }
        let (mut t0, mut t1) = (t[start], t[i]);
        if t1 <= t0 {
            if start > 0 {
                t0 = 0.5 * (t[start - 1] + t[start]);
            }
            if i + 1 < n {
                t1 = 0.5 * (t[i] + t[i + 1]);
            }
        }
        out.push((t0, t1));
        i += 1;
    }
    out
}

/// The travel violation of the contact ends of `preview` (see [`TravelViolation`]).
pub fn travel_violation(preview: &RunData) -> TravelViolation {
    let tr = &preview.trajectory;
    let sm = &preview.summary;
    let max_p = finite(sm.model.max_protrusion_m).unwrap_or(f64::INFINITY);
    let min_p = sm.config.robot.min_protrusion_m.unwrap_or(0.0);
    let top = |i: usize| tr.r1[i].max(tr.r2[i]);
    let low = |i: usize| tr.r1[i].min(tr.r2[i]);
    let (mut over_m, mut over_t, mut under_m) = (f64::NEG_INFINITY, 0.0, f64::NEG_INFINITY);
    for i in 0..tr.len() {
        if top(i) - max_p > over_m {
            over_m = top(i) - max_p;
            over_t = tr.t[i];
        }
        under_m = under_m.max(min_p - low(i));
    }
    TravelViolation {
        over_m,
        over_t,
        under_m,
        over_spans: spans_where(&tr.t, |i| top(i) > max_p),
        under_spans: spans_where(&tr.t, |i| low(i) < min_p),
    }
}

/// The closed-form Phase I of a run that did not start (`preview`, see
/// [`super::preview::phase_one`]): the angles theta and beta, the protrusions r1 (rear) and
/// r2 (front) of the contact ends with the available travel (L - 2r - least protrusion) and
/// the least protrusion, the intervals where an end goes beyond them shaded and the
/// exceedance named, and the centre height with the core radius.
pub fn phase1_profile_svg(preview: &RunData) -> Result<String> {
    if !preview.has_motion() {
        bail!("no Phase I samples to plot");
    }
    let tr = &preview.trajectory;
    let rows = plot_rows(preview);
    let tl = Timeline::of(preview);
    let sm = &preview.summary;
    let angle = Panel::new(
        "angle [deg]",
        vec![
            series_of(preview, &rows, "\u{3b8} (rear leg)", 0, &tr.theta_deg),
            series_of(preview, &rows, "\u{3b2} (front leg)", 1, &tr.beta_deg),
        ],
    );
    let mut ext = Panel::new(
        "extension [m]",
        vec![
            series_of(preview, &rows, "r1 (rear end)", 0, &tr.r1),
            series_of(preview, &rows, "r2 (front end)", 1, &tr.r2),
        ],
    );
    let v = travel_violation(preview);
    if let Some(max_p) = finite(sm.model.max_protrusion_m) {
        ext.hlines.push(HLine {
            label: format!("available travel {} m", style::num(max_p)),
            y: max_p,
            colour: style::ALERT,
        });
    }
    let min_p = sm.config.robot.min_protrusion_m.unwrap_or(0.0);
    ext.hlines.push(HLine::new(
        format!("least protrusion {} m", style::num(min_p)),
        min_p,
    ));
    let mut spans = v.over_spans.clone();
    let mut what = Vec::new();
    if v.over_m > 0.0 {
        what.push(format!(
            "beyond by {} mm (t = {} s)",
            style::num(1e3 * v.over_m),
            style::num(v.over_t)
        ));
    }
    if v.under_m > 0.0 {
        spans.extend(v.under_spans.iter().copied());
        what.push(format!("below by {} mm", style::num(1e3 * v.under_m)));
    }
    if !what.is_empty() {
        ext.shade = Some((spans, what.join("; ")));
    }
    let mut height = Panel::new(
        "centre height y_C [m]",
        vec![series_of(preview, &rows, "y_C", 0, &tr.y)],
    );
    height.hlines.push(HLine {
        label: format!(
            "core radius r = {} m",
            style::num(preview.summary.config.robot.core_radius_m)
        ),
        y: preview.summary.config.robot.core_radius_m,
        colour: style::ALERT,
    });
    time_plot(
        "Phase I profiles (closed form; the run did not start)",
        &tl,
        &[angle, ext, height],
        "time t [s]",
    )
}
