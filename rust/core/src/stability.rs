//! Stability limits of the integrators (docs/physics.md §4) and the default step.

use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::integrator::Integrator;
use crate::modal::{
    each_uniform_order, max_omega, order_sin2_table, state_matrix, uniform_order_at,
    OrderOscillator,
};
use crate::ring::{Ring, Uniform};
use crate::rolling::Contact;
use nalgebra::DMatrix;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// Largest stable step of explicit Euler for one damped oscillator: |1 + λ dt| < 1 for both roots.
fn euler_limit(o: &OrderOscillator) -> f64 {
    let (w, s) = (o.omega, o.sigma);
    if w == 0.0 {
        // a free mode: λ = 0 (drift, not growth) and λ = −2σ
        return if s > 0.0 { 1.0 / s } else { f64::INFINITY };
    }
    if s < w {
        2.0 * s / (w * w)
    } else {
        2.0 / (s + (s * s - w * w).sqrt())
    }
}

/// Largest stable step of symplectic Euler for one damped oscillator (Jury criterion):
/// dt < 2/(√(ω²+σ²)+σ), which is 2/ω undamped and (2/ω)(√(1+ζ²)−ζ) in general.
fn symplectic_limit(o: &OrderOscillator) -> f64 {
    two_over(symplectic_rate(o))
}

/// r = √(ω²+σ²)+σ of [`symplectic_limit`]: the limit is 2/r.
#[inline(always)]
fn symplectic_rate(o: &OrderOscillator) -> f64 {
    (o.omega * o.omega + o.sigma * o.sigma).sqrt() + o.sigma
}

#[inline(always)]
fn two_over(r: f64) -> f64 {
    if r > 0.0 {
        2.0 / r
    } else {
        f64::INFINITY
    }
}

/// The least [`symplectic_limit`] over the orders of a uniform ring, with the same bits as taking
/// each order's limit. A correctly rounded division falls monotonically as r grows, so the least
/// 2/r is 2/(the largest r): one division instead of one per order. Four running maxima let the
/// orders' square roots overlap (two to a register even on baseline x86-64); a batch of a thousand
/// rings spent most of its fixed cost here. `if r > m` skips a NaN r as `r > 0.0` did.
fn uniform_symplectic_limit(u: &Uniform, table: &[f64]) -> f64 {
    let rate = |k: usize, s2: f64| symplectic_rate(&uniform_order_at(u, k, s2));
    let larger = |m: f64, r: f64| if r > m { r } else { m };
    let mut largest = [0.0f64; 4];
    let mut chunks = table.chunks_exact(4);
    for (c, chunk) in (&mut chunks).enumerate() {
        for l in 0..4 {
            largest[l] = larger(largest[l], rate(4 * c + l, chunk[l]));
        }
    }
    let done = table.len() - chunks.remainder().len();
    for (k, &s2) in chunks.remainder().iter().enumerate() {
        largest[0] = larger(largest[0], rate(done + k, s2));
    }
    two_over(largest.into_iter().fold(0.0, larger))
}

/// The largest stable step of `integrator` on `ring`, s: infinite for `exact`, 0 when no step is stable.
pub fn stability_limit(ring: &Ring, integrator: Integrator) -> f64 {
    if integrator == Integrator::Exact {
        return f64::INFINITY;
    }
    match (integrator, ring.as_uniform()) {
        (Integrator::SymplecticEuler, Some(u)) => {
            uniform_symplectic_limit(&u, &order_sin2_table(ring.n()))
        }
        (_, Some(u)) => each_uniform_order(&u, ring.n())
            .map(|o| euler_limit(&o))
            .fold(f64::INFINITY, f64::min),
        (_, None) => remembered(ring, integrator, || match integrator {
            Integrator::Euler => general_euler_limit(ring),
            _ => general_symplectic_limit(ring),
        }),
    }
}

/// The limits of non-uniform rings found so far, by the ring's parameters (their bits) and the
/// integrator: finding one takes eigenvalue problems of the 2N-dimensional state (a tenth of a second
/// or more at N = 72), and one run asks for it several times (its default step, its check, the
/// binding's check), as does every run of a loop over the same tyre.
fn remembered(ring: &Ring, integrator: Integrator, compute: impl FnOnce() -> f64) -> f64 {
    type Key = (Integrator, Vec<u64>);
    static FOUND: OnceLock<Mutex<HashMap<Key, f64>>> = OnceLock::new();
    /// Enough for the tyres of a session; beyond it the memory starts again.
    const KEEP: usize = 256;
    let bits = [&ring.mass, &ring.s_f, &ring.d_f, &ring.s_n, &ring.d_n]
        .into_iter()
        .flat_map(|v| v.iter())
        .chain([&ring.s_b, &ring.diameter])
        .map(|x| x.to_bits())
        .collect();
    let key = (integrator, bits);
    let found = FOUND.get_or_init(Mutex::default);
    // a poisoned lock only means another caller panicked while inserting: the map is still whole
    if let Some(&limit) = found.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return limit;
    }
    let limit = compute();
    let mut map = found.lock().unwrap_or_else(|e| e.into_inner());
    if map.len() >= KEEP {
        map.clear();
    }
    map.insert(key, limit);
    limit
}

fn general_euler_limit(ring: &Ring) -> f64 {
    let eig = crate::modal::damped_eigenvalues(ring);
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut limit = f64::INFINITY;
    for l in eig {
        let mag2 = l.norm_sqr();
        if mag2 <= (1e-12 * scale).powi(2) {
            continue; // a free mode drifts, it does not grow
        }
        if l.re >= -1e-12 * scale {
            return 0.0;
        }
        limit = limit.min(-2.0 * l.re / mag2);
    }
    limit
}

/// Spectral radius of the symplectic-Euler amplification matrix at step h.
fn symplectic_radius(j: &DMatrix<f64>, n: usize, h: f64) -> f64 {
    // With a = −M⁻¹K x − M⁻¹C v: v' = v + h a(x, v), x' = x + h v'.
    let a = j.view((n, 0), (n, n));
    let b = j.view((n, n), (n, n));
    let id = DMatrix::<f64>::identity(n, n);
    let vv = &id + b * h; // ∂v'/∂v
    let vx = a * h; // ∂v'/∂x
    let xx = &id + &vx * h;
    let xv = &vv * h;
    let mut g = DMatrix::zeros(2 * n, 2 * n);
    g.view_mut((0, 0), (n, n)).copy_from(&xx);
    g.view_mut((0, n), (n, n)).copy_from(&xv);
    g.view_mut((n, 0), (n, n)).copy_from(&vx);
    g.view_mut((n, n), (n, n)).copy_from(&vv);
    g.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

fn general_symplectic_limit(ring: &Ring) -> f64 {
    let w = max_omega(ring);
    if w == 0.0 {
        return f64::INFINITY;
    }
    let j = state_matrix(ring);
    let n = ring.n();
    let stable = |h: f64| symplectic_radius(&j, n, h) <= 1.0 + 1e-9;
    // Damping only lowers the limit below the undamped 2/ω_max.
    let hi = 2.0 / w;
    if stable(hi * (1.0 - 1e-9)) {
        return hi;
    }
    // Symplectic Euler loses stability where an eigenvalue of its step leaves through z = −1, at the
    // smallest h > 0 with det(h²A + 2hB − 4I) = 0 (A = M⁻¹K, B = M⁻¹C): one eigenproblem instead of
    // a bisection's dozens. Taken when the radius confirms it on both sides; else the bisection.
    if let Some(h) = minus_one_crossing(&j, n).filter(|&h| h > 0.0 && h <= hi) {
        if stable(h * (1.0 - 1e-9)) && !stable(h * (1.0 + 1e-6)) {
            return h * (1.0 - 1e-9);
        }
    }
    bisected_symplectic_limit(hi, stable)
}

/// The smallest h > 0 at which a step of symplectic Euler has the eigenvalue −1, from the state
/// matrix J = [[0, I], [−A, −B]]: with λ = 1/h the quadratic (A + 2λB − 4λ²I)v = 0, whose
/// linearisation is λ[v; u] = [[0, I], [A/4, B/2]][v; u]; the largest real λ gives the smallest h.
/// For one damped oscillator (A = ω², B = 2σ) this is the closed form 2/(√(ω² + σ²) + σ).
fn minus_one_crossing(j: &DMatrix<f64>, n: usize) -> Option<f64> {
    let mut l = DMatrix::zeros(2 * n, 2 * n);
    l.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::<f64>::identity(n, n));
    l.view_mut((n, 0), (n, n))
        .copy_from(&(j.view((n, 0), (n, n)) * -0.25));
    l.view_mut((n, n), (n, n))
        .copy_from(&(j.view((n, n), (n, n)) * -0.5));
    let eig = l.complex_eigenvalues();
    let scale = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
    eig.iter()
        .filter(|z| z.im.abs() <= 1e-9 * scale && z.re > 0.0)
        .map(|z| z.re)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
        .map(|lambda| 1.0 / lambda)
}

/// The limit by bisection of [0, hi] on `stable` to 1e-10 (relative), the largest stable step found.
fn bisected_symplectic_limit(hi: f64, stable: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-10 * hi {
            break;
        }
    }
    lo
}

/// The stability limit of a run: the ring's own, lowered by a penalty contact, whose spring the
/// integrators treat explicitly (its force is evaluated at the start of each step).
pub fn run_stability_limit(ring: &Ring, integrator: Integrator, excitation: &Excitation) -> f64 {
    let own = stability_limit(ring, integrator);
    let Some(Contact::Penalty { stiffness, damping }) = excitation.moving_load().map(|l| l.contact)
    else {
        return own;
    };
    let with_contact = match integrator {
        Integrator::Exact => {
            let m = ring.mass.iter().fold(f64::INFINITY, |a, &b| a.min(b));
            symplectic_limit(&OrderOscillator {
                order: 0,
                omega: (stiffness / m).sqrt(),
                sigma: damping / (2.0 * m),
            })
        }
        _ => {
            // as if every element were in contact: the stiffest the ring can get
            let mut stiff = ring.clone();
            stiff.s_f.iter_mut().for_each(|k| *k += stiffness);
            stiff.d_f.iter_mut().for_each(|c| *c += damping);
            stability_limit(&stiff, integrator)
        }
    };
    own.min(with_contact)
}

/// Refuse a step at or above the stability limit (unless the caller asked to watch it blow up).
pub fn check_step(
    ring: &Ring,
    integrator: Integrator,
    excitation: &Excitation,
    dt: f64,
    allow_unstable: bool,
) -> Result<f64> {
    let limit = run_stability_limit(ring, integrator, excitation);
    if allow_unstable || dt < limit {
        return Ok(limit);
    }
    let advice = if limit == 0.0 {
        "it has a mode without damping (explicit Euler amplifies every undamped oscillation by \
         √(1+ω²dt²) per step): use integrator 'symplectic_euler' or 'exact', add damping, or pass \
         allow_unstable=True to watch it blow up"
            .to_string()
    } else {
        format!(
            "use dt below {:.3e} s (dt=None picks a safe step), or integrator 'exact', which is \
             unconditionally stable, or pass allow_unstable=True to watch it blow up",
            limit
        )
    };
    Err(Error::UnstableStep {
        integrator: integrator.name(),
        dt,
        limit,
        advice,
    })
}

/// Round down to 1, 2 or 5 times a power of ten, so default steps and record times are round numbers.
fn round_down_125(x: f64) -> f64 {
    let e = x.log10().floor() as i32;
    // dividing by a positive power of ten keeps round values exact (5/1e6 is the double nearest 5e-6)
    let scale = |d: f64| {
        if e < 0 {
            d / 10f64.powi(-e)
        } else {
            d * 10f64.powi(e)
        }
    };
    let m = x / scale(1.0);
    let d = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    scale(d)
}

/// A safe default step, s: a twentieth of the undamped symplectic limit (ω_max dt ≤ 0.1, accurate as
/// well as stable), at most a quarter of the run's stability limit, and a twentieth of the shortest
/// time the excitation needs resolved (a hammer pulse, a load passing one element); rounded down to
/// 1-2-5.
pub fn default_dt(ring: &Ring, integrator: Integrator, excitation: Option<&Excitation>) -> f64 {
    let w = max_omega(ring);
    let mut dt = if w > 0.0 { 0.1 / w } else { 1e-4 };
    let limit = match excitation {
        Some(e) => run_stability_limit(ring, integrator, e),
        None => stability_limit(ring, integrator),
    };
    if limit > 0.0 {
        dt = dt.min(0.25 * limit);
    }
    if let Some(tau) = excitation
        .and_then(|e| e.time_scale(ring))
        .filter(|&t| t > 0.0)
    {
        dt = dt.min(tau / 20.0);
    }
    round_down_125(dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn preset(d_f: f64, d_n: f64) -> Uniform {
        Uniform {
            mass: 0.05,
            s_f: 11724.0,
            d_f,
            s_n: 206831.0,
            d_n,
            s_b: 0.0,
        }
    }

    #[test]
    fn the_uniform_symplectic_limit_has_each_orders_least_bits() {
        // against the order-by-order fold it replaced, over ring sizes with every remainder of
        // four, damped, undamped, with bending, and a free ring (r = 0 at order 0)
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut draw = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [3, 4, 5, 6, 7, 12, 71, 72, 73, 200] {
            for case in 0..40 {
                let u = Uniform {
                    mass: 0.01 + draw(),
                    s_f: if case % 5 == 0 { 0.0 } else { 1e5 * draw() },
                    d_f: if case % 3 == 0 { 0.0 } else { 10.0 * draw() },
                    s_n: 1e6 * draw(),
                    d_n: if case % 4 == 0 { 0.0 } else { 100.0 * draw() },
                    s_b: if case % 2 == 0 { 0.0 } else { 1e4 * draw() },
                };
                let by_order = each_uniform_order(&u, n)
                    .map(|o| symplectic_limit(&o))
                    .fold(f64::INFINITY, f64::min);
                let fast = uniform_symplectic_limit(&u, &order_sin2_table(n));
                assert_eq!(fast.to_bits(), by_order.to_bits(), "N = {n}, {u:?}");
            }
        }
        let still = Uniform {
            mass: 1.0,
            s_f: 0.0,
            d_f: 0.0,
            s_n: 0.0,
            d_n: 0.0,
            s_b: 0.0,
        };
        assert!(uniform_symplectic_limit(&still, &order_sin2_table(12)).is_infinite());
    }

    #[test]
    fn undamped_symplectic_limit_is_two_over_omega_max() {
        let r = Ring::uniform(72, 0.6, preset(0.0, 0.0)).unwrap();
        let w = max_omega(&r);
        let l = stability_limit(&r, Integrator::SymplecticEuler);
        assert!((l - 2.0 / w).abs() < 1e-15 / w);
        assert_eq!(stability_limit(&r, Integrator::Euler), 0.0);
        assert!(stability_limit(&r, Integrator::Exact).is_infinite());
    }

    #[test]
    fn general_limits_match_closed_form_on_a_uniform_ring() {
        let u = preset(0.8, 0.9);
        let uniform = Ring::uniform(12, 0.6, u).unwrap();
        let euler = stability_limit(&uniform, Integrator::Euler);
        let sympl = stability_limit(&uniform, Integrator::SymplecticEuler);
        let ge = general_euler_limit(&uniform);
        let gs = general_symplectic_limit(&uniform);
        assert!((ge - euler).abs() < 1e-6 * euler, "{ge} {euler}");
        assert!((gs - sympl).abs() < 1e-6 * sympl, "{gs} {sympl}");
    }

    #[test]
    fn remembered_limits_belong_to_their_ring_and_integrator() {
        // a non-uniform ring, then the same with one link stiffer: each gets its own limit, equal to
        // a fresh computation, asked before or after the other, for each integrator
        let u = preset(0.8, 0.9);
        let base = Ring::uniform(12, 0.6, u).unwrap();
        let mut soft = base.clone();
        soft.s_n[3] *= 1.5;
        let mut stiff = soft.clone();
        stiff.s_n[3] *= 3.0;
        for _ in 0..2 {
            for r in [&soft, &stiff] {
                assert_eq!(
                    stability_limit(r, Integrator::SymplecticEuler),
                    general_symplectic_limit(r)
                );
                assert_eq!(
                    stability_limit(r, Integrator::Euler),
                    general_euler_limit(r)
                );
            }
        }
        let (a, b) = (
            stability_limit(&soft, Integrator::SymplecticEuler),
            stability_limit(&stiff, Integrator::SymplecticEuler),
        );
        assert!(b < a, "a stiffer link lowers the limit: {b} vs {a}");
    }

    #[test]
    fn the_minus_one_crossing_is_the_bisected_limit_on_non_uniform_rings() {
        // rings with every element's mass, stiffness and damping scattered (damping not proportional
        // to stiffness), one with bending: the direct limit equals the bisection's to its tolerance
        for seed in 0..4u64 {
            let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let mut next = || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 11) as f64 / (1u64 << 53) as f64
            };
            let n = 24;
            let u = preset(0.8, 3.9);
            let mut r = Ring::uniform(n, 0.6, u).unwrap();
            for i in 0..n {
                r.mass[i] *= 0.7 + 0.6 * next();
                r.s_f[i] *= 0.5 + next();
                r.d_f[i] *= 3.0 * next();
                r.s_n[i] *= 0.6 + 0.8 * next();
                r.d_n[i] *= 4.0 * next();
            }
            r.s_b = if seed == 3 { 2.0e4 } else { 0.0 };
            let j = state_matrix(&r);
            let stable = |h: f64| symplectic_radius(&j, n, h) <= 1.0 + 1e-9;
            let w = max_omega(&r);
            let direct = general_symplectic_limit(&r);
            let bisected = bisected_symplectic_limit(2.0 / w, stable);
            // the bisection stops where the radius passes 1 + 1e-9, a little beyond the crossing
            assert!(
                (direct - bisected).abs() <= 1e-8 * bisected,
                "seed {seed}: {direct} vs {bisected}"
            );
            assert!(stable(direct) && direct < 2.0 / w);
            // and it was the direct one (the radius confirmed the crossing)
            let crossing = minus_one_crossing(&j, n).expect("a real crossing");
            assert_eq!(direct, crossing * (1.0 - 1e-9), "seed {seed}");
        }
    }

    #[test]
    fn rounding() {
        assert_eq!(round_down_125(2.44e-5), 2e-5);
        assert_eq!(round_down_125(7.0e-6), 5e-6);
        assert_eq!(round_down_125(1.9e-3), 1e-3);
    }
}
