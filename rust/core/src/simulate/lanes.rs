//! The lane loop: [`LANES`] uniform rings stepped together by an explicit integrator.

use super::health::growth_bound;
use super::lane_batch::{GroupStop, LaneBatch};
use super::output::{Cadence, RingOut};
use super::plan::excitation_of;
use crate::detector::{FrontDetector, FrontSummary, LaneFrontDetector};
use crate::integrator::Integrator;
use crate::lanes::{LaneCoefficients, LaneState, Taps, LANES};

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
        let n_sens = plan.sensors.len();
        let mut records = Cadence::new(cfg.record_every);
        let mut snapshots = cfg.snapshot_every.map(Cadence::new);
        let mut force = vec![vec![0.0; n]; LANES];
        let (mut rec, mut snap) = (0usize, 0usize);
        let mut since_control = 0u64;
        // a hammer's force is over for good once it is over (t only grows): from the first step
        // without force on any lane the forces are no longer asked for
        let mut pulse_on = true;

        // what a block of fused steps keeps of each step (the sensors' rows, the detectors' while
        // they wait) and the kept rows
        let (mut tap_x, mut tap_v) = (Vec::new(), Vec::new());
        let mut kept = Vec::new();

        let mut k = 0;
        loop {
            let t = k as f64 * dt;
            let hammer = if pulse_on {
                self.hammer_forces(&index, t)
            } else {
                [None; LANES]
            };
            pulse_on = hammer.iter().any(Option::is_some);
            let recording = records.due();
            // a step without force and without a recorded acceleration is one fused pass
            let fused = hammer.iter().all(Option::is_none) && !(recording && record.acceleration);
            if !fused && (k < plan.n_steps || (recording && record.acceleration)) {
                state.evaluate(&coefficients, self.isa);
            }
            if recording {
                self.record_sensors(members, rec, &state, |l, e| {
                    let f_e = match hammer[l] {
                        Some((i, value)) if i == e => value,
                        _ => 0.0,
                    };
                    state.recorded_acceleration(&coefficients, l, e, f_e)
                });
                rec += 1;
            }
            if snapshots.as_mut().is_some_and(Cadence::due) {
                self.record_snapshot(members, snap, &state, |_| f64::NAN);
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
            if self.diverged(k, &state, m, &bound) {
                return Err(GroupStop::Diverged);
            }
            if k == plan.n_steps {
                break;
            }
            // the force is over for good and no acceleration is recorded: the steps up to the
            // next health check, snapshot or the end run back to back, what is read between them
            // kept by the pass (the states between are not checked and have no snapshot)
            let block = if pulse_on || record.acceleration {
                1
            } else {
                self.steps_to_next_check(k, snapshots.as_ref())
            };
            if block > 1 {
                let steps = block as usize;
                tap_x.clear();
                tap_v.clear();
                if record.displacement {
                    tap_x.extend_from_slice(&plan.sensors);
                }
                if record.velocity {
                    tap_v.extend_from_slice(&plan.sensors);
                }
                let n_recorded = tap_x.len();
                if let Some(d) = shared_front.as_ref().filter(|d| !d.done()) {
                    tap_x.extend(d.watched());
                }
                for d in detectors.iter().flatten().filter(|d| !d.done()) {
                    tap_x.extend(d.watched());
                }
                let taps = Taps {
                    x: &tap_x,
                    v: &tap_v,
                };
                kept.resize(steps * taps.len(), [0.0; LANES]);
                state.advance_steps(
                    &coefficients,
                    symplectic,
                    dt,
                    self.isa,
                    steps,
                    taps,
                    &mut kept,
                );
                // the states k + 1..k + block - 1 (k + block is the state itself, seen above next)
                if let Some(c) = snapshots.as_mut() {
                    c.pass_quiet(steps - 1);
                }
                let width = taps.len();
                let at = |j: u64| &kept[(j as usize - 1) * width..j as usize * width];
                for j in (1..block).filter(|_| records.due()) {
                    let kept = at(j);
                    let x = &kept[..n_recorded];
                    let v = &kept[tap_x.len()..];
                    self.record_kept(members, rec, x, v);
                    rec += 1;
                }
                // where element i's kept row is, among the detectors' (only asked while they wait)
                let watched = |i: usize| {
                    let tap = tap_x[n_recorded..].iter().position(|&e| e == i);
                    n_recorded + tap.expect("a waiting detector's elements are kept")
                };
                for j in 1..block {
                    let (t, row) = ((k + j) as f64 * dt, at(j));
                    if let Some(d) = shared_front.as_mut() {
                        d.update(t, dt, |i| &row[watched(i)]);
                    }
                    for (l, d) in detectors.iter_mut().enumerate() {
                        if let Some(d) = d {
                            d.update(t, dt, |i| row[watched(i)][l]);
                        }
                    }
                }
                for _ in 0..block {
                    self.progress(&mut since_control, m)?;
                }
                k += block;
                continue;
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
            self.progress(&mut since_control, m)?;
            k += 1;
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
