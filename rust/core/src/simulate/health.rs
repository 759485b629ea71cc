//! Whether a state is still healthy: the passive growth bound, the checks, and how often loops look.

use super::plan::Plan;
use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::integrator::Integrator;
use crate::ring::Ring;
use crate::ring_integrator::RingIntegrator;

/// A ring stepped alone (the scalar loop, a [`Stepper`](crate::stepper::Stepper)) checks its
/// health every this many steps (and at the end), so that a divergence is reported near the step
/// it happened at.
pub(crate) const RING_HEALTH_EVERY: u64 = 8;
/// A lane group (either lane kernel) checks its health every this many steps (and at the end): a
/// group that fails is rerun ring by ring, which finds the step, so it may look less often.
pub(crate) const GROUP_HEALTH_EVERY: u64 = 64;
/// Every loop of a batch reports its progress and looks for a cancellation every this many steps.
pub(crate) const CONTROL_EVERY: u64 = 1024;
/// Slack over the physical bound of the displacement before a run is called diverged: numerical
/// integrators inside their limit stay within a modest factor of it; a blow-up passes it fast.
pub(crate) const BOUND_SLACK: f64 = 1e6;

/// The largest displacement a passive ring can reach from this excitation, with slack, m.
pub(crate) fn growth_bound(
    ring: &Ring,
    excitation: &Excitation,
    x0: &[f64],
    v0: &[f64],
    plan: &Plan,
) -> f64 {
    let energy = excitation.energy_bound(ring, x0, v0);
    let x_start = x0.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    displacement_bound(ring, energy, x_start, plan.n_steps as f64, plan.dt)
}

/// The largest displacement a passive ring reaches from `energy` J and a start at most `x_start` m
/// from rest within `steps` steps of `dt` s, with [`BOUND_SLACK`], m.
pub(crate) fn displacement_bound(
    ring: &Ring,
    energy: f64,
    x_start: f64,
    steps: f64,
    dt: f64,
) -> f64 {
    let m_min = ring.mass.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let v_max = (2.0 * energy / m_min).sqrt();
    BOUND_SLACK * (x_start + v_max * steps * dt)
}

/// The state's health at step `k`: [`Error::Divergence`] when it is not finite or (given a bound)
/// beyond it, naming the step, the time, the integrator and its stability limit.
pub(crate) fn check_health(
    integration: &RingIntegrator<'_>,
    k: u64,
    dt: f64,
    bound: Option<f64>,
    integrator: Integrator,
    limit: f64,
) -> Result<()> {
    let (big, finite) = integration.health();
    if finite && !bound.is_some_and(|b| big > b) {
        return Ok(());
    }
    let what = if finite {
        format!(
            "|x| reached {big:.3e} m, beyond anything this excitation can cause ({:.3e} m)",
            bound.unwrap_or(f64::NAN) / BOUND_SLACK
        )
    } else {
        "the state is no longer finite".to_string()
    };
    Err(Error::Divergence {
        step: k,
        time: k as f64 * dt,
        detail: format!(
            "{what}; {} with dt = {dt:.3e} s (stability limit for this tyre: {})",
            integrator.name(),
            describe_limit(limit)
        ),
    })
}

fn describe_limit(limit: f64) -> String {
    if limit.is_infinite() {
        "none".into()
    } else if limit == 0.0 {
        "no stable step".into()
    } else {
        format!("dt < {limit:.3e} s")
    }
}
