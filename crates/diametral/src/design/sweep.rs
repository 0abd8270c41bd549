//! Design sweeps: a grid of designs around a base [`Config`], any numeric config keys by
//! their dotted paths, in one deterministic order.
//!
//! A [`SweepGrid`] is the Cartesian product of its [`Axis`] values. Design `index` (0-based)
//! is decoded from the index in mixed radix, the last axis fastest (the first axis varies
//! slowest): [`SweepGrid::picks`] is the one place that does it. Every design is a pure
//! function of the base config and its index, so any partition of the indices over threads
//! gives the same rows.
//!
//! ```
//! use diametral::keys::Config;
//! use diametral::sweep::{Axis, SweepGrid};
//!
//! let mut base = Config::default();
//! base.robot.legs = 4;
//! base.gait.theta0_deg = 75.0;
//! let grid = SweepGrid::new(
//!     base,
//!     vec![
//!         Axis::stepped("gait.theta0_deg", 72.0, 74.0, 1.0, "constant_rate").unwrap(),
//!         Axis::stepped("gait.profile.rate_mps", 0.1, 0.3, 0.1, "constant_rate").unwrap(),
//!     ],
//! )
//! .unwrap();
//! assert_eq!(grid.len(), 9);
//! assert_eq!(grid.values(4), vec![73.0, 0.2]);
//! let row = grid.evaluate(4);
//! assert!(matches!(row, diametral::sweep::Row::Done(_)));
//! ```

use serde::Serialize;

use crate::design::keys::{self, Config, Effect, KeyError, KeySpec, ValueKind};
use crate::error::{ParamError, fmt_num};
use crate::pipeline::evaluate::{DesignSummary, Workspace, evaluate_model_with};

/// Most designs one sweep may have.
pub const MAX_DESIGNS: u64 = 10_000_000;

/// Most axes (varied keys) one sweep may have.
pub const MAX_AXES: usize = 32;

/// Why an axis or a grid is not valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The key cannot be varied in this config.
    #[error(transparent)]
    Key(#[from] KeyError),
    /// The key changes only what `simulate` writes, not any row of a sweep.
    #[error(
        "`{key}` cannot change a sweep row: it only sets what `simulate` writes (the verdict, every check and every sweep column are independent of it)"
    )]
    OutputOnly {
        /// The key.
        key: &'static str,
    },
    /// START, STOP or STEP is not finite.
    #[error("{name} = {value} must be finite")]
    NotFinite {
        /// `START`, `STOP` or `STEP`.
        name: &'static str,
        /// The value, formatted.
        value: String,
    },
    /// START, STOP or STEP of an integer key is not a whole number in `u32`.
    #[error(
        "{name} = `{value}` must be a whole number in 0..={max} for the integer key `{key}` ({range})",
        max = u32::MAX
    )]
    NotWhole {
        /// `START`, `STOP` or `STEP`.
        name: &'static str,
        /// The value, formatted.
        value: String,
        /// The key.
        key: &'static str,
        /// The key's range in words.
        range: String,
    },
    /// STEP <= 0.
    #[error("STEP = {step} must be > 0 (values run upwards from START to STOP)")]
    Step {
        /// The step, formatted.
        step: String,
    },
    /// START > STOP.
    #[error("START = {start} must be <= STOP = {stop} (give the range in increasing order)")]
    Reversed {
        /// START, formatted.
        start: String,
        /// STOP, formatted.
        stop: String,
    },
    /// Too many values on one axis.
    #[error("{count} values is more than the limit of {MAX_DESIGNS} designs per sweep")]
    TooManyValues {
        /// The count, formatted.
        count: String,
    },
    /// An axis with no values.
    #[error("`{key}` has no values")]
    Empty {
        /// The key.
        key: &'static str,
    },
    /// A value that is not finite.
    #[error("`{key}` has the value {value}: every value must be finite")]
    NotFiniteValue {
        /// The key.
        key: &'static str,
        /// The value, formatted.
        value: String,
    },
    /// The same key on two axes.
    #[error("`{key}` is varied twice")]
    Duplicate {
        /// The key.
        key: &'static str,
        /// Index of the second axis.
        axis: usize,
    },
    /// More than [`MAX_AXES`] axes.
    #[error("{count} keys given, at most {MAX_AXES}")]
    TooManyAxes {
        /// The number of axes.
        count: usize,
    },
    /// More than [`MAX_DESIGNS`] designs.
    #[error("the grid has {total} designs, more than the limit of {MAX_DESIGNS} ({detail})")]
    TooManyDesigns {
        /// The product of the axis lengths, formatted.
        total: String,
        /// `n values of KEY x ...`.
        detail: String,
    },
}

/// One varied key and its values, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The key.
    pub spec: &'static KeySpec,
    /// Its values, in order (at least one; finite; whole for integer keys).
    pub values: Vec<f64>,
}

impl Axis {
    /// An axis of the numeric key at `path` (of a config whose profile is `kind`) with the
    /// given values.
    pub fn new(path: &str, values: Vec<f64>, kind: &'static str) -> Result<Self, GridError> {
        let spec = sweepable(path, kind)?;
        if values.is_empty() {
            return Err(GridError::Empty { key: spec.path });
        }
        for &v in &values {
            if !v.is_finite() {
                return Err(GridError::NotFiniteValue {
                    key: spec.path,
                    value: fmt_num(v),
                });
            }
            keys::check_kind(spec, v)?;
        }
        Ok(Self { spec, values })
    }

    /// START, START + STEP, ... up to STOP inclusive (STOP counts when it is within 1e-9
    /// relative of a step, and is then the last value exactly).
    ///
    /// When START and STEP are short decimals (their shortest round-trip texts have at
    /// most 15 decimals and fit in 2^52 as integers over the common power of ten), each
    /// value is computed in exact integer arithmetic and rounded once:
    /// `0.1, 0.2, 0.3` for `0.1:0.3:0.1` (not `0.30000000000000004`).
    pub fn stepped(
        path: &str,
        start: f64,
        stop: f64,
        step: f64,
        kind: &'static str,
    ) -> Result<Self, GridError> {
        let spec = sweepable(path, kind)?;
        for (name, v) in [("START", start), ("STOP", stop), ("STEP", step)] {
            if !v.is_finite() {
                return Err(GridError::NotFinite {
                    name,
                    value: fmt_num(v),
                });
            }
        }
        if spec.kind == ValueKind::Integer {
            for (name, v) in [("START", start), ("STOP", stop), ("STEP", step)] {
                if keys::check_kind(spec, v).is_err() {
                    return Err(GridError::NotWhole {
                        name,
                        value: fmt_num(v),
                        key: spec.path,
                        range: spec.range(),
                    });
                }
            }
        }
        if step <= 0.0 {
            return Err(GridError::Step {
                step: fmt_num(step),
            });
        }
        if start > stop {
            return Err(GridError::Reversed {
                start: fmt_num(start),
                stop: fmt_num(stop),
            });
        }
        let q = (stop - start) / step;
        let k = q.round();
        let (count, snap) = if (q - k).abs() <= 1e-9 * q.max(1.0) {
            (k + 1.0, true)
        } else {
            (q.floor() + 1.0, false)
        };
        if count.is_nan() || count > MAX_DESIGNS as f64 {
            return Err(GridError::TooManyValues {
                count: fmt_num(count),
            });
        }
        let count = count as usize;
        let mut values: Vec<f64> = match decimal_grid(start, step) {
            Some((s0, ds, scale)) => (0..count).map(|i| (s0 + i as f64 * ds) / scale).collect(),
            None => (0..count).map(|i| start + i as f64 * step).collect(),
        };
        if snap && let Some(last) = values.last_mut() {
            *last = stop;
        }
        Ok(Self { spec, values })
    }

    /// Whether the key is an integer key.
    pub fn integer(&self) -> bool {
        self.spec.kind == ValueKind::Integer
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether the axis has no values (never, for a constructed axis).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// A value as text: the shortest round-trip float, or an integer.
    pub fn text(&self, v: f64) -> String {
        if self.integer() {
            format!("{}", v as u64)
        } else {
            format!("{v}")
        }
    }
}

/// The key at `path` if a sweep can vary it in a config whose profile is `kind`.
pub fn sweepable(path: &str, kind: &'static str) -> Result<&'static KeySpec, GridError> {
    let spec = keys::numeric_key(path, kind)?;
    if spec.effect == Effect::OutputOnly {
        return Err(GridError::OutputOnly { key: spec.path });
    }
    Ok(spec)
}

/// START and STEP as integers over a common power of ten, `(START * 10^d, STEP * 10^d,
/// 10^d)`, when both are plain decimals small enough for exact integer arithmetic.
fn decimal_grid(start: f64, step: f64) -> Option<(f64, f64, f64)> {
    let (a, c) = (format!("{start}"), format!("{step}"));
    fn decimals(s: &str) -> Option<usize> {
        let s = s.trim_start_matches('-');
        if s.is_empty() || !s.chars().all(|c| c.is_ascii_digit() || c == '.') {
            return None;
        }
        Some(s.split_once('.').map_or(0, |(_, f)| f.len()))
    }
    let d = decimals(&a)?.max(decimals(&c)?);
    if d > 15 {
        return None;
    }
    let scale = 10f64.powi(d as i32);
    let as_int = |s: &str| -> Option<f64> {
        let digits: String = s.chars().filter(|c| *c != '.').collect();
        let frac = s.split_once('.').map_or(0, |(_, f)| f.len());
        let n: i64 = digits.parse().ok()?;
        let n = n.checked_mul(10i64.checked_pow((d - frac) as u32)?)?;
        (n.unsigned_abs() < (1u64 << 52)).then_some(n as f64)
    };
    Some((as_int(&a)?, as_int(&c)?, scale))
}

/// The value index on each of `axes` of design `index` of their product, in mixed radix
/// with the last axis fastest: the one definition of a grid's order. `out` has one entry
/// per axis; `index` is taken modulo the number of designs.
pub fn decode(axes: &[Axis], index: u64, out: &mut [usize]) {
    assert_eq!(out.len(), axes.len(), "one pick per axis");
    let mut rest = index;
    for (k, axis) in axes.iter().enumerate().rev() {
        let n = axis.values.len().max(1) as u64;
        out[k] = (rest % n) as usize;
        rest /= n;
    }
}

/// A grid of designs: a base config and the axes varied around it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepGrid {
    base: Config,
    axes: Vec<Axis>,
    designs: u64,
}

impl SweepGrid {
    /// A grid over `axes` around `base`. Every axis must be a numeric key of the base's
    /// profile kind that can change a result, no key twice, at most [`MAX_AXES`] axes and
    /// [`MAX_DESIGNS`] designs. The base itself is not validated here (see
    /// [`Config::validate`]): a design that is invalid becomes an [`Row::Invalid`] row.
    pub fn new(base: Config, axes: Vec<Axis>) -> Result<Self, GridError> {
        if axes.len() > MAX_AXES {
            return Err(GridError::TooManyAxes { count: axes.len() });
        }
        let kind = base.profile_kind();
        for (i, a) in axes.iter().enumerate() {
            sweepable(a.spec.path, kind)?;
            if a.values.is_empty() {
                return Err(GridError::Empty { key: a.spec.path });
            }
            if axes[..i].iter().any(|b| b.spec.path == a.spec.path) {
                return Err(GridError::Duplicate {
                    key: a.spec.path,
                    axis: i,
                });
            }
        }
        let designs = axes
            .iter()
            .try_fold(1u64, |acc, a| acc.checked_mul(a.values.len() as u64))
            .filter(|n| *n <= MAX_DESIGNS)
            .ok_or_else(|| GridError::TooManyDesigns {
                total: {
                    let t: f64 = axes.iter().map(|a| a.values.len() as f64).product();
                    if t < 1e15 { format!("{t}") } else { fmt_num(t) }
                },
                detail: axes
                    .iter()
                    .map(|a| format!("{} values of {}", a.values.len(), a.spec.path))
                    .collect::<Vec<_>>()
                    .join(" x "),
            })?;
        Ok(Self {
            base,
            axes,
            designs,
        })
    }

    /// The base config.
    pub fn base(&self) -> &Config {
        &self.base
    }

    /// The axes, in order (the first varies slowest).
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of designs.
    pub fn len(&self) -> u64 {
        self.designs
    }

    /// Whether the grid has no designs (never: an empty axis list is the base alone).
    pub fn is_empty(&self) -> bool {
        self.designs == 0
    }

    /// The value index on each axis of design `index` (mixed radix, last axis fastest).
    /// `out` has one entry per axis.
    pub fn picks(&self, index: u64, out: &mut [usize]) {
        debug_assert!(index < self.designs);
        decode(&self.axes, index, out);
    }

    /// The grid values of design `index`, one per axis.
    pub fn values(&self, index: u64) -> Vec<f64> {
        let mut picks = vec![0; self.axes.len()];
        self.picks(index, &mut picks);
        picks
            .iter()
            .zip(&self.axes)
            .map(|(&p, a)| a.values[p])
            .collect()
    }

    /// The config of design `index`: the base with each axis key set to its value.
    pub fn config(&self, index: u64) -> Result<Config, ParamError> {
        let mut c = self.base.clone();
        for (axis, v) in self.axes.iter().zip(self.values(index)) {
            keys::set_key(&mut c, axis.spec.path, v)?;
        }
        Ok(c)
    }

    /// Evaluates design `index`: [`Config::validate`], then the summary-only evaluation
    /// ([`evaluate_model_with`]). A design the library rejects is [`Row::Invalid`] with the
    /// reason. A worker evaluating many designs should use [`SweepGrid::evaluate_with`].
    pub fn evaluate(&self, index: u64) -> Row {
        self.evaluate_with(index, &mut Workspace::default())
    }

    /// [`SweepGrid::evaluate`] with the worker's own workspace (its buffers are reused from
    /// design to design; the row does not depend on what the workspace held before).
    pub fn evaluate_with(&self, index: u64, ws: &mut Workspace) -> Row {
        match self.config(index) {
            Ok(c) => evaluate_config_with(&c, ws),
            Err(e) => Row::Invalid(e.to_string()),
        }
    }
}

/// The summary-only evaluation of a config: [`Config::validate`] then
/// [`evaluate_model_with`].
pub fn evaluate_config(config: &Config) -> Row {
    evaluate_config_with(config, &mut Workspace::default())
}

/// [`evaluate_config`] with a caller-owned workspace.
pub fn evaluate_config_with(config: &Config, ws: &mut Workspace) -> Row {
    let result = config
        .validate()
        .and_then(|model| evaluate_model_with(&model, &config.simulation, &config.forces, ws));
    match result {
        Ok(s) => Row::Done(s),
        Err(e) => Row::Invalid(e.to_string()),
    }
}

/// The outcome of one design of a grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Row {
    /// Evaluated.
    Done(DesignSummary),
    /// Rejected by the library, with the reason.
    Invalid(String),
}

/// Numeric result columns of a row (what a heatmap or an optimiser can use).
pub const METRICS: &[&str] = &[
    "first_failed_margin",
    "step_length_m",
    "period_s",
    "average_speed_mps",
    "peak_actuator_force_n",
    "max_mu_required",
    "cost_of_transport",
];

impl Row {
    /// Whether the design is feasible.
    pub fn feasible(&self) -> bool {
        matches!(self, Row::Done(s) if s.feasible)
    }

    /// The value of a numeric result column of [`METRICS`], if the row has one.
    pub fn metric(&self, column: &str) -> Option<f64> {
        let Row::Done(s) = self else { return None };
        match column {
            "first_failed_margin" => s.first_failed_margin,
            "step_length_m" => Some(s.step_length_m),
            "period_s" => s.period_s,
            "average_speed_mps" => s.average_speed_mps,
            "peak_actuator_force_n" => s.peak_actuator_force_n,
            "max_mu_required" => s.max_mu_required,
            "cost_of_transport" => s.cost_of_transport,
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Config {
        let mut c = Config::default();
        c.robot.legs = 4;
        c.gait.theta0_deg = 75.0;
        c
    }

    #[test]
    fn stepped_values_are_exact_decimals_and_include_stop() {
        let a = Axis::stepped("gait.profile.rate_mps", 0.1, 0.3, 0.1, "constant_rate").unwrap();
        assert_eq!(a.values, [0.1, 0.2, 0.3]);
        let a = Axis::stepped("gait.theta0_deg", 72.0, 80.0, 0.5, "constant_rate").unwrap();
        assert_eq!(a.len(), 17);
        assert_eq!(a.values[16], 80.0);
        let a = Axis::stepped("gait.theta0_deg", 72.0, 73.0, 0.3, "constant_rate").unwrap();
        assert_eq!(a.values, [72.0, 72.3, 72.6, 72.9]);
        let a = Axis::stepped("robot.legs", 2.0, 6.0, 2.0, "constant_rate").unwrap();
        assert_eq!(a.text(a.values[1]), "4");
    }

    #[test]
    fn bad_axes_are_refused() {
        let e = Axis::stepped("simulation.sample_rate_hz", 0.0, 10.0, 1.0, "constant_rate");
        assert!(matches!(e, Err(GridError::OutputOnly { .. })), "{e:?}");
        let e = Axis::stepped("gait.profile.end_rate_mps", 0.1, 1.0, 0.1, "constant_rate");
        assert!(matches!(
            e,
            Err(GridError::Key(KeyError::OtherProfile { .. }))
        ));
        let e = Axis::stepped("robot.legs", 2.0, 6.5, 1.0, "constant_rate");
        assert!(matches!(e, Err(GridError::NotWhole { name: "STOP", .. })));
        let e = Axis::new("robot.legs", vec![2.0, 6.5], "constant_rate");
        assert!(matches!(e, Err(GridError::Key(KeyError::NotWhole { .. }))));
        let e = Axis::stepped("gait.theta0_deg", 80.0, 70.0, 1.0, "constant_rate");
        assert!(matches!(e, Err(GridError::Reversed { .. })));
        let e = Axis::stepped("gait.theta0_deg", 70.0, 80.0, 0.0, "constant_rate");
        assert!(matches!(e, Err(GridError::Step { .. })));
        let a = Axis::stepped("gait.theta0_deg", 70.0, 80.0, 1.0, "constant_rate").unwrap();
        let e = SweepGrid::new(base(), vec![a.clone(), a]);
        assert!(matches!(e, Err(GridError::Duplicate { axis: 1, .. })));
        let big = Axis::stepped("gait.r10_m", 0.0, 1.0, 1e-4, "constant_rate").unwrap();
        let big2 = Axis::stepped("gait.theta0_deg", 70.0, 80.0, 1e-2, "constant_rate").unwrap();
        let e = SweepGrid::new(base(), vec![big, big2]).unwrap_err();
        assert!(
            e.to_string()
                .contains("10001 values of gait.r10_m x 1001 values"),
            "{e}"
        );
    }

    /// The mixed-radix decoding against a brute-force enumeration of nested loops.
    #[test]
    fn picks_enumerate_the_product_in_nested_loop_order() {
        let axes = vec![
            Axis::new("robot.legs", vec![2.0, 3.0, 4.0], "constant_rate").unwrap(),
            Axis::new("gait.r10_m", vec![0.1, 0.2], "constant_rate").unwrap(),
            Axis::new(
                "robot.core_mass_kg",
                vec![1.0, 2.0, 3.0, 4.0, 5.0],
                "constant_rate",
            )
            .unwrap(),
        ];
        let grid = SweepGrid::new(base(), axes).unwrap();
        assert_eq!(grid.len(), 30);
        let mut i = 0;
        for legs in [2.0, 3.0, 4.0] {
            for r10 in [0.1, 0.2] {
                for m in [1.0, 2.0, 3.0, 4.0, 5.0] {
                    assert_eq!(grid.values(i), vec![legs, r10, m], "index {i}");
                    let c = grid.config(i).unwrap();
                    assert_eq!(f64::from(c.robot.legs), legs);
                    assert_eq!((c.gait.r10_m, c.robot.core_mass_kg), (r10, m));
                    i += 1;
                }
            }
        }
    }

    /// One workspace reused across designs of different leg counts, rates and angles, in
    /// a scrambled order (its buffers grow, shrink and hold another design's numbers), gives
    /// exactly the rows of a fresh workspace per design.
    #[test]
    fn a_reused_workspace_gives_the_rows_of_fresh_ones() {
        let axes = vec![
            Axis::new("robot.legs", vec![3.0, 4.0, 6.0, 12.0], "constant_rate").unwrap(),
            Axis::new("gait.theta0_deg", vec![62.0, 75.0, 86.0], "constant_rate").unwrap(),
            Axis::new(
                "gait.profile.rate_mps",
                vec![0.05, 0.3, 1.2],
                "constant_rate",
            )
            .unwrap(),
        ];
        let grid = SweepGrid::new(base(), axes).unwrap();
        let mut ws = Workspace::default();
        let mut done = 0;
        // 7 is prime to the 36 designs: every index once, neighbours far apart.
        for k in 0..grid.len() {
            let i = (k * 7) % grid.len();
            let reused = grid.evaluate_with(i, &mut ws);
            assert_eq!(reused, grid.evaluate(i), "design {i}");
            done += usize::from(matches!(reused, Row::Done(_)));
        }
        assert!(done >= 12, "only {done} designs evaluated");
    }

    /// A grid row equals the direct evaluation of the same design; an out-of-range design
    /// is an invalid row naming the key.
    #[test]
    fn rows_equal_direct_evaluations() {
        let axes =
            vec![Axis::new("gait.theta0_deg", vec![60.0, 75.0, 90.0], "constant_rate").unwrap()];
        let grid = SweepGrid::new(base(), axes).unwrap();
        let mut c = base();
        c.gait.theta0_deg = 75.0;
        let direct = crate::evaluate_design(&c.robot, &c.gait, &c.simulation, &c.forces).unwrap();
        assert_eq!(grid.evaluate(1), Row::Done(direct));
        for i in [0, 2] {
            match grid.evaluate(i) {
                Row::Invalid(why) => assert!(why.starts_with("gait.theta0_deg = "), "{why}"),
                r => panic!("{r:?}"),
            }
        }
    }
}
