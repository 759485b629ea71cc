//! Eight tyres in modal coordinates: the step's propagators, the state, the closed form inside a step.

use super::basis::ModalBasis;
use crate::exact::{oscillator_phi, oscillator_step};
use crate::lanes::{Row, LANES};
use crate::modal::uniform_order_at;
use crate::ring::Uniform;

/// The detector's screening needs ω_max·h at most this over each (sub-)step.
const DETECT_OMEGA_H: f64 = 1.0;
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

/// Eight tyres in modal coordinates: the propagators of each active column and the state.
pub(super) struct ModalGroup {
    /// Active columns, ascending.
    pub(super) active: Vec<usize>,
    /// Q restricted to the active columns, row-major: `compact[e * na + j] = Q[e][active[j]]`.
    pub(super) compact: Vec<f64>,
    /// Per active column: Φ₀₀, Φ₀₁, Φ₁₀, Φ₁₁, γ₀, γ₁ of the full step.
    pub(super) full: Vec<[Row; 6]>,
    /// The same over a sub-step of the detector (when `substeps` > 1).
    pub(super) sub: Vec<[Row; 6]>,
    pub(super) substeps: usize,
    /// Per active column: −ω², −2σ (accelerations).
    pub(super) rates: Vec<[Row; 2]>,
    pub(super) omega: Vec<Row>,
    pub(super) sigma: Vec<Row>,
    pub(super) inv_mass: Row,
    pub(super) q: Vec<Row>,
    pub(super) p: Vec<Row>,
    /// The state at the start of the current (sub-)step, for the closed form inside it.
    pub(super) q0: Vec<Row>,
    pub(super) p0: Vec<Row>,
    /// The modal force (per unit mass) held over the current step (zero without force).
    pub(super) g: Vec<Row>,
    pub(super) forced: bool,
}

impl ModalGroup {
    /// `modal0[l]` holds lane l's initial (q, p) on every column; `pushed` the elements a force acts on.
    pub(super) fn new(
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

    pub(super) fn na(&self) -> usize {
        self.active.len()
    }

    /// Hold the force of every lane over the next step: `hammer[l]` = (element, N) or None.
    pub(super) fn hold(&mut self, hammer: &[Option<(usize, f64)>; LANES]) {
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
    pub(super) fn displacements(&self, l: usize, x: &mut [f64]) {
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
    pub(super) fn inside(&self, l: usize, e: usize, tau: f64) -> (f64, f64, f64) {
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
    pub(super) fn health(&self) -> ([f64; LANES], [bool; LANES]) {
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
