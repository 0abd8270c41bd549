//! `summary.json`: the run's verdict, outcome, geometry, checks and cycle records, together
//! with the full effective config and the tool version that produced it.
//!
//! The layout is a stable contract documented in `docs/output.md`. Non-finite floats are
//! written as `null` (serde_json's behaviour for NaN and infinities).

use std::io::Write;

use anyhow::Result;
use diametral::design::suggest::{Change, smallest_changes};
use diametral::forces::ForceAnalysis;
use diametral::simulation::Outcome;
use diametral::{Check, Model, Simulation};
use serde::Serialize;

use crate::config::{Config, Source};

/// Name of the summary file.
pub const FILE_NAME: &str = "summary.json";

/// The tool that wrote an output.
#[derive(Debug, Clone, Serialize)]
pub struct Tool {
    /// Always `diametral`.
    pub name: &'static str,
    /// The crate version (`CARGO_PKG_VERSION`).
    pub version: &'static str,
}

impl Tool {
    /// This build of the tool.
    pub fn current() -> Self {
        Self {
            name: "diametral",
            version: env!("CARGO_PKG_VERSION"),
        }
    }
}

/// Where the config came from, as recorded in the summary.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SourceRecord {
    /// A built-in preset.
    Preset {
        /// Its name.
        name: String,
    },
    /// A config file.
    File {
        /// The path as given on the command line.
        path: String,
    },
}

impl From<&Source> for SourceRecord {
    fn from(s: &Source) -> Self {
        match s {
            Source::Preset(name) => SourceRecord::Preset { name: name.clone() },
            Source::File(p) => SourceRecord::File {
                path: p.display().to_string(),
            },
        }
    }
}

/// Closed-form geometry of the gait, in output units (angles in degrees).
#[derive(Debug, Clone, Serialize)]
pub struct GeometryRecord {
    /// Radius R of the circle C describes in Phase I \[m\] (Eq. 2).
    #[serde(rename = "R_m")]
    pub r_m: f64,
    /// Step length a = 2R sin(180/N): forward travel per cycle \[m\].
    pub step_length_m: f64,
    /// Height h of C at every transition \[m\] (Eq. 9).
    pub transition_height_m: f64,
    /// beta0 = 180 - 180/N - theta0 \[deg\].
    pub beta0_deg: f64,
    /// Largest protrusion any contact end needs, 2R sin(theta0) - r \[m\].
    pub max_extension_m: f64,
    /// Least protrusion any contact end needs, r_{1,0} \[m\].
    pub min_extension_m: f64,
    /// Angle between neighbouring leg ends, 180/N \[deg\].
    pub phi_deg: f64,
    /// theta0 \[deg\].
    pub theta0_deg: f64,
    /// Phase II pivot distance r + r_{1,0} \[m\].
    pub pivot_radius_m: f64,
    /// Core rotation during Phase I, theta0 - beta0 \[deg\].
    pub phase1_rotation_deg: f64,
    /// Core rotation during Phase II, 180 - 2 theta0 \[deg\].
    pub phase2_rotation_deg: f64,
    /// Speed factor of the paper's impact model, sin(theta0 + 180/N).
    pub velocity_factor: f64,
    /// Highest point of C in Phase I \[m\] (Eq. 7).
    pub phase1_apex_height_m: f64,
    /// Highest point of C in Phase II \[m\] (Eq. 7).
    pub phase2_apex_height_m: f64,
    /// Feasible theta0 interval (lo, hi] \[deg\].
    pub theta0_range_deg: [f64; 2],
    /// Duration of each Phase I \[s\].
    pub phase1_duration_s: f64,
}

impl GeometryRecord {
    /// The geometry of `model`.
    pub fn new(model: &Model) -> Self {
        let g = &model.geometry;
        Self {
            r_m: g.circle_radius_m,
            step_length_m: g.step_length_m,
            transition_height_m: g.transition_height_m,
            beta0_deg: g.beta0_deg(),
            max_extension_m: g.max_extension_m,
            min_extension_m: g.min_extension_m,
            phi_deg: g.phi_rad.to_degrees(),
            theta0_deg: g.theta0_rad.to_degrees(),
            pivot_radius_m: g.pivot_radius_m,
            phase1_rotation_deg: g.phase1_rotation_rad.to_degrees(),
            phase2_rotation_deg: g.phase2_rotation_rad.to_degrees(),
            velocity_factor: g.velocity_factor,
            phase1_apex_height_m: g.phase1_apex_height_m,
            phase2_apex_height_m: g.phase2_apex_height_m,
            theta0_range_deg: [g.theta0_range_deg.0, g.theta0_range_deg.1],
            phase1_duration_s: model.phase_one.duration_s(),
        }
    }
}

/// Derived mass properties and limits of the model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelRecord {
    /// Core inertia I_c actually used (1/2 M_d r^2 when the config leaves it out) \[kg m^2\].
    pub core_inertia_kgm2: f64,
    /// Phase II inertia about the pivot, I_c + M_d (r + r_{1,0})^2 \[kg m^2\].
    pub pivot_inertia_kgm2: f64,
    /// Least beta-dot after braking for Phase II to pass its apex \[rad/s\].
    pub required_beta_rate_radps: f64,
    /// Sum of the protrusions of a leg's two ends, L - 2r \[m\].
    pub leg_travel_m: f64,
    /// Largest protrusion any end may have, L - 2r - least protrusion \[m\].
    pub max_protrusion_m: f64,
}

impl ModelRecord {
    /// The derived quantities of `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            core_inertia_kgm2: model.mass.inertia_kgm2,
            pivot_inertia_kgm2: model.pivot_inertia(),
            required_beta_rate_radps: model.required_beta_rate(),
            leg_travel_m: model.leg_travel_m(),
            max_protrusion_m: model.robot.max_protrusion_m(),
        }
    }
}

/// The whole `summary.json` document.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    /// The tool and version that wrote it.
    pub tool: Tool,
    /// Where the config came from.
    pub source: SourceRecord,
    /// The full effective config (defaults filled in, `--cycles` applied).
    pub config: &'a Config,
    /// Whether every check passed and every cycle completed.
    pub feasible: bool,
    /// How the run ended.
    pub outcome: &'a Outcome,
    /// Closed-form geometry.
    pub geometry: GeometryRecord,
    /// Derived mass properties and limits.
    pub model: ModelRecord,
    /// Every check: static, dynamic, then the force checks.
    pub checks: &'a [Check],
    /// The failing static checks the run went past (`simulate --allow`): they still fail
    /// and the verdict is infeasible, but the motion was simulated.
    pub allowed_checks: Vec<&'static str>,
    /// For every failed static check, the smallest single change of a config key that
    /// passes it (all other keys unchanged); empty when every static check passes.
    pub suggestions: Vec<Change>,
    /// The force analysis (`null` when the run did not start): the model, per-phase and
    /// per-cycle peaks, what each force model needs, and the energy table.
    pub forces: Option<&'a ForceAnalysis>,
    /// One record per started cycle.
    pub cycles: &'a [diametral::simulation::CycleRecord],
    /// Number of rows of `trajectory.csv` and `legs.csv`.
    pub samples: usize,
    /// End time of the run \[s\].
    pub end_time_s: f64,
    /// The files of this output set, in writing order.
    pub files: Vec<String>,
}

impl<'a> Summary<'a> {
    /// The summary of `sim`, run from `config` given by `source`; `files` lists the output
    /// files (including `summary.json` itself).
    pub fn new(
        sim: &'a Simulation,
        forces: Option<&'a ForceAnalysis>,
        config: &'a Config,
        source: &Source,
        files: Vec<String>,
    ) -> Self {
        Self {
            tool: Tool::current(),
            source: source.into(),
            config,
            feasible: sim.feasible(),
            outcome: &sim.outcome,
            geometry: GeometryRecord::new(&sim.model),
            model: ModelRecord::new(&sim.model),
            checks: &sim.checks,
            allowed_checks: sim.verdict.allowed.iter().map(|k| k.name()).collect(),
            suggestions: smallest_changes(config),
            forces,
            cycles: &sim.cycles,
            samples: sim.samples.len(),
            end_time_s: sim.end_time_s,
            files,
        }
    }

    /// Writes the summary as pretty-printed JSON with a final newline.
    pub fn write(&self, w: &mut dyn Write) -> Result<()> {
        serde_json::to_writer_pretty(&mut *w, self)?;
        w.write_all(b"\n")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn non_finite_floats_become_null() {
        let v = serde_json::to_string(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.5]).unwrap();
        assert_eq!(v, "[null,null,null,1.5]");
    }
}
