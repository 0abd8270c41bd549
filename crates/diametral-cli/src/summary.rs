//! `summary.json`: the run's verdict, outcome, geometry, checks and cycle records, together
//! with the full effective config and the tool version that produced it.
//!
//! The layout is a stable contract documented in `docs/output.md`. Non-finite floats are
//! written as `null` (serde_json's behaviour for NaN and infinities).
//!
//! The file is read back through [`SummaryRecord`] (by `report` and `compare`), the one
//! typed reading of the layout. The records that own their data ([`Tool`],
//! [`SourceRecord`], [`GeometryRecord`], [`ModelRecord`]) are written and read as the same
//! type; the writer's other parts borrow the run or are the library's strict types, so they
//! have reader records here that accept what older versions wrote: a field a reader does
//! not know is ignored, an optional one may be missing (`None`, NaN or empty), and a
//! missing required one (`config.robot.legs`, `outcome.status`, ...) is an error naming it.

use std::io::Write;

use anyhow::Result;
use diametral::design::suggest::{Change, smallest_changes};
use diametral::forces::ForceAnalysis;
use diametral::simulation::{Outcome, Status};
use diametral::{Check, Model, Simulation};
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::{Map, Value};

use crate::config::{Config, Source};

/// Name of the summary file.
pub const FILE_NAME: &str = "summary.json";

/// The tool that wrote an output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tool {
    /// Always `diametral`.
    pub name: String,
    /// The crate version (`CARGO_PKG_VERSION`).
    pub version: String,
}

impl Tool {
    /// This build of the tool.
    pub fn current() -> Self {
        Self {
            name: "diametral".to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }

    /// What a reader assumes of a summary without a tool record: `diametral`, version `?`.
    fn unknown() -> Self {
        Self {
            name: "diametral".to_string(),
            version: "?".to_string(),
        }
    }
}

/// Where the config came from, as recorded in the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

impl std::fmt::Display for SourceRecord {
    /// `preset NAME`, or the config file's path.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SourceRecord::Preset { name } => write!(f, "preset {name}"),
            SourceRecord::File { path } => write!(f, "{path}"),
        }
    }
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

/// Closed-form geometry of the gait, in output units (angles in degrees). Read back, a field
/// an older summary lacks is NaN (no value; see the [`Default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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

impl Default for GeometryRecord {
    /// Every field NaN (no value).
    fn default() -> Self {
        let nan = f64::NAN;
        Self {
            r_m: nan,
            step_length_m: nan,
            transition_height_m: nan,
            beta0_deg: nan,
            max_extension_m: nan,
            min_extension_m: nan,
            phi_deg: nan,
            theta0_deg: nan,
            pivot_radius_m: nan,
            phase1_rotation_deg: nan,
            phase2_rotation_deg: nan,
            velocity_factor: nan,
            phase1_apex_height_m: nan,
            phase2_apex_height_m: nan,
            theta0_range_deg: [nan, nan],
            phase1_duration_s: nan,
        }
    }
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

/// Derived mass properties and limits of the model. Read back, a field an older summary
/// lacks is NaN (no value; see the [`Default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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

impl Default for ModelRecord {
    /// Every field NaN (no value).
    fn default() -> Self {
        Self {
            core_inertia_kgm2: f64::NAN,
            pivot_inertia_kgm2: f64::NAN,
            required_beta_rate_radps: f64::NAN,
            leg_travel_m: f64::NAN,
            max_protrusion_m: f64::NAN,
        }
    }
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

// Reading. The writer's [`Summary`] borrows the run, and its config, outcome, checks,
// suggestions, force analysis and cycles are the library's types: strict input types
// (`deny_unknown_fields`), `&'static str` names, or `f64` fields that are written as `null`
// when not finite. The records below read those parts back, owned and lenient, with the
// fields the readers use; the readers show every other field as written from
// [`SummaryRecord::document`].

/// `summary.json` as `report` and `compare` read it.
#[derive(Debug, Clone, Deserialize)]
pub struct SummaryRecord {
    /// The whole document as written, for the tables that show every field of a section
    /// (the config, the geometry, the model, the cycles, the force analysis) and for the
    /// library's own strict reading of the config.
    #[serde(skip)]
    pub document: Value,
    /// The tool and version that wrote it (`diametral` `?` when missing).
    #[serde(default = "Tool::unknown")]
    pub tool: Tool,
    /// Where the config came from, if recorded.
    #[serde(default)]
    pub source: Option<SourceRecord>,
    /// The parts of the effective config the readers use.
    pub config: ConfigRecord,
    /// Whether every check passed and every cycle completed (false when missing).
    #[serde(default)]
    pub feasible: bool,
    /// How the run ended.
    pub outcome: OutcomeRecord,
    /// Closed-form geometry (NaN fields when missing).
    #[serde(default)]
    pub geometry: GeometryRecord,
    /// Derived mass properties and limits (NaN fields when missing).
    #[serde(default)]
    pub model: ModelRecord,
    /// Every check.
    #[serde(default)]
    pub checks: Vec<CheckRecord>,
    /// The failing static checks the run went past (`simulate --allow`).
    #[serde(default)]
    pub allowed_checks: Vec<String>,
    /// The smallest single change passing each failed static check.
    #[serde(default)]
    pub suggestions: Vec<SuggestionRecord>,
    /// The force analysis (`None` when the run did not start or computed none).
    #[serde(default)]
    pub forces: Option<ForcesRecord>,
    /// One record per started cycle.
    #[serde(default)]
    pub cycles: Vec<CycleRow>,
    /// Number of rows of `trajectory.csv` and `legs.csv`.
    #[serde(default)]
    pub samples: Option<usize>,
    /// End time of the run \[s\].
    #[serde(default)]
    pub end_time_s: Option<f64>,
    /// The files of the output set, in writing order.
    #[serde(default)]
    pub files: Vec<String>,
}

impl SummaryRecord {
    /// Parses `summary.json`; a missing required field is an error naming it.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let document: Value = serde_json::from_slice(bytes)?;
        if !document.is_object() {
            anyhow::bail!("the summary is not a JSON object");
        }
        let mut record: Self = serde_json::from_slice(bytes)?;
        let legs = record.config.robot.legs;
        if !(2..=1000).contains(&legs) {
            anyhow::bail!("`config.robot.legs` = {legs} is not in 2..=1000");
        }
        record.document = document;
        Ok(record)
    }

    /// The object `key` of the document, if it is one.
    pub fn section(&self, key: &str) -> Option<&Map<String, Value>> {
        self.document.get(key)?.as_object()
    }

    /// The force model of the run's force analysis: `forces.config.model` (or the string
    /// `forces.model` of older summaries), if any.
    pub fn force_model(&self) -> Option<&str> {
        let f = self.forces.as_ref()?;
        f.config
            .as_ref()
            .and_then(|c| c.model.as_deref())
            .or(f.model.as_deref())
    }
}

/// `x` if it is a finite number: a number of [`GeometryRecord`] or [`ModelRecord`] read
/// back, NaN when the summary has none.
pub fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The parts of the config (`config`) the readers use. The config written is the library's
/// [`Config`], a strict input type (every key required, unknown keys refused); this reads
/// the summaries of older versions too.
#[derive(Debug, Clone, Deserialize)]
pub struct ConfigRecord {
    /// `config.robot`.
    pub robot: RobotRecord,
    /// `config.gait`.
    #[serde(default)]
    pub gait: GaitRecord,
    /// `config.simulation`.
    #[serde(default)]
    pub simulation: SimulationRecord,
}

/// `config.robot`: the parameters the drawings need, and those the page names.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RobotRecord {
    /// Core radius r \[m\].
    pub core_radius_m: f64,
    /// Number of legs N.
    pub legs: usize,
    /// Leg length L \[m\].
    pub leg_length_m: f64,
    /// Core mass M_d \[kg\], if given.
    #[serde(default)]
    pub core_mass_kg: Option<f64>,
    /// Core inertia: `None` when the key is missing, `Some(None)` when it is `null` (the
    /// default 1/2 M_d r^2).
    #[serde(default, deserialize_with = "present")]
    pub core_inertia_kgm2: Option<Option<f64>>,
    /// Least protrusion of any end \[m\], if given.
    #[serde(default)]
    pub min_protrusion_m: Option<f64>,
    /// Available friction coefficient, if given.
    #[serde(default)]
    pub friction_coefficient: Option<f64>,
}

impl RobotRecord {
    /// Number of leg ends, 2N.
    pub fn ends(&self) -> usize {
        2 * self.legs
    }

    /// Sum of the protrusions of a leg's two ends, L - 2r \[m\].
    pub fn leg_travel_m(&self) -> f64 {
        self.leg_length_m - 2.0 * self.core_radius_m
    }
}

/// A field that may be `null`: `Some(None)` for `null`, with `#[serde(default)]` `None` when
/// missing.
fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<Option<T>>, D::Error> {
    Option::<T>::deserialize(d).map(Some)
}

/// `config.gait`: the keys the page names.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct GaitRecord {
    /// theta0 \[deg\].
    #[serde(default)]
    pub theta0_deg: Option<f64>,
    /// r_{1,0} \[m\].
    #[serde(default)]
    pub r10_m: Option<f64>,
    /// `config.gait.profile`.
    #[serde(default)]
    pub profile: ProfileRecord,
    /// The impact model's name.
    #[serde(default)]
    pub impact_model: Option<String>,
}

/// `config.gait.profile`: its kind and, for a constant rate, the rate.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ProfileRecord {
    /// `constant_rate`, `smooth`, ...
    #[serde(default)]
    pub kind: Option<String>,
    /// The rate of a constant-rate profile \[m/s\].
    #[serde(default)]
    pub rate_mps: Option<f64>,
}

/// `config.simulation`: the keys the page names.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct SimulationRecord {
    /// Number of cycles requested.
    #[serde(default)]
    pub cycles: Option<u32>,
    /// Output sample rate \[Hz\].
    #[serde(default)]
    pub sample_rate_hz: Option<f64>,
}

/// `outcome`. The library's [`Outcome`] requires every field.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct OutcomeRecord {
    /// Completed, stalled or not started.
    pub status: Status,
    /// One line saying why (empty when missing).
    #[serde(default)]
    pub reason: String,
    /// Cycles that reached their touchdown.
    #[serde(default)]
    pub cycles_completed: Option<u32>,
}

/// One check of `checks` (the library's [`Check`] serialised). Its name is kept as written,
/// so that a check this version does not know is still shown.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct CheckRecord {
    /// Its name (`?` when missing).
    #[serde(default = "unnamed")]
    pub name: String,
    /// Whether it passed (false when missing).
    #[serde(default)]
    pub ok: bool,
    /// Signed margin in `unit` (`null`, not finite: `None`).
    #[serde(default)]
    pub margin: Option<f64>,
    /// Unit of the margin.
    #[serde(default)]
    pub unit: String,
    /// One line of detail.
    #[serde(default)]
    pub detail: String,
    /// Worst instant \[s\], if the check varies in time.
    #[serde(default)]
    pub worst_time_s: Option<f64>,
}

fn unnamed() -> String {
    "?".to_string()
}

/// One of `suggestions` (the library's [`Change`] serialised).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SuggestionRecord {
    /// The failed check it passes.
    pub check: String,
    /// The config key changed.
    pub key: String,
    /// The key's unit (`-`: none).
    #[serde(default)]
    pub unit: Option<String>,
    /// The configured value.
    #[serde(default)]
    pub current: Option<f64>,
    /// The nearest passing value (`None`: not a finite number, no suggestion).
    #[serde(default)]
    pub value: Option<f64>,
    /// `at_least` or `at_most`.
    #[serde(default)]
    pub side: Option<String>,
    /// Whether every static check passes at `value`.
    #[serde(default)]
    pub passes_all_static: bool,
}

/// One of `cycles` (the library's [`CycleRecord`](diametral::simulation::CycleRecord)
/// serialised, its non-finite numbers `null`): the fields the readers compute with; `None`
/// when missing or not a finite number.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct CycleRow {
    /// Cycle index, from 0.
    #[serde(default)]
    pub index: Option<u32>,
    /// Start of Phase I \[s\].
    #[serde(default)]
    pub phase1_start_s: Option<f64>,
    /// Speed of C just before braking \[m/s\].
    #[serde(default)]
    pub speed_before_braking_mps: Option<f64>,
    /// Kinetic energy lost at braking \[J\].
    #[serde(default)]
    pub braking_loss_j: Option<f64>,
    /// Touchdown time \[s\] (`None` if Phase II stalled).
    #[serde(default)]
    pub phase2_end_s: Option<f64>,
    /// Kinetic energy lost at touchdown \[J\].
    #[serde(default)]
    pub touchdown_loss_j: Option<f64>,
    /// Kinetic energy the speed jump at the next Phase I start adds \[J\].
    #[serde(default)]
    pub speed_jump_energy_j: Option<f64>,
    /// Forward position of C at the start of the cycle \[m\].
    #[serde(default)]
    pub start_z_m: Option<f64>,
    /// Forward position of C at touchdown \[m\].
    #[serde(default)]
    pub end_z_m: Option<f64>,
}

/// `forces` (the library's [`ForceAnalysis`] serialised): the fields the readers use.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ForcesRecord {
    /// The force config.
    #[serde(default)]
    pub config: Option<ForceConfigRecord>,
    /// The force model's name, as older summaries wrote it.
    #[serde(default)]
    pub model: Option<String>,
    /// What every force model needs.
    #[serde(default)]
    pub models: Option<Vec<ForceModelRecord>>,
    /// Peaks over the run.
    #[serde(default)]
    pub run: Option<RunPeaksRecord>,
    /// The energy table.
    #[serde(default)]
    pub energy: Option<EnergyRecord>,
}

/// `forces.config`.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ForceConfigRecord {
    /// `particle`, `min_norm` or `min_friction`.
    #[serde(default)]
    pub model: Option<String>,
}

/// One of `forces.models`: what a force model needs over the run.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ForceModelRecord {
    /// Its name.
    #[serde(default)]
    pub model: Option<String>,
    /// Whether it decides the force checks (and is plotted).
    #[serde(default)]
    pub chosen: bool,
    /// Largest required friction ratio.
    #[serde(default)]
    pub max_mu_required: Option<PeakRecord>,
    /// Least normal force \[N\].
    #[serde(default)]
    pub min_normal_force_n: Option<PeakRecord>,
    /// Largest |F_m| \[N\].
    #[serde(default)]
    pub max_actuator_force_n: Option<PeakRecord>,
    /// Whether every normal force is >= 0.
    #[serde(default)]
    pub normal_ok: Option<bool>,
    /// Whether the friction needed stays within the available coefficient.
    #[serde(default)]
    pub friction_ok: Option<bool>,
    /// Instants with a normal force <= 0.
    #[serde(default)]
    pub nonpositive_normal_instants: Option<u64>,
}

/// `forces.run`: the peaks of Phase I, Phase II and the whole run.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct RunPeaksRecord {
    /// The whole run.
    #[serde(default)]
    pub all: PeaksRecord,
}

/// Peaks of the force analysis.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct PeaksRecord {
    /// Largest |F_m| \[N\].
    #[serde(default)]
    pub max_actuator_force_n: Option<PeakRecord>,
    /// Largest required friction ratio.
    #[serde(default)]
    pub max_mu_required: Option<PeakRecord>,
    /// Least normal force \[N\].
    #[serde(default)]
    pub min_normal_force_n: Option<PeakRecord>,
}

/// A peak (the library's `Extreme`), `{value, time_s, index}`.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct PeakRecord {
    /// Its value.
    #[serde(default)]
    pub value: Option<f64>,
    /// When \[s\].
    #[serde(default)]
    pub time_s: Option<f64>,
    /// The leg or contact (1-based), if one.
    #[serde(default)]
    pub index: Option<u64>,
}

/// `forces.energy`: the per-cycle input and the totals.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct EnergyRecord {
    /// Per cycle.
    #[serde(default)]
    pub cycles: Vec<EnergyCycleRecord>,
    /// Actuator input over the completed cycles \[J\].
    #[serde(default)]
    pub total_input_j: Option<f64>,
    /// Distance over the completed cycles \[m\].
    #[serde(default)]
    pub total_distance_m: Option<f64>,
    /// Cost of transport.
    #[serde(default)]
    pub cost_of_transport: Option<f64>,
}

/// One of `forces.energy.cycles`.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct EnergyCycleRecord {
    /// Cycle index.
    #[serde(default)]
    pub index: Option<u32>,
    /// Actuator input over the cycle under the force model \[J\].
    #[serde(default)]
    pub input_j: Option<f64>,
}

#[cfg(test)]
mod tests {
    #[test]
    fn non_finite_floats_become_null() {
        let v = serde_json::to_string(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.5]).unwrap();
        assert_eq!(v, "[null,null,null,1.5]");
    }
}
