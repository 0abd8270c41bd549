//! The closed-form Phase I of a run that did not start: what the robot would have to do in
//! its first Phase I, for the report's gait diagram and Phase I profiles.
//!
//! A run whose static checks stop it (`leg_travel`, `initial_extension`, ...) writes no
//! samples. Its config is in `summary.json`, so the report solves the first cycle's Phase I
//! again with the library, going past exactly the failed checks (as `simulate --allow`
//! would), and keeps the rows up to the braking instant. Phase I is kinematic (the contact
//! ends follow the circle of Eq. 2 and the rear leg follows its profile), so these rows are
//! the closed form sampled; nothing of Phase II is shown. Deterministic: `report DIR`
//! rebuilds the same page.

use anyhow::{Context, Result};

use diametral::CheckKind;
use diametral::keys::Config;

use super::data::RunData;

/// Samples drawn over the Phase I.
const SAMPLES: f64 = 400.0;

/// The failed static checks that stop a run, from the summary's checks.
pub fn stopping_failures(run: &RunData) -> Vec<CheckKind> {
    run.summary
        .checks
        .iter()
        .filter(|c| !c.ok)
        .filter_map(|c| c.name.parse::<CheckKind>().ok())
        .filter(|k| k.stops_run())
        .collect()
}

/// The first Phase I of a run that did not start, as run data with the rows from the start
/// to the braking instant; `None` when the run has motion or no stopping check failed.
pub fn phase_one(run: &RunData) -> Result<Option<RunData>> {
    if run.has_motion() {
        return Ok(None);
    }
    let allowed = stopping_failures(run);
    if allowed.is_empty() {
        return Ok(None);
    }
    let config: Config = serde_json::from_value(
        run.summary
            .document
            .get("config")
            .cloned()
            .context("the summary has no `config`")?,
    )
    .context("cannot read the summary's `config`")?;
    let model = config.validate()?;
    let duration = model.phase_one.duration_s();
    let mut params = config.simulation.clone();
    params.cycles = 1;
    params.sample_rate_hz = (SAMPLES / duration).clamp(1.0, 1e6);
    let (sim, _) = diametral::run(
        &model,
        &params,
        None,
        &diametral::RunOptions { allowed },
        &mut diametral::Workspace::default(),
    )?;
    let mut trajectory = Vec::new();
    crate::tables::write_trajectory(&sim, &mut trajectory)?;
    let mut legs = Vec::new();
    crate::tables::write_legs(&sim, &mut legs)?;
    let summary = serde_json::to_vec(&run.summary.document)?;
    let mut data = RunData::from_bytes(&summary, &trajectory, &legs, None)?;
    // Up to the braking instant: its first row (the end of Phase I).
    let tr = &mut data.trajectory;
    let Some(end) = tr.event.iter().position(|e| e == "braking") else {
        return Ok(None);
    };
    let keep = end + 1;
    macro_rules! cut {
        ($($f:ident),*) => { $( tr.$f.truncate(keep); )* };
    }
    cut!(
        t,
        phase,
        cycle,
        event,
        z,
        y,
        core_angle_deg,
        theta_deg,
        beta_deg,
        r1,
        r2,
        kinetic,
        potential,
        speed
    );
    for p in &mut data.legs.protrusion {
        p.truncate(keep);
    }
    Ok(Some(data))
}
