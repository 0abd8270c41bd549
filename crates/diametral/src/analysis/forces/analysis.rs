//! The force analysis of a run: peaks per phase and cycle, the force checks, what every
//! model needs, and the energy table.

use serde::{Deserialize, Serialize};

use super::config::{ForceConfig, ForceModel};
use super::kinematics::{Kinematics, kinematics_at, sample_local_time};
use super::peaks::{
    CyclePeaks, Extreme, ModelNeeds, PhasePeaks, RunPeaks, TIE_REL, instant_order, worse_max_with,
};
use super::refine::{ModeScan, Quantity, Refiner, fill_at_param_with, lean_badness, time_at_param};
use super::series::{ForceSample, ForceSeries};
use super::solver::{ForceSolver, InstantForces, LegForce};
use crate::analysis::check_kind::{Check, CheckKind, CheckStage, ForceMeasure, Measurements};
use crate::analysis::energy::{self, EnergyTable};
use crate::error::ParamError;
use crate::motion::run::{Mode, Motion};
use crate::motion::schedule::quintic_blend;
use std::cmp::Ordering;

/// Everything the force analysis of one run produces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceAnalysis {
    /// The settings used.
    pub config: ForceConfig,
    /// Leg mass M_r used [kg].
    pub leg_mass_kg: f64,
    /// Forces at every output sample (the rows of `forces.csv`); not serialised.
    #[serde(skip)]
    pub series: ForceSeries,
    /// Peaks per cycle and phase.
    pub cycles: Vec<CyclePeaks>,
    /// Peaks over the run.
    pub run: RunPeaks,
    /// The force checks: `normal_force`, `friction`, and `actuator_force_limit`,
    /// `actuator_speed_limit` when the limits are set.
    pub checks: Vec<Check>,
    /// What each of the three models needs (the chosen one flagged).
    pub models: Vec<ModelNeeds>,
    /// Work and energy of every cycle.
    pub energy: EnergyTable,
    /// Whether the simulated Phase II motion is consistent with the dynamics: true for
    /// massless legs and for a run solved with leg mass (its residual couple is zero to the
    /// integration's accuracy, `run.phase2.max_residual_moment_nm`); false only for a motion
    /// without leg mass analysed with it.
    pub phase2_motion_consistent: bool,
}

/// Runs the force analysis of `sim` under `config` for the outputs: forces at every sample
/// (for `forces.csv`), peaks per phase and cycle, the force checks, what every model would
/// need, and the energy table. Pure; cost is linear in the samples and cycles. The verdict
/// of a run takes its force checks from [`force_measure`], which evaluates the same
/// instants under the deciding model only.
pub fn analyze_forces(sim: &Motion, config: &ForceConfig) -> Result<ForceAnalysis, ParamError> {
    config.validate()?;
    let n = sim.model.robot.legs as usize;
    let chosen = config.model;
    let mut series = ForceSeries {
        model: chosen,
        legs: n as u32,
        samples: Vec::with_capacity(sim.samples.len()),
        leg_forces: Vec::with_capacity(sim.samples.len() * n),
    };
    let mut kin = Kinematics::new(n);
    let mut solver = ForceSolver::new(&sim.model);
    let mut legs = vec![LegForce::default(); n];
    let mut cycles: Vec<CyclePeaks> = Vec::with_capacity(sim.spans.len());
    // Per model: (min normal, max mu, max |F_m|, lifted instants).
    let mut needs = [(Extreme::min(), Extreme::max(), Extreme::max(), 0u32); 3];
    let mut where_min_normal: Option<(Mode, u32, u32)> = None;
    let mut where_max_mu: Option<(Mode, u32, u32)> = None;
    let chosen_idx = ForceModel::ALL
        .iter()
        .position(|m| *m == chosen)
        .unwrap_or(1);
    let pts = sim.params.check_points_per_mode as usize;
    let mut scans = [
        ModeScan::default(),
        ModeScan::default(),
        ModeScan::default(),
    ];
    let mut sample_i = 0usize;
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        let mut phase_peaks = [PhasePeaks::new(n), PhasePeaks::new(n)];
        for (pi, mode, t0, t1) in [
            (0, Mode::PhaseOne, span.t1s, span.t1e),
            (1, Mode::PhaseTwo, span.t1e, span.t2e),
        ] {
            // Output samples of this mode feed forces.csv only; the checks, needs and peaks
            // are evaluated at the mode's two ends and its interior check points, so the
            // verdict does not depend on the output sample rate (as for the clearance checks).
            let mut taus_from_samples = 0usize;
            while sample_i < sim.samples.len()
                && sim.samples[sample_i].cycle == c
                && sim.samples[sample_i].mode == mode
            {
                taus_from_samples += 1;
                sample_i += 1;
            }
            let first = sample_i - taus_from_samples;
            for sc in scans.iter_mut() {
                sc.begin(n, pts, false);
            }
            for k in 0..(taus_from_samples + pts + 2) {
                let (tau, row) = if k < taus_from_samples {
                    (sample_local_time(sim, first + k), true)
                } else {
                    let i = k - taus_from_samples;
                    let tau = if i < pts {
                        (t1 - t0) * (i as f64 + 0.5) / pts as f64
                    } else if i == pts {
                        0.0
                    } else {
                        t1 - t0
                    };
                    (tau, false)
                };
                if !row && t1 <= t0 {
                    continue;
                }
                if row {
                    kinematics_at(sim, mode, c, tau, &mut kin);
                } else {
                    fill_check_instant(sim, c, mode, k - taus_from_samples, &mut kin);
                }
                if row {
                    kin.t_s = sim.samples[first + k].t_s;
                }
                let t = kin.t_s;
                solver.prepare(&kin);
                if row {
                    let f = solver.finish(&kin, chosen, &mut legs);
                    series.leg_forces.extend_from_slice(&legs);
                    series.samples.push(ForceSample {
                        t_s: t,
                        mode,
                        cycle: c,
                        contacts: f.contacts,
                        residual_moment_nm: f.residual_moment_nm,
                    });
                    continue;
                }
                let i = k - taus_from_samples;
                for (mi, m) in ForceModel::ALL.iter().enumerate() {
                    if mi == chosen_idx {
                        continue;
                    }
                    let f = solver.finish(&kin, *m, &mut legs);
                    scans[mi].record(i, &kin, &f, &legs);
                    accumulate_needs(&mut needs[mi], t, &legs, &f);
                }
                let f = solver.finish(&kin, chosen, &mut legs);
                scans[chosen_idx].record(i, &kin, &f, &legs);
                let (new_min, new_mu) = accumulate_needs(&mut needs[chosen_idx], t, &legs, &f);
                let nd = &needs[chosen_idx];
                if new_min {
                    where_min_normal = Some((mode, c, nd.0.index.unwrap_or(0)));
                }
                if new_mu {
                    where_max_mu = Some((mode, c, nd.1.index.unwrap_or(0)));
                }
                phase_peaks[pi].add(t, &kin, &legs, &f);
            }
            if t1 <= t0 {
                continue;
            }
            // The true extremes inside every bracket of the scan, for every model's needs
            // and the chosen model's peaks (the verdict's `force_measure` refines the same
            // brackets where they can be the worst, so they agree).
            for (mi, m) in ForceModel::ALL.iter().enumerate() {
                let is_chosen = mi == chosen_idx;
                let qs: &[Quantity] = if is_chosen {
                    &Quantity::ALL
                } else {
                    &Quantity::ALL[..3]
                };
                let mut refiner = Refiner {
                    sim,
                    cycle: c,
                    mode,
                    model: *m,
                    solver: &mut solver,
                    kin: &mut kin,
                    legs: &mut legs[..],
                    lean: false,
                };
                let need = &mut needs[mi];
                let peaks = &mut phase_peaks[pi];
                refiner.refine(&scans[mi], qs, None, |q, comp, v, _, k| {
                    let t = k.t_s;
                    let idx = Some(comp as u32 + 1);
                    match q {
                        Quantity::Normal => {
                            if need.0.down(-v, t, idx) && is_chosen {
                                where_min_normal = Some((mode, c, comp as u32 + 1));
                            }
                            if is_chosen {
                                peaks.min_normal_force_n.down(-v, t, idx);
                            }
                        }
                        Quantity::Mu => {
                            if need.1.up(v, t, idx) && is_chosen {
                                where_max_mu = Some((mode, c, comp as u32 + 1));
                            }
                            if is_chosen {
                                peaks.max_mu_required.up(v, t, idx);
                            }
                        }
                        Quantity::Force => {
                            need.2.up(v, t, idx);
                            if is_chosen {
                                peaks.max_actuator_force_n.up(v, t, idx);
                                let by_leg = &mut peaks.actuator_force_by_leg_n[comp];
                                *by_leg = by_leg.max(v);
                            }
                        }
                        Quantity::Speed => {
                            peaks.max_actuator_speed_mps.up(v, t, idx);
                        }
                    }
                });
            }
        }
        let [mut p1, mut p2] = phase_peaks;
        let mut whole = p1.clone();
        whole.merge(&p2);
        p1.finalize();
        p2.finalize();
        whole.finalize();
        cycles.push(CyclePeaks {
            index: c,
            phase1: p1,
            phase2: p2,
            cycle: whole,
        });
    }
    let mut run = RunPeaks {
        phase1: PhasePeaks::new(n),
        phase2: PhasePeaks::new(n),
        all: PhasePeaks::new(n),
    };
    for cp in &cycles {
        run.phase1.merge(&cp.phase1);
        run.phase2.merge(&cp.phase2);
        run.all.merge(&cp.cycle);
    }
    run.phase1.finalize();
    run.phase2.finalize();
    run.all.finalize();

    let mu_avail = sim.model.robot.friction_coefficient;
    let models: Vec<ModelNeeds> = ForceModel::ALL
        .iter()
        .zip(needs.iter())
        .map(|(m, (nmin, mu, fm, lifted))| {
            let mut nmin = *nmin;
            let mut mu = *mu;
            let mut fm = *fm;
            nmin.finalize();
            mu.finalize();
            fm.finalize();
            ModelNeeds {
                model: *m,
                chosen: *m == chosen,
                max_mu_required: mu,
                min_normal_force_n: nmin,
                max_actuator_force_n: fm,
                normal_ok: nmin.time_s.is_none() || nmin.value >= 0.0,
                friction_ok: mu.value <= mu_avail,
                nonpositive_normal_instants: *lifted,
            }
        })
        .collect();

    let measure = ForceMeasure {
        model: chosen,
        min_normal_force_n: needs[chosen_idx].0,
        min_normal_at: where_min_normal,
        max_mu_required: needs[chosen_idx].1,
        max_mu_at: where_max_mu,
        nonpositive_normal_instants: needs[chosen_idx].3,
        mu_available: mu_avail,
        max_actuator_force_n: run.all.max_actuator_force_n,
        max_actuator_speed_mps: run.all.max_actuator_speed_mps,
        force_limit_n: config.max_actuator_force_n,
        speed_limit_mps: config.max_actuator_speed_mps,
    };
    let checks = if sim.spans.is_empty() {
        Vec::new()
    } else {
        force_checks(&measure)
    };
    let energy = energy::energy_table(sim, chosen);
    Ok(ForceAnalysis {
        config: config.clone(),
        leg_mass_kg: sim.model.robot.leg_mass_kg,
        series,
        cycles,
        run,
        checks,
        models,
        energy,
        phase2_motion_consistent: sim.model.robot.leg_mass_kg == 0.0 || !sim.legs.is_empty(),
    })
}

/// Folds one instant into (min normal, max mu, max |F_m|, lifted count); returns whether
/// the min normal and the max mu moved.
fn accumulate_needs(
    acc: &mut (Extreme, Extreme, Extreme, u32),
    t: f64,
    legs: &[LegForce],
    f: &InstantForces,
) -> (bool, bool) {
    let (mut new_min, mut new_mu) = (false, false);
    for (j, c) in f.contacts.iter().enumerate() {
        let Some(c) = c else { continue };
        let i = Some(j as u32 + 1);
        new_min |= acc.0.down(c.normal_n, t, i);
        if c.normal_n > 0.0 {
            new_mu |= acc.1.up(c.mu_required, t, i);
        } else {
            acc.3 += 1;
        }
    }
    for (k, l) in legs.iter().enumerate() {
        acc.2.up(l.axial_n.abs(), t, Some(k as u32 + 1));
    }
    (new_min, new_mu)
}

/// The force checks of `m`, in output order.
pub fn force_checks(m: &ForceMeasure) -> Vec<Check> {
    let all = Measurements {
        statics: None,
        clearance: None,
        forces: Some(m),
        impulses: None,
    };
    CheckKind::ALL
        .into_iter()
        .filter(|k| k.stage() == CheckStage::Force)
        .filter_map(|k| k.check(&all))
        .collect()
}

/// Fills `kin` with check instant `i` of `mode` of cycle `c`: for `i < pts` the interior
/// check points (Phase I uniform in time; Phase II uniform in beta, with the closed-form
/// time of each angle, as the clearance checks), then the mode's start (`i == pts`) and end
/// (`i == pts + 1`). Returns false for a mode of zero length (no instants).
pub fn fill_check_instant(
    sim: &Motion,
    c: u32,
    mode: Mode,
    i: usize,
    kin: &mut Kinematics,
) -> bool {
    fill_check_instant_with(sim, c, mode, i, kin, false)
}

/// [`fill_check_instant`]; with `lean` the interior instants are those of
/// [`fill_at_param_with`]'s lean form (massless legs: no free legs, no Phase II time).
pub fn fill_check_instant_with(
    sim: &Motion,
    c: u32,
    mode: Mode,
    i: usize,
    kin: &mut Kinematics,
    lean: bool,
) -> bool {
    let span = &sim.spans[c as usize];
    let pts = sim.params.check_points_per_mode as usize;
    let (t0, t1) = match mode {
        Mode::PhaseOne => (span.t1s, span.t1e),
        Mode::PhaseTwo => (span.t1e, span.t2e),
    };
    if t1 <= t0 {
        return false;
    }
    if i < pts {
        fill_at_param_with(sim, c, mode, (i as f64 + 0.5) / pts as f64, kin, lean);
        return true;
    }
    let tau = if i == pts { 0.0 } else { t1 - t0 };
    kinematics_at(sim, mode, c, tau, kin);
    true
}

/// The parameter in [0, 1] of check instant `i` (see [`fill_check_instant`]).
fn check_param(i: usize, pts: usize) -> f64 {
    if i < pts {
        (i as f64 + 0.5) / pts as f64
    } else if i == pts {
        0.0
    } else {
        1.0
    }
}

/// Buffers of the force evaluation, owned by the caller (one per worker): the instant's
/// kinematics, the solver, the leg forces and the scan of a mode.
#[derive(Debug, Clone, Default)]
pub struct ForceWorkspace {
    kin: Option<Kinematics>,
    solver: Option<ForceSolver>,
    legs: Vec<LegForce>,
    scan: ModeScan,
    /// A Phase II's scan instants from the closed forms ([`pivot_extremes`]).
    pivot: Vec<(f64, u32, f64, f64)>,
}

impl ForceWorkspace {
    /// The instant-kinematics buffer, sized for `model`.
    pub fn kinematics(&mut self, model: &crate::model::Model) -> &mut Kinematics {
        let n = model.robot.legs as usize;
        if self.kin.as_ref().is_none_or(|k| k.legs.len() != n) {
            self.kin = Some(Kinematics::new(n));
        }
        self.kin.as_mut().expect("set above")
    }

    /// The kinematics buffer, a solver and the per-leg forces, for `model`.
    pub fn parts(
        &mut self,
        model: &crate::model::Model,
    ) -> (&mut Kinematics, &mut ForceSolver, &mut [LegForce]) {
        self.prepare(model);
        let (Some(kin), Some(solver)) = (self.kin.as_mut(), self.solver.as_mut()) else {
            unreachable!("prepared above")
        };
        (kin, solver, &mut self.legs[..])
    }

    fn prepare(&mut self, model: &crate::model::Model) {
        let n = model.robot.legs as usize;
        if self.kin.as_ref().is_none_or(|k| k.legs.len() != n) {
            self.kin = Some(Kinematics::new(n));
        }
        self.solver = Some(ForceSolver::new(model));
        self.legs.clear();
        self.legs.resize(n, LegForce::default());
    }
}

/// The worst value of a quantity found so far and where: a badness to maximise (the
/// normal force negated) at parameter `s` of `mode` of solved cycle `c`, or at a known run
/// time.
#[derive(Debug, Clone, Copy)]
struct Best {
    v: f64,
    /// 2 [`TIE_REL`] |v|: see [`Best::offer`].
    band: f64,
    index: u32,
    at: At,
}

#[derive(Debug, Clone, Copy)]
enum At {
    None,
    Param { c: u32, mode: Mode, s: f64 },
    RunTime { c: u32, mode: Mode, t: f64 },
}

impl At {
    /// The order of two instants by [`instant_order`] of their run times; two instants of
    /// one mode by their parameter, which orders them as their times (time increases with
    /// it, and distinct scan or refined parameters are far more than 1e-13 of the run time
    /// apart), without computing the times (a Phase II time needs its integral).
    fn order(self, other: At, sim: &Motion) -> Ordering {
        match (self, other) {
            (
                At::Param { c, mode, s },
                At::Param {
                    c: c2,
                    mode: mode2,
                    s: s2,
                },
            ) if c == c2 && mode == mode2 => s.partial_cmp(&s2).unwrap_or(Ordering::Greater),
            _ => instant_order(self.time(sim), other.time(sim)),
        }
    }

    /// The run time [s] of the instant (`NaN` for `None`).
    fn time(self, sim: &Motion) -> f64 {
        match self {
            At::None => f64::NAN,
            At::Param { c, mode, s } => time_at_param(sim, c, mode, s),
            At::RunTime { t, .. } => t,
        }
    }
}

impl Best {
    const NONE: Best = Best {
        v: f64::NEG_INFINITY,
        band: 0.0,
        index: 0,
        at: At::None,
    };

    /// Takes `v` when worse by the tie rule of [`Extreme`] ([`super::peaks::worse_max`]:
    /// tied values go to the earlier instant, then the lower index), or the first. Most
    /// offers are decided by `band`: a value more than 2 [`TIE_REL`] |v| from the current
    /// one is not [`super::peaks::tied`] to it (if |v'| <= 2 |v| the tolerance is at most
    /// 2 TIE_REL |v|; otherwise |v' - v| > |v'| / 2).
    fn offer(&mut self, sim: &Motion, v: f64, index: u32, at: At) -> bool {
        let better = if v > self.v + self.band {
            true
        } else if v < self.v - self.band {
            false
        } else {
            self.tie_rule(sim, v, index, at)
        };
        if better {
            *self = Best {
                v,
                band: 2.0 * TIE_REL * v.abs(),
                index,
                at,
            };
        }
        better
    }

    /// [`Best::offer`] for a value within `band`: the full rule.
    #[cold]
    #[inline(never)]
    fn tie_rule(&self, sim: &Motion, v: f64, index: u32, at: At) -> bool {
        match self.at {
            At::None => true,
            cur => worse_max_with(v, Some(index), self.v, Some(self.index), || {
                at.order(cur, sim)
            }),
        }
    }

    /// The extreme in run time (`sign` -1 for a minimum), and its mode and run cycle.
    fn extreme(&self, sim: &Motion, sign: f64) -> (Extreme, Option<(Mode, u32)>) {
        let (t, place) = match self.at {
            At::None => {
                let mut e = if sign > 0.0 {
                    Extreme::max()
                } else {
                    Extreme::min()
                };
                e.index = None;
                return (e, None);
            }
            At::Param { c, mode, .. } | At::RunTime { c, mode, .. } => {
                (self.at.time(sim), (mode, c))
            }
        };
        (
            Extreme {
                value: sign * self.v,
                time_s: Some(t),
                index: Some(self.index),
            },
            Some(place),
        )
    }
}

/// Offers the loads `loads` (with their badness `vals`, [`lean_badness`]) of a massless-leg
/// instant `kin` at `at` to the worst values so far, in the order of the quantities
/// (normal force negated, friction ratio, |F_m|, |p-dot|); returns how many of its contacts
/// have no positive normal force (lifted: their friction ratio is not offered).
fn offer_lean(
    best: &mut [Best; 4],
    sim: &Motion,
    kin: &Kinematics,
    loads: &[Option<super::solver::ContactLoad>; 2],
    vals: &[f64; 8],
    at: At,
) -> u32 {
    let mut lifted = 0;
    for (j, l) in loads.iter().enumerate() {
        let Some(l) = l else { continue };
        best[0].offer(sim, -l.normal_n, j as u32 + 1, at);
        if l.normal_n > 0.0 {
            best[1].offer(sim, l.mu_required, j as u32 + 1, at);
        } else {
            lifted += 1;
        }
    }
    // The contact legs in leg order (ties go to the lower leg, as in the full layout).
    let mut order = [(usize::MAX, 0usize); 2];
    for (j, ct) in kin.contacts.iter().enumerate() {
        if let Some(ct) = ct {
            order[j] = (ct.leg, j);
        }
    }
    if order[1].0 < order[0].0 {
        order.swap(0, 1);
    }
    for (leg, j) in order {
        if leg != usize::MAX {
            // A contact's leg is already 0-based in 0..N.
            let index = leg as u32 + 1;
            best[2].offer(sim, vals[4 + j], index, at);
            best[3].offer(sim, vals[6 + j], index, at);
        }
    }
    lifted
}

/// The massless-leg Phase II of solved cycle `c`, from the closed-form instants of its
/// pivot's extremes ([`super::pivot`]): each evaluated with `solver` as a scan instant would
/// be (the start as the scan's start instant) and offered to `best`, as the mirrored scan and
/// its refinement would offer them. Where the pivot stays loaded (its least normal force, one
/// of the candidates, above [`PIVOT_NORMAL_MARGIN`] of the weight) every quantity's extreme
/// is a candidate. Where it unloads, the scan's rules: the least normal force and the largest
/// |F_m| are still candidates (the scan refines them), but the friction ratio is the largest
/// over the loaded scan instants (unrefined), and the scan instants with no positive normal
/// force are counted, mirror copies included; both from the closed forms at the scan's
/// angles (`buf` holds them), the solver deciding where rounding could. Returns that count
/// (per cycle the mode stands for), or `None`, having offered nothing, for a mode of no extent
/// or non-finite loads (the scan decides).
#[allow(clippy::too_many_arguments)]
fn pivot_extremes(
    sim: &Motion,
    c: u32,
    solver: &mut ForceSolver,
    kin: &mut Kinematics,
    model: ForceModel,
    best: &mut [Best; 4],
    buf: &mut Vec<(f64, u32, f64, f64)>,
) -> Option<u32> {
    use super::pivot::{MAX_CANDIDATES, Rise};
    use super::refine::phase_two_param;
    let span = &sim.spans[c as usize];
    if span.t2e <= span.t1e {
        return None;
    }
    let gravity = sim.model.robot.gravity_mps2;
    let p2 = &span.phase_two;
    let rise = Rise::of(p2, gravity)?;
    // Rounding of a normal force is ~1e-15 of the weight: a least value above this margin
    // keeps every instant of the mode loaded.
    let margin = PIVOT_NORMAL_MARGIN * sim.model.mass.mass_kg * gravity;
    let mut params = [0.0; 2 * MAX_CANDIDATES];
    let mut evaluated = [([None, None], [0.0; 8]); 2 * MAX_CANDIDATES];
    let mut eval = |s: f64, kin: &mut Kinematics| {
        if s == 0.0 {
            // The mode's start, exactly as the scan takes it.
            kinematics_at(sim, Mode::PhaseTwo, c, 0.0, kin);
        } else {
            fill_at_param_with(sim, c, Mode::PhaseTwo, s, kin, true);
        }
        let loads = solver.contact_loads(kin, model);
        (loads, lean_badness(kin, &loads))
    };
    let at = |s: f64| At::Param {
        c,
        mode: Mode::PhaseTwo,
        s,
    };
    // The normal force first: the least one decides which rules apply.
    let mut found = [0.0; MAX_CANDIDATES];
    let m = rise.normal_params(&mut found);
    let mut unloads = false;
    for (k, &s) in found[..m].iter().enumerate() {
        let (loads, vals) = eval(s, kin);
        let normal = loads[1]?.normal_n;
        if !normal.is_finite() {
            return None;
        }
        unloads |= normal <= margin;
        params[k] = s;
        evaluated[k] = (loads, vals);
    }
    if !unloads {
        let f = rise.friction_params(&mut found);
        for (k, &s) in found[..f].iter().enumerate() {
            params[m + k] = s;
            evaluated[m + k] = eval(s, kin);
        }
        // The contacts (the pivot alone) are those of every instant of the mode.
        for (&s, (loads, vals)) in params[..m + f].iter().zip(&evaluated) {
            offer_lean(best, sim, kin, loads, vals, at(s));
        }
        return Some(0);
    }
    // It unloads. The least normal force and the largest |F_m| at the candidates, and the
    // pivot leg's zero speed at the start (the earliest of equal values), as the scan and
    // its refinement of those rows give them.
    // (Every Phase II instant has the pivot: the candidates' loads were checked above.)
    let pivot = |l: &[Option<super::solver::ContactLoad>; 2]| l[1].expect("the pivot");
    let leg = kin.contacts[1].expect("the pivot").leg as u32 + 1;
    for (&s, (loads, vals)) in params[..m].iter().zip(&evaluated) {
        let normal = pivot(loads).normal_n;
        best[0].offer(sim, -normal, 2, at(s));
        best[2].offer(sim, vals[5], leg, at(s));
        best[3].offer(sim, vals[7], leg, at(s));
    }
    // The scan's instants of the first half (the second half holds their mirror images,
    // counted and not offered): the start (its copy is the end), then the interior ones
    // (the middle one of an odd count is its own image), with the number of scan instants
    // each stands for, n / K and mu from the closed forms.
    let pts = sim.params.check_points_per_mode as usize;
    buf.clear();
    buf.push((0.0, 2, f64::NAN, f64::NAN));
    for i in 0..pts.div_ceil(2) {
        let copies = if 2 * i + 1 == pts { 1 } else { 2 };
        buf.push(((i as f64 + 0.5) / pts as f64, copies, f64::NAN, f64::NAN));
    }
    for (s, _, nk, mu) in buf.iter_mut() {
        let beta = if *s == 0.0 {
            p2.beta_start
        } else {
            phase_two_param(p2, *s).0
        };
        let (x, cb) = beta.sin_cos();
        *nk = rise.normal_per_k(x);
        *mu = (cb * rise.tangential_per_k(x)).abs() / *nk;
    }
    // Within `tol` of zero the sign of n is rounding's (the solver decides); elsewhere mu
    // is known to a relative `tol / n` (+ 1e-12).
    let tol = 1e-12 * rise.normal_scale();
    let rel = |nk: f64| tol / nk + 1e-12;
    let largest = buf
        .iter()
        .filter(|b| b.2 > tol)
        .map(|b| b.3 * (1.0 - rel(b.2)))
        .fold(f64::NEG_INFINITY, f64::max);
    let mut lifted = 0;
    for &(s, copies, nk, mu) in buf.iter() {
        if nk < -tol {
            lifted += copies;
            continue;
        }
        if nk > tol && mu * (1.0 + rel(nk)) < largest {
            // Loaded, and below the largest friction ratio beyond rounding.
            continue;
        }
        let (loads, _) = eval(s, kin);
        let l = pivot(&loads);
        if l.normal_n > 0.0 {
            best[1].offer(sim, l.mu_required, 2, at(s));
        } else {
            lifted += copies;
        }
    }
    Some(lifted)
}

/// The least normal force, relative to the weight, for which a massless-leg Phase II is
/// taken from the closed form of its extremes ([`pivot_extremes`]).
const PIVOT_NORMAL_MARGIN: f64 = 1e-9;

/// The deciding model's force extremes of `sim`, in run times (see
/// [`crate::motion::run::Repetition`]): what the force checks and the sweep row read. Only
/// `config.model` is solved. Each mode is scanned at its check instants (the exact ends and
/// `check_points_per_mode` interior points), and every scanned extreme that can be the
/// run's worst is refined to the true extreme inside its bracket ([`super::refine`]).
///
/// With massless legs the contact forces and the contact legs' rates of every cycle are
/// those of cycle 0 with the legs' roles rotated (every cycle repeats the same core motion,
/// and a free leg carries no force), so only cycle 0 is scanned, its lifted instants
/// counted once per run cycle; the free legs' largest rate is the closed-form peak of their
/// rest-to-rest quintics, 15/8 |p1 - p0| / (t1 - t0) at the middle of each move. With leg
/// mass every solved cycle is scanned.
///
/// With massless legs Phase II is also symmetric about its middle, and only its first half
/// is solved. The pivot is the only contact, so its ground force is the whole robot's
/// M_d (C-ddot - g) under every force model, and the pivot leg is locked (p-dot = 0).
/// Eq. (19)'s energy integral makes beta-dot^2 and beta-ddot functions of sin(beta) and
/// cos(beta): over the top, beta and 180 deg - beta (= theta0 .. 180 deg - theta0, the scan's
/// parameters s and 1 - s) are mirror images in the vertical through the pivot (normal force
/// and |F_m| equal, tangential force negated, so the friction ratio equal); after a stall
/// the fall back retraces the rise with beta-dot negated (every load equal). The later
/// copy of a pair is counted (lifted instants) but not offered: the tie rule reports the
/// earlier instant of equal values, and the refinement searches the first half's brackets
/// only ([`ModeScan::mirror_lean`]; the premise is tested against the solved loads, and
/// the verdict against the unmirrored output analysis). Where the pivot stays loaded
/// throughout, that first half is not scanned either: its extremes are at closed-form
/// instants ([`super::pivot`], evaluated by [`pivot_extremes`]).
pub fn force_measure(sim: &Motion, config: &ForceConfig, ws: &mut ForceWorkspace) -> ForceMeasure {
    ws.prepare(&sim.model);
    let ForceWorkspace {
        kin,
        solver,
        legs,
        scan,
        pivot,
    } = ws;
    let (Some(kin), Some(solver)) = (kin.as_mut(), solver.as_mut()) else {
        unreachable!("prepared above")
    };
    let n = sim.model.robot.legs as usize;
    let chosen = config.model;
    let rep = sim.repetition;
    let pts = sim.params.check_points_per_mode as usize;
    let lean = sim.model.robot.leg_mass_kg == 0.0;
    let scanned = if lean {
        sim.spans.len().min(1)
    } else {
        sim.spans.len()
    };
    // Cycles of the run each scanned instant stands for.
    let run_cycles = if rep.solved < rep.cycles {
        rep.cycles
    } else {
        sim.spans.len() as u32
    };
    // Normal (negated), friction ratio, |F_m|, |p-dot|.
    let mut best = [Best::NONE; 4];
    let mut lifted = 0u32;
    for ci in 0..scanned {
        let c = ci as u32;
        let times = if lean {
            run_cycles
        } else {
            rep.multiplicity(c)
        };
        let leg_of = |k: usize| (k % n) as u32 + 1;
        for mode in [Mode::PhaseOne, Mode::PhaseTwo] {
            scan.begin(n, pts, lean);
            // With massless legs Phase II is symmetric about its middle (see below).
            let mirror = lean && mode == Mode::PhaseTwo;
            // Its pivot's loads take their extremes at known instants (`super::pivot`):
            // those are evaluated instead of the scan where no contact unloads.
            if mirror && let Some(l) = pivot_extremes(sim, c, solver, kin, chosen, &mut best, pivot)
            {
                lifted += times * l;
                continue;
            }
            let mut any = false;
            for i in 0..pts + 2 {
                if let Some(j) = scan.mirror_of(i).filter(|_| mirror && any) {
                    // The mirror image of instant j: the same loads, later (so not offered:
                    // a tie goes to the earlier instant).
                    let vals = scan.mirror_lean(i, j);
                    for v in &vals[..2] {
                        // vals[k] = -normal of contact k (-inf where absent), counted as
                        // the solved instant's loads are (not n > 0).
                        let normal = -v;
                        if normal > 0.0 {
                            continue;
                        }
                        lifted += times;
                    }
                    continue;
                }
                if !fill_check_instant_with(sim, c, mode, i, kin, lean) {
                    break;
                }
                any = true;
                let at = At::Param {
                    c,
                    mode,
                    s: check_param(i, pts),
                };
                if lean {
                    // Massless legs: only the contacts' loads (a free leg carries no force,
                    // its |F_m| is 0 and never the largest; its speed is taken in closed
                    // form below).
                    let loads = solver.contact_loads(kin, chosen);
                    let vals = lean_badness(kin, &loads);
                    scan.record_lean(i, kin, &vals);
                    // Every cycle the instant stands for has its lifted contacts.
                    lifted += times * offer_lean(&mut best, sim, kin, &loads, &vals, at);
                    continue;
                }
                let f = solver.solve(kin, chosen, legs);
                scan.record(i, kin, &f, legs);
                for (j, ct) in f.contacts.iter().enumerate() {
                    let Some(ct) = ct else { continue };
                    best[0].offer(sim, -ct.normal_n, j as u32 + 1, at);
                    if ct.normal_n > 0.0 {
                        best[1].offer(sim, ct.mu_required, j as u32 + 1, at);
                    } else {
                        // Every cycle the instant stands for has it.
                        lifted += times;
                    }
                }
                for (k, (l, m)) in legs.iter().zip(&kin.legs).enumerate() {
                    best[2].offer(sim, l.axial_n.abs(), leg_of(k), at);
                    best[3].offer(sim, m.rate_mps.abs(), leg_of(k), at);
                }
            }
            if !any {
                continue;
            }
            // The true extremes inside the brackets that can beat the worst so far.
            let mut thresholds = [best[0].v, best[1].v, best[2].v, best[3].v];
            let mut refiner = Refiner {
                sim,
                cycle: c,
                mode,
                model: chosen,
                solver: &mut *solver,
                kin: &mut *kin,
                legs: &mut legs[..],
                lean,
            };
            refiner.refine(
                scan,
                &Quantity::ALL,
                Some(&mut thresholds),
                |q, comp, v, s, _| {
                    let at = At::Param { c, mode, s };
                    match q {
                        Quantity::Normal => best[0].offer(sim, v, comp as u32 + 1, at),
                        Quantity::Mu => best[1].offer(sim, v, comp as u32 + 1, at),
                        Quantity::Force => best[2].offer(sim, v, leg_of(comp), at),
                        Quantity::Speed => best[3].offer(sim, v, leg_of(comp), at),
                    };
                },
            );
        }
    }
    if lean {
        // The free legs' moves, in run time. A move aimed at a touchdown after the run is
        // cut by the run's end: the quintic's rate rises until the middle, so inside the
        // run its peak is at the middle or, if that lies after the end, at the end.
        let t_end = sim.end_time_s;
        for (k, segs) in sim.schedule.legs.iter().enumerate() {
            for seg in segs {
                let crate::motion::schedule::Segment::Move { t0, t1, p0, p1 } = *seg else {
                    continue;
                };
                if t1 <= t0 || t0 >= t_end {
                    continue;
                }
                let mid = (0.5 * (t0 + t1)).min(t_end);
                let Some(c) = sim
                    .spans
                    .iter()
                    .position(|sp| mid <= sp.t2e)
                    .map(|c| c as u32)
                else {
                    continue;
                };
                let span = &sim.spans[c as usize];
                let mode = if mid < span.t1e {
                    Mode::PhaseOne
                } else {
                    Mode::PhaseTwo
                };
                let at = At::RunTime { c, mode, t: mid };
                let (_, blend_rate, _) = quintic_blend((mid - t0) / (t1 - t0));
                best[3].offer(
                    sim,
                    blend_rate * (p1 - p0).abs() / (t1 - t0),
                    (k % n) as u32 + 1,
                    at,
                );
            }
        }
    }
    let (min_normal, normal_at) = best[0].extreme(sim, -1.0);
    let (max_mu, mu_at) = best[1].extreme(sim, 1.0);
    let (max_force, _) = best[2].extreme(sim, 1.0);
    let (max_speed, _) = best[3].extreme(sim, 1.0);
    ForceMeasure {
        model: chosen,
        min_normal_force_n: min_normal,
        min_normal_at: normal_at.map(|(m, c)| (m, c, min_normal.index.unwrap_or(0))),
        max_mu_required: max_mu,
        max_mu_at: mu_at.map(|(m, c)| (m, c, max_mu.index.unwrap_or(0))),
        nonpositive_normal_instants: lifted,
        mu_available: sim.model.robot.friction_coefficient,
        max_actuator_force_n: max_force,
        max_actuator_speed_mps: max_speed,
        force_limit_n: config.max_actuator_force_n,
        speed_limit_mps: config.max_actuator_speed_mps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::run::{SimulationParams, solve};
    use crate::{Gait, Model, Profile, Robot};

    /// [`pivot_extremes`] at one design against every scan instant of its whole Phase II
    /// solved in full ([`fill_check_instant`], [`ForceSolver::solve`], both halves, no closed
    /// form). Returns the count of scan instants with n <= 0 and their number, or `None`
    /// without a Phase II.
    fn check_against_full_scan(
        legs: u32,
        leg_length_m: f64,
        theta0_frac: f64,
        rate: f64,
        model: ForceModel,
        pts: u32,
    ) -> Option<(u32, u32)> {
        let (lo, hi) = crate::theta0_range_deg(legs);
        let robot = Robot {
            legs,
            leg_length_m,
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: lo + (hi - lo) * theta0_frac,
            profile: Profile::ConstantRate { rate_mps: rate },
            ..Gait::default()
        };
        let m = Model::new(&robot, &gait).ok()?;
        let params = SimulationParams {
            cycles: 1,
            sample_rate_hz: 0.0,
            check_points_per_mode: pts,
        };
        let sim = solve(&m, &params);
        let span = sim.spans.first()?;
        if span.t2e <= span.t1e {
            return None;
        }
        let n = legs as usize;
        let mut solver = ForceSolver::new(&sim.model);
        let mut kin = Kinematics::new(n);
        let mut legs_f = vec![LegForce::default(); n];
        let (mut lifted, mut mu, mut mu_s) = (0u32, f64::NEG_INFINITY, f64::NAN);
        let (mut n_min, mut f_max) = (f64::INFINITY, 0.0f64);
        let pts = pts as usize;
        // In time order: the start, the interior points, the end.
        let order = std::iter::once(pts)
            .chain(0..pts)
            .chain(std::iter::once(pts + 1));
        for i in order {
            assert!(fill_check_instant(&sim, 0, Mode::PhaseTwo, i, &mut kin));
            let f = solver.solve(&kin, model, &mut legs_f);
            let p = f.contacts[1].expect("the pivot");
            n_min = n_min.min(p.normal_n);
            f_max = f_max.max(legs_f[p.leg as usize - 1].axial_n.abs());
            if p.normal_n > 0.0 {
                // Equal values (mirror images) go to the earlier instant.
                if p.mu_required > mu * (1.0 + 1e-12) {
                    mu = p.mu_required;
                    mu_s = check_param(i, pts);
                }
            } else {
                lifted += 1;
            }
        }
        let mut best = [Best::NONE; 4];
        let mut buf = Vec::new();
        let mut lean = ForceSolver::new(&sim.model);
        let what =
            format!("N {legs} L {leg_length_m} theta0 {theta0_frac} rate {rate} {model:?} {pts}");
        let got = pivot_extremes(&sim, 0, &mut lean, &mut kin, model, &mut best, &mut buf);
        assert_eq!(got, Some(lifted), "{what}");
        let weight = sim.model.mass.mass_kg * robot.gravity_mps2;
        assert!(-best[0].v <= n_min + 1e-10 * weight, "{what}");
        assert!(best[2].v >= f_max - 1e-10 * weight, "{what}");
        if lifted == 0 {
            // Loaded throughout: the closed form's refined largest friction ratio.
            assert!(best[1].v >= mu * (1.0 - 1e-12), "{what}");
        } else if mu.is_finite() {
            assert!(
                (best[1].v - mu).abs() <= 1e-12 * mu,
                "{what}: {} vs {mu}",
                best[1].v
            );
            let At::Param { s, .. } = best[1].at else {
                panic!("{what}: no instant");
            };
            // The mirrored scan's parameter of the same instant (s and 1 - s are mirror
            // images; the earlier is reported).
            assert!(
                (s - mu_s.min(1.0 - mu_s)).abs() < 1e-12,
                "{what}: {s} {mu_s}"
            );
        } else {
            assert!(best[1].v == f64::NEG_INFINITY, "{what}");
        }
        Some((lifted, pts as u32 + 2))
    }

    /// [`pivot_extremes`] against the full scan (see [`check_against_full_scan`]) where the
    /// pivot stays loaded, where it unloads throughout, and, found by bisection on the rate,
    /// where it unloads over part of Phase II only (there the count of instants with n <= 0
    /// and the largest friction ratio over the loaded ones, unrefined, are the scan's
    /// rules); N = 2..8, three models, even and odd scan counts.
    #[test]
    fn an_unloading_pivot_keeps_the_rules_of_the_full_scan() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut seen = [0u32; 3]; // loaded, partly, wholly unloaded
        for case in 0..42u32 {
            let legs = 2 + case % 7;
            let model = [
                ForceModel::Particle,
                ForceModel::MinNorm,
                ForceModel::MinFriction,
            ][(case / 7) as usize % 3];
            let pts = [8u32, 9, 16, 17, 31, 64][case as usize % 6];
            let (len, frac) = (0.8 + 0.8 * next(), next());
            let mut probe = |rate: f64| {
                let r = check_against_full_scan(legs, len, frac, rate, model, pts);
                if let Some((lifted, total)) = r {
                    let kind = if lifted == 0 {
                        0
                    } else if lifted < total {
                        1
                    } else {
                        2
                    };
                    seen[kind] += 1;
                }
                r
            };
            // Bisection on the rate between a loaded and an unloading Phase II.
            let (mut lo, mut hi) = (0.05, 3.0);
            let (Some((0, _)), Some((l, _))) = (probe(lo), probe(hi)) else {
                continue;
            };
            if l == 0 {
                continue;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                match probe(mid) {
                    Some((0, _)) => lo = mid,
                    Some((l, t)) if l < t => break,
                    Some(_) => hi = mid,
                    None => break,
                }
            }
        }
        assert!(seen.iter().all(|&k| k >= 20), "{seen:?}");
    }
}
