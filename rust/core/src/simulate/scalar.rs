//! The scalar loop: one ring stepped alone, the reference of the other kernels.

use super::config::RunConfig;
use super::health::{check_health, growth_bound, CONTROL_EVERY, RING_HEALTH_EVERY};
use super::output::{Cadence, RingOut};
use super::plan::Plan;
use crate::control::Control;
use crate::detector::{FrontDetector, FrontSummary};
use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::forcing::Forcing;
use crate::ring::Ring;
use crate::ring_integrator::RingIntegrator;

/// Run one ring, writing its records into `out`.
pub(super) fn run_ring(
    ring: &Ring,
    excitation: &Excitation,
    cfg: &RunConfig,
    plan: &Plan,
    limit: f64,
    out: &mut RingOut<'_>,
    control: &Control,
) -> Result<FrontSummary> {
    let n = ring.n();
    let dt = plan.dt;
    let n_sens = plan.sensors.len();
    let mut x0 = vec![0.0; n];
    let mut v0 = vec![0.0; n];
    excitation.initial_state(ring, &mut x0, &mut v0);
    let mut integration = RingIntegrator::new(ring, cfg.integrator, dt);
    integration.set_state(&x0, &v0);

    let bound = growth_bound(ring, excitation, &x0, &v0, plan);
    let record = cfg.record;
    let check_growth = !cfg.allow_unstable;

    let mut detector = excitation
        .hit_element()
        .map(|hit| FrontDetector::new(ring, hit, &plan.sensors, cfg.front_fraction));
    let mut forcing = Forcing::new(ring, excitation);
    forcing.hold(ring, &mut integration, 0.0);
    let (mut rec, mut snap) = (0usize, 0usize);
    let mut records = Cadence::new(cfg.record_every);
    let mut snapshots = cfg.snapshot_every.map(Cadence::new);
    let mut since_control = 0u64;

    for k in 0..=plan.n_steps {
        let t = k as f64 * dt;
        let now = forcing.at(ring, &integration, t);
        let f = now.force;

        if records.due() {
            let rows = |q: &'_ mut [f64], on: bool| -> std::ops::Range<usize> {
                let row = if on { rec * n_sens } else { 0 };
                row..row + if on && !q.is_empty() { n_sens } else { 0 }
            };
            let (dr, vr, ar) = (
                rows(out.displacement, record.displacement),
                rows(out.velocity, record.velocity),
                rows(out.acceleration, record.acceleration),
            );
            integration.record(
                &plan.sensors,
                f,
                &mut out.displacement[dr],
                &mut out.velocity[vr],
                &mut out.acceleration[ar],
            );
            if let Some(angle) = out.load_angle.get_mut(rec) {
                *angle = now.road.map_or(f64::NAN, |r| r.angle);
            }
            if let Some(force) = out.contact_force.get_mut(rec) {
                *force = now.normal_force;
            }
            rec += 1;
        }
        if snapshots.as_mut().is_some_and(Cadence::due) {
            integration.displacements(&mut out.snapshots[snap * n..(snap + 1) * n]);
            out.snapshot_load_angle[snap] = now.road.map_or(f64::NAN, |r| r.angle);
            snap += 1;
        }
        if let Some(d) = detector.as_mut() {
            d.update(t, dt, |i| integration.displacement(i));
        }
        if k % RING_HEALTH_EVERY == 0 || k == plan.n_steps {
            check_health(
                &integration,
                k,
                dt,
                check_growth.then_some(bound),
                cfg.integrator,
                limit,
            )?;
        }
        if k == plan.n_steps {
            break;
        }
        integration.step(f);
        forcing.hold(ring, &mut integration, (k + 1) as f64 * dt);
        since_control += 1;
        if since_control == CONTROL_EVERY {
            control.add_steps(since_control);
            since_control = 0;
            if control.is_cancelled() {
                return Err(Error::Cancelled);
            }
        }
    }
    control.add_steps(since_control);
    Ok(match detector {
        Some(d) => d.finish(ring),
        None => FrontSummary::none(n_sens),
    })
}
