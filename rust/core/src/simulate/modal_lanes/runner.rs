//! A modal group's run: record, detect, check, step, until nothing more is read.

use super::basis::ModalBasis;
use super::front::{LaneFront, Sampled, Watch};
use super::group::ModalGroup;
use super::kernels::{accelerations, step, synthesize};
use crate::detector::{
    summarize, tracked_elements, FrontDetection, FrontDetector, FrontSummary, LaneFrontDetector,
};
use crate::excitation::Excitation;
use crate::lanes::LANES;
use crate::simulate::health::{growth_bound, CONTROL_EVERY, GROUP_HEALTH_EVERY};
use crate::simulate::lane_batch::{GroupStop, LaneBatch};
use crate::simulate::output::{Cadence, RingOut};
use crate::simulate::plan::excitation_of;

/// Everything the groups of one batch share.
pub(in crate::simulate) struct ModalRun<'r> {
    pub(in crate::simulate) batch: LaneBatch<'r>,
    pub(in crate::simulate) basis: &'r ModalBasis,
}

impl ModalRun<'_> {
    /// Run up to [`LANES`] tyres (batch index, outputs) together.
    pub(in crate::simulate) fn run_group(
        &self,
        members: &mut [(usize, RingOut<'_>)],
    ) -> std::result::Result<Vec<FrontSummary>, GroupStop> {
        let (cfg, plan) = (self.batch.cfg, self.batch.plan);
        let m = members.len();
        let n = plan.n_elements;
        let dt = plan.dt;
        let (index, uniform) = self.batch.lanes(members);
        let ring = |l: usize| &self.batch.rings[index[l]];
        let excitation = |l: usize| excitation_of(self.batch.excitations, index[l]);
        let mut bound = [0.0; LANES];
        let (mut x0, mut v0) = (vec![0.0; n], vec![0.0; n]);
        let modal0: [(Vec<f64>, Vec<f64>); LANES] = std::array::from_fn(|l| {
            excitation(l).initial_state(ring(l), &mut x0, &mut v0);
            bound[l] = growth_bound(ring(l), excitation(l), &x0, &v0, plan);
            let (mut q, mut p) = (vec![0.0; n], vec![0.0; n]);
            self.basis.project(&x0, &mut q);
            self.basis.project(&v0, &mut p);
            (q, p)
        });
        let mut pushed: Vec<usize> = (0..LANES)
            .filter_map(|l| match excitation(l) {
                Excitation::Hammer {
                    element, duration, ..
                } if *duration > 0.0 => Some(*element),
                _ => None,
            })
            .collect();
        pushed.dedup();
        let mut group = ModalGroup::new(self.basis, &uniform, dt, &modal0, &pushed);

        // the watched elements: every member's tracked elements and hit element, once each
        let continuous = cfg.front_detection == FrontDetection::Continuous;
        let hits: [Option<usize>; LANES] = std::array::from_fn(|l| excitation(l).hit_element());
        let mut watched: Vec<usize> = Vec::new();
        for h in hits[..m].iter().flatten() {
            for e in std::iter::once(*h).chain(tracked_elements(n, *h, &plan.sensors)) {
                if !watched.contains(&e) {
                    watched.push(e);
                }
            }
        }
        let mut slot_of = vec![usize::MAX; n];
        for (i, &e) in watched.iter().enumerate() {
            slot_of[e] = i;
        }
        let mut fronts: Vec<Option<LaneFront>> = (0..m)
            .map(|l| {
                hits[l].filter(|_| continuous).map(|hit| {
                    let tracked = tracked_elements(n, hit, &plan.sensors);
                    let len = tracked.len();
                    LaneFront {
                        fraction: cfg.front_fraction,
                        hit: slot_of[hit],
                        tracked: tracked.iter().map(|&e| slot_of[e]).collect(),
                        arrival: vec![f64::NAN; len],
                        pending: len,
                        peak: 0.0,
                    }
                })
            })
            .collect();
        // FrontDetection::Steps: the detectors of the scalar path, on the same synthesised values
        let mut sampled = match hits[0] {
            _ if continuous => Sampled::None,
            Some(h) if hits.iter().all(|&x| x == Some(h)) => Sampled::Shared(
                LaneFrontDetector::new(n, h, &plan.sensors, cfg.front_fraction),
            ),
            _ => Sampled::Each(
                (0..m)
                    .map(|l| {
                        hits[l].map(|h| {
                            FrontDetector::new(ring(l), h, &plan.sensors, cfg.front_fraction)
                        })
                    })
                    .collect(),
            ),
        };
        let nw = watched.len();
        let (mut wx0, mut wv0) = (vec![[0.0; LANES]; nw], vec![[0.0; LANES]; nw]);
        let (mut wx1, mut wv1) = (vec![[0.0; LANES]; nw], vec![[0.0; LANES]; nw]);
        let n_sens = plan.sensors.len();
        let (mut sx, mut sv) = (vec![[0.0; LANES]; n_sens], vec![[0.0; LANES]; n_sens]);
        let mut sa = vec![[0.0; LANES]; n_sens];
        let record = cfg.record;
        let check_growth = !cfg.allow_unstable;
        let record_every = cfg.record_every as u64;
        let snapshot_every = cfg.snapshot_every.map(|s| s as u64);
        // the last step anything is read at, besides the detector
        let last_read = ((plan.n_records as u64).saturating_sub(1) * record_every)
            .max(snapshot_every.map_or(0, |s| (plan.n_snapshots as u64).saturating_sub(1) * s));
        let pending = |fronts: &[Option<LaneFront>], sampled: &Sampled| {
            fronts
                .iter()
                .any(|f| f.as_ref().is_some_and(|f| f.pending > 0))
                || sampled.waiting()
        };
        if nw > 0 {
            synthesize(
                self.batch.isa,
                &group,
                &watched,
                continuous,
                &mut wx1,
                &mut wv1,
            );
            for (l, f) in fronts.iter_mut().enumerate() {
                if let Some(f) = f {
                    f.start(l, &wx1);
                }
            }
            sampled.update(0.0, dt, &wx1, &slot_of);
        }
        let mut waiting = pending(&fronts, &sampled);
        let (mut rec, mut snap) = (0usize, 0usize);
        let mut since_control = 0u64;
        let mut snapshot = vec![0.0; n];
        let mut records = Cadence::new(cfg.record_every);
        let mut snapshots = cfg.snapshot_every.map(Cadence::new);

        for k in 0..=plan.n_steps {
            let t = k as f64 * dt;
            let hammer = self.batch.hammer_forces(&index, t);
            group.hold(&hammer);
            if records.due() {
                let row = rec * n_sens;
                if record.displacement || record.velocity {
                    synthesize(
                        self.batch.isa,
                        &group,
                        &plan.sensors,
                        record.velocity,
                        &mut sx,
                        &mut sv,
                    );
                }
                if record.acceleration {
                    accelerations(self.batch.isa, &group, &plan.sensors, &mut sa);
                }
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    for s in 0..n_sens {
                        if record.displacement {
                            out.displacement[row + s] = sx[s][l];
                        }
                        if record.velocity {
                            out.velocity[row + s] = sv[s][l];
                        }
                        if record.acceleration {
                            out.acceleration[row + s] = sa[s][l];
                        }
                    }
                }
                rec += 1;
            }
            if snapshots.as_mut().is_some_and(Cadence::due) {
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    group.displacements(l, &mut snapshot);
                    out.snapshots[snap * n..(snap + 1) * n].copy_from_slice(&snapshot);
                    out.snapshot_load_angle[snap] = f64::NAN;
                }
                snap += 1;
            }
            if k % GROUP_HEALTH_EVERY == 0 || k == plan.n_steps {
                let (big, finite) = group.health();
                if (0..m).any(|l| !finite[l] || (check_growth && big[l] > bound[l])) {
                    return Err(GroupStop::Diverged);
                }
            }
            if k == plan.n_steps || (!waiting && k >= last_read) {
                // nothing more is read: the rest of the run would change no output
                since_control += plan.n_steps - k;
                break;
            }
            if waiting && !continuous {
                step(self.batch.isa, &mut group, false);
                synthesize(self.batch.isa, &group, &watched, false, &mut wx1, &mut wv1);
                sampled.update((k + 1) as f64 * dt, dt, &wx1, &slot_of);
                waiting = pending(&fronts, &sampled);
            } else if waiting {
                let subs = group.substeps;
                let h = dt / subs as f64;
                for j in 0..subs {
                    step(self.batch.isa, &mut group, subs > 1);
                    std::mem::swap(&mut wx0, &mut wx1);
                    std::mem::swap(&mut wv0, &mut wv1);
                    synthesize(self.batch.isa, &group, &watched, true, &mut wx1, &mut wv1);
                    let w = Watch {
                        x0: &wx0,
                        v0: &wv0,
                        x1: &wx1,
                        v1: &wv1,
                    };
                    let t0 = t + j as f64 * h;
                    for (l, f) in fronts.iter_mut().enumerate() {
                        if let Some(f) = f.as_mut().filter(|f| f.pending > 0) {
                            f.update(&group, l, &watched, &w, t0, h);
                        }
                    }
                }
                waiting = pending(&fronts, &sampled);
            } else {
                step(self.batch.isa, &mut group, false);
            }
            since_control += 1;
            if since_control >= CONTROL_EVERY {
                self.batch.control.add_steps(since_control * m as u64);
                since_control = 0;
                if self.batch.control.is_cancelled() {
                    return Err(GroupStop::Cancelled);
                }
            }
        }
        self.batch.control.add_steps(since_control * m as u64);
        Ok(fronts
            .into_iter()
            .enumerate()
            .map(|(l, f)| {
                let summary = match (f, hits[l], &sampled) {
                    (Some(f), Some(hit), _) => {
                        Some(summarize(ring(l), hit, &plan.sensors, &f.arrival))
                    }
                    (_, Some(_), Sampled::Shared(d)) => Some(d.finish(ring(l), l)),
                    (_, Some(_), Sampled::Each(each)) => {
                        each[l].as_ref().map(|d| d.finish(ring(l)))
                    }
                    _ => None,
                };
                summary.unwrap_or_else(|| FrontSummary::none(n_sens))
            })
            .collect())
    }
}
