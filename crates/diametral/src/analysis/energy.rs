//! Work and energy of every cycle: actuator work, mechanical energy at every event, impact
//! losses, the speed jump at the start of Phase I and the cost of transport.
//!
//! Mechanical energy counts the core and every leg (legs with mass M_r, inertia
//! J_r = M_r L^2/12, turning with the core and sliding per the schedule):
//!
//! E = 1/2 M_d |C-dot|^2 + 1/2 I_c psi-dot^2 + sum_k [1/2 M_r |x_k-dot|^2 + 1/2 J_r psi-dot^2]
//!   + g (M_d C_y + M_r sum_k x_k,y),
//!
//! with x_k-dot = C-dot + p_k-dot u_k + d_k psi-dot perp(u_k). The ground tips do not move
//! (no-slip) and the bearings' transverse force and couple do no work (no relative motion
//! across the axis or in rotation), so the only work on the system is the actuators'
//! F_m p-dot, leg by leg. Over Phase I, with forces that satisfy every Newton-Euler
//! equation (the rigid models), W = Delta E exactly; the table computes W by Gauss-Legendre
//! quadrature of F_m p-dot (Phase I is closed form and smooth between the profile's
//! breakpoints, so the quadrature is exact to rounding) and Delta E from the kinematics,
//! independently. The `particle` model drops the core's rotational equation (violating it by
//! delta = I_c psi-ddot - sum T_k), so its work is short by the integral of delta psi-dot:
//! for massless legs, the change of the core's spin energy 1/2 I_c psi-dot^2. Its
//! `balance_residual_j` shows that.
//!
//! Per cycle the balance is
//!
//! W_I + W_II + W_res + E_jump = (E_next - E_start) + L_braking + L_touchdown,
//!
//! where W_II is the free legs' actuator work in Phase II and W_res the work of the Phase II
//! residual couple (both zero for massless legs, see [`crate::analysis::forces`]), L the energy lost
//! at each plastic impact (the drop of E across it) and E_jump the energy the instantaneous
//! change from the impact-left speed to the profile's start speed adds.

use serde::{Deserialize, Serialize};

use crate::analysis::forces::config::ForceModel;
use crate::analysis::forces::kinematics::{Kinematics, fill_phase_one, kinematics_at};
use crate::analysis::forces::solver::{ForceSolver, LegForce};
use crate::math::vec2::Vec2;
use crate::model::Model;
use crate::model::profile::Profile;
use crate::motion::body::leg_centres;
use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::run::{Mode, Motion};
use crate::motion::transition::touchdown;

/// Kinetic, potential and total mechanical energy at one instant (core and legs) [J].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyState {
    /// Kinetic energy [J].
    pub kinetic_j: f64,
    /// Potential energy, zero at ground level [J].
    pub potential_j: f64,
    /// Sum [J].
    pub total_j: f64,
}

/// Linear momentum and angular momentum about C of core and legs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Momentum {
    /// Linear momentum [N s].
    pub linear_ns: Vec2,
    /// Angular momentum about the centre C [N m s].
    pub angular_nms: f64,
}

/// Inertia of one leg (uniform rod) about its own centre, M_r L^2 / 12 [kg m^2].
fn leg_inertia(model: &Model) -> f64 {
    let r = &model.robot;
    r.leg_mass_kg * r.leg_length_m * r.leg_length_m / 12.0
}

/// Mechanical energy of `kin` (core and legs).
pub fn mechanical_energy(model: &Model, kin: &Kinematics) -> EnergyState {
    let robot = &model.robot;
    let md = model.mass.mass_kg;
    let g = robot.gravity_mps2;
    let w = kin.spin;
    let mut kinetic = 0.5 * md * kin.velocity.norm2() + 0.5 * model.mass.inertia_kgm2 * w * w;
    let mut potential = md * g * kin.center.y;
    let mr = robot.leg_mass_kg;
    if mr > 0.0 {
        let jr = leg_inertia(model);
        for (r, v) in leg_centres(model, kin) {
            kinetic += 0.5 * mr * v.norm2() + 0.5 * jr * w * w;
            potential += mr * g * (kin.center.y + r.y);
        }
    }
    EnergyState {
        kinetic_j: kinetic,
        potential_j: potential,
        total_j: kinetic + potential,
    }
}

/// Linear momentum and angular momentum about C of `kin` (core and legs).
pub fn momentum(model: &Model, kin: &Kinematics) -> Momentum {
    let robot = &model.robot;
    let md = model.mass.mass_kg;
    let w = kin.spin;
    let mut p = kin.velocity * md;
    let mut h = model.mass.inertia_kgm2 * w;
    let mr = robot.leg_mass_kg;
    if mr > 0.0 {
        let jr = leg_inertia(model);
        for (r, v) in leg_centres(model, kin) {
            p = p + v * mr;
            h += jr * w + mr * r.cross(v);
        }
    }
    Momentum {
        linear_ns: p,
        angular_nms: h,
    }
}

/// Work and energy of one cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleEnergy {
    /// Cycle index.
    pub index: u32,
    /// Actuator work in Phase I, leg by leg (legs 1..=N), integral of F_m p-dot [J].
    pub phase1_work_by_leg_j: Vec<f64>,
    /// Their sum W_I [J].
    pub phase1_work_j: f64,
    /// Sum over legs of the positive part of the actuator power, integrated [J] (what
    /// actuators that cannot regenerate must supply; accurate to ~1e-6 relative, the
    /// integrand has kinks).
    pub phase1_positive_work_j: f64,
    /// Delta E over Phase I from the kinematics [J] (= W_I for the rigid models).
    pub phase1_energy_change_j: f64,
    /// Actuator work of the free legs in Phase II, W_II [J] (0 for massless legs).
    pub phase2_work_j: f64,
    /// Work of the Phase II residual couple, W_res [J] (0 for massless legs).
    pub phase2_residual_work_j: f64,
    /// Energy at the start of Phase I (the profile's start state).
    pub phase1_start: EnergyState,
    /// Energy at the end of Phase I, just before braking.
    pub phase1_end: EnergyState,
    /// Energy just after braking.
    pub phase2_start: EnergyState,
    /// Energy at the stall apex, if Phase II stalled.
    pub stall_apex: Option<EnergyState>,
    /// Energy at the end of Phase II: just before touchdown, or at the fall back.
    pub phase2_end: EnergyState,
    /// Energy the touchdown impact leaves.
    pub after_touchdown_impact: Option<EnergyState>,
    /// Energy at the start of the next Phase I, after the speed jump.
    pub next_phase1_start: Option<EnergyState>,
    /// Energy lost at braking, L_braking [J].
    pub braking_loss_j: f64,
    /// Energy lost at touchdown, L_touchdown [J].
    pub touchdown_loss_j: Option<f64>,
    /// Energy the speed jump adds, E_jump [J] (negative: removes).
    pub speed_jump_energy_j: Option<f64>,
    /// Magnitude of the linear impulse the jump needs (change of the total linear
    /// momentum) [N s].
    pub speed_jump_impulse_ns: Option<f64>,
    /// Magnitude of the angular impulse about C it needs [N m s].
    pub speed_jump_angular_impulse_nms: Option<f64>,
    /// Forward travel of C in the cycle [m] (the step length a when it completes).
    pub distance_m: f64,
    /// Energy the actuators put in: W_I + W_II + E_jump [J].
    pub input_j: f64,
    /// Cost of transport, input / (total weight x distance); `None` without travel.
    pub cost_of_transport: Option<f64>,
    /// (W_I + W_II + W_res + E_jump) - (Delta E + losses) [J]: zero to rounding for the
    /// rigid models; for `particle` it is minus the integral of (I_c psi-ddot - sum T) psi-dot,
    /// i.e. minus the change of the core's spin energy for massless legs.
    pub balance_residual_j: f64,
    /// Estimated absolute error of the work integrals [J] (adaptive Gauss-Legendre,
    /// relative tolerance 1e-12).
    pub quadrature_error_j: f64,
}

/// The energy table of a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyTable {
    /// Force model whose forces give the per-leg work.
    pub model: ForceModel,
    /// Total weight (M_d + N M_r) g [N].
    pub weight_n: f64,
    /// One entry per started cycle.
    pub cycles: Vec<CycleEnergy>,
    /// Sum of the cycles' actuator input [J].
    pub total_input_j: f64,
    /// Sum of the cycles' travel [m].
    pub total_distance_m: f64,
    /// Total input / (weight x total distance); `None` without travel.
    pub cost_of_transport: Option<f64>,
    /// Largest |balance_residual_j| over the cycles [J].
    pub max_abs_balance_residual_j: f64,
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the three-term recurrence).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            // p1 = P_n(z), p0 = P_{n-1}(z)
            dp = nf * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// Gauss-Legendre points per panel.
const GL_POINTS: usize = 20;
/// Initial panels per smooth piece of a phase (the energy table's; the summary's Phase I
/// work starts from one, [`cycle_input_quadrature`]).
const GL_PANELS: usize = 4;
/// Relative tolerance of the adaptive quadrature (against the integral of |integrand|).
const GL_RTOL: f64 = 1e-12;
/// Relative noise floor of one panel: the closed forms lose digits near singular
/// configurations (theta-dot near phi + theta = 90 deg, beta-dot near a stall apex), and
/// no panel can be more accurate than its integrand.
const GL_NOISE: f64 = 1e-11;
/// Most bisections of one initial panel.
const GL_MAX_DEPTH: u32 = 24;
/// Most panels refined in one integral.
const GL_MAX_PANELS: usize = 4_000;

/// The Gauss-Legendre rule of [`GL_POINTS`] points (a constant table, built once).
static GAUSS_LEGENDRE: std::sync::LazyLock<Quad> = std::sync::LazyLock::new(Quad::new);

/// Adaptive composite Gauss-Legendre quadrature of a vector integrand.
struct Quad {
    x: Vec<f64>,
    w: Vec<f64>,
}

impl Quad {
    fn new() -> Self {
        let (x, w) = gauss_legendre(GL_POINTS);
        Self { x, w }
    }

    /// Integrates f(tau, values) (writing `dim` values) over [a, b], split first at `breaks`
    /// (where the integrand is not smooth). A panel is accepted when its `controlled`
    /// leading components agree with the sum over its two halves to GL_RTOL of the
    /// integral of their absolute values; the rest (e.g. positive parts, which have kinks)
    /// ride along on the same panels. Returns the integrals and an estimate of their
    /// absolute error (the largest controlled component's, summed over panels).
    ///
    /// `energy_scale_j` floors the tolerance at GL_RTOL of the robot's energy scale (its
    /// weight times the leg length): an integral far below it (the Phase II work of
    /// near-massless legs) is accepted at that absolute accuracy instead of being refined
    /// through its own rounding noise up to the panel budget. Each smooth piece starts as
    /// `initial_panels` panels.
    #[allow(clippy::too_many_arguments)]
    fn integrate(
        &self,
        a: f64,
        b: f64,
        breaks: &[f64],
        initial_panels: usize,
        dim: usize,
        controlled: usize,
        energy_scale_j: f64,
        f: &mut impl FnMut(f64, &mut [f64]),
    ) -> (Vec<f64>, f64) {
        let mut total = vec![0.0; dim];
        let mut error = 0.0;
        if b <= a {
            return (total, error);
        }
        let mut pts = vec![a];
        pts.extend(breaks.iter().copied().filter(|&t| t > a && t < b));
        pts.push(b);
        let mut vals = vec![0.0; dim];
        let mut panel = |lo: f64, hi: f64, out: &mut [f64], abs: &mut f64| {
            out.iter_mut().for_each(|v| *v = 0.0);
            let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            for (x, w) in self.x.iter().zip(&self.w) {
                f(c + h * x, &mut vals);
                for (o, v) in out.iter_mut().zip(&vals) {
                    *o += h * w * v;
                }
                *abs += h * w * vals[..controlled].iter().map(|v| v.abs()).sum::<f64>();
            }
        };
        // Initial panels, and the scale of the integrand.
        let mut stack: Vec<(f64, f64, Vec<f64>, u32)> = Vec::new();
        let mut scale = 0.0;
        for win in pts.windows(2) {
            let h = (win[1] - win[0]) / initial_panels as f64;
            for p in 0..initial_panels {
                let (lo, hi) = (win[0] + h * p as f64, win[0] + h * (p + 1) as f64);
                let mut est = vec![0.0; dim];
                panel(lo, hi, &mut est, &mut scale);
                stack.push((lo, hi, est, 0));
            }
        }
        let tol = GL_RTOL * scale.max(energy_scale_j);
        let width = b - a;
        let (mut left, mut right) = (vec![0.0; dim], vec![0.0; dim]);
        let mut panels = 0usize;
        while let Some((lo, hi, est, depth)) = stack.pop() {
            panels += 1;
            let mid = 0.5 * (lo + hi);
            let mut local = 0.0;
            panel(lo, mid, &mut left, &mut local);
            panel(mid, hi, &mut right, &mut local);
            let err = (0..controlled)
                .map(|k| (left[k] + right[k] - est[k]).abs())
                .fold(0.0, f64::max);
            // Accept at the share of the tolerance this panel's width carries, or at the
            // rounding floor of its own sum; give up refining at the depth or panel budget.
            let accept = err <= (tol * (hi - lo) / width).max(GL_NOISE * local);
            if accept || depth >= GL_MAX_DEPTH || panels >= GL_MAX_PANELS {
                for k in 0..dim {
                    total[k] += left[k] + right[k];
                }
                error += err;
            } else {
                stack.push((lo, mid, left.clone(), depth + 1));
                stack.push((mid, hi, right.clone(), depth + 1));
            }
        }
        (total, error)
    }
}

/// Interior times where the Phase I profile's r1-ddot jumps.
fn profile_breaks(profile: &Profile, duration: f64) -> Vec<f64> {
    match *profile {
        Profile::Smooth {
            duration_s: Some(d),
            ..
        } if d > 0.0 && d < duration => vec![d],
        _ => Vec::new(),
    }
}

/// The energy table of `sim`, with the per-leg work from `force_model`'s forces.
pub fn energy_table(sim: &Motion, force_model: ForceModel) -> EnergyTable {
    let model = &sim.model;
    let robot = &model.robot;
    let n = robot.legs as usize;
    let weight = (model.mass.mass_kg + robot.leg_mass_kg * n as f64) * robot.gravity_mps2;
    let mut table = EnergyTable {
        model: force_model,
        weight_n: weight,
        ..EnergyTable::default()
    };
    if sim.spans.is_empty() {
        return table;
    }
    let quad = &*GAUSS_LEGENDRE;
    let mut kin = Kinematics::new(n);
    let mut solver = ForceSolver::new(model);
    let mut legs = vec![LegForce::default(); n];
    let p1 = &model.phase_one;
    let breaks = profile_breaks(&model.gait.profile, p1.duration_s());
    let has_leg_mass = robot.leg_mass_kg > 0.0;
    let energy_scale = weight * robot.leg_length_m;
    let mut phase1_cache: Option<(f64, f64, f64, f64)> = None;
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        let t1 = span.t1e - span.t1s;
        let t2 = span.t2e - span.t1e;
        let at = |mode: Mode, tau: f64, kin: &mut Kinematics| {
            kinematics_at(sim, mode, c, tau, kin);
            mechanical_energy(model, kin)
        };
        let e1s = at(Mode::PhaseOne, 0.0, &mut kin);
        let e1e = at(Mode::PhaseOne, t1, &mut kin);
        let e2s = at(Mode::PhaseTwo, 0.0, &mut kin);
        let e2e = at(Mode::PhaseTwo, t2, &mut kin);
        let p2_end = sim.phase_two_end(c);
        let stall_apex = match p2_end {
            PhaseTwoEnd::Stall { apex_time_s, .. } if apex_time_s.is_finite() => {
                Some(at(Mode::PhaseTwo, apex_time_s, &mut kin))
            }
            _ => None,
        };
        // Phase I actuator work, leg by leg: components 0..N per-leg power, N the
        // positive part. With massless legs every cycle's Phase I is the same motion with
        // the contact legs renamed, so the first cycle's integral is reused.
        let (work, positive, mut quad_err) = match (&phase1_cache, has_leg_mass) {
            (Some((rear_w, front_w, pos, err)), false) => {
                let mut w = vec![0.0; n];
                w[ci % (2 * n) % n] = *rear_w;
                w[(ci + 1) % (2 * n) % n] = *front_w;
                (w, *pos, *err)
            }
            _ => {
                let (v, err) = quad.integrate(
                    0.0,
                    t1,
                    &breaks,
                    GL_PANELS,
                    n + 1,
                    n,
                    energy_scale,
                    &mut |tau, out| {
                        kinematics_at(sim, Mode::PhaseOne, c, tau, &mut kin);
                        solver.solve(&kin, force_model, &mut legs);
                        for (o, l) in out.iter_mut().zip(&legs) {
                            *o = l.power_w;
                        }
                        out[n] = legs.iter().map(|l| l.power_w.max(0.0)).sum();
                    },
                );
                let w = v[..n].to_vec();
                if !has_leg_mass {
                    phase1_cache =
                        Some((w[ci % (2 * n) % n], w[(ci + 1) % (2 * n) % n], v[n], err));
                }
                (w, v[n], err)
            }
        };
        let w1: f64 = work.iter().sum();
        // Phase II: free legs' actuators and the residual couple (leg mass only).
        let (mut w2, mut wres) = (0.0, 0.0);
        if has_leg_mass && t2 > 0.0 {
            // A stall's apex is a breakpoint: beta-dot from the energy integral is noisy there.
            let apex = match p2_end {
                PhaseTwoEnd::Stall { apex_time_s, .. } if apex_time_s.is_finite() => {
                    vec![apex_time_s]
                }
                PhaseTwoEnd::Stall { .. } => Vec::new(),
                PhaseTwoEnd::Touchdown { .. } => Vec::new(),
            };
            let (v, err) = quad.integrate(
                0.0,
                t2,
                &apex,
                GL_PANELS,
                2,
                2,
                energy_scale,
                &mut |tau, out| {
                    kinematics_at(sim, Mode::PhaseTwo, c, tau, &mut kin);
                    let f = solver.solve(&kin, force_model, &mut legs);
                    out[0] = legs.iter().map(|l| l.power_w).sum::<f64>();
                    out[1] = f.residual_moment_nm * kin.spin;
                },
            );
            w2 = v[0];
            wres = v[1];
            quad_err += err;
        }
        let braking_loss = e1e.total_j - e2s.total_j;
        let mut rec = CycleEnergy {
            index: c,
            phase1_work_by_leg_j: work,
            phase1_work_j: w1,
            phase1_positive_work_j: positive,
            phase1_energy_change_j: e1e.total_j - e1s.total_j,
            phase2_work_j: w2,
            phase2_residual_work_j: wres,
            phase1_start: e1s,
            phase1_end: e1e,
            phase2_start: e2s,
            stall_apex,
            phase2_end: e2e,
            after_touchdown_impact: None,
            next_phase1_start: None,
            braking_loss_j: braking_loss,
            touchdown_loss_j: None,
            speed_jump_energy_j: None,
            speed_jump_impulse_ns: None,
            speed_jump_angular_impulse_nms: None,
            distance_m: 0.0,
            input_j: w1 + w2,
            cost_of_transport: None,
            balance_residual_j: 0.0,
            quadrature_error_j: quad_err,
        };
        let mut e_final = e2e.total_j;
        let mut losses = braking_loss;
        let mut jump = 0.0;
        if let PhaseTwoEnd::Touchdown { beta_rate, .. } = p2_end {
            // theta-dot the impact leaves: the whole robot's (leg mass) or Eq. (4)'s.
            let rate_after = match sim.leg_cycle(c).and_then(|lc| lc.touchdown) {
                Some(td) => td.rate_after,
                None => touchdown(model.gait.impact_model, p1, beta_rate, model.mass).rate_after,
            };
            let theta0 = model.geometry.theta0_rad;
            let left = p1.state_from_extension(
                model.geometry.min_extension_m,
                p1.extension_per_theta(theta0) * rate_after,
                0.0,
            );
            fill_phase_one(sim, c + 1, span.t2e, 0.0, &left, &mut kin);
            let e_left = mechanical_energy(model, &kin);
            let h_left = momentum(model, &kin);
            let start = p1.state(0.0);
            fill_phase_one(sim, c + 1, span.t2e, 0.0, &start, &mut kin);
            let e_next = mechanical_energy(model, &kin);
            let h_next = momentum(model, &kin);
            let l_td = e2e.total_j - e_left.total_j;
            jump = e_next.total_j - e_left.total_j;
            rec.after_touchdown_impact = Some(e_left);
            rec.next_phase1_start = Some(e_next);
            rec.touchdown_loss_j = Some(l_td);
            rec.speed_jump_energy_j = Some(jump);
            rec.speed_jump_impulse_ns = Some((h_next.linear_ns - h_left.linear_ns).norm());
            rec.speed_jump_angular_impulse_nms =
                Some((h_next.angular_nms - h_left.angular_nms).abs());
            rec.distance_m = model.geometry.step_length_m;
            rec.input_j += jump;
            rec.cost_of_transport = Some(rec.input_j / (weight * rec.distance_m));
            e_final = e_next.total_j;
            losses += l_td;
        }
        rec.balance_residual_j = (w1 + w2 + wres + jump) - ((e_final - e1s.total_j) + losses);
        table.total_input_j += rec.input_j;
        table.total_distance_m += rec.distance_m;
        table.max_abs_balance_residual_j = table
            .max_abs_balance_residual_j
            .max(rec.balance_residual_j.abs());
        table.cycles.push(rec);
    }
    if table.total_distance_m > 0.0 {
        table.cost_of_transport = Some(table.total_input_j / (weight * table.total_distance_m));
    }
    table
}

/// Actuator input W_I + W_II + E_jump [J] of solved cycle `c` of `sim` under `force_model`,
/// and its travel [m] (the step length if it completed, else 0), from the energy identity
/// instead of quadrature where it is exact. With a rigid model the Phase I work is the
/// change of mechanical energy, W_I = E(end) - E(start) (every Newton-Euler equation
/// holds, the contacts do not move, the bearings do no work), with or without leg mass;
/// the `particle` model drops the core's rotational equation and so, for massless legs, is
/// short by the change of the core's spin energy, W_I = Delta E - Delta(1/2 I_c psi-dot^2).
/// W_II = 0 for massless free legs; with leg mass it is the actuator work the Phase II
/// integration carries with the motion (`motion::phase_two_legs`, whose energy balance
/// closes to ~1e-10 relative): in Phase II only the free legs' actuators work, and their
/// forces follow from each free leg's axial Newton equation whatever the force model.
/// E_jump is the jump from the state the touchdown leaves (the whole robot's impact with
/// leg mass) to the profile's start. Returns `None` for the `particle` model with leg mass
/// (its shortfall has no such form: [`cycle_input_quadrature`] integrates its Phase I work).
/// The table's quadrature is the test oracle of this identity.
pub fn cycle_input_exact(
    sim: &Motion,
    c: u32,
    force_model: ForceModel,
    kin: &mut Kinematics,
) -> Option<(f64, f64)> {
    let model = &sim.model;
    let span = &sim.spans[c as usize];
    let leg_mass = model.robot.leg_mass_kg > 0.0;
    if leg_mass && (!force_model.is_rigid() || sim.leg_cycle(c).is_none()) {
        return None;
    }
    let t1 = span.t1e - span.t1s;
    kinematics_at(sim, Mode::PhaseOne, c, 0.0, kin);
    let e1s = mechanical_energy(model, kin);
    let spin_s = kin.spin;
    kinematics_at(sim, Mode::PhaseOne, c, t1, kin);
    let e1e = mechanical_energy(model, kin);
    let spin_e = kin.spin;
    let mut work = e1e.total_j - e1s.total_j;
    if !force_model.is_rigid() {
        let ic = model.mass.inertia_kgm2;
        work -= 0.5 * ic * spin_e * spin_e - 0.5 * ic * spin_s * spin_s;
    }
    Some(cycle_input_from(sim, c, work, kin))
}

/// [`cycle_input_exact`] where it has no exact form (the `particle` model with leg mass):
/// the Phase I work by quadrature, the rest (W_II, E_jump) as there. The quadrature is the
/// energy table's adaptive Gauss-Legendre rule on sum_k F_m p-dot, started from one panel per
/// smooth piece of the profile instead of the table's four (a smooth Phase I is then
/// accepted after 60 evaluations instead of 240; the same acceptance test and tolerance).
/// `solver` and `legs` are scratch for `sim`'s model.
pub fn cycle_input_quadrature(
    sim: &Motion,
    c: u32,
    force_model: ForceModel,
    kin: &mut Kinematics,
    solver: &mut ForceSolver,
    legs: &mut [LegForce],
) -> (f64, f64) {
    let model = &sim.model;
    let robot = &model.robot;
    let n = robot.legs as usize;
    let span = &sim.spans[c as usize];
    let t1 = span.t1e - span.t1s;
    let weight = (model.mass.mass_kg + robot.leg_mass_kg * n as f64) * robot.gravity_mps2;
    let breaks = profile_breaks(&model.gait.profile, model.phase_one.duration_s());
    let (v, _) = GAUSS_LEGENDRE.integrate(
        0.0,
        t1,
        &breaks,
        1,
        1,
        1,
        weight * robot.leg_length_m,
        &mut |tau, out| {
            kinematics_at(sim, Mode::PhaseOne, c, tau, kin);
            solver.solve(kin, force_model, legs);
            out[0] = legs.iter().map(|l| l.power_w).sum();
        },
    );
    cycle_input_from(sim, c, v[0], kin)
}

/// Actuator input of solved cycle `c` and its travel from its Phase I work `work` [J]:
/// plus the Phase II work the integration carries (leg mass) and the speed jump after the
/// touchdown.
fn cycle_input_from(sim: &Motion, c: u32, mut work: f64, kin: &mut Kinematics) -> (f64, f64) {
    let model = &sim.model;
    let span = &sim.spans[c as usize];
    let legs = sim.leg_cycle(c);
    if let Some(lc) = legs
        && span.t2e > span.t1e
    {
        work += lc.phase_two.work_j;
    }
    let PhaseTwoEnd::Touchdown { beta_rate, .. } = sim.phase_two_end(c) else {
        return (work, 0.0);
    };
    let p1 = &model.phase_one;
    let rate_after = match legs.and_then(|lc| lc.touchdown) {
        Some(td) => td.rate_after,
        None => touchdown(model.gait.impact_model, p1, beta_rate, model.mass).rate_after,
    };
    let left = p1.state_from_extension(
        model.geometry.min_extension_m,
        p1.extension_per_theta(model.geometry.theta0_rad) * rate_after,
        0.0,
    );
    fill_phase_one(sim, c + 1, span.t2e, 0.0, &left, kin);
    let e_left = mechanical_energy(model, kin);
    let start = p1.state(0.0);
    fill_phase_one(sim, c + 1, span.t2e, 0.0, &start, kin);
    let e_next = mechanical_energy(model, kin);
    (
        work + (e_next.total_j - e_left.total_j),
        model.geometry.step_length_m,
    )
}
