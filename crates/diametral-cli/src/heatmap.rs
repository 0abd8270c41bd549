//! The `--heatmap` SVG of a sweep: a colour map of one numeric result column over the
//! first two varied keys (plotters' SVG backend).
//!
//! * x: the first `--vary` key, y: the second; each design is a cell centred on its values.
//!   Further varied keys are held at their first value (said in the subtitle).
//! * Feasible cells are coloured by the metric (viridis, with a colour bar); feasible cells
//!   where the metric is not computed are white; infeasible and invalid cells are grey and
//!   hatched.
//! * The boundary of the feasible region, every cell edge between a feasible and an
//!   infeasible cell, is drawn in red ([`OUTLINE_COLOR`]).

use anyhow::{Result, anyhow};
use plotters::prelude::*;

use diametral::sweep::{Axis, Row};

/// Colour of the outline of the feasible region.
pub const OUTLINE_COLOR: RGBColor = RGBColor(0xD6, 0x27, 0x28);
/// Most cells a heatmap may have (larger grids would give unwieldy SVG files).
pub const MAX_CELLS: usize = 1_000_000;

/// Colour of infeasible cells.
pub const INFEASIBLE_COLOR: RGBColor = RGBColor(0xC8, 0xC8, 0xC8);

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
pub fn viridis(f: f64) -> RGBColor {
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
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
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

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("cannot draw the heatmap: {e}")
}

/// Renders the heatmap of `metric` for the sweep `rows` over `axes` as SVG text.
pub fn render(axes: &[Axis], rows: &[Row], metric: &str) -> Result<String> {
    let (ax, ay) = (&axes[0], &axes[1]);
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let rest: usize = axes[2..].iter().map(|a| a.values.len()).product();
    let cell = |ix: usize, iy: usize| &rows[(ix * ny + iy) * rest];
    let values: Vec<f64> = (0..nx)
        .flat_map(|ix| (0..ny).map(move |iy| (ix, iy)))
        .filter_map(|(ix, iy)| {
            let r = cell(ix, iy);
            r.feasible().then(|| r.metric(metric)).flatten()
        })
        .filter(|v| v.is_finite())
        .collect();
    let (vmin, vmax) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let have_range = vmin.is_finite();
    let span = if have_range && vmax > vmin {
        vmax - vmin
    } else {
        1.0
    };
    let (ex, ey) = (edges(&ax.values), edges(&ay.values));

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 680)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (main, side) = root.split_horizontally(800);
        let fixed: Vec<String> = axes[2..]
            .iter()
            .map(|a| format!("{} = {}", a.spec.path, a.text(a.values[0])))
            .collect();
        let caption = if fixed.is_empty() {
            format!("{metric} over {} x {}", ax.spec.path, ay.spec.path)
        } else {
            format!(
                "{metric} over {} x {} ({})",
                ax.spec.path,
                ay.spec.path,
                fixed.join(", ")
            )
        };
        let mut chart = ChartBuilder::on(&main)
            .caption(caption, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_desc(format!("{} [{}]", ax.spec.path, ax.spec.unit))
            .y_desc(format!("{} [{}]", ay.spec.path, ay.spec.unit))
            .draw()
            .map_err(err)?;
        // Cells.
        let mut cells = Vec::with_capacity(nx * ny);
        let mut hatches = Vec::new();
        for ix in 0..nx {
            for iy in 0..ny {
                let r = cell(ix, iy);
                let (x0, x1, y0, y1) = (ex[ix], ex[ix + 1], ey[iy], ey[iy + 1]);
                let color = if r.feasible() {
                    match r.metric(metric).filter(|v| v.is_finite()) {
                        Some(v) => viridis((v - vmin) / span),
                        None => WHITE,
                    }
                } else {
                    hatches.push(((x0, y0), (x1, y1)));
                    INFEASIBLE_COLOR
                };
                cells.push(Rectangle::new([(x0, y0), (x1, y1)], color.filled()));
            }
        }
        chart.draw_series(cells).map_err(err)?;
        let hatch = RGBColor(0x90, 0x90, 0x90).stroke_width(1);
        chart
            .draw_series(
                hatches
                    .iter()
                    .map(|&(a, b)| PathElement::new(vec![a, b], hatch)),
            )
            .map_err(err)?;
        // The boundary of the feasible region: edges between feasible and infeasible cells.
        let mut segments = Vec::new();
        for ix in 0..nx {
            for iy in 0..ny {
                let f = cell(ix, iy).feasible();
                if ix + 1 < nx && f != cell(ix + 1, iy).feasible() {
                    segments.push(vec![(ex[ix + 1], ey[iy]), (ex[ix + 1], ey[iy + 1])]);
                }
                if iy + 1 < ny && f != cell(ix, iy + 1).feasible() {
                    segments.push(vec![(ex[ix], ey[iy + 1]), (ex[ix + 1], ey[iy + 1])]);
                }
            }
        }
        let outline = OUTLINE_COLOR.stroke_width(3);
        chart
            .draw_series(segments.into_iter().map(|s| PathElement::new(s, outline)))
            .map_err(err)?;

        // Colour bar.
        let (lo, hi) = if have_range {
            (vmin, vmin + span)
        } else {
            (0.0, 1.0)
        };
        let mut bar = ChartBuilder::on(&side)
            .margin_top(52)
            .margin_bottom(62)
            .margin_right(40)
            .margin_left(4)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(err)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .y_desc(metric)
            .draw()
            .map_err(err)?;
        let steps = 64;
        bar.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, lo + (hi - lo) * a), (1.0, lo + (hi - lo) * b)],
                viridis(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(err)?;
        let any_feasible = rows.iter().any(Row::feasible);
        let note = if have_range {
            "grey, hatched: infeasible; red: feasible boundary".to_string()
        } else if any_feasible {
            format!("{metric}: not computed for any feasible design")
        } else {
            "no feasible design in this map (grey, hatched: infeasible)".to_string()
        };
        root.draw(&Text::new(
            note,
            (20, 660),
            ("sans-serif", 13).into_font().color(&BLACK),
        ))
        .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
