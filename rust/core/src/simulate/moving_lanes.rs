//! The moving-load lane loop: [`LANES`] uniform rings under moving loads (a force footprint or a
//! prescribed patch, docs/physics.md §6) stepped together by an explicit integrator.
//!
//! The ring's springs and dampers and the update are the hammer's lane kernel ([`LaneState`]); the
//! contact is evaluated per lane with the scalar path's own functions near the contact only
//! ([`near_contact`]), and enters the rows as f/m (a footprint) or as held elements after each step
//! (a patch). Lanes with the same load on the same radius share one evaluation of the contact. The
//! arithmetic is the scalar path's ([`run_ring`] with [`Forcing`]), so the results are bit-identical
//! to it and to any grouping or thread count.
//!
//! [`run_ring`]: super::scalar::run_ring
//! [`Forcing`]: crate::forcing::Forcing

use super::health::{growth_bound, CONTROL_EVERY, GROUP_HEALTH_EVERY};
use super::lane_batch::{GroupStop, LaneBatch};
use super::output::{Cadence, RingOut};
use super::plan::excitation_of;
use crate::detector::FrontSummary;
use crate::forcing::near_contact;
use crate::integrator::Integrator;
use crate::lanes::{LaneCoefficients, LaneState, Row, LANES};
use crate::ring::Ring;
use crate::rolling::{Contact, MovingLoad, RoadState};

/// One lane's contact at one instant: the elements it touches and what it gives them.
#[derive(Default)]
struct LaneContact {
    /// (element, force N) of a footprint, or (element, x m, v m/s) of a patch, in window order.
    touched: Vec<(usize, f64, f64)>,
    /// Whether any footprint force is not zero (the scalar path adds none otherwise).
    forced: bool,
}

/// The loads of a group and the lanes that share an evaluation.
struct Loads<'r> {
    load: [MovingLoad; LANES],
    ring: [&'r Ring; LANES],
    /// The first lane with the same load and radius (itself if none before it).
    source: [usize; LANES],
}

impl Loads<'_> {
    fn road(&self, t: f64) -> [RoadState; LANES] {
        let mut road = [self.load[0].road(self.ring[0], t); LANES];
        for l in 1..LANES {
            road[l] = if self.source[l] == l {
                self.load[l].road(self.ring[l], t)
            } else {
                road[self.source[l]]
            };
        }
        road
    }

    /// The footprint forces at the roads' positions (a lane of another contact touches nothing).
    fn footprints(&self, road: &[RoadState; LANES], contact: &mut [LaneContact; LANES]) {
        for l in 0..LANES {
            let s = self.source[l];
            if s != l {
                let (head, tail) = contact.split_at_mut(l);
                tail[0].touched.clone_from(&head[s].touched);
                tail[0].forced = head[s].forced;
                continue;
            }
            let c = &mut contact[l];
            c.touched.clear();
            c.forced = false;
            let (load, ring) = (&self.load[l], self.ring[l]);
            if let Contact::Force { force, half_angle } = load.contact {
                for i in near_contact(ring, road[l].angle, half_angle) {
                    let i = i % ring.n();
                    let f = load.footprint_force(ring, i, &road[l], force, half_angle);
                    c.forced |= f != 0.0;
                    c.touched.push((i, f, 0.0));
                }
            }
        }
    }

    /// The held elements of each lane's patch at the roads' positions (as `Forcing::hold`).
    fn patches(&self, road: &[RoadState; LANES], contact: &mut [LaneContact; LANES]) {
        for l in 0..LANES {
            let s = self.source[l];
            if s != l {
                let (head, tail) = contact.split_at_mut(l);
                tail[0].touched.clone_from(&head[s].touched);
                continue;
            }
            let c = &mut contact[l];
            c.touched.clear();
            let (load, ring, road) = (&self.load[l], self.ring[l], &road[l]);
            if load.contact != Contact::Prescribed || road.depth <= 0.0 {
                continue;
            }
            let r = ring.radius();
            let half = ((r - road.depth) / r).clamp(-1.0, 1.0).acos();
            for i in near_contact(ring, road.angle, half) {
                let i = i % ring.n();
                if let Some((x, v)) = load.prescribed(ring, i, road) {
                    c.touched.push((i, x, v));
                }
            }
        }
    }
}

/// Hold each lane's patch elements.
fn hold(state: &mut LaneState, contact: &[LaneContact; LANES]) {
    for (l, c) in contact.iter().enumerate() {
        for &(i, x, v) in &c.touched {
            state.set_element(l, i, x, v);
        }
    }
    state.wrap();
}

/// The f/m rows of the footprints: f/m where a lane is forced, −0.0 (adds nothing) where it is not.
struct ForceRows {
    rows: Vec<Row>,
    /// Each lane's value away from its footprint: +0.0 when forced (the scalar path adds f_i/m_i = 0
    /// to every element), −0.0 when not.
    zero: Row,
}

impl ForceRows {
    fn new(n: usize) -> ForceRows {
        ForceRows {
            rows: vec![[-0.0; LANES]; n],
            zero: [-0.0; LANES],
        }
    }

    /// Clear the last footprints, write these.
    fn set(
        &mut self,
        last: &[Vec<usize>; LANES],
        contact: &[LaneContact; LANES],
        mass: &Row,
    ) -> [Vec<usize>; LANES] {
        let mut written: [Vec<usize>; LANES] = Default::default();
        for (l, c) in contact.iter().enumerate() {
            let zero: f64 = if c.forced { 0.0 } else { -0.0 };
            if zero.to_bits() != self.zero[l].to_bits() {
                self.zero[l] = zero;
                self.rows.iter_mut().for_each(|r| r[l] = zero);
            } else {
                last[l].iter().for_each(|&i| self.rows[i][l] = zero);
            }
            if c.forced {
                for &(i, f, _) in &c.touched {
                    self.rows[i][l] = f / mass[l];
                    written[l].push(i);
                }
            }
        }
        written
    }
}

impl LaneBatch<'_> {
    /// Step up to [`LANES`] rings under moving loads together, doing for each what [`run_ring`]
    /// does for one (same records, health checks and progress), with the same arithmetic.
    ///
    /// [`run_ring`]: super::scalar::run_ring
    pub(super) fn run_moving_lanes(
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
        let load: [MovingLoad; LANES] = std::array::from_fn(|l| {
            *excitation(l)
                .moving_load()
                .expect("moving-load groups hold moving loads")
        });
        let source = std::array::from_fn(|l| {
            (0..l)
                .find(|&j| load[j] == load[l] && ring(j).radius() == ring(l).radius())
                .unwrap_or(l)
        });
        let loads = Loads {
            load,
            ring: std::array::from_fn(ring),
            source,
        };
        let coefficients = LaneCoefficients::new(&uniform);
        let mut state = LaneState::new(n);
        let mut bound = [0.0; LANES];
        let (x0, v0) = (vec![0.0; n], vec![0.0; n]);
        for (l, bound_l) in bound.iter_mut().enumerate() {
            // a moving load starts from rest
            *bound_l = growth_bound(ring(l), excitation(l), &x0, &v0, plan);
        }
        let symplectic = cfg.integrator == Integrator::SymplecticEuler;
        let footprint = load
            .iter()
            .any(|l| matches!(l.contact, Contact::Force { .. }));
        let patch = load.iter().any(|l| l.contact == Contact::Prescribed);
        let record = cfg.record;
        let check_growth = !cfg.allow_unstable;
        let n_sens = plan.sensors.len();
        let mut records = Cadence::new(cfg.record_every);
        let mut snapshots = cfg.snapshot_every.map(Cadence::new);
        let mut contact: [LaneContact; LANES] = Default::default();
        let mut force_rows = ForceRows::new(n);
        let mut written: [Vec<usize>; LANES] = Default::default();
        let (mut rec, mut snap) = (0usize, 0usize);
        let mut since_control = 0u64;

        let mut road = loads.road(0.0);
        if patch {
            loads.patches(&road, &mut contact);
            hold(&mut state, &contact);
        }
        for k in 0..=plan.n_steps {
            let recording = records.due();
            if k < plan.n_steps || (recording && record.acceleration) {
                state.evaluate(&coefficients, self.isa);
                if footprint {
                    loads.footprints(&road, &mut contact);
                    written = force_rows.set(&written, &contact, &coefficients.mass);
                    state.add_accelerations(&force_rows.rows);
                }
            }
            if recording {
                let row = rec * n_sens;
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    for (s, &e) in plan.sensors.iter().enumerate() {
                        if record.displacement {
                            out.displacement[row + s] = state.x(e)[l];
                        }
                        if record.velocity {
                            out.velocity[row + s] = state.v(e)[l];
                        }
                        if record.acceleration {
                            // + 0.0 as the scalar path's record
                            out.acceleration[row + s] = state.a(e)[l] + 0.0;
                        }
                    }
                    if let Some(angle) = out.load_angle.get_mut(rec) {
                        *angle = road[l].angle;
                    }
                    if let Some(force) = out.contact_force.get_mut(rec) {
                        *force = f64::NAN;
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
                    out.snapshot_load_angle[snap] = road[l].angle;
                }
                snap += 1;
            }
            if k % GROUP_HEALTH_EVERY == 0 || k == plan.n_steps {
                let (big, finite) = state.health();
                if (0..m).any(|l| !finite[l] || (check_growth && big[l] > bound[l])) {
                    return Err(GroupStop::Diverged);
                }
            }
            if k == plan.n_steps {
                break;
            }
            state.step(&coefficients, symplectic, dt, self.isa, &[None; LANES]);
            // the road at t_{k+1}: the patch held after the step, the next step's footprint
            road = loads.road((k + 1) as f64 * dt);
            if patch {
                loads.patches(&road, &mut contact);
                hold(&mut state, &contact);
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
        Ok((0..m).map(|_| FrontSummary::none(n_sens)).collect())
    }
}
