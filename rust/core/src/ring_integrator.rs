//! One interface over the integrators: advance one ring's state by one step, read elements.

use crate::exact::{DensePropagator, ModalPropagator};
use crate::integrator::Integrator;
use crate::lanes::{isa_variants, Isa};
use crate::ring::{ForceLaw, Ring};

/// How a step is computed: in element coordinates, or by a propagator of the exact solution.
enum Scheme<'a> {
    /// Euler or symplectic Euler, state in element coordinates.
    Explicit {
        symplectic: bool,
        law: ForceLaw<'a>,
        x: Vec<f64>,
        v: Vec<f64>,
        a: Vec<f64>,
        /// `a` already holds the acceleration of the current state (computed for a record), so
        /// the next step need not compute it again.
        prepared: bool,
        isa: Isa,
    },
    Modal(Box<ModalPropagator>),
    Dense(Box<DensePropagator>),
}

/// A ring being stepped by one integrator with a fixed step.
pub struct RingIntegrator<'a> {
    ring: &'a Ring,
    dt: f64,
    scheme: Scheme<'a>,
}

impl<'a> RingIntegrator<'a> {
    pub fn new(ring: &'a Ring, integrator: Integrator, dt: f64) -> RingIntegrator<'a> {
        let n = ring.n();
        let scheme = match integrator {
            Integrator::Euler | Integrator::SymplecticEuler => Scheme::Explicit {
                symplectic: integrator == Integrator::SymplecticEuler,
                law: ForceLaw::new(ring),
                x: vec![0.0; n],
                v: vec![0.0; n],
                a: vec![0.0; n],
                prepared: false,
                isa: Isa::detect(),
            },
            Integrator::Exact => match ring.as_uniform() {
                Some(u) => Scheme::Modal(Box::new(ModalPropagator::new(&u, n, dt))),
                None => Scheme::Dense(Box::new(DensePropagator::new(ring, dt))),
            },
        };
        RingIntegrator { ring, dt, scheme }
    }

    pub fn set_state(&mut self, x0: &[f64], v0: &[f64]) {
        let n = self.ring.n();
        match &mut self.scheme {
            Scheme::Explicit { x, v, prepared, .. } => {
                x.copy_from_slice(x0);
                v.copy_from_slice(v0);
                *prepared = false;
            }
            Scheme::Modal(m) => m.set_state(x0, v0),
            Scheme::Dense(d) => {
                d.z.rows_mut(0, n).copy_from_slice(x0);
                d.z.rows_mut(n, n).copy_from_slice(v0);
            }
        }
    }

    /// Advance from t_k to t_k + dt under the force f(t_k) (None: no external force).
    pub fn step(&mut self, f: Option<&[f64]>) {
        let phase = match &self.scheme {
            Scheme::Explicit { prepared: true, .. } => Phase::Update,
            _ => Phase::Both,
        };
        self.explicit(f, phase);
        match &mut self.scheme {
            Scheme::Explicit { prepared, .. } => *prepared = false,
            Scheme::Modal(m) => m.step(f),
            Scheme::Dense(d) => d.step(f),
        }
    }

    /// Run a phase of the explicit step (nothing for the exact schemes).
    fn explicit(&mut self, f: Option<&[f64]>, phase: Phase) {
        let dt = self.dt;
        if let Scheme::Explicit {
            symplectic,
            law,
            x,
            v,
            a,
            isa,
            ..
        } = &mut self.scheme
        {
            let s = Explicit {
                symplectic: *symplectic,
                law,
                ring: self.ring,
                dt,
                phase,
            };
            explicit_step(*isa, &s, x, v, f, a);
        }
    }

    /// Displacement of element i, m.
    pub fn displacement(&self, i: usize) -> f64 {
        match &self.scheme {
            Scheme::Explicit { x, .. } => x[i],
            Scheme::Modal(m) => m.element(i, &m.q),
            Scheme::Dense(d) => d.z[i],
        }
    }

    /// Velocity of element i, m/s.
    pub fn velocity(&self, i: usize) -> f64 {
        match &self.scheme {
            Scheme::Explicit { v, .. } => v[i],
            Scheme::Modal(m) => m.element(i, &m.p),
            Scheme::Dense(d) => d.z[self.ring.n() + i],
        }
    }

    /// Acceleration of element i in the current state under force f, m/s². The explicit schemes
    /// compute every element's once per state (the step that follows uses it; `f` must be the force
    /// that step gets).
    pub fn acceleration(&mut self, i: usize, f: Option<&[f64]>) -> f64 {
        if let Scheme::Explicit {
            prepared: false, ..
        } = &self.scheme
        {
            self.explicit(f, Phase::Acceleration);
            if let Scheme::Explicit { prepared, .. } = &mut self.scheme {
                *prepared = true;
            }
        }
        match &mut self.scheme {
            // + 0.0 turns a −0.0 into +0.0, as adding f_i/m_i = 0 does on every other path
            Scheme::Explicit { a, .. } => a[i] + 0.0,
            Scheme::Modal(m) => m.acceleration(i, f),
            Scheme::Dense(d) => d.acceleration(i, f),
        }
    }

    /// The sensors' displacement, velocity and acceleration (under force f) into `d`, `v` and `a`
    /// (one value per sensor; an empty slice is a quantity not recorded), with the values of
    /// [`RingIntegrator::displacement`], [`RingIntegrator::velocity`] and [`RingIntegrator::acceleration`].
    pub fn record(
        &mut self,
        sensors: &[usize],
        f: Option<&[f64]>,
        d: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
    ) {
        if !a.is_empty() && matches!(self.scheme, Scheme::Explicit { .. }) {
            // the explicit schemes compute every element's acceleration once, for the next step too
            self.acceleration(sensors[0], f);
        }
        match &mut self.scheme {
            Scheme::Explicit {
                x, v: vel, a: acc, ..
            } => {
                for (s, &e) in sensors.iter().enumerate() {
                    if let Some(d) = d.get_mut(s) {
                        *d = x[e];
                    }
                    if let Some(v) = v.get_mut(s) {
                        *v = vel[e];
                    }
                    if let Some(a) = a.get_mut(s) {
                        // + 0.0 as in `acceleration`
                        *a = acc[e] + 0.0;
                    }
                }
            }
            _ => {
                for (s, &e) in sensors.iter().enumerate() {
                    if let Some(d) = d.get_mut(s) {
                        *d = self.displacement(e);
                    }
                    if let Some(v) = v.get_mut(s) {
                        *v = self.velocity(e);
                    }
                    if let Some(a) = a.get_mut(s) {
                        *a = self.acceleration(e, f);
                    }
                }
            }
        }
    }

    /// The displacement of every element into `x`.
    pub fn displacements(&self, x: &mut [f64]) {
        match &self.scheme {
            Scheme::Explicit { x: s, .. } => x.copy_from_slice(s),
            Scheme::Modal(m) => {
                for (i, xi) in x.iter_mut().enumerate() {
                    *xi = m.element(i, &m.q);
                }
            }
            Scheme::Dense(d) => x.copy_from_slice(&d.z.as_slice()[..self.ring.n()]),
        }
    }

    /// Let `f` change the full state (x, v) of every element, e.g. to hold constrained elements.
    pub fn constrain(&mut self, f: impl FnOnce(&mut [f64], &mut [f64])) {
        let n = self.ring.n();
        match &mut self.scheme {
            Scheme::Explicit { x, v, prepared, .. } => {
                f(x, v);
                *prepared = false;
            }
            Scheme::Modal(m) => {
                let mut x = vec![0.0; n];
                let mut v = vec![0.0; n];
                m.state(&mut x, &mut v);
                f(&mut x, &mut v);
                m.set_state(&x, &v);
            }
            Scheme::Dense(d) => {
                let (x, v) = d.z.as_mut_slice().split_at_mut(n);
                f(x, v);
            }
        }
    }

    /// (largest |x_i| or an upper bound of it, whether every state value is finite).
    pub fn health(&self) -> (f64, bool) {
        match &self.scheme {
            Scheme::Explicit { x, v, .. } => scan(x, v),
            Scheme::Modal(m) => (m.displacement_norm(), m.is_finite()),
            Scheme::Dense(d) => {
                let n = self.ring.n();
                let big = d.z.rows(0, n).iter().fold(0.0f64, |m, e| m.max(e.abs()));
                (big, d.z.iter().all(|e| e.is_finite()))
            }
        }
    }
}

/// (max |x_i|, whether every x_i and v_i is finite) in one pass the compiler vectorises: eight
/// running maxima, and x·0 + v·0 summed, which is 0 exactly when everything is finite. The
/// maximum is the same number as a plain fold's wherever the state is finite.
fn scan(x: &[f64], v: &[f64]) -> (f64, bool) {
    let mut big = [0.0f64; 8];
    let mut zero = [0.0f64; 8];
    let (xc, vc) = (x.chunks_exact(8), v.chunks_exact(8));
    let (xr, vr) = (xc.remainder(), vc.remainder());
    for (xs, vs) in xc.zip(vc) {
        for l in 0..8 {
            let m = xs[l].abs();
            big[l] = if m > big[l] { m } else { big[l] };
            zero[l] += xs[l] * 0.0 + vs[l] * 0.0;
        }
    }
    let mut m = big.iter().fold(0.0f64, |a, &b| a.max(b));
    let mut z = zero.iter().sum::<f64>();
    for (xi, vi) in xr.iter().zip(vr) {
        m = m.max(xi.abs());
        z += xi * 0.0 + vi * 0.0;
    }
    (m, z == 0.0)
}

/// Which part of an explicit step to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// a = a(x, v, f), then the update.
    Both,
    /// Only a = a(x, v, f) (for a record).
    Acceleration,
    /// Only the update, with `a` already computed.
    Update,
}

/// What one explicit step needs besides the state.
struct Explicit<'s, 'a> {
    symplectic: bool,
    law: &'s ForceLaw<'a>,
    ring: &'a Ring,
    dt: f64,
    phase: Phase,
}

isa_variants! {
    /// One explicit step; compiled for the baseline target and, on x86-64, for AVX2 and AVX-512F
    /// (the compiler vectorises the loops for each).
    fn explicit_step(
        isa: Isa,
        s: &Explicit<'_, '_>,
        x: &mut [f64],
        v: &mut [f64],
        f: Option<&[f64]>,
        a: &mut [f64],
    ) {
        let dt = s.dt;
        if s.phase != Phase::Update {
            s.law.acceleration(s.ring, x, v, f, a);
        }
        if s.phase == Phase::Acceleration {
            return;
        }
        if s.symplectic {
            for ((xi, vi), ai) in x.iter_mut().zip(v.iter_mut()).zip(a.iter()) {
                *vi += dt * ai;
                *xi += dt * *vi;
            }
        } else {
            for ((xi, vi), ai) in x.iter_mut().zip(v.iter_mut()).zip(a.iter()) {
                *xi += dt * *vi;
                *vi += dt * ai;
            }
        }
    }
}
