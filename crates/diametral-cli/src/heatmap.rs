//! The `--heatmap` SVG of a sweep: two maps over the first two varied keys, drawn as SVG
//! text in the report's style ([`crate::report::style`]).
//!
//! * x: the first `--vary` key, y: the second; each design is a cell centred on its values;
//!   the axes are labelled with the keys and their units from the library's key table.
//!   Further varied keys are held at their first value (said in the subtitle).
//! * Top, the metric map: every design with a finite value of the metric is coloured by it
//!   (viridis, with a colour bar), feasible or not; designs without a value are light grey,
//!   invalid designs (rejected by the library) dark grey. Every infeasible design (invalid
//!   ones included) is hatched, and the boundary of the feasible region, every cell edge
//!   between a feasible and an infeasible cell, is drawn in red ([`OUTLINE_COLOR`]).
//! * Bottom, the check map: each cell in the colour of its first failing check (in the
//!   library's check order, [`CheckKind::ALL`]), or feasible, not completed (no check
//!   failed, the run did not complete) or invalid; the legend names each category present
//!   with its number of designs.
//!
//! Every cell carries its key values (`data-x`, `data-y`, written as in the CSV) and its
//! metric value (`data-value`, as in the CSV) or category (`data-check`, the CSV's
//! `first_failed_check`), so a test or a script can read the map back.

use std::fmt::Write as _;

use anyhow::{Result, anyhow};

use diametral::CheckKind;
use diametral::evaluate::NOT_COMPLETED;
use diametral::sweep::{Axis, Row};

use crate::report::style::{self, Colour, coord, esc};

/// Colour of the outline of the feasible region.
pub const OUTLINE_COLOR: Colour = Colour(0xD6, 0x27, 0x28);
/// Most cells a heatmap may have (larger grids would give unwieldy SVG files).
pub const MAX_CELLS: usize = 1_000_000;

/// Fill of a metric-map cell whose design has no value of the metric.
pub const NO_VALUE_COLOR: Colour = Colour(0xe4, 0xe4, 0xe4);
/// Fill of an invalid design's cell (both maps).
pub const INVALID_COLOR: Colour = Colour(0x9e, 0x9e, 0x9e);
/// Fill of a feasible design's cell in the check map.
pub const FEASIBLE_COLOR: Colour = Colour(0x2c, 0xa0, 0x2c);
/// Fill of a design that failed no check but did not complete.
pub const NOT_COMPLETED_COLOR: Colour = Colour(0x39, 0x3b, 0x79);

/// The check map's colour of each check, in the order of [`CheckKind::ALL`].
const CHECK_COLORS: [Colour; CheckKind::ALL.len()] = [
    Colour(0x8c, 0x56, 0x4b),
    Colour(0xc4, 0x9c, 0x94),
    Colour(0xbc, 0xbd, 0x22),
    Colour(0xe3, 0x77, 0xc2),
    Colour(0x1f, 0x77, 0xb4),
    Colour(0x17, 0xbe, 0xcf),
    Colour(0x9e, 0xda, 0xe5),
    Colour(0xff, 0x7f, 0x0e),
    Colour(0xff, 0xbb, 0x78),
    Colour(0xd6, 0x27, 0x28),
    Colour(0xff, 0x98, 0x96),
    Colour(0x94, 0x67, 0xbd),
    Colour(0xc5, 0xb0, 0xd5),
    Colour(0xdb, 0xdb, 0x8d),
    Colour(0xf7, 0xb6, 0xd2),
];

/// Viridis anchors (matplotlib), interpolated linearly.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The viridis colour of `f` in [0, 1].
pub fn viridis(f: f64) -> Colour {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = f * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let t = x - i as f64;
    let lerp = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    Colour(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// What the check map shows for a design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Category {
    /// Every check passed and every cycle completed.
    Feasible,
    /// The first failing check.
    Failed(CheckKind),
    /// No check failed but the run did not complete.
    NotCompleted,
    /// The library rejected the design.
    Invalid,
}

impl Category {
    /// The category of a sweep row.
    pub fn of(row: &Row) -> Result<Self> {
        let s = match row {
            Row::Invalid(_) => return Ok(Category::Invalid),
            Row::Done(s) => s,
        };
        if s.feasible {
            return Ok(Category::Feasible);
        }
        match s.first_failed_check {
            Some(name) if name == NOT_COMPLETED => Ok(Category::NotCompleted),
            Some(name) => name
                .parse::<CheckKind>()
                .map(Category::Failed)
                .map_err(|e| anyhow!("cannot draw the heatmap: {e}")),
            None => Ok(Category::NotCompleted),
        }
    }

    /// The name written in the map (`data-check`) and its legend: as the CSV's
    /// `first_failed_check`, or `feasible`, `invalid`.
    pub fn name(self) -> &'static str {
        match self {
            Category::Feasible => "feasible",
            Category::Failed(k) => k.name(),
            Category::NotCompleted => NOT_COMPLETED,
            Category::Invalid => "invalid",
        }
    }

    /// The fill colour of the category.
    pub fn colour(self) -> Colour {
        match self {
            Category::Feasible => FEASIBLE_COLOR,
            Category::Failed(k) => {
                let i = CheckKind::ALL
                    .iter()
                    .position(|c| *c == k)
                    .expect("every check is in ALL");
                CHECK_COLORS[i]
            }
            Category::NotCompleted => NOT_COMPLETED_COLOR,
            Category::Invalid => INVALID_COLOR,
        }
    }
}

/// Cell edges of an axis: midway between consecutive values, half a step beyond the ends.
fn edges(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n == 1 {
        let h = (values[0].abs() * 0.05).max(0.5);
        return vec![values[0] - h, values[0] + h];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(values[0] - 0.5 * (values[1] - values[0]));
    for w in values.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(values[n - 1] + 0.5 * (values[n - 1] - values[n - 2]));
    e
}

/// Width of the figure \[px\].
const WIDTH: f64 = 960.0;
/// Left edge and width of each map \[px\].
const MAP_LEFT: f64 = 96.0;
const MAP_WIDTH: f64 = 600.0;
/// Height of each map \[px\].
const MAP_HEIGHT: f64 = 330.0;
/// Top of the first map, and the distance between the two maps' tops \[px\].
const MAP1_TOP: f64 = 96.0;
const MAP_STRIDE: f64 = MAP_HEIGHT + 118.0;
/// Left edge of the colour bar and the legend \[px\].
const SIDE_LEFT: f64 = MAP_LEFT + MAP_WIDTH + 30.0;

/// The pixel frame of one map.
struct Frame<'a> {
    top: f64,
    ex: &'a [f64],
    ey: &'a [f64],
}

impl Frame<'_> {
    fn x(&self, v: f64) -> f64 {
        let (a, b) = (self.ex[0], self.ex[self.ex.len() - 1]);
        MAP_LEFT + (v - a) / (b - a) * MAP_WIDTH
    }

    fn y(&self, v: f64) -> f64 {
        let (a, b) = (self.ey[0], self.ey[self.ey.len() - 1]);
        self.top + MAP_HEIGHT - (v - a) / (b - a) * MAP_HEIGHT
    }

    /// The cell `(ix, iy)` as `x="" y="" width="" height=""`.
    fn rect(&self, ix: usize, iy: usize) -> String {
        let (x0, x1) = (self.x(self.ex[ix]), self.x(self.ex[ix + 1]));
        let (y0, y1) = (self.y(self.ey[iy + 1]), self.y(self.ey[iy]));
        format!(
            "x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"",
            coord(x0, 2),
            coord(y0, 2),
            coord(x1 - x0, 2),
            coord(y1 - y0, 2)
        )
    }
}

/// The tick positions and labels of an axis: each value when there are at most 12, else
/// "nice" ticks within the cells.
fn axis_ticks(a: &Axis, e: &[f64]) -> Vec<(f64, String)> {
    if a.values.len() <= 12 {
        a.values.iter().map(|&v| (v, a.text(v))).collect()
    } else {
        let (lo, hi) = (e[0], e[e.len() - 1]);
        style::ticks(lo, hi, 8)
            .into_iter()
            .filter(|t| !a.integer() || t.fract() == 0.0)
            .map(|t| (t, style::tick(t, (lo, hi))))
            .collect()
    }
}

/// The axis title of a key: its path and unit from the key table.
fn axis_title(a: &Axis) -> String {
    format!("{} [{}]", a.spec.path, a.spec.unit)
}

fn text(s: &mut String, x: f64, y: f64, size: u32, anchor: &str, body: &str) {
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" font-size=\"{size}\" text-anchor=\"{anchor}\" fill=\"{}\">{}</text>",
        coord(x, 2),
        coord(y, 2),
        style::INK.hex(),
        esc(body)
    );
}

/// The frame, ticks and axis titles of a map.
fn draw_axes(s: &mut String, f: &Frame<'_>, ax: &Axis, ay: &Axis) {
    let ink = style::INK.hex();
    let (left, right) = (MAP_LEFT, MAP_LEFT + MAP_WIDTH);
    let (top, bottom) = (f.top, f.top + MAP_HEIGHT);
    let _ = writeln!(
        s,
        "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"{ink}\"/>",
        coord(left, 2),
        coord(top, 2),
        coord(MAP_WIDTH, 2),
        coord(MAP_HEIGHT, 2)
    );
    let small = style::SMALL_SIZE;
    for (v, label) in axis_ticks(ax, f.ex) {
        let x = coord(f.x(v), 2);
        let _ = writeln!(
            s,
            "<line x1=\"{x}\" y1=\"{}\" x2=\"{x}\" y2=\"{}\" stroke=\"{ink}\"/>",
            coord(bottom, 2),
            coord(bottom + 5.0, 2)
        );
        text(s, f.x(v), bottom + 18.0, small, "middle", &label);
    }
    for (v, label) in axis_ticks(ay, f.ey) {
        let y = coord(f.y(v), 2);
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"{ink}\"/>",
            coord(left - 5.0, 2),
            coord(left, 2)
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{y}\" dy=\"0.35em\" font-size=\"{small}\" text-anchor=\"end\" fill=\"{ink}\">{}</text>",
            coord(left - 8.0, 2),
            esc(&label)
        );
    }
    let fs = style::FONT_SIZE;
    text(
        s,
        0.5 * (left + right),
        bottom + 38.0,
        fs,
        "middle",
        &axis_title(ax),
    );
    let cy = coord(0.5 * (top + bottom), 2);
    let _ = writeln!(
        s,
        "<text class=\"axis-title\" x=\"22\" y=\"{cy}\" font-size=\"{fs}\" text-anchor=\"middle\" fill=\"{ink}\" \
         transform=\"rotate(-90 22 {cy})\">{}</text>",
        esc(&axis_title(ay))
    );
}

/// Renders the two maps of `metric` for the sweep `rows` over `axes` as SVG text; `source`
/// names the base config or preset in the title.
pub fn render(axes: &[Axis], rows: &[Row], metric: &str, source: &str) -> Result<String> {
    let (ax, ay) = (&axes[0], &axes[1]);
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let rest: usize = axes[2..].iter().map(|a| a.values.len()).product();
    let cell = |ix: usize, iy: usize| &rows[(ix * ny + iy) * rest];
    let value = |r: &Row| r.metric(metric).filter(|v| v.is_finite());
    let mut vmin = f64::INFINITY;
    let mut vmax = f64::NEG_INFINITY;
    let mut categories: Vec<Category> = Vec::with_capacity(nx * ny);
    for ix in 0..nx {
        for iy in 0..ny {
            let r = cell(ix, iy);
            if let Some(v) = value(r) {
                vmin = vmin.min(v);
                vmax = vmax.max(v);
            }
            categories.push(Category::of(r)?);
        }
    }
    let have_range = vmin.is_finite();
    let span = if have_range && vmax > vmin {
        vmax - vmin
    } else {
        1.0
    };
    let (lo, hi) = if have_range {
        (vmin, vmin + span)
    } else {
        (0.0, 1.0)
    };
    let (ex, ey) = (edges(&ax.values), edges(&ay.values));
    let map1 = Frame {
        top: MAP1_TOP,
        ex: &ex,
        ey: &ey,
    };
    let map2 = Frame {
        top: MAP1_TOP + MAP_STRIDE,
        ex: &ex,
        ey: &ey,
    };
    let height = map2.top + MAP_HEIGHT + 62.0;

    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\" \
         font-family=\"{}\">",
        esc(style::FONT),
        w = WIDTH,
        h = height
    );
    let _ = writeln!(
        s,
        "<defs><pattern id=\"hatch\" width=\"7\" height=\"7\" patternUnits=\"userSpaceOnUse\" \
         patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"7\" stroke=\"#000000\" \
         stroke-opacity=\"0.45\" stroke-width=\"1.4\"/></pattern></defs>"
    );
    let _ = writeln!(
        s,
        "<rect width=\"{WIDTH}\" height=\"{height}\" fill=\"#ffffff\"/>"
    );

    // Title and subtitle.
    let metric_unit = style::unit_of(metric);
    let metric_title = if metric_unit.is_empty() {
        metric.to_string()
    } else {
        format!("{metric} [{metric_unit}]")
    };
    let _ = writeln!(
        s,
        "<text class=\"title\" x=\"16\" y=\"26\" font-size=\"{}\" font-weight=\"bold\" fill=\"{}\">{}</text>",
        style::TITLE_SIZE,
        style::INK.hex(),
        esc(&format!(
            "Sweep of {source}: {metric} over {} x {}",
            ax.spec.path, ay.spec.path
        ))
    );
    let feasible = categories
        .iter()
        .filter(|c| **c == Category::Feasible)
        .count();
    let invalid = categories
        .iter()
        .filter(|c| **c == Category::Invalid)
        .count();
    let mut sub = format!(
        "{} designs in this map: {feasible} feasible, {} infeasible, {invalid} invalid",
        nx * ny,
        nx * ny - feasible - invalid
    );
    let fixed: Vec<String> = axes[2..]
        .iter()
        .map(|a| format!("{} = {}", a.spec.path, a.text(a.values[0])))
        .collect();
    if !fixed.is_empty() {
        let _ = write!(sub, "; held at {}", fixed.join(", "));
    }
    let _ = write!(sub, " \u{b7} diametral {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(
        s,
        "<text class=\"subtitle\" x=\"16\" y=\"46\" font-size=\"{}\" fill=\"{}\">{}</text>",
        style::SMALL_SIZE,
        style::MUTED.hex(),
        esc(&sub)
    );

    // The metric map.
    text(
        &mut s,
        MAP_LEFT,
        map1.top - 10.0,
        style::FONT_SIZE,
        "start",
        &format!("{metric_title}: every design with a value; hatched: infeasible"),
    );
    let mut hatches = String::new();
    s.push_str("<g class=\"cells\" shape-rendering=\"crispEdges\">\n");
    for ix in 0..nx {
        for iy in 0..ny {
            let r = cell(ix, iy);
            let rect = map1.rect(ix, iy);
            let (xs, ys) = (ax.text(ax.values[ix]), ay.text(ay.values[iy]));
            match value(r) {
                Some(v) => {
                    let _ = writeln!(
                        s,
                        "<rect class=\"cell value\" data-x=\"{xs}\" data-y=\"{ys}\" data-value=\"{v}\" {rect} fill=\"{}\"/>",
                        viridis((v - vmin) / span).hex()
                    );
                }
                None => {
                    let fill = if matches!(r, Row::Invalid(_)) {
                        INVALID_COLOR
                    } else {
                        NO_VALUE_COLOR
                    };
                    let _ = writeln!(
                        s,
                        "<rect class=\"cell none\" data-x=\"{xs}\" data-y=\"{ys}\" {rect} fill=\"{}\"/>",
                        fill.hex()
                    );
                }
            }
            if !r.feasible() {
                let _ = writeln!(
                    hatches,
                    "<rect class=\"hatch\" data-x=\"{xs}\" data-y=\"{ys}\" {rect} fill=\"url(#hatch)\"/>"
                );
            }
        }
    }
    s.push_str("</g>\n");
    s.push_str(&hatches);
    // The boundary of the feasible region: edges between feasible and infeasible cells.
    let mut d = String::new();
    for ix in 0..nx {
        for iy in 0..ny {
            let f = cell(ix, iy).feasible();
            if ix + 1 < nx && f != cell(ix + 1, iy).feasible() {
                let x = coord(map1.x(ex[ix + 1]), 2);
                let _ = write!(
                    d,
                    "M{x} {}V{}",
                    coord(map1.y(ey[iy]), 2),
                    coord(map1.y(ey[iy + 1]), 2)
                );
            }
            if iy + 1 < ny && f != cell(ix, iy + 1).feasible() {
                let y = coord(map1.y(ey[iy + 1]), 2);
                let _ = write!(
                    d,
                    "M{} {y}H{}",
                    coord(map1.x(ex[ix]), 2),
                    coord(map1.x(ex[ix + 1]), 2)
                );
            }
        }
    }
    if !d.is_empty() {
        let _ = writeln!(
            s,
            "<path class=\"outline\" d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"3\" stroke-linecap=\"square\"/>",
            OUTLINE_COLOR.hex().to_uppercase()
        );
    }
    draw_axes(&mut s, &map1, ax, ay);

    // The colour bar.
    let steps = 64;
    let (bar_top, bar_h) = (map1.top, MAP_HEIGHT - 90.0);
    for k in 0..steps {
        let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        let _ = writeln!(
            s,
            "<rect class=\"bar\" x=\"{}\" y=\"{}\" width=\"18\" height=\"{}\" fill=\"{}\"/>",
            coord(SIDE_LEFT, 2),
            coord(bar_top + bar_h * (1.0 - b), 2),
            coord(bar_h / steps as f64 + 0.3, 2),
            viridis(0.5 * (a + b)).hex()
        );
    }
    let ink = style::INK.hex();
    let _ = writeln!(
        s,
        "<rect x=\"{}\" y=\"{}\" width=\"18\" height=\"{}\" fill=\"none\" stroke=\"{ink}\"/>",
        coord(SIDE_LEFT, 2),
        coord(bar_top, 2),
        coord(bar_h, 2)
    );
    if have_range {
        for t in style::ticks(lo, hi, 5) {
            let y = bar_top + bar_h * (1.0 - (t - lo) / (hi - lo));
            let _ = writeln!(
                s,
                "<line x1=\"{}\" y1=\"{y2}\" x2=\"{}\" y2=\"{y2}\" stroke=\"{ink}\"/>",
                coord(SIDE_LEFT + 18.0, 2),
                coord(SIDE_LEFT + 23.0, 2),
                y2 = coord(y, 2)
            );
            let _ = writeln!(
                s,
                "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" font-size=\"{}\" fill=\"{ink}\">{}</text>",
                coord(SIDE_LEFT + 26.0, 2),
                coord(y, 2),
                style::SMALL_SIZE,
                esc(&style::tick(t, (lo, hi)))
            );
        }
    } else {
        text(
            &mut s,
            SIDE_LEFT,
            bar_top + bar_h + 16.0,
            style::SMALL_SIZE,
            "start",
            &format!("no design has a value of {metric}"),
        );
    }
    // The key of the metric map.
    let key_top = bar_top + bar_h + 30.0;
    let keys: [(&str, String); 4] = [
        ("no-value", format!("no value of {metric}")),
        ("invalid", "invalid design".to_string()),
        ("hatch", "infeasible design".to_string()),
        ("outline", "feasible boundary".to_string()),
    ];
    for (k, (what, label)) in keys.iter().enumerate() {
        let y = key_top + 16.0 * k as f64;
        let sw = match *what {
            "no-value" => format!("fill=\"{}\" stroke=\"{ink}\"", NO_VALUE_COLOR.hex()),
            "invalid" => format!("fill=\"{}\" stroke=\"{ink}\"", INVALID_COLOR.hex()),
            "hatch" => format!("fill=\"url(#hatch)\" stroke=\"{ink}\""),
            _ => format!("fill=\"{}\"", OUTLINE_COLOR.hex()),
        };
        let hgt = if *what == "outline" { 3.0 } else { 11.0 };
        let _ = writeln!(
            s,
            "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"{hgt}\" {sw}/>",
            coord(SIDE_LEFT, 2),
            coord(y - 5.5 - 0.5 * (hgt - 11.0), 2)
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" font-size=\"{}\" fill=\"{ink}\">{}</text>",
            coord(SIDE_LEFT + 20.0, 2),
            coord(y, 2),
            style::SMALL_SIZE,
            esc(label)
        );
    }

    // The check map.
    text(
        &mut s,
        MAP_LEFT,
        map2.top - 10.0,
        style::FONT_SIZE,
        "start",
        "first failing check (in the library's check order)",
    );
    let mut k = 0;
    s.push_str("<g class=\"cells\" shape-rendering=\"crispEdges\">\n");
    for ix in 0..nx {
        for iy in 0..ny {
            let c = categories[k];
            k += 1;
            let _ = writeln!(
                s,
                "<rect class=\"check-cell\" data-x=\"{}\" data-y=\"{}\" data-check=\"{}\" {} fill=\"{}\"/>",
                ax.text(ax.values[ix]),
                ay.text(ay.values[iy]),
                c.name(),
                map2.rect(ix, iy),
                c.colour().hex()
            );
        }
    }
    s.push_str("</g>\n");
    draw_axes(&mut s, &map2, ax, ay);
    // The legend: every category present, in check order, with its count.
    let mut present: Vec<(Category, usize)> = Vec::new();
    let mut sorted = categories.clone();
    sorted.sort();
    for c in sorted {
        match present.last_mut() {
            Some((last, n)) if *last == c => *n += 1,
            _ => present.push((c, 1)),
        }
    }
    let row_h = (MAP_HEIGHT / present.len().max(1) as f64).min(18.0);
    for (k, (c, n)) in present.iter().enumerate() {
        let y = map2.top + 8.0 + row_h * k as f64;
        let _ = writeln!(
            s,
            "<g class=\"legend-entry\" data-check=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"14\" height=\"11\" fill=\"{}\" stroke=\"{ink}\"/>\
             <text x=\"{}\" y=\"{}\" dy=\"0.35em\" font-size=\"{}\" fill=\"{ink}\">{} ({n})</text></g>",
            c.name(),
            coord(SIDE_LEFT, 2),
            coord(y - 5.5, 2),
            c.colour().hex(),
            coord(SIDE_LEFT + 20.0, 2),
            coord(y, 2),
            style::SMALL_SIZE,
            esc(c.name())
        );
    }
    s.push_str("</svg>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_check_has_its_own_colour_and_no_category_shares_one() {
        let mut all: Vec<Category> = vec![
            Category::Feasible,
            Category::NotCompleted,
            Category::Invalid,
        ];
        all.extend(CheckKind::ALL.iter().map(|k| Category::Failed(*k)));
        let mut colours: Vec<String> = all.iter().map(|c| c.colour().hex()).collect();
        colours.sort();
        colours.dedup();
        assert_eq!(colours.len(), all.len());
        let mut names: Vec<&str> = all.iter().map(|c| c.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), all.len());
    }

    #[test]
    fn the_legend_order_is_the_library_check_order() {
        let mut v: Vec<Category> = CheckKind::ALL
            .iter()
            .rev()
            .map(|k| Category::Failed(*k))
            .collect();
        v.push(Category::Invalid);
        v.insert(3, Category::Feasible);
        v.sort();
        assert_eq!(v[0], Category::Feasible);
        let kinds: Vec<CheckKind> = v
            .iter()
            .filter_map(|c| match c {
                Category::Failed(k) => Some(*k),
                _ => None,
            })
            .collect();
        assert_eq!(kinds, CheckKind::ALL);
        assert_eq!(*v.last().unwrap(), Category::Invalid);
    }
}
