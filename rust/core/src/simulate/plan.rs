//! A run checked before it starts: its sizes and step, which kernel can run it, its memory and work.

use super::config::{Kernel, Record, RunConfig};
use crate::detector::FrontDetection;
use crate::error::{invalid, Error, Result};
use crate::excitation::Excitation;
use crate::integrator::Integrator;
use crate::ring::Ring;
use crate::rolling::Contact;
use crate::stability::{check_step, default_dt};

/// Sizes and step of a checked run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub dt: f64,
    pub n_steps: u64,
    pub n_records: usize,
    pub n_snapshots: usize,
    pub sensors: Vec<usize>,
    pub n_elements: usize,
}

const MAX_STEPS: u64 = 1 << 40;

pub(super) fn plan(rings: &[Ring], excitations: &[Excitation], cfg: &RunConfig) -> Result<Plan> {
    let first = rings
        .first()
        .ok_or_else(|| Error::InvalidParameter("the batch holds no tyre".into()))?;
    let n = first.n();
    if let Some((k, r)) = rings.iter().enumerate().find(|(_, r)| r.n() != n) {
        return invalid(format!(
            "every tyre of a batch needs the same number of elements: tyre 0 has {n}, tyre {k} has {}",
            r.n()
        ));
    }
    if excitations.len() != 1 && excitations.len() != rings.len() {
        return invalid(format!(
            "give one excitation for the whole batch or one per tyre: {} excitations for {} tyres",
            excitations.len(),
            rings.len()
        ));
    }
    for (k, r) in rings.iter().enumerate() {
        excitation_of(excitations, k)
            .validate(r)
            .map_err(|e| in_batch(e, k, rings.len()))?;
    }
    if !(cfg.duration.is_finite() && cfg.duration >= 0.0) {
        return invalid(format!(
            "duration = {} s must be finite and not negative",
            cfg.duration
        ));
    }
    let dt = match cfg.dt {
        Some(dt) => {
            if !(dt.is_finite() && dt > 0.0) {
                return invalid(format!("dt = {dt} s must be positive and finite"));
            }
            dt
        }
        None => rings
            .iter()
            .enumerate()
            .map(|(k, r)| default_dt(r, cfg.integrator, Some(excitation_of(excitations, k))))
            .fold(f64::INFINITY, f64::min),
    };
    if cfg.record_every == 0 {
        return invalid("record_every must be at least 1");
    }
    if cfg.snapshot_every == Some(0) {
        return invalid("snapshot_every must be at least 1 (or None for no snapshots)");
    }
    if cfg.front_detection == FrontDetection::Continuous
        && !(cfg.kernel != Kernel::Scalar
            && modal_applies(
                rings.iter().all(|r| r.as_uniform().is_some()),
                excitations,
                cfg,
            ))
    {
        return invalid(
            "front_detection = 'continuous' locates crossings from the closed form of the modes: it \
             needs integrator 'exact' on uniform tyres without a moving load (and a kernel other \
             than 'scalar')",
        );
    }
    if !(cfg.front_fraction > 0.0 && cfg.front_fraction < 1.0) {
        return invalid(format!(
            "front_fraction = {} must lie strictly between 0 and 1",
            cfg.front_fraction
        ));
    }
    let sensors = match &cfg.sensors {
        Some(s) => s.clone(),
        None => vec![0, n / 4, n / 2, 3 * n / 4],
    };
    if sensors.is_empty() {
        return invalid("at least one sensor is needed");
    }
    if let Some(&s) = sensors.iter().find(|&&s| s >= n) {
        return invalid(format!(
            "sensor element {s} is out of range: the ring has elements 0..{}",
            n - 1
        ));
    }
    let steps = (cfg.duration / dt).round();
    if steps > MAX_STEPS as f64 {
        return invalid(format!(
            "duration/dt = {steps:.3e} steps is more than this kernel runs in one call ({MAX_STEPS})"
        ));
    }
    let n_steps = steps as u64;
    let n_records = (n_steps / cfg.record_every as u64 + 1) as usize;
    let n_snapshots = cfg
        .snapshot_every
        .map_or(0, |s| (n_steps / s as u64 + 1) as usize);
    Ok(Plan {
        dt,
        n_steps,
        n_records,
        n_snapshots,
        sensors,
        n_elements: n,
    })
}

/// The excitation of ring k: the shared one, or its own.
pub(super) fn excitation_of(excitations: &[Excitation], k: usize) -> &Excitation {
    if excitations.len() == 1 {
        &excitations[0]
    } else {
        &excitations[k]
    }
}

pub(super) fn in_batch(e: Error, k: usize, batch: usize) -> Error {
    if batch == 1 {
        return e;
    }
    match e {
        Error::InvalidParameter(m) => {
            Error::InvalidParameter(format!("tyre {k} of the batch: {m}"))
        }
        Error::UnstableStep {
            integrator,
            dt,
            limit,
            advice,
        } => Error::UnstableStep {
            integrator,
            dt,
            limit,
            advice: format!("(tyre {k} of the batch) {advice}"),
        },
        Error::Divergence { step, time, detail } => Error::Divergence {
            step,
            time,
            detail: format!("tyre {k} of the batch: {detail}"),
        },
        other => other,
    }
}

/// Bytes a batch run will allocate, from its plan: the records and snapshots, and little more.
pub fn estimate_bytes(
    plan: &Plan,
    batch: usize,
    integrator: Integrator,
    uniform: bool,
    record: Record,
) -> u128 {
    let f = 8u128;
    let per_ring = record.count() as u128 * plan.n_records as u128 * plan.sensors.len() as u128
        + plan.n_snapshots as u128 * plan.n_elements as u128
        + plan.sensors.len() as u128
        + 3;
    let n = plan.n_elements as u128;
    let working = match (integrator, uniform) {
        (Integrator::Exact, false) => 9 * n * n + 8 * n,
        (Integrator::Exact, true) => n * n + 8 * n,
        _ => 8 * n,
    } * rayon::current_num_threads() as u128;
    f * (batch as u128 * per_ring + plan.n_records as u128 + plan.n_snapshots as u128 + working)
}

/// How much work a planned run is, in element updates: N per ring and step, N² where the step is
/// a dense propagator (`exact` on a non-uniform ring). A rough measure of its time (about a
/// nanosecond each on the explicit paths), to decide whether a run is short.
pub fn work(plan: &Plan, rings: &[Ring], integrator: Integrator) -> u128 {
    let n = plan.n_elements as u128;
    let steps = plan.n_steps as u128 + 1;
    rings
        .iter()
        .map(|r| match (integrator, r.as_uniform()) {
            (Integrator::Exact, None) => n * n,
            _ => n,
        })
        .sum::<u128>()
        * steps
}

/// Check a run without running it: its plan and the stability limit of each ring.
pub fn prepare(
    rings: &[Ring],
    excitations: &[Excitation],
    cfg: &RunConfig,
) -> Result<(Plan, Vec<f64>)> {
    let plan = plan(rings, excitations, cfg)?;
    let mut limits = Vec::with_capacity(rings.len());
    for (k, r) in rings.iter().enumerate() {
        let e = excitation_of(excitations, k);
        let limit = check_step(r, cfg.integrator, e, plan.dt, cfg.allow_unstable)
            .map_err(|e| in_batch(e, k, rings.len()))?;
        limits.push(limit);
    }
    Ok((plan, limits))
}

/// Which lane loop can run this batch (explicit integrators, uniform rings: `all_uniform`): the
/// hammer's when no excitation is a moving load, the moving load's when every one is a footprint or
/// a patch.
pub(super) fn lanes_apply(
    all_uniform: bool,
    excitations: &[Excitation],
    cfg: &RunConfig,
) -> Option<LaneLoop> {
    let explicit = matches!(
        cfg.integrator,
        Integrator::Euler | Integrator::SymplecticEuler
    ) && all_uniform;
    if !explicit {
        None
    } else if excitations.iter().all(|e| e.moving_load().is_none()) {
        Some(LaneLoop::Hammer)
    } else if excitations.iter().all(moving_lanes_run) {
        Some(LaneLoop::MovingLoad)
    } else {
        None
    }
}

/// The lane loops of the explicit integrators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum LaneLoop {
    /// `lanes`: no moving load.
    Hammer,
    /// `moving_lanes`: footprints and prescribed patches.
    MovingLoad,
}

/// Whether the modal lane kernel can run a batch: `exact`, uniform rings (`all_uniform`), no
/// moving load.
pub(super) fn modal_applies(
    all_uniform: bool,
    excitations: &[Excitation],
    cfg: &RunConfig,
) -> bool {
    cfg.integrator == Integrator::Exact
        && all_uniform
        && excitations.iter().all(|e| e.moving_load().is_none())
}

/// Whether the moving-load lane loop runs this excitation: a footprint or a prescribed patch (the
/// penalty contact's force depends on every element's state and stays on the scalar path).
fn moving_lanes_run(excitation: &Excitation) -> bool {
    matches!(
        excitation.moving_load().map(|l| l.contact),
        Some(Contact::Force { .. } | Contact::Prescribed)
    )
}
