//! The one style every plot, drawing and the page share: fonts, colours, sizes, and the
//! number formats of labels and tables.

use plotters::style::RGBColor;

/// Font family of every text (SVG `font-family` and CSS).
pub const FONT: &str = "DejaVu Sans, Liberation Sans, Helvetica, Arial, sans-serif";
/// Body text size \[px\].
pub const FONT_SIZE: u32 = 13;
/// Title size \[px\].
pub const TITLE_SIZE: u32 = 15;
/// Small text size (legends, event labels) \[px\].
pub const SMALL_SIZE: u32 = 11;

/// Width of every plot \[px\].
pub const PLOT_WIDTH: u32 = 920;
/// Height of one panel of a time plot \[px\].
pub const PANEL_HEIGHT: u32 = 190;
/// Height of the header strip of a plot (title, key, event labels) \[px\].
pub const HEADER_HEIGHT: u32 = 56;
/// Width of the legend column right of each panel \[px\].
pub const LEGEND_WIDTH: u32 = 170;
/// Width of the y-label area left of each panel \[px\].
pub const Y_LABEL_WIDTH: u32 = 70;
/// Line width of data series \[px\].
pub const SERIES_WIDTH: u32 = 2;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Colour(pub u8, pub u8, pub u8);

impl Colour {
    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }

    /// The plotters colour.
    pub fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// Text and axis colour.
pub const INK: Colour = Colour(0x22, 0x22, 0x22);
/// Secondary text colour.
pub const MUTED: Colour = Colour(0x66, 0x66, 0x66);
/// Grid lines.
pub const GRID: Colour = Colour(0xd8, 0xd8, 0xd8);
/// Background band of Phase I (two-point contact).
pub const PHASE1_BAND: Colour = Colour(0xdc, 0xea, 0xf7);
/// Background band of Phase II (one-point contact).
pub const PHASE2_BAND: Colour = Colour(0xfb, 0xe6, 0xd2);
/// Failed checks, stalls.
pub const ALERT: Colour = Colour(0xc0, 0x1c, 0x28);
/// Shading of the intervals where a check fails: [`ALERT`] at 22 % over white.
pub const ALERT_SHADE: Colour = Colour(0xf1, 0xcd, 0xd0);
/// The fall back after a stall (distinct from the stall's [`ALERT`]).
pub const FALL_BACK: Colour = Colour(0x6a, 0x3d, 0x9a);
/// Passed checks, feasible verdicts.
pub const GOOD: Colour = Colour(0x1a, 0x7f, 0x37);
/// Ground.
pub const GROUND: Colour = Colour(0x6b, 0x55, 0x3a);

/// Series colours, in order (Okabe and Ito's colour-blind-safe palette).
pub const SERIES: [Colour; 7] = [
    Colour(0x00, 0x72, 0xb2),
    Colour(0xd5, 0x5e, 0x00),
    Colour(0x00, 0x9e, 0x73),
    Colour(0xcc, 0x79, 0xa7),
    Colour(0xe6, 0x9f, 0x00),
    Colour(0x56, 0xb4, 0xe9),
    Colour(0x00, 0x00, 0x00),
];

/// The `i`-th series colour (cycling).
pub fn series(i: usize) -> Colour {
    SERIES[i % SERIES.len()]
}

/// How an event is marked: colour, dashed or not, and its short label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventMark {
    /// Line colour.
    pub colour: Colour,
    /// Dashed line.
    pub dashed: bool,
    /// Short label for plots.
    pub label: &'static str,
    /// Name for legends.
    pub name: &'static str,
}

/// The mark of an event kind; `None` for the run's start and end (the plot's edges).
pub fn event_mark(kind: &str) -> Option<EventMark> {
    let (colour, dashed, label, name) = match kind {
        "braking" => (
            Colour(0x44, 0x44, 0x44),
            true,
            "B",
            "braking (Phase I \u{2192} II)",
        ),
        "touchdown" => (
            Colour(0x44, 0x44, 0x44),
            false,
            "T",
            "touchdown (Phase II \u{2192} I)",
        ),
        "stall_apex" => (ALERT, false, "stall", "Phase II stall (apex)"),
        "fall_back" => (FALL_BACK, true, "fall back", "fall back onto the rear end"),
        _ => return None,
    };
    Some(EventMark {
        colour,
        dashed,
        label,
        name,
    })
}

/// Colour of the robot drawn at an event instant in the gait diagram.
pub fn pose_colour(kind: &str) -> Colour {
    match kind {
        "start" => SERIES[0],
        "braking" => SERIES[1],
        "touchdown" => SERIES[2],
        "stall_apex" => ALERT,
        "fall_back" => FALL_BACK,
        _ => SERIES[5],
    }
}

/// `x` with 6 significant digits, trailing zeros trimmed (`50`, `-0.00235696`, `1.2e-9`);
/// non-finite values as `-` (missing), `inf` or `-inf`.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "\u{2013}".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            "\u{221e}"
        } else {
            "\u{2212}\u{221e}"
        }
        .to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor();
    if !(-4.0..9.0).contains(&mag) {
        return format!("{x:.5e}");
    }
    let decimals = (5.0 - mag).clamp(0.0, 12.0) as usize;
    trim(format!("{x:.decimals$}"))
}

/// An axis tick label: [`num`], with a value within 1e-9 of the axis span of zero written
/// as `0` (a tick computed as `k * step` can land at `-1.1e-16` instead of 0).
pub fn tick(x: f64, (lo, hi): (f64, f64)) -> String {
    if x.abs() <= 1e-9 * (hi - lo).abs() {
        "0".to_string()
    } else {
        num(x)
    }
}

/// `num` with an explicit sign (margins).
pub fn signed(x: f64) -> String {
    let s = num(x);
    if x > 0.0 { format!("+{s}") } else { s }
}

/// A coordinate for SVG text: at most `decimals` decimals, trailing zeros trimmed.
pub fn coord(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return "0".to_string();
    }
    trim(format!("{x:.decimals$}"))
}

fn trim(s: String) -> String {
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".to_string() } else { s }
}

/// Escapes text for HTML and SVG (element content and attribute values).
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// "Nice" tick positions covering `\[lo, hi\]` with about `target` intervals.
pub fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Unit of a field from its name's suffix (`_m`, `_deg`, `_mps`, ...), as displayed.
pub fn unit_of(key: &str) -> &'static str {
    const UNITS: &[(&str, &str)] = &[
        ("_kgm2", "kg m\u{b2}"),
        ("_mps2", "m/s\u{b2}"),
        ("_mps", "m/s"),
        ("_nms", "N m s"),
        ("_nm", "N m"),
        ("_Nm", "N m"),
        ("_ns", "N s"),
        ("_radps", "rad/s"),
        ("_dps", "deg/s"),
        ("_deg", "deg"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_j", "J"),
        ("_s", "s"),
        ("_m", "m"),
        ("_N", "N"),
        ("_n", "N"),
        ("_w", "W"),
    ];
    UNITS
        .iter()
        .find(|(suffix, _)| key.ends_with(suffix))
        .map_or("", |(_, u)| u)
}
