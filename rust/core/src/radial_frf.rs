//! The radial ring's H1 of a truncated hammer record at the sensors, and its partial derivatives by
//! each order's ω_n² and c_n/m: the hot loop of the radial FRF fit
//! (`python/tyre_ring/identify/model.py`, which forms the per-order constants from the measured force
//! and takes the result through the channels' skew; its `_terms` docstring gives the derivation).
//!
//! Per order n at bin ω the full response is g (iω)^k / D with D = ω_n² − ω² + iω c_n/m; the part of
//! the response after the record's end is subtracted: over the order's two poles p with roots Q
//! (p = −c_n/2m ± iQ), Σ_p A_p / (1 − e^{pΔ} e^{−iωΔ}), over the force's spectrum F(ω). So
//!
//! ```text
//! T_n(ω) = g (iω)^k / D − Σ_p A_p / (1 − e^{pΔ} e^{−iωΔ}) / F(ω)
//! ∂T_n/∂ω_n²  = −g (iω)^k / D² − Σ_p t_p (G_p ∂p/∂ω_n² − (∂Q/∂ω_n²) / Q) / F(ω)
//! ∂T_n/∂(c_n/m) = iω ·(−g (iω)^k / D²) − Σ_p t_p (G_p ∂p/∂(c/m) − (∂Q/∂(c/m)) / Q) / F(ω)
//! ```
//!
//! with t_p the pole's tail, G_p = s_p + Δ e^{pΔ}e^{−iωΔ} / (1 − e^{pΔ}e^{−iωΔ}) (s_p the slope of
//! ln A_p in p at fixed Q, which the caller forms from the force), ∂p/∂ω_n² = i/2Q, ∂Q/∂ω_n² = 1/2Q,
//! ∂p/∂(c/m) = −1/2 − i(c/m)/4Q, ∂Q/∂(c/m) = −(c/m)/4Q. Each is summed over the orders with the
//! channels' shape weights: H_c(ω) = Σ_n S_cn T_n(ω), and each partial with its own weights (the
//! stiffnesses' and dampings' factors per order folded into them).

use crate::error::{invalid, Result};
use nalgebra::Complex;

type C = Complex<f64>;

/// The bins: ω (rad/s), e^{−iωΔ} and 1/F(ω), one value a bin each.
#[derive(Debug, Clone, Copy)]
pub struct Bins<'a> {
    pub omega: &'a [f64],
    pub step_back: &'a [C],
    pub over_force: &'a [C],
}

/// The orders: ω_n² (1/s²) and c_n/m (1/s) one value an order; per pole (two an order, order by
/// order) the root Q, e^{pΔ}, the tail's amplitude A_p (the gain g included) and, for the partials,
/// the slope s_p.
#[derive(Debug, Clone, Copy)]
pub struct Orders<'a> {
    pub stiffness: &'a [f64],
    pub damping: &'a [f64],
    pub root: &'a [C],
    pub decay: &'a [C],
    pub amplitude: &'a [C],
    pub slope: Option<&'a [C]>,
}

/// The record: the gain g = 1/m, the power k of iω (0 receptance, 1 mobility, 2 accelerance) and the
/// sampling step Δ, s.
#[derive(Debug, Clone, Copy)]
pub struct Record {
    pub gain: f64,
    pub power: u32,
    pub dt: f64,
}

/// The channels' weights, each matrix n_channels × n_orders row-major: `value` for H, then one matrix
/// per output plane of ∂/∂ω_n² (`stiffness`, stacked) and of ∂/∂(c_n/m) (`damping`, stacked).
#[derive(Debug, Clone, Copy)]
pub struct Shapes<'a> {
    pub channels: usize,
    pub value: &'a [f64],
    pub stiffness: &'a [f64],
    pub damping: &'a [f64],
}

impl Shapes<'_> {
    /// The number of output planes: H, then the stiffness planes, then the damping planes.
    pub fn planes(&self, n_orders: usize) -> Result<usize> {
        let cell = self.channels * n_orders;
        if cell == 0 {
            return invalid("the weights need at least one channel and one order");
        }
        let whole = |name: &str, m: &[f64]| -> Result<usize> {
            let count = m.len() / cell;
            if count * cell != m.len() {
                return invalid(format!(
                    "the {name} weights hold {} values: whole matrices of n_channels × n_orders = {cell} expected",
                    m.len()
                ));
            }
            Ok(count)
        };
        if whole("value", self.value)? != 1 {
            return invalid("the value weights must be one n_channels × n_orders matrix");
        }
        Ok(1 + whole("stiffness", self.stiffness)? + whole("damping", self.damping)?)
    }
}

fn check_len<T>(name: &str, x: &[T], len: usize, per: &str) -> Result<()> {
    if x.len() != len {
        return invalid(format!(
            "{name} holds {} values, {len} expected (one {per})",
            x.len()
        ));
    }
    Ok(())
}

/// Each pole's factors of its tail's partials: (∂p/∂ω_n², (∂Q/∂ω_n²)/Q, ∂p/∂(c/m), (∂Q/∂(c/m))/Q).
fn pole_factors(q: C, beta: f64) -> [C; 4] {
    let i = C::new(0.0, 1.0);
    let two_q = 2.0 * q;
    [
        i / two_q,
        1.0 / (two_q * q),
        C::new(-0.5, 0.0) - i * beta / (2.0 * two_q),
        -beta / (2.0 * two_q * q),
    ]
}

/// 1/z with one division.
#[inline]
fn reciprocal(z: C) -> C {
    let r = 1.0 / z.norm_sqr();
    C::new(z.re * r, -z.im * r)
}

/// The power k of iω.
fn i_omega_power(w: f64, power: u32) -> C {
    match power {
        0 => C::new(1.0, 0.0),
        1 => C::new(0.0, w),
        _ => C::new(0.0, w).powu(power),
    }
}

/// H (and with the stiffness and damping weights, its partials) of every channel at every bin, into
/// `out`: planes × n_bins × n_channels, the planes in [`Shapes`]' order.
pub fn truncated_frf_into(
    bins: &Bins<'_>,
    orders: &Orders<'_>,
    record: Record,
    shapes: &Shapes<'_>,
    out: &mut [C],
) -> Result<()> {
    let n_bins = bins.omega.len();
    let n_orders = orders.stiffness.len();
    check_len("step_back", bins.step_back, n_bins, "a bin")?;
    check_len("over_force", bins.over_force, n_bins, "a bin")?;
    check_len("damping", orders.damping, n_orders, "an order")?;
    for (name, x) in [
        ("root", orders.root),
        ("decay", orders.decay),
        ("amplitude", orders.amplitude),
    ] {
        check_len(name, x, 2 * n_orders, "a pole")?;
    }
    if bins.omega.iter().any(|w| !w.is_finite()) {
        return invalid("the angular frequencies must be finite");
    }
    if record.power > 2 {
        return invalid(format!(
            "the power of iω must be 0, 1 or 2, got {}",
            record.power
        ));
    }
    let planes = shapes.planes(n_orders)?;
    let partials = planes > 1;
    let slope = match (orders.slope, partials) {
        (Some(s), true) => {
            check_len("slope", s, 2 * n_orders, "a pole")?;
            s
        }
        (None, false) => &[],
        (None, true) => return invalid("the partials need each pole's slope"),
        (Some(_), false) => return invalid("a slope without stiffness or damping weights"),
    };
    let channels = shapes.channels;
    check_len(
        "out",
        out,
        planes * n_bins * channels,
        "a plane, bin and channel",
    )?;
    if n_bins == 0 {
        return Ok(());
    }
    let factors: Vec<[C; 4]> = orders
        .root
        .iter()
        .enumerate()
        .map(|(j, &q)| pole_factors(q, orders.damping[j / 2]))
        .collect();
    // each plane's weights order by order, (n_orders × n_channels), and which of the value (0),
    // ∂/∂ω_n² (1) and ∂/∂(c/m) (2) it weighs
    let cell = channels * n_orders;
    let matrices: Vec<(&[f64], usize)> = std::iter::once((shapes.value, 0))
        .chain(shapes.stiffness.chunks_exact(cell).map(|m| (m, 1)))
        .chain(shapes.damping.chunks_exact(cell).map(|m| (m, 2)))
        .collect();
    let mut by_order = vec![0.0; planes * cell];
    for (p, (m, _)) in matrices.iter().enumerate() {
        for (c, row) in m.chunks_exact(n_orders).enumerate() {
            for (n, &x) in row.iter().enumerate() {
                by_order[p * cell + n * channels + c] = x;
            }
        }
    }
    let plane = n_bins * channels;
    // one bin's sums, plane by plane and channel by channel
    let mut sums = vec![C::new(0.0, 0.0); planes * channels];
    for (f, &w) in bins.omega.iter().enumerate() {
        let z = bins.step_back[f];
        let over_f = bins.over_force[f];
        let num = i_omega_power(w, record.power);
        sums.fill(C::new(0.0, 0.0));
        for n in 0..n_orders {
            let den = C::new(orders.stiffness[n] - w * w, w * orders.damping[n]);
            let over_den = reciprocal(den);
            let direct = record.gain * (num * over_den);
            let mut tail = C::new(0.0, 0.0);
            let (mut tail_k, mut tail_c) = (C::new(0.0, 0.0), C::new(0.0, 0.0));
            for j in 2 * n..2 * n + 2 {
                let ez = orders.decay[j] * z;
                let one_less = reciprocal(1.0 - ez);
                let t = orders.amplitude[j] * one_less;
                tail += t;
                if partials {
                    let g = slope[j] + record.dt * ez * one_less;
                    let [dp_k, dq_k, dp_c, dq_c] = factors[j];
                    tail_k += t * (g * dp_k - dq_k);
                    tail_c += t * (g * dp_c - dq_c);
                }
            }
            let mut terms = [direct - tail * over_f, C::new(0.0, 0.0), C::new(0.0, 0.0)];
            if partials {
                let d_direct = -direct * over_den;
                terms[1] = d_direct - tail_k * over_f;
                terms[2] = d_direct * C::new(0.0, w) - tail_c * over_f;
            }
            for (p, &(_, which)) in matrices.iter().enumerate() {
                let t = terms[which];
                let weights = &by_order[p * cell + n * channels..p * cell + (n + 1) * channels];
                for (acc, &s) in sums[p * channels..(p + 1) * channels]
                    .iter_mut()
                    .zip(weights)
                {
                    *acc += t * s;
                }
            }
        }
        for p in 0..planes {
            out[p * plane + f * channels..p * plane + (f + 1) * channels]
                .copy_from_slice(&sums[p * channels..(p + 1) * channels]);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small ring: 5 orders, 3 channels, 40 bins, accelerance, the constants as the caller forms them
    /// (amplitudes and slopes made up: the loop is linear in them).
    struct Case {
        omega: Vec<f64>,
        step_back: Vec<C>,
        over_force: Vec<C>,
        stiffness: Vec<f64>,
        damping: Vec<f64>,
        root: Vec<C>,
        decay: Vec<C>,
        amplitude: Vec<C>,
        slope: Vec<C>,
        shape: Vec<f64>,
        dt: f64,
    }

    impl Case {
        fn new(damping_scale: f64) -> Case {
            let dt = 1.0 / 8192.0;
            let n = 5;
            let stiffness: Vec<f64> = (0..n).map(|k| 3e5 + 4e6 * (k * k) as f64 / 10.0).collect();
            let damping: Vec<f64> = (0..n).map(|k| damping_scale * (20.0 + k as f64)).collect();
            let mut root = Vec::new();
            let mut decay = Vec::new();
            for k in 0..n {
                let q = C::new(stiffness[k] - 0.25 * damping[k] * damping[k], 0.0).sqrt();
                for big_q in [q, -q] {
                    let p = C::new(-0.5 * damping[k], 0.0) + C::new(0.0, 1.0) * big_q;
                    root.push(big_q);
                    decay.push((p * dt).exp());
                }
            }
            let amplitude = (0..2 * n)
                .map(|j| C::new(0.3 + 0.1 * j as f64, -0.2 * j as f64))
                .collect();
            let slope = (0..2 * n).map(|j| C::new(1e-3 * j as f64, 2e-3)).collect();
            let omega: Vec<f64> = (1..41)
                .map(|k| 2.0 * std::f64::consts::PI * 7.0 * k as f64)
                .collect();
            Case {
                step_back: omega.iter().map(|w| C::new(0.0, -w * dt).exp()).collect(),
                over_force: omega.iter().map(|w| C::new(1.0, 1e-4 * w)).collect(),
                omega,
                stiffness,
                damping,
                root,
                decay,
                amplitude,
                slope,
                shape: (0..3 * n)
                    .map(|j| ((j * 7) % 11) as f64 / 11.0 - 0.4)
                    .collect(),
                dt,
            }
        }

        fn run(&self, partials: bool) -> Vec<C> {
            let bins = Bins {
                omega: &self.omega,
                step_back: &self.step_back,
                over_force: &self.over_force,
            };
            let orders = Orders {
                stiffness: &self.stiffness,
                damping: &self.damping,
                root: &self.root,
                decay: &self.decay,
                amplitude: &self.amplitude,
                slope: partials.then_some(&self.slope[..]),
            };
            let empty: &[f64] = &[];
            let shapes = Shapes {
                channels: 3,
                value: &self.shape,
                stiffness: if partials { &self.shape } else { empty },
                damping: if partials { &self.shape } else { empty },
            };
            let planes = if partials { 3 } else { 1 };
            let mut out = vec![C::new(0.0, 0.0); planes * self.omega.len() * 3];
            let record = Record {
                gain: 20.0,
                power: 2,
                dt: self.dt,
            };
            truncated_frf_into(&bins, &orders, record, &shapes, &mut out).unwrap();
            out
        }

        /// The module's formula for H, in plain complex arithmetic.
        fn direct(&self, f: usize, c: usize) -> C {
            let w = self.omega[f];
            let iw = C::new(0.0, w);
            (0..self.stiffness.len())
                .map(|n| {
                    let d = C::new(self.stiffness[n] - w * w, 0.0) + iw * self.damping[n];
                    let tail: C = (2 * n..2 * n + 2)
                        .map(|j| self.amplitude[j] / (1.0 - self.decay[j] * self.step_back[f]))
                        .sum();
                    let t = 20.0 * iw * iw / d - tail * self.over_force[f];
                    t * self.shape[c * self.stiffness.len() + n]
                })
                .sum()
        }
    }

    #[test]
    fn value_is_the_formula_and_the_same_with_partials() {
        let case = Case::new(1.0);
        let plain = case.run(false);
        let with = case.run(true);
        assert_eq!(
            plain[..],
            with[..plain.len()],
            "both paths give the same bits"
        );
        for f in 0..case.omega.len() {
            for c in 0..3 {
                let want = case.direct(f, c);
                assert!(
                    (plain[f * 3 + c] - want).norm() <= 1e-12 * want.norm(),
                    "{f}, {c}"
                );
            }
        }
    }

    #[test]
    fn partials_are_the_derivatives() {
        // central differences in ω_n² and c_n/m of one order, its poles' constants moved with it
        // (the amplitudes and slopes are held: the caller's part)
        let base = Case::new(1.0);
        let plane = base.omega.len() * 3;
        let n = 2;
        for (which, relative) in [(1, 1e-6), (2, 1e-5)] {
            let mut moved = [Vec::new(), Vec::new()];
            let h = relative
                * if which == 1 {
                    base.stiffness[n]
                } else {
                    base.damping[n]
                };
            for (slot, sign) in [(0, 1.0), (1, -1.0)] {
                let mut case = Case::new(1.0);
                if which == 1 {
                    case.stiffness[n] += sign * h;
                } else {
                    case.damping[n] += sign * h;
                }
                let (k, b) = (case.stiffness[n], case.damping[n]);
                let q = C::new(k - 0.25 * b * b, 0.0).sqrt();
                for (j, big_q) in [(2 * n, q), (2 * n + 1, -q)] {
                    let p = C::new(-0.5 * b, 0.0) + C::new(0.0, 1.0) * big_q;
                    // A_p ∝ e^{s_p p}/Q at fixed force: the slope's definition
                    let a0 = base.amplitude[j] * base.root[j];
                    let p0 = C::new(-0.5 * base.damping[n], 0.0) + C::new(0.0, 1.0) * base.root[j];
                    case.amplitude[j] = a0 * (base.slope[j] * (p - p0)).exp() / big_q;
                    case.root[j] = big_q;
                    case.decay[j] = (p * case.dt).exp();
                }
                // only order n's own column of the shapes: one order's partial
                for c in 0..3 {
                    for m in 0..case.stiffness.len() {
                        if m != n {
                            case.shape[c * case.stiffness.len() + m] = 0.0;
                        }
                    }
                }
                moved[slot] = case.run(false);
            }
            let mut single = Case::new(1.0);
            for c in 0..3 {
                for m in 0..single.stiffness.len() {
                    if m != n {
                        single.shape[c * single.stiffness.len() + m] = 0.0;
                    }
                }
            }
            let analytic = single.run(true);
            for f in 0..base.omega.len() {
                for c in 0..3 {
                    let numeric = (moved[0][f * 3 + c] - moved[1][f * 3 + c]) / (2.0 * h);
                    let got = analytic[which * plane + f * 3 + c];
                    assert!(
                        (numeric - got).norm() <= 1e-5 * got.norm().max(1e-12),
                        "plane {which} at {f}, {c}: {numeric} against {got}"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let case = Case::new(1.0);
        let bins = Bins {
            omega: &case.omega,
            step_back: &case.step_back,
            over_force: &case.over_force,
        };
        let orders = Orders {
            stiffness: &case.stiffness,
            damping: &case.damping,
            root: &case.root,
            decay: &case.decay,
            amplitude: &case.amplitude,
            slope: None,
        };
        let record = Record {
            gain: 1.0,
            power: 2,
            dt: case.dt,
        };
        let shapes = Shapes {
            channels: 3,
            value: &case.shape,
            stiffness: &[],
            damping: &[],
        };
        let mut out = vec![C::new(0.0, 0.0); case.omega.len() * 3];
        assert!(truncated_frf_into(&bins, &orders, record, &shapes, &mut out).is_ok());
        let mut short = vec![C::new(0.0, 0.0); 5];
        assert!(truncated_frf_into(&bins, &orders, record, &shapes, &mut short).is_err());
        let three = Record { power: 3, ..record };
        assert!(truncated_frf_into(&bins, &orders, three, &shapes, &mut out).is_err());
        let odd = Shapes {
            value: &case.shape[..7],
            ..shapes
        };
        assert!(truncated_frf_into(&bins, &orders, record, &odd, &mut out).is_err());
        let needs_slope = Shapes {
            stiffness: &case.shape,
            ..shapes
        };
        assert!(truncated_frf_into(&bins, &orders, record, &needs_slope, &mut out).is_err());
        let nan = [f64::NAN; 40];
        let bad = Bins {
            omega: &nan,
            ..bins
        };
        assert!(truncated_frf_into(&bad, &orders, record, &shapes, &mut out).is_err());
        let few = Orders {
            root: &case.root[..3],
            ..orders
        };
        assert!(truncated_frf_into(&bins, &few, record, &shapes, &mut out).is_err());
    }
}
