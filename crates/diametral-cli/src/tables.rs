//! `trajectory.csv` and `legs.csv`: one row per sample of the run.
//!
//! Floats are written with Rust's `{}` formatting, the shortest text that parses back to
//! the same `f64`, so the files are exact and byte-for-byte reproducible. Each event
//! instant appears twice: the last row of the old mode, then the first row of the new one.

use std::io::Write;

use anyhow::Result;
use diametral::Simulation;
use diametral::forces::{ForceAnalysis, ForceSeries};
use diametral::simulation::Sample;

/// Name of the trajectory file.
pub const TRAJECTORY_FILE: &str = "trajectory.csv";
/// Name of the leg file.
pub const LEGS_FILE: &str = "legs.csv";
/// Name of the force file.
pub const FORCES_FILE: &str = "forces.csv";

/// Columns of `trajectory.csv`, in order.
pub const TRAJECTORY_COLUMNS: &[&str] = &[
    "t_s",
    "phase",
    "cycle",
    "event",
    "center_z_m",
    "center_y_m",
    "center_vz_mps",
    "center_vy_mps",
    "center_az_mps2",
    "center_ay_mps2",
    "core_angle_deg",
    "core_spin_dps",
    "theta_deg",
    "theta_rate_dps",
    "beta_deg",
    "beta_rate_dps",
    "r1_m",
    "r2_m",
    "kinetic_j",
    "potential_j",
];

// The row is `t_s, phase, cycle, event` and then `trajectory_numbers`.
const _: () = assert!(TRAJECTORY_COLUMNS.len() == 4 + 16);

/// Columns of `legs.csv` for `legs` legs: `t_s, phase, cycle`, then `leg1_m ..= legN_m`,
/// then `leg1_rate_mps ..= legN_rate_mps`.
pub fn legs_columns(legs: usize) -> Vec<String> {
    let mut cols: Vec<String> = ["t_s", "phase", "cycle"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    cols.extend((1..=legs).map(|k| format!("leg{k}_m")));
    cols.extend((1..=legs).map(|k| format!("leg{k}_rate_mps")));
    cols
}

/// Builds CSV rows of text fields, reusing one buffer.
struct Rows<'w> {
    out: csv::Writer<&'w mut dyn Write>,
    record: csv::ByteRecord,
    buf: String,
}

impl<'w> Rows<'w> {
    fn new(w: &'w mut dyn Write) -> Self {
        Self {
            out: csv::WriterBuilder::new()
                .terminator(csv::Terminator::Any(b'\n'))
                .from_writer(w),
            record: csv::ByteRecord::new(),
            buf: String::new(),
        }
    }

    fn header<S: AsRef<str>>(&mut self, cols: &[S]) -> Result<()> {
        self.out.write_record(cols.iter().map(|c| c.as_ref()))?;
        Ok(())
    }

    fn field(&mut self, v: impl std::fmt::Display) {
        use std::fmt::Write as _;
        self.buf.clear();
        let _ = write!(self.buf, "{v}");
        self.record.push_field(self.buf.as_bytes());
    }

    /// A number, as `Display` writes it ([`crate::decimal`]: the same text, faster).
    fn number(&mut self, x: f64) {
        self.buf.clear();
        crate::decimal::push_display(&mut self.buf, x);
        self.record.push_field(self.buf.as_bytes());
    }

    fn end_row(&mut self) -> Result<()> {
        self.out.write_byte_record(&self.record)?;
        self.record.clear();
        Ok(())
    }

    fn finish(mut self) -> Result<()> {
        self.out.flush()?;
        Ok(())
    }
}

/// The numbers of `trajectory.csv`'s row for `s` after `t_s, phase, cycle, event`, in the
/// order of [`TRAJECTORY_COLUMNS`] (the one place that order is written: the Python
/// package's arrays use it too).
pub fn trajectory_numbers(s: &Sample) -> [f64; 16] {
    [
        s.center.z,
        s.center.y,
        s.velocity.z,
        s.velocity.y,
        s.acceleration.z,
        s.acceleration.y,
        s.core_angle_rad.to_degrees(),
        s.core_spin.to_degrees(),
        s.theta.to_degrees(),
        s.theta_rate.to_degrees(),
        s.beta.to_degrees(),
        s.beta_rate.to_degrees(),
        s.r1,
        s.r2,
        s.kinetic_j,
        s.potential_j,
    ]
}

fn sample_prefix(rows: &mut Rows<'_>, s: &Sample) {
    rows.number(s.t_s);
    rows.field(s.mode.number());
    rows.field(s.cycle);
}

/// Writes `trajectory.csv` for `sim`.
pub fn write_trajectory(sim: &Simulation, w: &mut dyn Write) -> Result<()> {
    let mut rows = Rows::new(w);
    rows.header(TRAJECTORY_COLUMNS)?;
    for s in &sim.samples {
        sample_prefix(&mut rows, s);
        rows.field(s.event.map_or("", |e| e.name()));
        for v in trajectory_numbers(s) {
            rows.number(v);
        }
        rows.end_row()?;
    }
    rows.finish()
}

/// Writes `legs.csv` for `sim`.
pub fn write_legs(sim: &Simulation, w: &mut dyn Write) -> Result<()> {
    let n = sim.model.robot.legs as usize;
    let mut rows = Rows::new(w);
    rows.header(&legs_columns(n))?;
    for (i, s) in sim.samples.iter().enumerate() {
        sample_prefix(&mut rows, s);
        for &p in sim.legs_at(i) {
            rows.number(p);
        }
        for &r in &sim.leg_rate_mps[i * n..(i + 1) * n] {
            rows.number(r);
        }
        rows.end_row()?;
    }
    rows.finish()
}

/// Writes `forces.csv`: the library's force columns (see `ForceSeries::columns`), one row
/// per sample; an absent contact is an empty cell. With no analysis (a run that did not
/// start) only the header is written.
pub fn write_forces(forces: Option<&ForceAnalysis>, legs: u32, w: &mut dyn Write) -> Result<()> {
    let mut rows = Rows::new(w);
    let empty = ForceSeries {
        legs,
        ..ForceSeries::default()
    };
    let series = forces.map_or(&empty, |f| &f.series);
    rows.header(&series.columns())?;
    let mut row = Vec::new();
    for i in 0..series.samples.len() {
        series.row(i, &mut row);
        for v in &row {
            match v {
                Some(x) => rows.number(*x),
                None => rows.field(""),
            }
        }
        rows.end_row()?;
    }
    rows.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legs_columns_for_three_legs() {
        assert_eq!(
            legs_columns(3),
            [
                "t_s",
                "phase",
                "cycle",
                "leg1_m",
                "leg2_m",
                "leg3_m",
                "leg1_rate_mps",
                "leg2_rate_mps",
                "leg3_rate_mps"
            ]
        );
    }

    #[test]
    fn display_round_trips_f64() {
        for x in [
            0.1 + 0.2,
            1e-300,
            -0.0,
            123_456_789.123_456_79,
            std::f64::consts::PI / 7.0,
        ] {
            let s = format!("{x}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
    }
}
