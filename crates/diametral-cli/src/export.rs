//! `diametral export mjcf CONFIG|--preset NAME --out DIR [--rate HZ] [--cycles K]`: the
//! robot as a MuJoCo model (MJCF), the actuator schedule of the library's run as a CSV of
//! servo targets, what the project predicts (`expected.json`) and a README saying how to
//! replay it (`tools/mujoco/replay.py DIR`).
//!
//! The model is built here; the schedule is the library's run sampled at the chosen rate
//! (every event instant included, twice, as in `legs.csv`). Frame: the project's forward z
//! is MuJoCo's x, its height y is MuJoCo's z; the motion is in MuJoCo's x-z plane and the
//! project's counter-clockwise angles (from forward towards up) turn about MuJoCo's -y axis.
//!
//! Contact and servo parameters make MuJoCo's soft-contact engine behave like the project's
//! rigid, plastic-impact robot (see [`MjcfParams`] for what each choice fixes; the README
//! written with the model repeats it).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use diametral::simulation::{EventKind, Mode};
use diametral::{Model, Simulation};
use serde::Serialize;

use crate::config::{self, Config, ConfigSource};
use crate::error::InputError;
use crate::output::OutputSet;
use crate::summary::{SourceRecord, Tool};

/// Name of the MJCF file.
pub const MODEL_FILE: &str = "robot.xml";
/// Name of the schedule file.
pub const SCHEDULE_FILE: &str = "schedule.csv";
/// Name of the prediction file.
pub const EXPECTED_FILE: &str = "expected.json";
/// Name of the README.
pub const README_FILE: &str = "README.md";
/// Default schedule rate [Hz].
pub const DEFAULT_RATE_HZ: f64 = 2000.0;

/// Arguments of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// What to export.
    #[command(subcommand)]
    pub what: ExportCommand,
}

/// The export formats.
#[derive(Debug, Subcommand)]
pub enum ExportCommand {
    /// A MuJoCo model (MJCF) of the robot, its actuator schedule as a CSV of servo targets,
    /// the project's prediction and a README on replaying it with tools/mujoco/replay.py.
    Mjcf(MjcfArgs),
}

/// Arguments of `export mjcf`.
#[derive(Debug, Args)]
pub struct MjcfArgs {
    /// The config.
    #[command(flatten)]
    pub source: ConfigSource,
    /// Output directory (created if missing; its files are replaced atomically).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Sample rate of the schedule [Hz] (every event instant is included besides).
    #[arg(long, value_name = "HZ", default_value_t = DEFAULT_RATE_HZ)]
    pub rate: f64,
    /// Number of cycles, overriding `simulation.cycles`.
    #[arg(long, value_name = "K")]
    pub cycles: Option<u32>,
    /// Friction coefficient of the MuJoCo contacts (default: the config's
    /// `robot.friction_coefficient`). The project's verdict is not affected.
    #[arg(long, value_name = "MU")]
    pub friction: Option<f64>,
}

/// The MuJoCo parameters of the export and what each one fixes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MjcfParams {
    /// Integration step [s]: 2.5 us resolves the contacts' 50 us time constant (20 steps)
    /// and the braking and touchdown transients.
    pub timestep_s: f64,
    /// Integrator: `implicitfast` treats the servos' large velocity gains implicitly, so the
    /// stiff, overdamped servos are stable at this step.
    pub integrator: &'static str,
    /// Radius of the contact spheres at the leg ends [m]: 0.1 mm makes a point contact
    /// (larger spheres roll measurably, moving the contact point along the ground).
    pub tip_radius_m: f64,
    /// Contact solref (time constant [s], damping ratio): a stiff, critically damped contact,
    /// i.e. a plastic impact without bounce.
    pub solref: [f64; 2],
    /// Contact solimp (d0, dwidth, width [m]): a hard contact (impedance 0.99 to 0.999 over
    /// 0.2 mm of penetration) that still lets the solver converge.
    pub solimp: [f64; 3],
    /// Noslip iterations: removes the creep of soft friction, so a sticking contact does
    /// not slide.
    pub noslip_iterations: u32,
    /// Position gain of each leg servo [N/m]: with 2e6 N/m a 50 N load compresses a leg by
    /// 25 um.
    pub kp_n_per_m: f64,
    /// Velocity gain of each leg servo, as a multiple of the critical damping
    /// 2 sqrt(kp M_d) of the core mass on one servo: 3 is overdamped (no ringing after an
    /// impact) [-].
    pub kv_critical_factor: f64,
    /// Mass of each leg when the config has massless legs, as a fraction of the core mass:
    /// MuJoCo needs mass on every moving body; 0.01 % per leg leaves the robot's mass and
    /// inertia as the project's to 1e-4 [-].
    pub massless_leg_fraction: f64,
    /// Armature (reflected inertia) of each leg slide [kg]: gives the light leg's slide a
    /// mass comparable to the servo's implicit damping (timestep x kv = 0.047 kg for the
    /// paper's robot), without which the leg ends chatter on the ground at micrometre
    /// amplitude and the robot drifts or hops. It acts only on the slide's own motion: it
    /// has no weight, and the servo force that accelerates it also pushes the core (at a
    /// transition an impulse of armature x the leg's rate jump, about 0.01 N s here).
    pub leg_armature_kg: f64,
    /// Floor of the core inertia when the config sets I_c = 0 [kg m^2] (MuJoCo needs
    /// inertia on every moving body).
    pub min_inertia_kgm2: f64,
}

/// The parameters the export uses.
pub const PARAMS: MjcfParams = MjcfParams {
    timestep_s: 2.5e-6,
    integrator: "implicitfast",
    tip_radius_m: 1e-4,
    solref: [5e-5, 1.0],
    solimp: [0.99, 0.999, 2e-4],
    noslip_iterations: 10,
    kp_n_per_m: 2e6,
    kv_critical_factor: 3.0,
    massless_leg_fraction: 1e-4,
    leg_armature_kg: 0.05,
    min_inertia_kgm2: 1e-9,
};

/// Mass of each leg body in the MuJoCo model [kg].
pub fn leg_body_mass(model: &Model, p: &MjcfParams) -> f64 {
    if model.robot.leg_mass_kg > 0.0 {
        model.robot.leg_mass_kg
    } else {
        p.massless_leg_fraction * model.robot.core_mass_kg
    }
}

/// Velocity gain of each leg servo [N s/m].
pub fn servo_kv(model: &Model, p: &MjcfParams) -> f64 {
    p.kv_critical_factor * 2.0 * (p.kp_n_per_m * model.robot.core_mass_kg).sqrt()
}

/// The MJCF text of `model`'s robot with parameters `p`, its initial state taken from the
/// first sample of `sim` (the start of Phase I) as the keyframe `start`.
///
/// Bodies: `core` on joints `core_x`, `core_z` (slides) and `core_pitch` (hinge about -y:
/// the project's core angle, the direction of end 1); `leg1..legN` on slides `leg1..legN`
/// whose value is the protrusion of the leg's reference end (end k). Geoms `end1..end2N`
/// (spheres at the leg ends) and `core` (a sphere of the core radius) collide with the
/// `ground` plane only; sites of the same names carry touch sensors. Actuators `legK_pos`
/// (position servo) and `legK_vel` (velocity servo) per leg, in that order.
pub fn mjcf(model: &Model, sim: &Simulation, p: &MjcfParams, friction: f64) -> String {
    let robot = &model.robot;
    let n = robot.legs as usize;
    let r = robot.core_radius_m;
    let l = robot.leg_length_m;
    let mu = friction;
    let phi = model.geometry.phi_rad;
    let tip = p.tip_radius_m;
    let m_leg = leg_body_mass(model, p);
    let i_leg = m_leg * l * l / 12.0;
    let ic = model.mass.inertia_kgm2.max(p.min_inertia_kgm2);
    let kv = servo_kv(model, p);
    let mut x = String::new();
    let _ = writeln!(x, "<mujoco model=\"diametral\">");
    let _ = writeln!(
        x,
        "  <!-- Written by diametral {} (`diametral export mjcf`): N = {n} legs. Frame: x forward, z up; \
         the motion is in the x-z plane. See README.md. -->",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(x, "  <compiler angle=\"radian\" autolimits=\"true\"/>");
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" integrator=\"{}\" gravity=\"0 0 {}\" noslip_iterations=\"{}\"/>",
        p.timestep_s, p.integrator, -robot.gravity_mps2, p.noslip_iterations
    );
    let _ = writeln!(x, "  <default>");
    let _ = writeln!(
        x,
        "    <geom solref=\"{} {}\" solimp=\"{} {} {}\" friction=\"{mu} 0.005 0.0001\"/>",
        p.solref[0], p.solref[1], p.solimp[0], p.solimp[1], p.solimp[2]
    );
    let _ = writeln!(
        x,
        "    <default class=\"tip\"><geom type=\"sphere\" size=\"{tip}\" contype=\"1\" conaffinity=\"0\" mass=\"0\" rgba=\"0.8 0.2 0.2 1\"/></default>"
    );
    let _ = writeln!(x, "  </default>");
    let _ = writeln!(x, "  <worldbody>");
    let _ = writeln!(
        x,
        "    <light pos=\"0 -3 3\" dir=\"0 1 -1\"/>\n    <geom name=\"ground\" type=\"plane\" pos=\"0 0 {}\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\" rgba=\"0.6 0.7 0.6 1\"/>",
        -tip
    );
    let _ = writeln!(x, "    <body name=\"core\">");
    let _ = writeln!(
        x,
        "      <joint name=\"core_x\" type=\"slide\" axis=\"1 0 0\"/>\n      <joint name=\"core_z\" type=\"slide\" axis=\"0 0 1\"/>\n      <joint name=\"core_pitch\" type=\"hinge\" axis=\"0 -1 0\"/>"
    );
    let _ = writeln!(
        x,
        "      <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"{} {ic} {}\"/>",
        robot.core_mass_kg,
        0.5 * ic,
        0.5 * ic
    );
    let _ = writeln!(
        x,
        "      <geom name=\"core\" type=\"sphere\" size=\"{r}\" contype=\"1\" conaffinity=\"0\" mass=\"0\" rgba=\"0.7 0.7 0.75 0.6\"/>\n      <site name=\"core\" size=\"{}\"/>",
        r + 2.0 * tip
    );
    for k in 0..n {
        let angle = k as f64 * phi;
        let (a, b) = (k + 1, k + 1 + n);
        let _ = writeln!(
            x,
            "      <body name=\"leg{a}\" axisangle=\"0 -1 0 {angle}\">\n        \
             <joint name=\"leg{a}\" type=\"slide\" axis=\"1 0 0\" armature=\"{arm}\"/>\n        \
             <inertial pos=\"{} 0 0\" mass=\"{m_leg}\" diaginertia=\"{} {i_leg} {i_leg}\"/>\n        \
             <geom name=\"leg{a}_bar\" type=\"capsule\" fromto=\"{} 0 0 {r} 0 0\" size=\"0.004\" contype=\"0\" conaffinity=\"0\" mass=\"0\" rgba=\"0.3 0.3 0.8 1\"/>\n        \
             <geom name=\"end{a}\" class=\"tip\" pos=\"{r} 0 0\"/>\n        \
             <geom name=\"end{b}\" class=\"tip\" pos=\"{} 0 0\"/>\n        \
             <site name=\"end{a}\" pos=\"{r} 0 0\" size=\"{}\"/>\n        \
             <site name=\"end{b}\" pos=\"{} 0 0\" size=\"{}\"/>\n      \
             </body>",
            r - 0.5 * l,
            1e-3 * i_leg,
            r - l,
            r - l,
            2.0 * tip,
            r - l,
            2.0 * tip,
            arm = p.leg_armature_kg,
        );
    }
    let _ = writeln!(x, "    </body>");
    let _ = writeln!(x, "  </worldbody>");
    let _ = writeln!(x, "  <actuator>");
    for k in 1..=n {
        let _ = writeln!(
            x,
            "    <position name=\"leg{k}_pos\" joint=\"leg{k}\" kp=\"{}\"/>\n    <velocity name=\"leg{k}_vel\" joint=\"leg{k}\" kv=\"{kv}\"/>",
            p.kp_n_per_m
        );
    }
    let _ = writeln!(x, "  </actuator>");
    let _ = writeln!(x, "  <sensor>");
    for e in 1..=2 * n {
        let _ = writeln!(x, "    <touch name=\"end{e}\" site=\"end{e}\"/>");
    }
    let _ = writeln!(x, "    <touch name=\"core\" site=\"core\"/>");
    let _ = writeln!(x, "  </sensor>");
    if let Some(s) = sim.samples.first() {
        let legs = sim.legs_at(0);
        let rates = &sim.leg_rate_mps[..n];
        let join = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        let _ = writeln!(x, "  <keyframe>");
        let _ = writeln!(
            x,
            "    <key name=\"start\" time=\"{}\" qpos=\"{} {} {} {}\" qvel=\"{} {} {} {}\"/>",
            s.t_s,
            s.center.z,
            s.center.y,
            s.core_angle_rad,
            join(legs),
            s.velocity.z,
            s.velocity.y,
            s.core_spin,
            join(rates)
        );
        let _ = writeln!(x, "  </keyframe>");
    }
    x.push_str("</mujoco>\n");
    x
}

/// Columns of `schedule.csv` for `legs` legs.
pub fn schedule_columns(legs: usize) -> Vec<String> {
    let mut c = vec!["t_s".to_string(), "event".to_string()];
    for k in 1..=legs {
        c.push(format!("leg{k}_target_m"));
        c.push(format!("leg{k}_target_rate_mps"));
    }
    c.extend(
        ["center_z_m", "center_y_m", "core_angle_rad"]
            .iter()
            .map(|s| s.to_string()),
    );
    c
}

/// Writes `schedule.csv`: per sample of `sim`, the servo targets in actuator order
/// (`legK_pos` takes `legK_target_m`, `legK_vel` takes `legK_target_rate_mps`) and the
/// project's centre and core angle.
pub fn write_schedule(sim: &Simulation, w: &mut dyn Write) -> Result<()> {
    let n = sim.model.robot.legs as usize;
    let mut out = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(w);
    out.write_record(schedule_columns(n))?;
    let mut row: Vec<String> = Vec::with_capacity(2 * n + 5);
    for (i, s) in sim.samples.iter().enumerate() {
        row.clear();
        row.push(s.t_s.to_string());
        row.push(s.event.map_or("", |e| e.name()).to_string());
        for k in 0..n {
            row.push(sim.leg_protrusion_m[i * n + k].to_string());
            row.push(sim.leg_rate_mps[i * n + k].to_string());
        }
        row.push(s.center.z.to_string());
        row.push(s.center.y.to_string());
        row.push(s.core_angle_rad.to_string());
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}

/// One scheduled ground contact of a leg end.
#[derive(Debug, Clone, Serialize)]
pub struct ContactRecord {
    /// End number, 1-based (the geom and site `endE`).
    pub end: u32,
    /// Touchdown time [s] (0 for the two ends of the first Phase I).
    pub t_on_s: f64,
    /// Lift-off time [s] (the end of the run if it stays).
    pub t_off_s: f64,
    /// Forward position of the contact point on the ground [m].
    pub ground_z_m: f64,
}

/// The project's prediction for one cycle.
#[derive(Debug, Clone, Serialize)]
pub struct CycleExpectation {
    /// Cycle index, from 0.
    pub index: u32,
    /// Braking instant, the end of Phase I [s].
    pub phase1_end_s: f64,
    /// Centre (forward, height) at the end of Phase I [m].
    pub center_at_phase1_end_m: [f64; 2],
    /// Speed of C just before braking [m/s].
    pub speed_before_braking_mps: f64,
    /// Touchdown time [s], `null` if Phase II stalls.
    pub touchdown_s: Option<f64>,
    /// End that lands at this touchdown, 1-based.
    pub landing_end: u32,
    /// Time of the Phase II apex [s].
    pub phase2_apex_s: Option<f64>,
    /// Height of C at the Phase II apex [m].
    pub phase2_apex_height_m: f64,
}

/// `expected.json`: what the project predicts, for the replay to compare with.
#[derive(Debug, Clone, Serialize)]
pub struct Expected<'a> {
    /// The tool that wrote it.
    pub tool: Tool,
    /// Where the config came from.
    pub source: SourceRecord,
    /// The full effective config.
    pub config: &'a Config,
    /// The project's verdict.
    pub feasible: bool,
    /// The failed checks: name, margin and detail.
    pub failed_checks: Vec<FailedCheck>,
    /// How the run ended.
    pub status: diametral::Status,
    /// Number of legs N.
    pub legs: u32,
    /// The MuJoCo parameters used.
    pub mujoco: MjcfParams,
    /// Mass of each leg body in the model [kg].
    pub leg_body_mass_kg: f64,
    /// Velocity gain of each servo [N s/m].
    pub servo_kv_n_s_per_m: f64,
    /// Schedule sample rate [Hz].
    pub schedule_rate_hz: f64,
    /// Friction coefficient of the MuJoCo contacts.
    pub mujoco_friction: f64,
    /// End of the run [s].
    pub end_time_s: f64,
    /// Centre at the start [m].
    pub start_center_m: [f64; 2],
    /// Centre at the end of the run [m].
    pub final_center_m: [f64; 2],
    /// Per cycle.
    pub cycles: Vec<CycleExpectation>,
    /// Every scheduled ground contact of a leg end, in touchdown order.
    pub contacts: Vec<ContactRecord>,
}

/// A failed check in `expected.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FailedCheck {
    /// Its name.
    pub name: String,
    /// Its margin.
    pub margin: f64,
    /// Its detail line.
    pub detail: String,
}

/// The prediction of `sim` (run with the config `config` from `source`).
pub fn expected<'a>(
    sim: &Simulation,
    config: &'a Config,
    source: &crate::config::Source,
    rate: f64,
    friction: f64,
) -> Expected<'a> {
    let model = &sim.model;
    let g = &model.geometry;
    let n_ends = model.robot.ends() as u32;
    let first = sim.samples.first();
    let last = sim.samples.last();
    let xy = |s: Option<&diametral::simulation::Sample>| {
        s.map_or([0.0; 2], |s| [s.center.z, s.center.y])
    };
    let braking_sample = |c: u32| {
        sim.samples.iter().find(|s| {
            s.cycle == c && s.mode == Mode::PhaseOne && s.event == Some(EventKind::Braking)
        })
    };
    let cycles = sim
        .cycles
        .iter()
        .zip(&sim.spans)
        .map(|(c, span)| {
            let apex_height = if span.completed {
                g.phase2_apex_height_m
            } else {
                g.pivot_radius_m * c.phase2_apex_deg.to_radians().sin()
            };
            CycleExpectation {
                index: c.index,
                phase1_end_s: c.phase1_end_s,
                center_at_phase1_end_m: xy(braking_sample(c.index)),
                speed_before_braking_mps: c.speed_before_braking_mps,
                touchdown_s: c.phase2_end_s,
                landing_end: (c.index + 2) % n_ends + 1,
                phase2_apex_s: c.phase2_apex_s,
                phase2_apex_height_m: apex_height,
            }
        })
        .collect();
    // End E (unwrapped, from 0) lands at E a: at t = 0 for E = 0, 1, else at the touchdown
    // of cycle E - 2, and lifts off at the braking of cycle E.
    let mut contacts = Vec::new();
    for e in 0..(sim.spans.len() as u32 + 2) {
        let t_on = if e <= 1 {
            Some(0.0)
        } else {
            sim.spans
                .get(e as usize - 2)
                .filter(|s| s.completed)
                .map(|s| s.t2e)
        };
        let Some(t_on) = t_on else { break };
        let t_off = sim.spans.get(e as usize).map_or(sim.end_time_s, |s| s.t1e);
        contacts.push(ContactRecord {
            end: e % n_ends + 1,
            t_on_s: t_on,
            t_off_s: t_off,
            ground_z_m: f64::from(e) * g.step_length_m,
        });
    }
    let p = PARAMS;
    Expected {
        tool: Tool::current(),
        source: source.into(),
        config,
        feasible: sim.feasible(),
        failed_checks: sim
            .checks
            .iter()
            .filter(|c| !c.ok)
            .map(|c| FailedCheck {
                name: c.name().to_string(),
                margin: c.margin,
                detail: c.detail.clone(),
            })
            .collect(),
        status: sim.outcome.status,
        legs: model.robot.legs,
        mujoco: p,
        leg_body_mass_kg: leg_body_mass(model, &p),
        servo_kv_n_s_per_m: servo_kv(model, &p),
        schedule_rate_hz: rate,
        mujoco_friction: friction,
        end_time_s: sim.end_time_s,
        start_center_m: xy(first),
        final_center_m: xy(last),
        cycles,
        contacts,
    }
}

/// The README written into the export directory.
pub fn readme(model: &Model, e: &Expected<'_>) -> String {
    let p = &e.mujoco;
    let n = model.robot.legs;
    let verdict = if e.feasible {
        "feasible (every check passes)".to_string()
    } else {
        let names: Vec<&str> = e.failed_checks.iter().map(|c| c.name.as_str()).collect();
        format!("infeasible (failed: {})", names.join(", "))
    };
    format!(
        "# MuJoCo export of a diametral gait\n\n\
         Written by diametral {version} (`diametral export mjcf`). N = {n} legs, {cycles} cycles, \
         {end:.6} s; the project's verdict: {verdict}.\n\n\
         ## Replay\n\n\
         From the diametral repository (Python 3 with the pinned `mujoco` and `numpy`):\n\n\
         \x20   python3 -m venv venv && venv/bin/pip install -r tools/mujoco/requirements.txt\n\
         \x20   venv/bin/python tools/mujoco/replay.py THIS_DIR\n\n\
         It loads `{model_file}`, sets the keyframe `start`, feeds the servos the targets of \
         `{schedule}` (linearly interpolated, the later row at an event instant), steps MuJoCo to \
         the end of the run and writes `mujoco_trajectory.csv`, `mujoco_compare.json` and \
         `mujoco_compare.svg` here: per cycle the centre at the end of Phase I, the speed before \
         braking, the touchdown time and the Phase II apex against `{expected}`, the largest \
         deviation of the centre path, every contact the project did not schedule (free leg \
         ends, the core), and lift-offs and slip of the scheduled ones.\n\n\
         ## Files\n\n\
         * `{model_file}`: the MJCF model. Frame: x forward (the project's z), z up (the \
         project's y); the motion is in the x-z plane. Body `core` on joints `core_x`, `core_z` \
         (slides: the centre C) and `core_pitch` (hinge about -y: the project's core angle, the \
         direction of end 1, counter-clockwise from forward). Bodies `leg1..leg{n}` on slides \
         `leg1..leg{n}`, whose value is the protrusion of the reference end (end k of leg k). \
         Spheres `end1..end{ends}` at the leg ends and `core` (radius r) collide with the ground \
         plane only (legs pass through each other and the core); sites of the same names carry \
         touch sensors (normal force). Actuators, in control order: `legK_pos` (position servo) \
         and `legK_vel` (velocity servo) for K = 1..{n}.\n\
         * `{schedule}`: one row per sample at {rate} Hz plus every event instant (twice: the \
         end of the old mode, then the start of the new one): `t_s`, `event`, then per leg \
         `legK_target_m` (for `legK_pos`) and `legK_target_rate_mps` (for `legK_vel`), then the \
         project's `center_z_m`, `center_y_m`, `core_angle_rad` for comparison.\n\
         * `{expected}`: the config, the verdict, per cycle the predicted transitions, every \
         scheduled contact (end, touchdown and lift-off time, ground point) and the parameters \
         below.\n\n\
         ## Parameters and what each fixes\n\n\
         * timestep {dt} s with the `{integ}` integrator: resolves the contacts' time constant \
         (20 steps) and the impacts; `implicitfast` integrates the servos' large velocity gains \
         implicitly, so the stiff servos are stable at this step.\n\
         * Contact spheres of radius {tip} m at the leg ends, the ground plane {tip} m below \
         z = 0 so a sphere centred on the project's contact point touches it: a point contact \
         (larger spheres roll measurably).\n\
         * solref ({sr0} s, {sr1}): a stiff, critically damped contact: a plastic impact \
         without bounce. solimp ({si0}, {si1}, {si2} m): a hard contact that the solver still \
         converges on.\n\
         * noslip_iterations {noslip}: removes the creep of soft friction, so a sticking contact \
         does not slide.\n\
         * Friction {mu}{mu_note}, pyramidal cone, condim 3.\n\
         * Servos: kp = {kp} N/m (a 50 N load compresses a leg by 25 um) and kv = {kv:.1} N s/m, \
         {kvf} times the critical damping 2 sqrt(kp M_d) of the core mass on one servo: \
         overdamped, no ringing after an impact.\n\
         * Leg bodies of {ml} kg each{leg_note}; each leg slide has an armature (reflected \
         inertia) of {arm} kg, comparable to the servo's implicit damping (timestep x kv): \
         without it the light legs chatter on the ground at micrometre amplitude and the robot \
         drifts or hops. The armature acts only on the slide's own motion. The core's inertia \
         about the hinge is I_c = {ic} kg m^2.\n",
        version = env!("CARGO_PKG_VERSION"),
        cycles = e.cycles.len(),
        end = e.end_time_s,
        model_file = MODEL_FILE,
        schedule = SCHEDULE_FILE,
        expected = EXPECTED_FILE,
        ends = 2 * n,
        rate = e.schedule_rate_hz,
        dt = p.timestep_s,
        integ = p.integrator,
        tip = p.tip_radius_m,
        sr0 = p.solref[0],
        sr1 = p.solref[1],
        si0 = p.solimp[0],
        si1 = p.solimp[1],
        si2 = p.solimp[2],
        noslip = p.noslip_iterations,
        mu = e.mujoco_friction,
        mu_note = if e.mujoco_friction == model.robot.friction_coefficient {
            " (the config's `robot.friction_coefficient`)".to_string()
        } else {
            format!(
                " (`--friction`; the config's `robot.friction_coefficient` is {})",
                model.robot.friction_coefficient
            )
        },
        kp = p.kp_n_per_m,
        kv = e.servo_kv_n_s_per_m,
        kvf = p.kv_critical_factor,
        ml = e.leg_body_mass_kg,
        leg_note = if model.robot.leg_mass_kg > 0.0 {
            " (the config's `robot.leg_mass_kg`)".to_string()
        } else {
            format!(
                " (the config's legs are massless, as the project's dynamics assume; MuJoCo needs \
                 mass on every moving body: {} of the core mass per leg)",
                p.massless_leg_fraction
            )
        },
        ic = model.mass.inertia_kgm2.max(p.min_inertia_kgm2),
        arm = p.leg_armature_kg,
    )
}

/// `export`: dispatch.
pub fn run(args: &ExportArgs) -> Result<String> {
    match &args.what {
        ExportCommand::Mjcf(a) => export_mjcf(a),
    }
}

/// `export mjcf`: validate, run the library's simulation at the schedule rate, write the
/// four files atomically.
pub fn export_mjcf(args: &MjcfArgs) -> Result<String> {
    let mut loaded = config::load(
        args.source.config.as_deref(),
        args.source.preset.as_deref(),
        None,
    )?;
    if let Some(k) = args.cycles {
        loaded.override_cycles(k);
    }
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 1e6) {
        return Err(InputError::new(format!(
            "invalid --rate: {} must be > 0 and <= 1e6 Hz",
            args.rate
        ))
        .into());
    }
    if let Some(mu) = args.friction {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(InputError::new(format!(
                "invalid --friction: {mu} must be finite and >= 0"
            ))
            .into());
        }
    }
    let valid = loaded.validate()?;
    let friction = args
        .friction
        .unwrap_or(valid.model.robot.friction_coefficient);
    let mut params = valid.params.clone();
    params.sample_rate_hz = args.rate;
    let (sim, _) = diametral::forces::simulate_with_forces(&valid.model, &params, &valid.forces)
        .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;
    if sim.samples.is_empty() {
        return Err(InputError::new(format!(
            "{}: the gait cannot start ({}); there is no motion to export",
            loaded.source, sim.outcome.reason
        ))
        .into());
    }
    let e = expected(&sim, &loaded.config, &loaded.source, args.rate, friction);
    let xml = mjcf(&valid.model, &sim, &PARAMS, friction);
    let mut schedule = Vec::new();
    write_schedule(&sim, &mut schedule)?;
    let mut json = serde_json::to_vec_pretty(&e)?;
    json.push(b'\n');
    let text = readme(&valid.model, &e);
    let mut set = OutputSet::create(&args.out)?;
    set.stage(MODEL_FILE, |w| Ok(w.write_all(xml.as_bytes())?))?;
    set.stage(SCHEDULE_FILE, |w| Ok(w.write_all(&schedule)?))?;
    set.stage(EXPECTED_FILE, |w| Ok(w.write_all(&json)?))?;
    set.stage(README_FILE, |w| Ok(w.write_all(text.as_bytes())?))?;
    set.commit()
        .with_context(|| format!("cannot write the export to `{}`", args.out.display()))?;
    Ok(format!(
        "diametral {}: {} exported as MJCF ({} legs, {} cycles, {:.6} s; project verdict: {})\n\
         wrote {}: {MODEL_FILE}, {SCHEDULE_FILE} ({} rows at {} Hz plus events), {EXPECTED_FILE}, {README_FILE}\n\
         replay: python3 tools/mujoco/replay.py {}\n",
        env!("CARGO_PKG_VERSION"),
        loaded.source,
        valid.model.robot.legs,
        sim.cycles.len(),
        sim.end_time_s,
        if e.feasible { "feasible" } else { "infeasible" },
        args.out.display(),
        sim.samples.len(),
        args.rate,
        args.out.display()
    ))
}
