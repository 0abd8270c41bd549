//! A run's output files, parsed: `summary.json`, `trajectory.csv`, `legs.csv` and, when the
//! forces were computed, `forces.csv`. The CSV files are read by column name, not position,
//! and extra columns or JSON fields are ignored. Empty CSV fields read as NaN (no value).
//! `summary.json` is read through the typed records of [`crate::summary`].

use std::path::Path;

use anyhow::{Context, Result, bail};

/// Name of the summary file.
pub const SUMMARY_FILE: &str = "summary.json";
/// Name of the trajectory file.
pub const TRAJECTORY_FILE: &str = "trajectory.csv";
/// Name of the leg file.
pub const LEGS_FILE: &str = "legs.csv";
/// Name of the optional force file.
pub const FORCES_FILE: &str = "forces.csv";

/// Everything the report shows, read from one run's output files.
#[derive(Debug, Clone)]
pub struct RunData {
    /// `summary.json`.
    pub summary: Summary,
    /// `trajectory.csv`.
    pub trajectory: Trajectory,
    /// `legs.csv`.
    pub legs: Legs,
    /// `forces.csv`, if the run computed forces.
    pub forces: Option<Forces>,
}

impl RunData {
    /// Reads the output files of the run in `dir` (`forces.csv` is optional).
    pub fn from_dir(dir: &Path) -> Result<Self> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).with_context(|| format!("cannot read `{}`", path.display()))
        };
        let summary = read(SUMMARY_FILE)?;
        let trajectory = read(TRAJECTORY_FILE)?;
        let legs = read(LEGS_FILE)?;
        let forces_path = dir.join(FORCES_FILE);
        let forces = if forces_path.exists() {
            Some(read(FORCES_FILE)?)
        } else {
            None
        };
        Self::from_bytes(&summary, &trajectory, &legs, forces.as_deref())
            .with_context(|| format!("invalid run outputs in `{}`", dir.display()))
    }

    /// Parses the contents of the output files (what `simulate` is about to write).
    pub fn from_bytes(
        summary: &[u8],
        trajectory: &[u8],
        legs: &[u8],
        forces: Option<&[u8]>,
    ) -> Result<Self> {
        let summary = Summary::parse(summary).context("cannot parse `summary.json`")?;
        let trajectory = Trajectory::parse(trajectory).context("cannot parse `trajectory.csv`")?;
        let legs =
            Legs::parse(legs, summary.config.robot.legs).context("cannot parse `legs.csv`")?;
        if legs.rows() != trajectory.len() {
            bail!(
                "`legs.csv` has {} rows but `trajectory.csv` has {}",
                legs.rows(),
                trajectory.len()
            );
        }
        let forces = forces
            .map(|b| Forces::parse(b).context("cannot parse `forces.csv`"))
            .transpose()?;
        Ok(Self {
            summary,
            trajectory,
            legs,
            forces,
        })
    }

    /// Whether there is any motion to show (the run started and wrote samples).
    pub fn has_motion(&self) -> bool {
        !self.trajectory.is_empty()
    }
}

/// The robot parameters the drawings need (`config.robot`).
pub use crate::summary::RobotRecord as RobotParams;
/// `summary.json`, typed (see [`crate::summary::SummaryRecord`]).
pub use crate::summary::SummaryRecord as Summary;

/// A CSV file as a header and rows of text fields.
struct Table {
    headers: Vec<String>,
    rows: Vec<csv::StringRecord>,
}

impl Table {
    fn parse(bytes: &[u8]) -> Result<Self> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(bytes);
        let headers = reader
            .headers()?
            .iter()
            .map(str::to_string)
            .collect::<Vec<_>>();
        let rows = reader.records().collect::<Result<Vec<_>, _>>()?;
        Ok(Self { headers, rows })
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }

    fn require(&self, name: &str) -> Result<usize> {
        self.index(name)
            .with_context(|| format!("missing column `{name}`"))
    }

    fn floats_at(&self, col: usize) -> Result<Vec<f64>> {
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                parse_float(r.get(col).unwrap_or(""))
                    .with_context(|| format!("row {}, column `{}`", i + 2, self.headers[col]))
            })
            .collect()
    }

    fn floats(&self, name: &str) -> Result<Vec<f64>> {
        self.floats_at(self.require(name)?)
    }

    fn ints(&self, name: &str) -> Result<Vec<u32>> {
        let col = self.require(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let s = r.get(col).unwrap_or("");
                s.parse::<u32>().with_context(|| {
                    format!("row {}, column `{name}`: `{s}` is not an integer", i + 2)
                })
            })
            .collect()
    }
}

/// Parses a CSV number; empty means "no value" (NaN). Accepts `inf`, `-inf` and `NaN`.
fn parse_float(s: &str) -> Result<f64> {
    if s.is_empty() {
        return Ok(f64::NAN);
    }
    s.parse::<f64>()
        .with_context(|| format!("`{s}` is not a number"))
}

/// `trajectory.csv`: one entry per sample in every vector.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Phase, 1 or 2.
    pub phase: Vec<u32>,
    /// Cycle index, from 0.
    pub cycle: Vec<u32>,
    /// Event name, empty if none.
    pub event: Vec<String>,
    /// Forward position of C \[m\].
    pub z: Vec<f64>,
    /// Height of C \[m\].
    pub y: Vec<f64>,
    /// Direction of end 1 from C \[deg\].
    pub core_angle_deg: Vec<f64>,
    /// theta \[deg\].
    pub theta_deg: Vec<f64>,
    /// beta \[deg\].
    pub beta_deg: Vec<f64>,
    /// Rear contact protrusion r1 \[m\].
    pub r1: Vec<f64>,
    /// Front contact protrusion r2 \[m\].
    pub r2: Vec<f64>,
    /// Kinetic energy \[J\].
    pub kinetic: Vec<f64>,
    /// Potential energy \[J\].
    pub potential: Vec<f64>,
    /// Speed of C, hypot(`center_vz_mps`, `center_vy_mps`) \[m/s\] (NaN when the file has no
    /// velocity columns).
    pub speed: Vec<f64>,
}

/// A stretch of samples in one mode of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start \[s\].
    pub t0: f64,
    /// End \[s\].
    pub t1: f64,
    /// Phase, 1 or 2.
    pub phase: u32,
    /// Cycle index.
    pub cycle: u32,
}

/// An event instant (listed once even though the file repeats it at a mode change).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time \[s\].
    pub t: f64,
    /// Event name: start, braking, touchdown, stall_apex, fall_back or end.
    pub kind: String,
    /// Cycle of the first row at this instant.
    pub cycle: u32,
    /// First row of the instant.
    pub first_row: usize,
    /// Last row of the instant (the first row of the new mode at a mode change).
    pub last_row: usize,
}

impl Trajectory {
    /// Parses `trajectory.csv`.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let t = Table::parse(bytes)?;
        let event_col = t.require("event")?;
        let traj = Self {
            t: t.floats("t_s")?,
            phase: t.ints("phase")?,
            cycle: t.ints("cycle")?,
            event: t
                .rows
                .iter()
                .map(|r| r.get(event_col).unwrap_or("").to_string())
                .collect(),
            z: t.floats("center_z_m")?,
            y: t.floats("center_y_m")?,
            core_angle_deg: t.floats("core_angle_deg")?,
            theta_deg: t.floats("theta_deg")?,
            beta_deg: t.floats("beta_deg")?,
            r1: t.floats("r1_m")?,
            r2: t.floats("r2_m")?,
            kinetic: t.floats("kinetic_j")?,
            potential: t.floats("potential_j")?,
            speed: match (t.index("center_vz_mps"), t.index("center_vy_mps")) {
                (Some(a), Some(b)) => t
                    .floats_at(a)?
                    .into_iter()
                    .zip(t.floats_at(b)?)
                    .map(|(vz, vy)| vz.hypot(vy))
                    .collect(),
                _ => vec![f64::NAN; t.rows.len()],
            },
        };
        if let Some(i) = traj.t.iter().position(|x| !x.is_finite()) {
            bail!("row {}: `t_s` is not a finite number", i + 2);
        }
        if let Some(i) = traj.t.windows(2).position(|w| w[1] < w[0]) {
            bail!("row {}: `t_s` decreases", i + 3);
        }
        Ok(traj)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Time span \[s\] (0, 0 when empty).
    pub fn span(&self) -> (f64, f64) {
        match (self.t.first(), self.t.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => (0.0, 0.0),
        }
    }

    /// Total energy, kinetic plus potential \[J\].
    pub fn total_energy(&self) -> Vec<f64> {
        self.kinetic
            .iter()
            .zip(&self.potential)
            .map(|(k, p)| k + p)
            .collect()
    }

    /// The stretches of constant (phase, cycle), in time order.
    pub fn segments(&self) -> Vec<Segment> {
        let mut out: Vec<Segment> = Vec::new();
        for i in 0..self.len() {
            match out.last_mut() {
                Some(s) if s.phase == self.phase[i] && s.cycle == self.cycle[i] => {
                    s.t1 = self.t[i];
                }
                _ => out.push(Segment {
                    t0: self.t[i],
                    t1: self.t[i],
                    phase: self.phase[i],
                    cycle: self.cycle[i],
                }),
            }
        }
        out
    }

    /// Every event instant once, in time order.
    pub fn events(&self) -> Vec<Event> {
        let mut out: Vec<Event> = Vec::new();
        for i in 0..self.len() {
            let kind = &self.event[i];
            if kind.is_empty() {
                continue;
            }
            match out.last_mut() {
                Some(e) if e.t == self.t[i] && &e.kind == kind && e.last_row + 1 == i => {
                    e.last_row = i;
                }
                _ => out.push(Event {
                    t: self.t[i],
                    kind: kind.clone(),
                    cycle: self.cycle[i],
                    first_row: i,
                    last_row: i,
                }),
            }
        }
        out
    }
}

/// `legs.csv`: the protrusion of every leg's reference end at every sample.
#[derive(Debug, Clone, Default)]
pub struct Legs {
    /// `protrusion\[k\]\[i\]`: protrusion of end k+1 (the reference end of leg k+1) at sample i
    /// \[m\].
    pub protrusion: Vec<Vec<f64>>,
}

impl Legs {
    /// Parses `legs.csv` for a robot with `legs` legs.
    pub fn parse(bytes: &[u8], legs: usize) -> Result<Self> {
        let t = Table::parse(bytes)?;
        let protrusion = (1..=legs)
            .map(|k| t.floats(&format!("leg{k}_m")))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { protrusion })
    }

    /// Number of samples.
    pub fn rows(&self) -> usize {
        self.protrusion.first().map_or(0, Vec::len)
    }

    /// Protrusion of end `e` (0-based, 0..2N) at sample `i` \[m\]: end k+N protrudes
    /// (L - 2r) minus end k's protrusion.
    pub fn end_protrusion(&self, robot: &RobotParams, e: usize, i: usize) -> f64 {
        let n = robot.legs;
        if e < n {
            self.protrusion[e][i]
        } else {
            robot.leg_travel_m() - self.protrusion[e - n][i]
        }
    }
}

/// One ground contact's forces in `forces.csv`.
#[derive(Debug, Clone, Default)]
pub struct ContactForces {
    /// Contact number (1 = rear, 2 = front), as in the column names.
    pub index: usize,
    /// Tangential ground force, along +z \[N\] (NaN: no such contact).
    pub tangential: Vec<f64>,
    /// Normal ground force, along +y \[N\].
    pub normal: Vec<f64>,
    /// Friction coefficient required to hold the contact.
    pub mu_required: Vec<f64>,
    /// Signed friction ratio tangential / normal (the paper's mu in Fig. 8; NaN without the
    /// `contact{j}_mu_signed` column).
    pub mu_signed: Vec<f64>,
}

/// `forces.csv`.
#[derive(Debug, Clone, Default)]
pub struct Forces {
    /// Time \[s\].
    pub t: Vec<f64>,
    /// `(k, F)`: actuator force of leg k \[N\], for every `leg{k}_force_N` column.
    pub legs: Vec<(usize, Vec<f64>)>,
    /// Every contact with `contact{j}_*` columns.
    pub contacts: Vec<ContactForces>,
}

fn numbered(header: &str, prefix: &str, suffix: &str) -> Option<usize> {
    header
        .strip_prefix(prefix)?
        .strip_suffix(suffix)?
        .parse()
        .ok()
}

impl Forces {
    /// Parses `forces.csv`: `t_s`, then any `leg{k}_force_N` and
    /// `contact{j}_{tangential_N,normal_N,mu_required}` columns (others are ignored).
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let table = Table::parse(bytes)?;
        let mut legs = Vec::new();
        let mut contact_ids = Vec::new();
        for (col, h) in table.headers.iter().enumerate() {
            if let Some(k) = numbered(h, "leg", "_force_N") {
                legs.push((k, table.floats_at(col)?));
            }
            for suffix in ["_tangential_N", "_normal_N", "_mu_required"] {
                if let Some(j) = numbered(h, "contact", suffix)
                    && !contact_ids.contains(&j)
                {
                    contact_ids.push(j);
                }
            }
        }
        legs.sort_by_key(|(k, _)| *k);
        contact_ids.sort_unstable();
        let nan = vec![f64::NAN; table.rows.len()];
        let column = |name: String| -> Result<Vec<f64>> {
            match table.index(&name) {
                Some(col) => table.floats_at(col),
                None => Ok(nan.clone()),
            }
        };
        let contacts = contact_ids
            .into_iter()
            .map(|j| {
                Ok(ContactForces {
                    index: j,
                    tangential: column(format!("contact{j}_tangential_N"))?,
                    normal: column(format!("contact{j}_normal_N"))?,
                    mu_required: column(format!("contact{j}_mu_required"))?,
                    mu_signed: column(format!("contact{j}_mu_signed"))?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            t: table.floats("t_s")?,
            legs,
            contacts,
        })
    }
}

/// Contact ends (0-based) of a sample in `phase` of `cycle` for a robot with `ends` = 2N
/// ends: rear and front in Phase I, the pivot alone in Phase II.
pub fn contact_ends(phase: u32, cycle: u32, ends: usize) -> Vec<usize> {
    let c = cycle as usize;
    if phase == 2 {
        vec![(c + 1) % ends]
    } else {
        vec![c % ends, (c + 1) % ends]
    }
}

/// The actuator force along the contact end of contact `j` (1 rear, 2 front) at every row of
/// `forces.csv`, positive when it pushes that end outwards (against the ground): the paper's
/// F_m1 and F_m2 of Fig. 8. `legK_force_N` drives leg K's reference end K outwards, so the
/// force on end e (0-based) is `+F` of leg e + 1 for e < N and `-F` of leg e + 1 - N
/// otherwise. NaN where there is no such contact (the rear one in Phase II). `None` when the
/// rows of `forces.csv` and `trajectory.csv` differ.
pub fn contact_end_force(run: &RunData, j: usize) -> Option<Vec<f64>> {
    let f = run.forces.as_ref()?;
    let tr = &run.trajectory;
    if f.t.len() != tr.len() {
        return None;
    }
    let n = run.summary.config.robot.legs;
    let ends = 2 * n;
    let leg = |k: usize| f.legs.iter().find(|(i, _)| *i == k).map(|(_, v)| v);
    Some(
        (0..tr.len())
            .map(|i| {
                let c = tr.cycle[i] as usize;
                let end = match (tr.phase[i], j) {
                    (1, 1) => c % ends,
                    (_, 2) => (c + 1) % ends,
                    _ => return f64::NAN,
                };
                let (k, sign) = if end < n {
                    (end + 1, 1.0)
                } else {
                    (end + 1 - n, -1.0)
                };
                leg(k).map_or(f64::NAN, |v| sign * v[i])
            })
            .collect(),
    )
}

/// The time intervals `[t0, t1]` of `forces.csv` in which a force check fails at the
/// samples: a contact's normal force is negative (lift-off, hop) or its required friction
/// exceeds `mu_available`; with what fails, for the plots' shading and the animation.
pub fn force_failures(f: &Forces, mu_available: Option<f64>) -> Vec<(f64, f64, String)> {
    let n = f.t.len();
    let what = |i: usize| -> Option<String> {
        let mut out = Vec::new();
        for c in &f.contacts {
            let name = match c.index {
                1 => "rear".to_string(),
                2 => "front".to_string(),
                j => format!("contact {j}"),
            };
            let normal = c.normal[i];
            if normal < 0.0 {
                out.push(format!("{name} normal force < 0"));
            } else if let Some(mu) = mu_available
                && normal > 0.0
                && c.mu_required[i] > mu
            {
                out.push(format!("{name} needs \u{3bc} > {}", super::style::num(mu)));
            }
        }
        (!out.is_empty()).then(|| out.join(", "))
    };
    let mut spans: Vec<(f64, f64, String)> = Vec::new();
    let mut i = 0;
    while i < n {
        let Some(w) = what(i) else {
            i += 1;
            continue;
        };
        let start = i;
        while i + 1 < n && what(i + 1).as_deref() == Some(w.as_str()) {
            i += 1;
        }
        // From the first failing sample to the last; an isolated sample gets the half
        // intervals to its neighbours so that it shows.
        let mut t0 = f.t[start];
        let mut t1 = f.t[i];
        if t1 <= t0 {
            if start > 0 {
                t0 = 0.5 * (f.t[start - 1] + f.t[start]);
            }
            if i + 1 < n {
                t1 = 0.5 * (f.t[i] + f.t[i + 1]);
            }
        }
        match spans.last_mut() {
            Some(last) if last.2 == w && t0 <= last.1 => last.1 = t1,
            _ => spans.push((t0, t1, w)),
        }
        i += 1;
    }
    spans
}
