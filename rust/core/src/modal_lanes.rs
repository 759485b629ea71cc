//! The `exact` integrator on a batch of uniform rings, [`LANES`] tyres at a time (docs/physics.md §4).
//!
//! Each tyre is carried in its modal coordinates, the real Fourier basis x = Q q of
//! [`crate::modal::fourier_basis`]. Column c of every tyre of a group is one row `[f64; LANES]`, and
//! a step is the closed-form 2×2 damped-oscillator map of each column with the force held over the
//! step (zero-order hold): the arithmetic of [`crate::exact::ModalPropagator`], operation by
//! operation, on eight tyres at once. Columns that nothing excites (no initial state and no force
//! projecting on them, such as the sine columns of a hammer on element 0) stay exactly zero and are
//! skipped. Element values are synthesised from the modes only where they are read: the sensors at
//! record steps, and, while the wave-front detector still waits, its tracked elements and the hit
//! element. Once the detector is done and nothing more is recorded, the run stops stepping.
//!
//! The detector (docs/physics.md §5) is evaluated in continuous time. Between two steps every
//! watched element follows the cubic Hermite interpolant of its exact x and v at both ends, which
//! screens the step for a new peak of the hit element and for a threshold crossing; where one may
//! be, the closed-form response inside the step (the oscillator maps at a sub-step time) places it
//! with a Newton step. So `exact` can step as coarsely as the records allow: where the step is
//! longer than 1/ω_max, the detector's screening runs on sub-steps of at most 1/ω_max while it
//! waits, the held force unchanged over the whole step.
//!
//! Groups are fixed by batch order and each is run by one thread: results do not depend on the
//! number of threads. No fused multiply-add anywhere: every instruction set gives the same bits.

// columns and lanes index several arrays at once: a range reads better than zipped iterators
#![allow(clippy::needless_range_loop)]

use crate::detector::{
    summarize, tracked_elements, FrontDetection, FrontDetector, FrontSummary, LaneFrontDetector,
};
use crate::exact::{oscillator_phi, oscillator_step};
use crate::excitation::Excitation;
use crate::integrator::Integrator;
use crate::lanes::{isa_variants, Row, Vector, LANES};
use crate::modal::{fourier_basis, order_sin2, uniform_order_at};
use crate::ring::{Ring, Uniform};
use crate::simulate::{excitation_of, LaneBatch, RingOut, RunConfig};
use nalgebra::{DMatrix, DVector};

/// The detector's screening needs ω_max·h at most this over each (sub-)step.
const DETECT_OMEGA_H: f64 = 1.0;
/// A step is examined closely when its interpolant comes within this share of the threshold (the
/// cubic's error is below 0.3 % of the signal at ω·h = 1, so nothing the closed form would find
/// above the threshold escapes).
const SCREEN_MARGIN: f64 = 0.02;
const CONTROL_EVERY: u64 = 1024;
/// The series of [`series_c`] and [`series_s`] reach rounding for |u| up to this ((ω_d τ)² ≤ 2.6) ...
const SERIES_U: f64 = 2.6;
/// ... and that of [`series_exp`] for σ τ up to this.
const SERIES_Z: f64 = 0.5;

/// Σ_{k < terms} coef(k) (−u)^k on eight values, by Horner's rule from the last term.
fn alternating_series(u: &[f64; 8], terms: usize, coef: impl Fn(usize) -> f64) -> [f64; 8] {
    std::array::from_fn(|c| (0..terms).rev().fold(0.0, |acc, k| acc * -u[c] + coef(k)))
}

/// cos √u = Σ (−u)^k/(2k)! on eight values (12 terms: below 1e-16 for |u| ≤ 2.6; u < 0 gives
/// cosh, the overdamped case).
fn series_c(u: &[f64; 8]) -> [f64; 8] {
    alternating_series(u, 12, |k| INV_FACT[2 * k])
}

/// sin √u / √u = Σ (−u)^k/(2k+1)! on eight values (as [`series_c`]).
fn series_s(u: &[f64; 8]) -> [f64; 8] {
    alternating_series(u, 12, |k| INV_FACT[2 * k + 1])
}

/// e^{−z} = Σ (−z)^k/k! on eight values (17 terms: below 1e-16 for 0 ≤ z ≤ 0.5).
fn series_exp(z: &[f64; 8]) -> [f64; 8] {
    alternating_series(z, 17, |k| INV_FACT[k])
}

/// 1/k! for k = 0..24.
const INV_FACT: [f64; 25] = {
    let mut f = [1.0; 25];
    let mut k = 1;
    while k < 25 {
        f[k] = f[k - 1] / k as f64;
        k += 1;
    }
    f
};
const HEALTH_EVERY: u64 = 64;

/// The real Fourier basis of rings of N elements, shared by every group of a batch.
#[derive(Debug, Clone)]
pub struct ModalBasis {
    n: usize,
    matrix: DMatrix<f64>,
    orders: Vec<usize>,
    /// sin²(πk/N) of the order of each column.
    sin2: Vec<f64>,
}

impl ModalBasis {
    pub fn new(n: usize) -> ModalBasis {
        let (matrix, orders) = fourier_basis(n);
        let sin2 = orders.iter().map(|&k| order_sin2(n, k)).collect();
        ModalBasis {
            n,
            matrix,
            orders,
            sin2,
        }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Qᵀ x with the arithmetic of [`crate::exact::ModalPropagator::set_state`]; a vector with a
    /// single non-zero entry (a hammer's velocity) directly as that entry times the basis row.
    fn project(&self, x: &[f64], out: &mut [f64]) {
        let mut nonzero = x.iter().enumerate().filter(|(_, v)| **v != 0.0);
        match (nonzero.next(), nonzero.next()) {
            (None, _) => out.iter_mut().for_each(|o| *o = 0.0),
            (Some((j, &xj)), None) => {
                for (c, o) in out.iter_mut().enumerate() {
                    *o = self.matrix[(j, c)] * xj;
                }
            }
            _ => {
                let t = self.matrix.tr_mul(&DVector::from_column_slice(x));
                out.copy_from_slice(t.as_slice());
            }
        }
    }
}

/// Why a group of a lane kernel stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupStop {
    Cancelled,
    /// A state stopped being finite or grew past the passive bound: each ring of the group is rerun
    /// alone, for the error the scalar path reports.
    Diverged,
}

/// Whether this kernel can run a batch: `exact`, uniform rings, no moving load.
pub fn applies(rings: &[Ring], excitations: &[Excitation], cfg: &RunConfig) -> bool {
    cfg.integrator == Integrator::Exact
        && rings.iter().all(|r| r.as_uniform().is_some())
        && excitations.iter().all(|e| e.moving_load().is_none())
}

/// Eight tyres in modal coordinates: the propagators of each active column and the state.
struct ModalGroup {
    /// Active columns, ascending.
    active: Vec<usize>,
    /// Q restricted to the active columns, row-major: `compact[e * na + j] = Q[e][active[j]]`.
    compact: Vec<f64>,
    /// Per active column: Φ₀₀, Φ₀₁, Φ₁₀, Φ₁₁, γ₀, γ₁ of the full step.
    full: Vec<[Row; 6]>,
    /// The same over a sub-step of the detector (when `substeps` > 1).
    sub: Vec<[Row; 6]>,
    substeps: usize,
    /// Per active column: −ω², −2σ (accelerations).
    rates: Vec<[Row; 2]>,
    omega: Vec<Row>,
    sigma: Vec<Row>,
    inv_mass: Row,
    q: Vec<Row>,
    p: Vec<Row>,
    /// The state at the start of the current (sub-)step, for the closed form inside it.
    q0: Vec<Row>,
    p0: Vec<Row>,
    /// The modal force (per unit mass) held over the current step (zero without force).
    g: Vec<Row>,
    forced: bool,
}

impl ModalGroup {
    /// `modal0[l]` holds lane l's initial (q, p) on every column; `pushed` the elements a force acts on.
    fn new(
        basis: &ModalBasis,
        uniform: &[Uniform; LANES],
        dt: f64,
        modal0: &[(Vec<f64>, Vec<f64>); LANES],
        pushed: &[usize],
    ) -> ModalGroup {
        let n = basis.n;
        let active: Vec<usize> = (0..n)
            .filter(|&c| {
                modal0.iter().any(|(q, p)| q[c] != 0.0 || p[c] != 0.0)
                    || pushed.iter().any(|&j| basis.matrix[(j, c)] != 0.0)
            })
            .collect();
        let na = active.len();
        let mut compact = vec![0.0; n * na];
        for e in 0..n {
            for (j, &c) in active.iter().enumerate() {
                compact[e * na + j] = basis.matrix[(e, c)];
            }
        }
        // (ω, σ) of each active column and lane, from each order once
        let mut omega = vec![[0.0; LANES]; na];
        let mut sigma = vec![[0.0; LANES]; na];
        for l in 0..LANES {
            let mut last: Option<(usize, f64, f64)> = None;
            for (j, &c) in active.iter().enumerate() {
                let k = basis.orders[c];
                let (w, s) = match last {
                    Some((lk, w, s)) if lk == k => (w, s),
                    _ => {
                        let o = uniform_order_at(&uniform[l], k, basis.sin2[c]);
                        (o.omega, o.sigma)
                    }
                };
                last = Some((k, w, s));
                omega[j][l] = w;
                sigma[j][l] = s;
            }
        }
        let omega_max = omega
            .iter()
            .flat_map(|r| r.iter())
            .fold(0.0f64, |a, &b| a.max(b));
        // (a step of exactly 1/ω_max, as the sweep picks, must not round up to two sub-steps)
        let substeps = ((omega_max * dt / DETECT_OMEGA_H * (1.0 - 1e-12)).ceil() as usize).max(1);
        let forced = !pushed.is_empty();
        let full = propagators(&omega, &sigma, dt, forced);
        let sub = if substeps > 1 {
            propagators(&omega, &sigma, dt / substeps as f64, forced)
        } else {
            Vec::new()
        };
        let rates = omega
            .iter()
            .zip(&sigma)
            .map(|(w, s)| {
                [
                    std::array::from_fn(|l| -w[l] * w[l]),
                    std::array::from_fn(|l| -2.0 * s[l]),
                ]
            })
            .collect();
        let mut q = vec![[0.0; LANES]; na];
        let mut p = vec![[0.0; LANES]; na];
        for (l, (q0, p0)) in modal0.iter().enumerate() {
            for (j, &c) in active.iter().enumerate() {
                q[j][l] = q0[c];
                p[j][l] = p0[c];
            }
        }
        ModalGroup {
            compact,
            full,
            sub,
            substeps,
            rates,
            omega,
            sigma,
            inv_mass: std::array::from_fn(|l| 1.0 / uniform[l].mass),
            q0: q.clone(),
            p0: p.clone(),
            q,
            p,
            g: vec![[0.0; LANES]; na],
            forced: false,
            active,
        }
    }

    fn na(&self) -> usize {
        self.active.len()
    }

    /// Hold the force of every lane over the next step: `hammer[l]` = (element, N) or None.
    fn hold(&mut self, hammer: &[Option<(usize, f64)>; LANES]) {
        let was = self.forced;
        self.forced = hammer.iter().any(|h| h.is_some());
        if !self.forced {
            if was {
                // no force from now on: g stays zero, as the single-ring path's
                self.g.iter_mut().for_each(|g| *g = [0.0; LANES]);
            }
            return;
        }
        let na = self.na();
        for (l, h) in hammer.iter().enumerate() {
            for j in 0..na {
                // Σᵢ Q[i][c] fᵢ with one non-zero fᵢ is that one product, as the scalar sum gives
                self.g[j][l] = match *h {
                    Some((e, f)) => self.compact[e * na + j] * f * self.inv_mass[l],
                    None => 0.0,
                };
            }
        }
    }

    /// Displacement of every element of lane l into `x`.
    fn displacements(&self, l: usize, x: &mut [f64]) {
        let na = self.na();
        for (e, xe) in x.iter_mut().enumerate() {
            let row = &self.compact[e * na..(e + 1) * na];
            let mut acc = -0.0;
            for j in 0..na {
                acc += row[j] * self.q[j][l];
            }
            *xe = acc;
        }
    }

    /// (x, v, a) of element e of lane l at time τ after the start of the current (sub-)step: the
    /// closed form of every column from the state at the start, with the held force.
    fn inside(&self, l: usize, e: usize, tau: f64) -> (f64, f64, f64) {
        let na = self.na();
        let row = &self.compact[e * na..(e + 1) * na];
        let (mut x, mut v, mut a) = (0.0, 0.0, 0.0);
        // eight columns at a time: the free maps from branch-free series, the rest from the closed form
        for start in (0..na).step_by(8) {
            let m = (na - start).min(8);
            let mut u = [0.0; 8];
            let mut z = [0.0; 8];
            for c in 0..m {
                let (w, s) = (self.omega[start + c][l], self.sigma[start + c][l]);
                u[c] = (w * w - s * s) * tau * tau;
                z[c] = s * tau;
            }
            let (cs, sn, ex) = (series_c(&u), series_s(&u), series_exp(&z));
            for c in 0..m {
                let j = start + c;
                let (w, s) = (self.omega[j][l], self.sigma[j][l]);
                let g = self.g[j][l];
                let (phi, gamma) = if g != 0.0 {
                    let st = oscillator_step(w, s, tau);
                    (st.phi, st.gamma)
                } else if u[c].abs() <= SERIES_U && z[c] <= SERIES_Z {
                    let (ec, es) = (ex[c] * cs[c], ex[c] * sn[c] * tau);
                    (
                        [[ec + s * es, es], [-(w * w) * es, ec - s * es]],
                        [0.0, 0.0],
                    )
                } else {
                    (oscillator_phi(w, s, tau), [0.0, 0.0])
                };
                let (q0, p0) = (self.q0[j][l], self.p0[j][l]);
                let q = phi[0][0] * q0 + phi[0][1] * p0 + gamma[0] * g;
                let p = phi[1][0] * q0 + phi[1][1] * p0 + gamma[1] * g;
                x += row[j] * q;
                v += row[j] * p;
                a += row[j] * (self.rates[j][0][l] * q + self.rates[j][1][l] * p + g);
            }
        }
        (x, v, a)
    }

    /// Per lane: (an upper bound of max |x_i|, whether the state is finite).
    fn health(&self) -> ([f64; LANES], [bool; LANES]) {
        let mut norm = [0.0f64; LANES];
        let mut finite = [true; LANES];
        for (q, p) in self.q.iter().zip(&self.p) {
            for l in 0..LANES {
                norm[l] += q[l] * q[l];
                finite[l] &= q[l].is_finite() & p[l].is_finite();
            }
        }
        (norm.map(f64::sqrt), finite)
    }
}

/// The step coefficients of every active column and lane over h (γ only when a force acts).
fn propagators(omega: &[Row], sigma: &[Row], h: f64, forced: bool) -> Vec<[Row; 6]> {
    let mut all: Vec<[Row; 6]> = Vec::with_capacity(omega.len());
    for (j, (w, s)) in omega.iter().zip(sigma).enumerate() {
        // the cos and sin columns of one order come together and share their coefficients
        if j > 0 && omega[j - 1] == *w && sigma[j - 1] == *s {
            all.push(all[j - 1]);
            continue;
        }
        let mut out = [[0.0; LANES]; 6];
        for l in 0..LANES {
            {
                let (phi, gamma) = if forced {
                    let st = oscillator_step(w[l], s[l], h);
                    (st.phi, st.gamma)
                } else {
                    (oscillator_phi(w[l], s[l], h), [0.0, 0.0])
                };
                out[0][l] = phi[0][0];
                out[1][l] = phi[0][1];
                out[2][l] = phi[1][0];
                out[3][l] = phi[1][1];
                out[4][l] = gamma[0];
                out[5][l] = gamma[1];
            }
        }
        all.push(out);
    }
    all
}

#[inline(always)]
fn step_body<V: Vector, const FORCED: bool>(
    coef: &[[Row; 6]],
    q0: &[Row],
    p0: &[Row],
    g: &[Row],
    q: &mut [Row],
    p: &mut [Row],
) {
    let na = coef.len();
    assert!(q0.len() == na && p0.len() == na && q.len() == na && p.len() == na && g.len() == na);
    for j in 0..na {
        let k = &coef[j];
        let (qo, po) = (V::load(&q0[j]), V::load(&p0[j]));
        // q' = Φ₀₀ q + Φ₀₁ p + γ₀ g, p' = Φ₁₀ q + Φ₁₁ p + γ₁ g, in the scalar path's order
        let mut qn = V::load(&k[0]).mul(qo).add(V::load(&k[1]).mul(po));
        let mut pn = V::load(&k[2]).mul(qo).add(V::load(&k[3]).mul(po));
        if FORCED {
            let gj = V::load(&g[j]);
            qn = qn.add(V::load(&k[4]).mul(gj));
            pn = pn.add(V::load(&k[5]).mul(gj));
        }
        qn.store(&mut q[j]);
        pn.store(&mut p[j]);
    }
}

/// x (and v) of up to four elements at once: independent sums in flight, each over the columns in
/// order.
#[inline(always)]
fn synth_block<V: Vector, const B: usize, const VEL: bool>(
    rows: &[&[f64]; B],
    q: &[Row],
    p: &[Row],
    x: &mut [Row],
    v: &mut [Row],
) {
    let na = q.len();
    assert!(p.len() == na && rows.iter().all(|r| r.len() == na) && x.len() >= B && v.len() >= B);
    let mut ax = [V::splat(-0.0); B];
    let mut av = [V::splat(-0.0); B];
    for j in 0..na {
        let qj = V::load(&q[j]);
        let pj = if VEL { V::load(&p[j]) } else { qj };
        for b in 0..B {
            let w = V::splat(rows[b][j]);
            ax[b] = ax[b].add(w.mul(qj));
            if VEL {
                av[b] = av[b].add(w.mul(pj));
            }
        }
    }
    for b in 0..B {
        ax[b].store(&mut x[b]);
        if VEL {
            av[b].store(&mut v[b]);
        }
    }
}

#[inline(always)]
fn synth_body<V: Vector, const VEL: bool>(
    compact: &[f64],
    na: usize,
    elements: &[usize],
    q: &[Row],
    p: &[Row],
    x: &mut [Row],
    v: &mut [Row],
) {
    for (block, (xb, vb)) in elements.chunks(4).zip(x.chunks_mut(4).zip(v.chunks_mut(4))) {
        let row = |b: usize| &compact[block[b] * na..(block[b] + 1) * na];
        match block.len() {
            4 => synth_block::<V, 4, VEL>(&[row(0), row(1), row(2), row(3)], q, p, xb, vb),
            3 => synth_block::<V, 3, VEL>(&[row(0), row(1), row(2)], q, p, xb, vb),
            2 => synth_block::<V, 2, VEL>(&[row(0), row(1)], q, p, xb, vb),
            _ => synth_block::<V, 1, VEL>(&[row(0)], q, p, xb, vb),
        }
    }
}

/// The state the accelerations are read from: q, p, (−ω², −2σ) and the held modal force per column.
type AccelState<'s> = (&'s [Row], &'s [Row], &'s [[Row; 2]], &'s [Row]);

#[inline(always)]
fn accel_block<V: Vector, const B: usize>(rows: &[&[f64]; B], s: AccelState<'_>, a: &mut [Row]) {
    let (q, p, rates, g) = s;
    let na = q.len();
    assert!(p.len() == na && rates.len() == na && g.len() == na);
    assert!(rows.iter().all(|r| r.len() == na) && a.len() >= B);
    let mut acc = [V::splat(-0.0); B];
    for j in 0..na {
        // (−ω² q − 2σ p) + g, as the single-ring path
        let r = V::load(&rates[j][0])
            .mul(V::load(&q[j]))
            .add(V::load(&rates[j][1]).mul(V::load(&p[j])))
            .add(V::load(&g[j]));
        for b in 0..B {
            acc[b] = acc[b].add(V::splat(rows[b][j]).mul(r));
        }
    }
    for b in 0..B {
        acc[b].store(&mut a[b]);
    }
}

#[inline(always)]
fn accel_body<V: Vector>(
    compact: &[f64],
    na: usize,
    elements: &[usize],
    s: AccelState<'_>,
    a: &mut [Row],
) {
    for (block, ab) in elements.chunks(4).zip(a.chunks_mut(4)) {
        let row = |b: usize| &compact[block[b] * na..(block[b] + 1) * na];
        match block.len() {
            4 => accel_block::<V, 4>(&[row(0), row(1), row(2), row(3)], s, ab),
            3 => accel_block::<V, 3>(&[row(0), row(1), row(2)], s, ab),
            2 => accel_block::<V, 2>(&[row(0), row(1)], s, ab),
            _ => accel_block::<V, 1>(&[row(0)], s, ab),
        }
    }
}

isa_variants! {
    /// Advance one full step (or one detector sub-step) of the group under the held force.
    fn step<V>(isa: Isa, group: &mut ModalGroup, sub: bool) {
        std::mem::swap(&mut group.q, &mut group.q0);
        std::mem::swap(&mut group.p, &mut group.p0);
        let coef = if sub { &group.sub } else { &group.full };
        let (q0, p0, g) = (&group.q0, &group.p0, &group.g);
        let (q, p) = (&mut group.q, &mut group.p);
        if group.forced {
            step_body::<V, true>(coef, q0, p0, g, q, p)
        } else {
            step_body::<V, false>(coef, q0, p0, g, q, p)
        }
    }
}

isa_variants! {
    /// x (and v, if `velocity`) of `elements` (every lane) from the group's current state, summed
    /// over the columns in order.
    fn synthesize<V>(
        isa: Isa,
        group: &ModalGroup,
        elements: &[usize],
        velocity: bool,
        x: &mut [Row],
        v: &mut [Row],
    ) {
        let (c, na, q, p) = (&group.compact, group.na(), &group.q, &group.p);
        if velocity {
            synth_body::<V, true>(c, na, elements, q, p, x, v)
        } else {
            synth_body::<V, false>(c, na, elements, q, p, x, v)
        }
    }
}

isa_variants! {
    /// Acceleration of `elements` (every lane) in the group's current state under the held force,
    /// with the arithmetic of [`crate::exact::ModalPropagator::acceleration`].
    fn accelerations<V>(isa: Isa, group: &ModalGroup, elements: &[usize], a: &mut [Row]) {
        let (c, na) = (&group.compact, group.na());
        let s = (&group.q[..], &group.p[..], &group.rates[..], &group.g[..]);
        accel_body::<V>(c, na, elements, s, a)
    }
}

/// The cubic Hermite interpolant over one step, on u ∈ [0, 1]: H(u) = a₀ + a₁u + a₂u² + a₃u³.
#[derive(Debug, Clone, Copy)]
struct Cubic([f64; 4]);

impl Cubic {
    fn new(x0: f64, v0: f64, x1: f64, v1: f64, h: f64) -> Cubic {
        let (d0, d1) = (h * v0, h * v1);
        Cubic([
            x0,
            d0,
            3.0 * (x1 - x0) - 2.0 * d0 - d1,
            2.0 * (x0 - x1) + d0 + d1,
        ])
    }

    /// max |H| ≤ max(|x₀|, |x₁|) + (4/27)(|h v₀| + |h v₁|) (the Hermite basis' bounds).
    fn bound(x0: f64, v0: f64, x1: f64, v1: f64, h: f64) -> f64 {
        x0.abs().max(x1.abs()) + (4.0 / 27.0) * h * (v0.abs() + v1.abs())
    }

    fn at(&self, u: f64) -> f64 {
        let [a0, a1, a2, a3] = self.0;
        ((a3 * u + a2) * u + a1) * u + a0
    }

    /// The stationary points inside (0, 1), ascending; NaN where there are fewer.
    fn turns(&self) -> [f64; 2] {
        let [_, a1, a2, a3] = self.0;
        // H'(u) = 3a₃u² + 2a₂u + a₁
        let (a, b, c) = (3.0 * a3, 2.0 * a2, a1);
        let mut r = [f64::NAN; 2];
        let scale = a.abs().max(b.abs()).max(c.abs());
        if scale == 0.0 {
            return r;
        }
        if a.abs() <= 1e-12 * scale {
            if b != 0.0 {
                r[0] = -c / b;
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let sq = disc.sqrt();
                let t = -0.5 * (b + b.signum() * sq);
                let (u1, u2) = (t / a, if t != 0.0 { c / t } else { -b / a });
                r = [u1.min(u2), u1.max(u2)];
            }
        }
        r.map(|u| if u > 0.0 && u < 1.0 { u } else { f64::NAN })
    }

    /// The first u in [0, 1] where |H(u)| reaches `level`, given |H(0)| < level; None if it does
    /// not. On each monotone piece between turning points |H| reaches it at most once per sign.
    fn first_reach(&self, level: f64) -> Option<f64> {
        let t = self.turns();
        let mut ends = [0.0, 1.0, 1.0, 1.0];
        let mut m = 1;
        for u in t.into_iter().filter(|u| !u.is_nan()) {
            ends[m] = u;
            m += 1;
        }
        ends[m] = 1.0;
        for w in ends[..=m].windows(2) {
            let (ua, ub) = (w[0], w[1]);
            let yb = self.at(ub);
            if yb.abs() >= level {
                let target = level.copysign(yb);
                // bisection on the monotone piece (H − target changes sign on [ua, ub]) to 1e-9 of
                // the step: the closed form's Newton step that follows takes it to rounding
                let (mut lo, mut hi) = (ua, ub);
                for _ in 0..32 {
                    let mid = 0.5 * (lo + hi);
                    if (self.at(mid) - target) * (yb - target) > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    if hi - lo <= 1e-9 {
                        break;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
        }
        None
    }
}

/// The wave-front detector of one tyre, in continuous time (docs/physics.md §5).
struct LaneFront {
    fraction: f64,
    /// Index of the hit element in the group's watched list.
    hit: usize,
    /// Index in the watched list of each tracked element (sensors, then the opposite point).
    tracked: Vec<usize>,
    arrival: Vec<f64>,
    pending: usize,
    peak: f64,
}

/// The detectors of [`FrontDetection::Steps`]: those of the scalar path, fed the synthesised rows.
enum Sampled {
    None,
    /// Every lane (spare ones too) hit on the same element.
    Shared(LaneFrontDetector),
    Each(Vec<Option<FrontDetector>>),
}

impl Sampled {
    fn waiting(&self) -> bool {
        match self {
            Sampled::None => false,
            Sampled::Shared(d) => !d.done(),
            Sampled::Each(each) => each.iter().flatten().any(|d| !d.done()),
        }
    }

    /// The state at t; `rows[slot_of[e]]` is element e of every lane.
    fn update(&mut self, t: f64, dt: f64, rows: &[Row], slot_of: &[usize]) {
        match self {
            Sampled::None => {}
            Sampled::Shared(d) => d.update(t, dt, |i| &rows[slot_of[i]]),
            Sampled::Each(each) => {
                for (l, d) in each.iter_mut().enumerate() {
                    if let Some(d) = d {
                        d.update(t, dt, |i| rows[slot_of[i]][l]);
                    }
                }
            }
        }
    }
}

/// Values of the watched elements at both ends of the current (sub-)step.
struct Watch<'w> {
    x0: &'w [Row],
    v0: &'w [Row],
    x1: &'w [Row],
    v1: &'w [Row],
}

impl LaneFront {
    /// At t = 0: the peak so far is |x_hit(0)|; an element already at the threshold arrives at 0.
    fn start(&mut self, l: usize, x: &[Row]) {
        self.peak = x[self.hit][l].abs();
        let threshold = self.fraction * self.peak;
        if self.peak > 0.0 {
            for (e, &w) in self.tracked.iter().enumerate() {
                if x[w][l].abs() >= threshold {
                    self.arrival[e] = 0.0;
                    self.pending -= 1;
                }
            }
        }
    }

    /// Look for a new peak and the crossings in the (sub-)step from t0 to t0 + h.
    fn update(
        &mut self,
        group: &ModalGroup,
        l: usize,
        watched: &[usize],
        w: &Watch<'_>,
        t0: f64,
        h: f64,
    ) {
        let hit = self.hit;
        let (hx0, hv0, hx1, hv1) = (w.x0[hit][l], w.v0[hit][l], w.x1[hit][l], w.v1[hit][l]);
        // the hit element's peak
        let mut peak = self.peak.max(hx1.abs());
        if Cubic::bound(hx0, hv0, hx1, hv1, h) > peak * (1.0 - SCREEN_MARGIN) {
            let cubic = Cubic::new(hx0, hv0, hx1, hv1, h);
            for u in cubic.turns().into_iter().filter(|u| !u.is_nan()) {
                if cubic.at(u).abs() > peak * (1.0 - SCREEN_MARGIN) {
                    peak = peak.max(true_extremum(group, l, watched[self.hit], u * h, h).1);
                }
            }
        }
        self.peak = peak;
        if peak <= 0.0 {
            return;
        }
        let threshold = self.fraction * peak;
        let screen = threshold * (1.0 - SCREEN_MARGIN);
        for e in 0..self.tracked.len() {
            if !self.arrival[e].is_nan() {
                continue;
            }
            let i = self.tracked[e];
            // an element tracked twice (a sensor at the opposite point) arrives once
            if let Some(first) = self.tracked[..e].iter().position(|&j| j == i) {
                if !self.arrival[first].is_nan() {
                    self.arrival[e] = self.arrival[first];
                    self.pending -= 1;
                }
                continue;
            }
            let (a0, b0, a1, b1) = (w.x0[i][l], w.v0[i][l], w.x1[i][l], w.v1[i][l]);
            if a1.abs() < screen && Cubic::bound(a0, b0, a1, b1, h) < screen {
                continue;
            }
            if let Some(tau) = crossing(
                group,
                l,
                watched[i],
                Cubic::new(a0, b0, a1, b1, h),
                threshold,
                a1,
                h,
            ) {
                self.arrival[e] = (t0 + tau).max(0.0);
                self.pending -= 1;
            }
        }
    }
}

/// Where x of element e (lane l) turns near u·h inside the step: (τ, |x| there), one Newton step
/// on the closed-form velocity.
fn true_extremum(group: &ModalGroup, l: usize, e: usize, tau: f64, h: f64) -> (f64, f64) {
    let (x, v, a) = group.inside(l, e, tau);
    if a != 0.0 {
        let d = -v / a;
        if d.abs() <= 0.5 * h && (tau + d) >= 0.0 && (tau + d) <= h {
            return (tau + d, (x + v * d + 0.5 * a * d * d).abs());
        }
    }
    (tau, x.abs())
}

/// The first time τ in the step at which |x| of element e reaches the threshold, if it does: the
/// cubic places it, the closed form refines it (one Newton step); a graze the cubic misses by a
/// little is checked on the closed form at its turning point.
fn crossing(
    group: &ModalGroup,
    l: usize,
    e: usize,
    cubic: Cubic,
    threshold: f64,
    x_end: f64,
    h: f64,
) -> Option<f64> {
    if let Some(u) = cubic.first_reach(threshold) {
        let tau = u * h;
        let (x, v, _) = group.inside(l, e, tau);
        let s = x.signum();
        let d = if v != 0.0 {
            -(s * x - threshold) / (s * v)
        } else {
            0.0
        };
        let refined = if d.abs() <= 0.25 * h { tau + d } else { tau };
        return Some(refined.clamp(0.0, h));
    }
    if x_end.abs() >= threshold {
        // the cubic must reach the threshold where the end sample does
        return Some(h);
    }
    for u in cubic.turns().into_iter().filter(|u| !u.is_nan()) {
        if cubic.at(u).abs() >= threshold * (1.0 - SCREEN_MARGIN) {
            let (tau, top) = true_extremum(group, l, e, u * h, h);
            if top >= threshold {
                // just before a turning point |x| ≈ top − ½|a|(τ* − τ)²
                let a = group.inside(l, e, tau).2.abs();
                let back = if a > 0.0 {
                    (2.0 * (top - threshold) / a).sqrt()
                } else {
                    0.0
                };
                return Some((tau - back).clamp(0.0, h));
            }
        }
    }
    None
}

/// Everything the groups of one batch share.
pub(crate) struct ModalRun<'r> {
    pub batch: LaneBatch<'r>,
    pub basis: &'r ModalBasis,
}

impl ModalRun<'_> {
    /// Run up to [`LANES`] tyres (batch index, outputs) together.
    pub(crate) fn run_group(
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
            bound[l] = crate::simulate::growth_bound(ring(l), excitation(l), &x0, &v0, plan);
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

        for k in 0..=plan.n_steps {
            let t = k as f64 * dt;
            let hammer = self.batch.hammer_forces(&index, t);
            group.hold(&hammer);
            if k % record_every == 0 {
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
            if let Some(every) = snapshot_every {
                if k % every == 0 {
                    for (l, (_, out)) in members.iter_mut().enumerate() {
                        group.displacements(l, &mut snapshot);
                        out.snapshots[snap * n..(snap + 1) * n].copy_from_slice(&snapshot);
                        out.snapshot_load_angle[snap] = f64::NAN;
                    }
                    snap += 1;
                }
            }
            if k % HEALTH_EVERY == 0 || k == plan.n_steps {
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
                summary.unwrap_or_else(|| FrontSummary {
                    arrival_time: vec![f64::NAN; n_sens],
                    front_speed: f64::NAN,
                    half_delay: f64::NAN,
                })
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_equal_the_functions_in_their_range() {
        let u: [f64; 8] = [-2.6, -1.0, -1e-3, 0.0, 1e-6, 0.5, 1.7, 2.6];
        let z: [f64; 8] = [0.0, 1e-9, 1e-3, 0.05, 0.1, 0.25, 0.4, 0.5];
        let (c, s, e) = (series_c(&u), series_s(&u), series_exp(&z));
        for k in 0..8 {
            let (cos, sinc) = if u[k] >= 0.0 {
                let y = u[k].sqrt();
                (y.cos(), if y > 0.0 { y.sin() / y } else { 1.0 })
            } else {
                let y = (-u[k]).sqrt();
                (y.cosh(), y.sinh() / y)
            };
            assert!((c[k] - cos).abs() <= 1e-15, "cos at u = {}", u[k]);
            assert!((s[k] - sinc).abs() <= 1e-15, "sinc at u = {}", u[k]);
            assert!((e[k] - (-z[k]).exp()).abs() <= 1e-16, "exp at z = {}", z[k]);
        }
    }
}
