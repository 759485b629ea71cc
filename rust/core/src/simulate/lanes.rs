//! The lane loop: [`LANES`] uniform rings stepped together by an explicit integrator.

use super::health::{growth_bound, CONTROL_EVERY, GROUP_HEALTH_EVERY};
use super::lane_batch::{GroupStop, LaneBatch};
use super::output::{Cadence, RingOut};
use super::plan::excitation_of;
use crate::detector::{FrontDetector, FrontSummary, LaneFrontDetector};
use crate::integrator::Integrator;
use crate::lanes::{LaneCoefficients, LaneState, LANES};

impl LaneBatch<'_> {
    /// Step up to [`LANES`] rings together, doing for each what [`run_ring`] does for one (same
    /// records, detector, health checks and progress), with the same arithmetic.
    ///
    /// [`run_ring`]: super::scalar::run_ring
    pub(super) fn run_lanes(
        &self,
        members: &mut [(usize, RingOut<'_>)],
    ) -> std::result::Result<Vec<FrontSummary>, GroupStop> {
        let (cfg, plan) = (self.cfg, self.plan);
        let m = members.len();
        let n = plan.n_elements;
        let dt = plan.dt;
        let (index, uniform) = self.lanes(members);
        let ring = |l: usize| &self.rings[index[l]];
        let excitation = |l: usize| excitation_of(self.excitations, index[l]);
        let coefficients = LaneCoefficients::new(&uniform);
        let mut state = LaneState::new(n);
        let mut bound = [0.0; LANES];
        let mut detectors: Vec<Option<FrontDetector>> = Vec::with_capacity(m);
        let (mut x0, mut v0) = (vec![0.0; n], vec![0.0; n]);
        for (l, bound_l) in bound.iter_mut().enumerate() {
            excitation(l).initial_state(ring(l), &mut x0, &mut v0);
            state.set_lane(l, &x0, &v0);
            *bound_l = growth_bound(ring(l), excitation(l), &x0, &v0, plan);
            if l < m {
                detectors.push(excitation(l).hit_element().map(|hit| {
                    FrontDetector::new(ring(l), hit, &plan.sensors, cfg.front_fraction)
                }));
            }
        }
        state.wrap();
        // rings that share the hit element (all of them, spare lanes too) share one detector on rows
        let hits: [Option<usize>; LANES] = std::array::from_fn(|l| excitation(l).hit_element());
        let mut shared_front = match hits[0] {
            Some(h) if hits.iter().all(|&x| x == Some(h)) => {
                detectors.clear();
                Some(LaneFrontDetector::new(
                    n,
                    h,
                    &plan.sensors,
                    cfg.front_fraction,
                ))
            }
            _ => None,
        };
        let symplectic = cfg.integrator == Integrator::SymplecticEuler;
        let record = cfg.record;
        let check_growth = !cfg.allow_unstable;
        let n_sens = plan.sensors.len();
        let mut records = Cadence::new(cfg.record_every);
        let mut snapshots = cfg.snapshot_every.map(Cadence::new);
        let mut force = vec![vec![0.0; n]; LANES];
        let (mut rec, mut snap) = (0usize, 0usize);
        let mut since_control = 0u64;

        for k in 0..=plan.n_steps {
            let t = k as f64 * dt;
            let hammer = self.hammer_forces(&index, t);
            let recording = records.due();
            // a step without force and without a recorded acceleration is one fused pass
            let fused = hammer.iter().all(Option::is_none) && !(recording && record.acceleration);
            if !fused && (k < plan.n_steps || (recording && record.acceleration)) {
                state.evaluate(&coefficients, self.isa);
            }
            if recording {
                let row = rec * n_sens;
                // a sensor's row is read once and spread over the members (a tenth of the batch's
                // time went to this loop when it read the row again for each member)
                for (s, &e) in plan.sensors.iter().enumerate() {
                    if record.displacement {
                        let x = state.x(e);
                        for (l, (_, out)) in members.iter_mut().enumerate() {
                            out.displacement[row + s] = x[l];
                        }
                    }
                    if record.velocity {
                        let v = state.v(e);
                        for (l, (_, out)) in members.iter_mut().enumerate() {
                            out.velocity[row + s] = v[l];
                        }
                    }
                }
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    for (s, &e) in plan.sensors.iter().enumerate() {
                        if record.acceleration {
                            let f_e = match hammer[l] {
                                Some((i, value)) if i == e => value,
                                _ => 0.0,
                            };
                            out.acceleration[row + s] =
                                state.recorded_acceleration(&coefficients, l, e, f_e);
                        }
                    }
                }
                rec += 1;
            }
            if snapshots.as_mut().is_some_and(Cadence::due) {
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    for (i, s) in out.snapshots[snap * n..(snap + 1) * n]
                        .iter_mut()
                        .enumerate()
                    {
                        *s = state.x(i)[l];
                    }
                    out.snapshot_load_angle[snap] = f64::NAN;
                }
                snap += 1;
            }
            if let Some(d) = shared_front.as_mut() {
                d.update(t, dt, |i| state.x(i));
            }
            for (l, d) in detectors.iter_mut().enumerate() {
                if let Some(d) = d {
                    d.update(t, dt, |i| state.x(i)[l]);
                }
            }
            // a lane that goes wrong is rerun alone, which finds the step it went wrong at: the
            // group need not look as often
            if k % GROUP_HEALTH_EVERY == 0 || k == plan.n_steps {
                let (big, finite) = state.health();
                if (0..m).any(|l| !finite[l] || (check_growth && big[l] > bound[l])) {
                    return Err(GroupStop::Diverged);
                }
            }
            if k == plan.n_steps {
                break;
            }
            if fused {
                state.advance(&coefficients, symplectic, dt, self.isa);
            } else {
                for (l, h) in hammer.iter().enumerate() {
                    if let Some((i, value)) = *h {
                        force[l][i] = value;
                    }
                }
                let forces: [Option<&[f64]>; LANES] =
                    std::array::from_fn(|l| hammer[l].map(|_| force[l].as_slice()));
                state.step(&coefficients, symplectic, dt, self.isa, &forces);
                for (l, h) in hammer.iter().enumerate() {
                    if let Some((i, _)) = *h {
                        force[l][i] = 0.0;
                    }
                }
            }
            since_control += 1;
            if since_control == CONTROL_EVERY {
                self.control.add_steps(since_control * m as u64);
                since_control = 0;
                if self.control.is_cancelled() {
                    return Err(GroupStop::Cancelled);
                }
            }
        }
        self.control.add_steps(since_control * m as u64);
        if let Some(d) = shared_front {
            return Ok((0..m).map(|l| d.finish(ring(l), l)).collect());
        }
        Ok(detectors
            .into_iter()
            .enumerate()
            .map(|(l, d)| match d {
                Some(d) => d.finish(ring(l)),
                None => FrontSummary::none(n_sens),
            })
            .collect())
    }
}
