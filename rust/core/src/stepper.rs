//! A ring held in the kernel and stepped on demand, the [`Stepper`] (the paper's real-time
//! program): the state lives here between calls, and hits, mode starts, a moving load and
//! parameter changes arrive between steps.
//!
//! Every step is the one [`crate::simulate`](mod@crate::simulate) makes: the same
//! [`RingIntegrator`], the same `Forcing` of each excitation, the same [`FrontDetector`] fed the
//! same (time, state) pairs, and the same stability guard ([`check_step`]) whenever the ring, the
//! step or the load changes. A stepper's ring hit at rest and stepped n times is therefore
//! bit-identical to `simulate` of that hammer for n steps, however the n steps are split into calls
//! (tested below).

use crate::detector::{FrontDetector, FrontSummary};
use crate::error::{invalid, Result};
use crate::excitation::Excitation;
use crate::forcing::Forcing;
use crate::integrator::Integrator;
use crate::ring::Ring;
use crate::ring_integrator::RingIntegrator;
use crate::rolling::{MovingLoad, RoadState};
use crate::simulate::health::{check_health, displacement_bound, RING_HEALTH_EVERY};
use crate::stability::{check_step, default_dt};

self_cell::self_cell!(
    /// The ring and the [`RingIntegrator`] that borrows it (rebuilt together when the ring or the
    /// step changes).
    struct Held {
        owner: Ring,
        #[covariant]
        dependent: RingIntegrator,
    }
);

/// How a [`Stepper`] steps its ring: every field in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct StepperConfig {
    pub integrator: Integrator,
    /// Time step, s; None picks the ring's safe default (see [`default_dt`]).
    pub dt: Option<f64>,
    /// Elements whose wave-front arrival is timed after a hit; None is [0, N/4, N/2, 3N/4].
    pub sensors: Option<Vec<usize>>,
    /// The wave-front threshold as a fraction of the hit element's peak (0 < fraction < 1).
    pub front_fraction: f64,
    /// Step even above the stability limit (to watch an unstable integrator blow up).
    pub allow_unstable: bool,
}

impl Default for StepperConfig {
    fn default() -> StepperConfig {
        StepperConfig {
            integrator: Integrator::SymplecticEuler,
            dt: None,
            sensors: None,
            front_fraction: 0.05,
            allow_unstable: false,
        }
    }
}

/// An excitation that started at some step, with its own clock: t = base + (k − since)·dt, so that
/// it reads exactly k·dt from its start (as in `simulate`) until the step changes.
#[derive(Debug, Clone)]
struct Timed {
    excitation: Excitation,
    base: f64,
    since: u64,
}

impl Timed {
    fn new(excitation: Excitation, k: u64) -> Timed {
        Timed {
            excitation,
            base: 0.0,
            since: k,
        }
    }

    fn time(&self, k: u64, dt: f64) -> f64 {
        self.base + (k - self.since) as f64 * dt
    }

    /// Keep the clock running across a change of step: at old step k (step dt) it reads what it
    /// read, from new step `k_new` on.
    fn rebase(&mut self, k: u64, dt: f64, k_new: u64) {
        self.base = self.time(k, dt);
        self.since = k_new;
    }
}

/// The last hit: its excitation (a force pulse acts over its duration) and its wave-front detector.
#[derive(Debug, Clone)]
struct Hit {
    timed: Timed,
    detector: FrontDetector,
}

/// A ring whose state is kept between calls, stepped n steps at a time.
pub struct Stepper {
    held: Held,
    integrator: Integrator,
    dt: f64,
    limit: f64,
    sensors: Vec<usize>,
    front_fraction: f64,
    allow_unstable: bool,
    /// Steps made since the start or the last reset.
    k: u64,
    hit: Option<Hit>,
    load: Option<Timed>,
    /// The health bound: an upper bound of the energy in the ring since step `bound_since`, J, and
    /// the largest |x| then, m.
    energy: f64,
    x_start: f64,
    bound_since: u64,
    /// The summed force when a hit's pulse and the load act together, N.
    combined: Vec<f64>,
}

impl std::fmt::Debug for Stepper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stepper")
            .field("n", &self.ring().n())
            .field("integrator", &self.integrator)
            .field("dt", &self.dt)
            .field("k", &self.k)
            .finish_non_exhaustive()
    }
}

/// What the stability guard checks the step against: the load if one is on (a penalty contact
/// lowers the limit), else the ring alone (any excitation but a load leaves the limit as it is).
fn guard_excitation(load: Option<&Timed>, n: usize) -> Excitation {
    match load {
        Some(l) => l.excitation.clone(),
        None => Excitation::InitialState {
            x: vec![0.0; n],
            v: vec![0.0; n],
        },
    }
}

impl Stepper {
    /// A ring at rest, checked: the step positive and below the stability limit (unless allowed),
    /// the sensors on the ring, the fraction in (0, 1).
    pub fn new(ring: Ring, cfg: &StepperConfig) -> Result<Stepper> {
        let n = ring.n();
        if !(cfg.front_fraction > 0.0 && cfg.front_fraction < 1.0) {
            return invalid(format!(
                "front_fraction = {} must lie strictly between 0 and 1",
                cfg.front_fraction
            ));
        }
        let sensors = cfg
            .sensors
            .clone()
            .unwrap_or_else(|| vec![0, n / 4, n / 2, 3 * n / 4]);
        if let Some(&s) = sensors.iter().find(|&&s| s >= n) {
            return invalid(format!(
                "sensor element {s} is out of range: the ring has elements 0..{}",
                n - 1
            ));
        }
        let dt = match cfg.dt {
            Some(dt) => dt,
            None => default_dt(&ring, cfg.integrator, None),
        };
        let limit = Self::guard(&ring, cfg.integrator, dt, None, cfg.allow_unstable)?;
        let integrator = cfg.integrator;
        Ok(Stepper {
            held: Held::new(ring, |r| RingIntegrator::new(r, integrator, dt)),
            integrator,
            dt,
            limit,
            sensors,
            front_fraction: cfg.front_fraction,
            allow_unstable: cfg.allow_unstable,
            k: 0,
            hit: None,
            load: None,
            energy: 0.0,
            x_start: 0.0,
            bound_since: 0,
            combined: vec![0.0; n],
        })
    }

    /// The stability guard of `simulate`: the step checked against the ring (and the load).
    fn guard(
        ring: &Ring,
        integrator: Integrator,
        dt: f64,
        load: Option<&Timed>,
        allow_unstable: bool,
    ) -> Result<f64> {
        if !(dt.is_finite() && dt > 0.0) {
            return invalid(format!("dt = {dt} s must be positive and finite"));
        }
        check_step(
            ring,
            integrator,
            &guard_excitation(load, ring.n()),
            dt,
            allow_unstable,
        )
    }

    pub fn ring(&self) -> &Ring {
        self.held.borrow_owner()
    }

    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// The time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The integrator's stability limit for this ring (and load), s.
    pub fn stability_limit(&self) -> f64 {
        self.limit
    }

    /// Steps made since the start or the last reset.
    pub fn steps(&self) -> u64 {
        self.k
    }

    /// Time since the start or the last reset, s (k·dt while the step has not changed).
    pub fn time(&self) -> f64 {
        self.k as f64 * self.dt
    }

    /// The wave-front sensors.
    pub fn sensors(&self) -> &[usize] {
        &self.sensors
    }

    /// The displacement (m) and velocity (m/s) of every element.
    pub fn state(&self, x: &mut [f64], v: &mut [f64]) {
        let integration = self.held.borrow_dependent();
        integration.displacements(x);
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = integration.velocity(i);
        }
    }

    /// The acceleration of every element in the current state under the forces acting now, m/s².
    pub fn acceleration(&mut self, a: &mut [f64]) {
        let (dt, k) = (self.dt, self.k);
        let (hit, load) = (self.hit.as_ref().map(|h| &h.timed), self.load.as_ref());
        let combined = &mut self.combined;
        self.held.with_dependent_mut(|ring, integration| {
            let mut forcings = Forcings::new(ring, hit, load);
            let f = forcings.at(ring, integration, k, dt, combined);
            for (i, ai) in a.iter_mut().enumerate() {
                *ai = integration.acceleration(i, f);
            }
        });
    }

    /// Advance `n` steps. A state that is no longer finite, or that left what the energy put in can
    /// explain, stops the call with [`crate::error::Error::Divergence`] (the state stays as it was then: reset).
    pub fn step(&mut self, n: u64) -> Result<()> {
        let dt = self.dt;
        let check_growth = !self.allow_unstable;
        let integrator = self.integrator;
        let limit = self.limit;
        let (energy, x_start, bound_since) = (self.energy, self.x_start, self.bound_since);
        let Stepper {
            held,
            hit,
            load,
            combined,
            k,
            ..
        } = self;
        let (hit_clock, mut detector) = match hit.as_mut() {
            Some(Hit { timed, detector }) => (Some(&*timed), Some(detector)),
            None => (None, None),
        };
        held.with_dependent_mut(|ring, integration| {
            let health = |integration: &RingIntegrator<'_>, k: u64| {
                let bound = displacement_bound(ring, energy, x_start, (k - bound_since) as f64, dt);
                check_health(
                    integration,
                    k,
                    dt,
                    check_growth.then_some(bound),
                    integrator,
                    limit,
                )
            };
            let mut forcings = Forcings::new(ring, hit_clock, load.as_ref());
            for j in 0..n {
                if *k % RING_HEALTH_EVERY == 0 || j == 0 {
                    health(integration, *k)?;
                }
                let f = forcings.at(ring, integration, *k, dt, combined);
                integration.step(f);
                *k += 1;
                forcings.hold(ring, integration, *k, dt);
                if let (Some(d), Some(clock)) = (detector.as_mut(), hit_clock) {
                    d.update(clock.time(*k, dt), dt, |i| integration.displacement(i));
                }
            }
            health(integration, *k)
        })
    }

    /// Hit `element` with impulse `impulse` N·s over `duration` s (0: an ideal impulse, v += J/m
    /// now), on top of whatever moves; the wave-front detector starts again from this hit.
    pub fn hit(&mut self, element: usize, impulse: f64, duration: f64) -> Result<()> {
        let excitation = Excitation::Hammer {
            element,
            impulse,
            duration,
        };
        let (dx, dv) = self.initial_state(&excitation)?;
        let n = dx.len();
        let added = excitation.energy_bound(self.ring(), &dx, &dv);
        self.held.with_dependent_mut(|_, integration| {
            integration.constrain(|x, v| {
                for i in 0..n {
                    x[i] += dx[i];
                    v[i] += dv[i];
                }
            })
        });
        self.rebound(added);
        let k = self.k;
        let dt = self.dt;
        let (sensors, fraction) = (&self.sensors, self.front_fraction);
        let integration = self.held.borrow_dependent();
        let mut detector = FrontDetector::new(self.held.borrow_owner(), element, sensors, fraction);
        detector.update(0.0, dt, |i| integration.displacement(i));
        self.hit = Some(Hit {
            timed: Timed::new(excitation, k),
            detector,
        });
        Ok(())
    }

    /// Start from rest in the shape x_i = amplitude·cos(order·θ_i − phase) (the eigenmode of that
    /// order on a uniform ring); a hit's detector stops, a load stays on.
    pub fn start_mode(&mut self, order: usize, amplitude: f64, phase: f64) -> Result<()> {
        let excitation = Excitation::ModeShape {
            order,
            amplitude,
            phase,
        };
        let (x, v) = self.initial_state(&excitation)?;
        self.held
            .with_dependent_mut(|_, integration| integration.set_state(&x, &v));
        self.hit = None;
        self.energy = 0.0;
        self.rebound(0.0);
        self.hold_load();
        Ok(())
    }

    /// Put the road on (replacing any load): its clock starts now, so it ramps on as in `simulate`.
    /// Refused, with the load as it was, when the step is not below the limit with this load.
    pub fn set_load(&mut self, load: MovingLoad) -> Result<()> {
        let excitation = Excitation::MovingLoad(load);
        excitation.validate(self.ring())?;
        let timed = Timed::new(excitation, self.k);
        self.limit = Self::guard(
            self.ring(),
            self.integrator,
            self.dt,
            Some(&timed),
            self.allow_unstable,
        )?;
        self.load = Some(timed);
        self.rebound(0.0);
        self.hold_load();
        Ok(())
    }

    /// Take the road off (the ring then vibrates freely).
    pub fn clear_load(&mut self) {
        if self.load.take().is_some() {
            self.limit = Self::guard(self.ring(), self.integrator, self.dt, None, true)
                .expect("the ring alone was checked when it was set");
        }
    }

    /// The moving load, where its road is now and the road's total normal force on the current
    /// state (N; a penalty contact only, else NaN), if a load is on.
    pub fn load(&self) -> Option<(&MovingLoad, RoadState, f64)> {
        let l = self.load.as_ref()?;
        let load = l.excitation.moving_load()?;
        let ring = self.ring();
        let mut forcing = Forcing::new(ring, &l.excitation);
        let now = forcing.at(ring, self.held.borrow_dependent(), l.time(self.k, self.dt));
        Some((load, now.road?, now.normal_force))
    }

    /// Change the ring (same number of elements) and optionally the step, keeping the state, the
    /// hit's clock and the load. Refused, with everything as it was, when the step is not below the
    /// new stability limit (unless allowed).
    pub fn set_ring(&mut self, ring: Ring, dt: Option<f64>) -> Result<()> {
        let n = self.ring().n();
        if ring.n() != n {
            return invalid(format!(
                "the new ring has {} elements but this one has {n}: start a new stepper",
                ring.n()
            ));
        }
        let dt = dt.unwrap_or(self.dt);
        let limit = Self::guard(
            &ring,
            self.integrator,
            dt,
            self.load.as_ref(),
            self.allow_unstable,
        )?;
        let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
        self.state(&mut x, &mut v);
        let (k, old_dt) = (self.k, self.dt);
        // the step count keeps meaning time: rescaled to the new step
        let k_new = (k as f64 * old_dt / dt).round() as u64;
        for t in self
            .hit
            .iter_mut()
            .map(|h| &mut h.timed)
            .chain(self.load.iter_mut())
        {
            t.rebase(k, old_dt, k_new);
        }
        self.k = k_new;
        let integrator = self.integrator;
        self.held = Held::new(ring, |r| {
            let mut s = RingIntegrator::new(r, integrator, dt);
            s.set_state(&x, &v);
            s
        });
        self.dt = dt;
        self.limit = limit;
        self.energy = 0.0;
        self.rebound(0.0);
        Ok(())
    }

    /// Back to rest: no hit, no load, the clock at 0.
    pub fn reset(&mut self) {
        let n = self.ring().n();
        let zeros = vec![0.0; n];
        self.held
            .with_dependent_mut(|_, integration| integration.set_state(&zeros, &zeros));
        self.k = 0;
        self.hit = None;
        self.clear_load();
        self.energy = 0.0;
        self.rebound(0.0);
    }

    /// The wave front of the last hit so far: arrival times at the sensors and at the point opposite
    /// the hit (NaN where it has not come yet); None before any hit.
    pub fn front(&self) -> Option<FrontSummary> {
        self.hit.as_ref().map(|h| h.detector.finish(self.ring()))
    }

    /// The element of the last hit and the time since it, s.
    pub fn last_hit(&self) -> Option<(usize, f64)> {
        self.hit.as_ref().map(|h| {
            (
                h.timed.excitation.hit_element().expect("a hit is a hammer"),
                h.timed.time(self.k, self.dt),
            )
        })
    }

    /// The state an excitation starts from rest, checked against the ring: (x m, v m/s).
    fn initial_state(&self, excitation: &Excitation) -> Result<(Vec<f64>, Vec<f64>)> {
        excitation.validate(self.ring())?;
        let n = self.ring().n();
        let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
        excitation.initial_state(self.ring(), &mut x, &mut v);
        Ok((x, v))
    }

    /// Restart the health bound from the current state, with `added` J more to come.
    fn rebound(&mut self, added: f64) {
        let n = self.ring().n();
        let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
        self.state(&mut x, &mut v);
        let ring = self.ring();
        let now = Excitation::InitialState {
            x: x.clone(),
            v: v.clone(),
        }
        .energy_bound(ring, &x, &v);
        let load = self
            .load
            .as_ref()
            .map_or(0.0, |l| l.excitation.energy_bound(ring, &x, &v));
        // energies add as squared norms: √E ≤ √E₁ + √E₂ + ...
        self.energy = (now.sqrt() + added.sqrt() + load.sqrt()).powi(2);
        self.x_start = x.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        self.bound_since = self.k;
    }

    /// Hold a prescribed patch on the road at the current time (nothing for other loads).
    fn hold_load(&mut self) {
        let (k, dt) = (self.k, self.dt);
        let Stepper { held, load, .. } = self;
        if let Some(l) = load.as_ref() {
            held.with_dependent_mut(|ring, integration| {
                Forcing::new(ring, &l.excitation).hold(ring, integration, l.time(k, dt));
            });
        }
    }
}

/// The forcing of the last hit and of the load, each on its own clock.
struct Forcings<'e> {
    hit: Option<(Forcing<'e>, &'e Timed)>,
    load: Option<(Forcing<'e>, &'e Timed)>,
}

impl<'e> Forcings<'e> {
    fn new(ring: &Ring, hit: Option<&'e Timed>, load: Option<&'e Timed>) -> Forcings<'e> {
        let of = |t: &'e Timed| (Forcing::new(ring, &t.excitation), t);
        Forcings {
            hit: hit.map(of),
            load: load.map(of),
        }
    }

    /// The external force at step k: the hit's pulse, the load's force, or their sum.
    fn at<'s>(
        &'s mut self,
        ring: &Ring,
        integration: &RingIntegrator<'_>,
        k: u64,
        dt: f64,
        combined: &'s mut [f64],
    ) -> Option<&'s [f64]> {
        let hit = self
            .hit
            .as_mut()
            .and_then(|(f, t)| f.at(ring, integration, t.time(k, dt)).force);
        let load = self
            .load
            .as_mut()
            .and_then(|(f, t)| f.at(ring, integration, t.time(k, dt)).force);
        match (hit, load) {
            (Some(h), Some(l)) => {
                for ((c, a), b) in combined.iter_mut().zip(l).zip(h) {
                    *c = a + b;
                }
                Some(combined)
            }
            (h, l) => h.or(l),
        }
    }

    /// After a step to step k: hold a prescribed patch.
    fn hold(&self, ring: &Ring, integration: &mut RingIntegrator<'_>, k: u64, dt: f64) {
        if let Some((f, t)) = &self.load {
            f.hold(ring, integration, t.time(k, dt));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Control;
    use crate::rolling::Contact;
    use crate::simulate::{simulate, BatchOutput, RunConfig};
    use crate::{Error, Uniform};

    fn uniform() -> Ring {
        Ring::uniform(
            72,
            0.6,
            Uniform {
                mass: 0.05,
                s_f: 11724.0,
                d_f: 0.45,
                s_n: 206831.0,
                d_n: 0.03,
                s_b: 0.0,
            },
        )
        .unwrap()
    }

    /// A ring that is not uniform: one element heavier (the exact integrator goes dense).
    fn lumpy() -> Ring {
        let mut r = uniform();
        r.mass[5] *= 1.5;
        Ring::new(r.diameter, r.mass, r.s_f, r.d_f, r.s_n, r.d_n, 0.0).unwrap()
    }

    /// `simulate` of one excitation for n steps, recording every element at the start and end.
    fn reference(ring: &Ring, e: &Excitation, integrator: Integrator, n: u64) -> BatchOutput {
        let dt = default_dt(ring, integrator, None);
        let cfg = RunConfig {
            duration: n as f64 * dt,
            dt: Some(dt),
            integrator,
            sensors: Some((0..ring.n()).collect()),
            record_every: n as usize,
            ..RunConfig::default()
        };
        simulate(ring, e, &cfg, &Control::default()).unwrap()
    }

    fn stepper(ring: &Ring, integrator: Integrator) -> Stepper {
        Stepper::new(
            ring.clone(),
            &StepperConfig {
                integrator,
                sensors: Some((0..ring.n()).collect()),
                ..StepperConfig::default()
            },
        )
        .unwrap()
    }

    fn state(l: &Stepper) -> (Vec<f64>, Vec<f64>) {
        let n = l.ring().n();
        let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
        l.state(&mut x, &mut v);
        (x, v)
    }

    /// The stepper's state equals the run's last record, to the bit.
    fn assert_same_state(l: &Stepper, run: &BatchOutput) {
        let n = l.ring().n();
        let (x, v) = state(l);
        assert_eq!(x, run.displacement()[n..2 * n], "displacement");
        assert_eq!(v, run.velocity()[n..2 * n], "velocity");
    }

    /// Step in uneven chunks: the split must not matter.
    fn step_in_chunks(l: &mut Stepper, n: u64) {
        let mut left = n;
        for chunk in [1, 7, 64, 333].iter().cycle() {
            let c = left.min(*chunk);
            l.step(c).unwrap();
            left -= c;
            if left == 0 {
                break;
            }
        }
    }

    #[test]
    fn a_hit_steps_as_simulate_does_to_the_bit() {
        for ring in [uniform(), lumpy()] {
            for integrator in Integrator::ALL {
                if integrator == Integrator::Euler {
                    continue; // no stable step without more damping: below
                }
                for duration in [0.0, 2e-4] {
                    let e = Excitation::Hammer {
                        element: 3,
                        impulse: -1e-2,
                        duration,
                    };
                    let n = 1500;
                    let run = reference(&ring, &e, integrator, n);
                    let mut l = stepper(&ring, integrator);
                    l.hit(3, -1e-2, duration).unwrap();
                    step_in_chunks(&mut l, n);
                    assert_same_state(&l, &run);
                    let front = l.front().unwrap();
                    assert_eq!(front.half_delay.to_bits(), run.half_delay[0].to_bits());
                    for (a, b) in front.arrival_time.iter().zip(&run.arrival_time) {
                        assert_eq!(a.to_bits(), b.to_bits(), "{integrator:?} τ = {duration}");
                    }
                    let mut a = vec![0.0; ring.n()];
                    l.acceleration(&mut a);
                    assert_eq!(a, run.acceleration()[ring.n()..], "{integrator:?}");
                }
            }
        }
    }

    #[test]
    fn a_hit_after_a_wait_at_rest_times_the_front_from_the_hit() {
        let ring = uniform();
        let e = Excitation::Hammer {
            element: 10,
            impulse: 1e-2,
            duration: 0.0,
        };
        let run = reference(&ring, &e, Integrator::SymplecticEuler, 1200);
        let mut l = stepper(&ring, Integrator::SymplecticEuler);
        l.step(77).unwrap();
        l.hit(10, 1e-2, 0.0).unwrap();
        l.step(1200).unwrap();
        assert_same_state(&l, &run);
        assert_eq!(l.front().unwrap().half_delay, run.half_delay[0]);
        assert!(l.front().unwrap().half_delay > 0.0);
        assert_eq!(l.last_hit().unwrap().0, 10);
    }

    #[test]
    fn a_mode_start_steps_as_simulate_does() {
        let ring = uniform();
        for integrator in [Integrator::SymplecticEuler, Integrator::Exact] {
            let e = Excitation::ModeShape {
                order: 4,
                amplitude: 1e-3,
                phase: 0.3,
            };
            let run = reference(&ring, &e, integrator, 900);
            let mut l = stepper(&ring, integrator);
            l.start_mode(4, 1e-3, 0.3).unwrap();
            step_in_chunks(&mut l, 900);
            assert_same_state(&l, &run);
            assert!(l.front().is_none());
        }
    }

    #[test]
    fn a_moving_load_steps_as_simulate_does() {
        let ring = uniform();
        let contacts = [
            Contact::Prescribed,
            Contact::Penalty {
                stiffness: 1e5,
                damping: 1.0,
            },
            Contact::Force {
                force: 300.0,
                half_angle: 0.2,
            },
        ];
        for contact in contacts {
            let load = MovingLoad {
                speed: 230.0 / 3.6,
                depth: 0.005,
                start_angle: 0.4,
                load_ramp: 0.005,
                speed_ramp: 0.01,
                contact,
            };
            let e = Excitation::MovingLoad(load);
            let integrator = Integrator::SymplecticEuler;
            let mut l = stepper(&ring, integrator);
            l.set_load(load).unwrap();
            let n = 2000;
            step_in_chunks(&mut l, n);
            let run = reference(&ring, &e, integrator, n);
            assert_same_state(&l, &run);
            let (_, road, normal) = l.load().unwrap();
            assert_eq!(road.angle, run.load_angle()[1]);
            if let Contact::Penalty { .. } = contact {
                assert_eq!(normal, run.contact_force()[1]);
                assert!(normal > 0.0);
            } else {
                assert!(normal.is_nan());
            }
        }
    }

    #[test]
    fn a_hit_on_a_rolling_ring_adds_to_the_load() {
        // linear ring, force load: the response to both is the sum of the responses to each
        let ring = uniform();
        let load = MovingLoad::at_once(
            20.0,
            0.005,
            Contact::Force {
                force: 300.0,
                half_angle: 0.2,
            },
        );
        let run = |hit: bool, rolling: bool| {
            let mut l = stepper(&ring, Integrator::Exact);
            if rolling {
                l.set_load(load).unwrap();
            }
            if hit {
                l.hit(30, 1e-2, 3e-4).unwrap();
            }
            l.step(700).unwrap();
            state(&l).0
        };
        let (both, hit, roll) = (run(true, true), run(true, false), run(false, true));
        let scale = both.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..ring.n() {
            assert!(
                (both[i] - hit[i] - roll[i]).abs() < 1e-9 * scale,
                "element {i}"
            );
        }
    }

    #[test]
    fn a_ring_change_is_checked_against_the_stability_limit() {
        let ring = uniform();
        let mut l = stepper(&ring, Integrator::SymplecticEuler);
        l.hit(0, 1e-2, 0.0).unwrap();
        l.step(100).unwrap();
        let before = state(&l);
        let mut stiff = ring.clone();
        stiff.s_n.iter_mut().for_each(|s| *s *= 1000.0);
        let err = l.set_ring(stiff.clone(), None).unwrap_err();
        assert!(matches!(err, Error::UnstableStep { .. }), "{err}");
        assert_eq!(state(&l), before, "a refused change leaves the state");
        assert_eq!(l.ring(), &ring);
        l.step(10).unwrap();
        // with a smaller step it is taken; the state carries over and the clock keeps time
        let t = l.time();
        let dt = default_dt(&stiff, Integrator::SymplecticEuler, None);
        let x = state(&l).0;
        l.set_ring(stiff.clone(), Some(dt)).unwrap();
        assert_eq!(state(&l).0, x);
        assert!((l.time() - t).abs() <= dt);
        assert_eq!(l.ring(), &stiff);
        l.step(100).unwrap();
        let other = Stepper::new(
            Ring::uniform(12, 0.6, ring.as_uniform().unwrap()).unwrap(),
            &StepperConfig::default(),
        )
        .unwrap();
        assert!(l.set_ring(other.ring().clone(), None).is_err());
    }

    #[test]
    fn a_penalty_contact_lowers_the_limit_and_can_be_refused() {
        let ring = uniform();
        let mut l = stepper(&ring, Integrator::SymplecticEuler);
        let load = MovingLoad::at_once(
            20.0,
            0.005,
            Contact::Penalty {
                stiffness: 1e9,
                damping: 0.0,
            },
        );
        assert!(matches!(l.set_load(load), Err(Error::UnstableStep { .. })));
        assert!(l.load().is_none());
        l.step(10).unwrap();
    }

    #[test]
    fn a_blow_up_is_reported_and_a_reset_recovers() {
        let ring = uniform();
        let limit = crate::stability_limit(&ring, Integrator::SymplecticEuler);
        let cfg = StepperConfig {
            dt: Some(1.5 * limit),
            ..StepperConfig::default()
        };
        assert!(matches!(
            Stepper::new(ring.clone(), &cfg),
            Err(Error::UnstableStep { .. })
        ));
        let mut l = Stepper::new(
            ring.clone(),
            &StepperConfig {
                allow_unstable: true,
                ..cfg
            },
        )
        .unwrap();
        l.hit(0, 1e-2, 0.0).unwrap();
        let mut failed = None;
        for _ in 0..200 {
            if let Err(e) = l.step(100) {
                failed = Some(e);
                break;
            }
        }
        assert!(
            matches!(failed, Some(Error::Divergence { .. })),
            "{failed:?}"
        );
        l.reset();
        assert_eq!(state(&l).0, vec![0.0; 72]);
        assert_eq!(l.steps(), 0);
        l.step(100).unwrap();
    }

    #[test]
    fn bad_input_is_refused_with_the_state_kept() {
        let ring = uniform();
        let mut l = stepper(&ring, Integrator::SymplecticEuler);
        l.start_mode(2, 1e-3, 0.0).unwrap();
        let before = state(&l);
        assert!(l.hit(72, 1e-2, 0.0).is_err());
        assert!(l.hit(0, f64::NAN, 0.0).is_err());
        assert!(l.hit(0, 1e-2, -1.0).is_err());
        assert!(l.start_mode(37, 1e-3, 0.0).is_err());
        assert!(l.set_ring(ring.clone(), Some(-1.0)).is_err());
        let bad = MovingLoad::at_once(-1.0, 0.005, Contact::Prescribed);
        assert!(l.set_load(bad).is_err());
        assert_eq!(state(&l), before);
        for cfg in [
            StepperConfig {
                sensors: Some(vec![72]),
                ..StepperConfig::default()
            },
            StepperConfig {
                front_fraction: 1.0,
                ..StepperConfig::default()
            },
            StepperConfig {
                dt: Some(0.0),
                ..StepperConfig::default()
            },
        ] {
            assert!(Stepper::new(ring.clone(), &cfg).is_err(), "{cfg:?}");
        }
    }
}
