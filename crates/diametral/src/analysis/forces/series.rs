//! Forces at every output sample (the rows of `forces.csv`).

use serde::{Deserialize, Serialize};

use super::config::ForceModel;
use super::kinematics::{Kinematics, kinematics_at, sample_local_time};
use super::solver::{ContactForce, ForceSolver, LegForce};
use crate::motion::run::{Mode, Motion};

/// One row of the force table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    /// Time [s].
    pub t_s: f64,
    /// Phase.
    pub mode: Mode,
    /// Cycle index.
    pub cycle: u32,
    /// Contact 1 (rear, Phase I only) and contact 2 (front / pivot).
    pub contacts: [Option<ContactForce>; 2],
    /// Phase II couple the simulated motion would need (see [`InstantForces`]) [N m].
    pub residual_moment_nm: f64,
}

/// Forces at every sample of a simulation (one row per `Simulation::samples` entry).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ForceSeries {
    /// The force model.
    pub model: ForceModel,
    /// Number of legs N.
    pub legs: u32,
    /// One row per sample.
    pub samples: Vec<ForceSample>,
    /// Leg forces, `samples.len() * N` values, row-major.
    pub leg_forces: Vec<LegForce>,
}

impl ForceSeries {
    /// The forces of all legs at row `i`.
    pub fn legs_at(&self, i: usize) -> &[LegForce] {
        let n = self.legs as usize;
        &self.leg_forces[i * n..(i + 1) * n]
    }

    /// Column names of `forces.csv`: `t_s`, `leg{k}_force_N` (k = 1..=N, F_m), then for
    /// j = 1, 2: `contact{j}_tangential_N`, `contact{j}_normal_N`, `contact{j}_mu_required`;
    /// then the extras `phase`, `cycle`, `contact{j}_leg`, `contact{j}_mu_signed`,
    /// `residual_moment_Nm`, and per leg the bearing's `leg{k}_transverse_N` (F_t),
    /// `leg{k}_torque_Nm` (T) and the actuator power `leg{k}_power_W`.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["t_s".to_string()];
        c.extend((1..=self.legs).map(|k| format!("leg{k}_force_N")));
        for j in 1..=2 {
            c.push(format!("contact{j}_tangential_N"));
            c.push(format!("contact{j}_normal_N"));
            c.push(format!("contact{j}_mu_required"));
        }
        c.push("phase".into());
        c.push("cycle".into());
        for j in 1..=2 {
            c.push(format!("contact{j}_leg"));
        }
        for j in 1..=2 {
            c.push(format!("contact{j}_mu_signed"));
        }
        c.push("residual_moment_Nm".into());
        c.extend((1..=self.legs).map(|k| format!("leg{k}_transverse_N")));
        c.extend((1..=self.legs).map(|k| format!("leg{k}_torque_Nm")));
        c.extend((1..=self.legs).map(|k| format!("leg{k}_power_W")));
        c
    }

    /// Values of row `i` in the order of [`ForceSeries::columns`], written into `out`
    /// (cleared first); `None` where a contact is absent (contact 1 in Phase II). The
    /// friction ratios may be +-inf (normal force <= 0).
    pub fn row(&self, i: usize, out: &mut Vec<Option<f64>>) {
        out.clear();
        let s = &self.samples[i];
        out.push(Some(s.t_s));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.axial_n)));
        for c in &s.contacts {
            out.push(c.map(|c| c.tangential_n));
            out.push(c.map(|c| c.normal_n));
            out.push(c.map(|c| c.mu_required));
        }
        out.push(Some(f64::from(s.mode.number())));
        out.push(Some(f64::from(s.cycle)));
        for c in &s.contacts {
            out.push(c.map(|c| f64::from(c.leg)));
        }
        for c in &s.contacts {
            out.push(c.map(|c| c.mu_signed));
        }
        out.push(Some(s.residual_moment_nm));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.transverse_n)));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.torque_nm)));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.power_w)));
    }
}

/// Forces at every sample of `sim` under `model`.
pub fn force_series(sim: &Motion, model: ForceModel) -> ForceSeries {
    let n = sim.model.robot.legs as usize;
    let mut series = ForceSeries {
        model,
        legs: n as u32,
        samples: Vec::with_capacity(sim.samples.len()),
        leg_forces: vec![LegForce::default(); sim.samples.len() * n],
    };
    if sim.spans.is_empty() {
        series.leg_forces.clear();
        return series;
    }
    let mut kin = Kinematics::new(n);
    let mut solver = ForceSolver::new(&sim.model);
    for i in 0..sim.samples.len() {
        let s = &sim.samples[i];
        kinematics_at(sim, s.mode, s.cycle, sample_local_time(sim, i), &mut kin);
        kin.t_s = s.t_s;
        let f = solver.solve(&kin, model, &mut series.leg_forces[i * n..(i + 1) * n]);
        series.samples.push(ForceSample {
            t_s: s.t_s,
            mode: s.mode,
            cycle: s.cycle,
            contacts: f.contacts,
            residual_moment_nm: f.residual_moment_nm,
        });
    }
    series
}
