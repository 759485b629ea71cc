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
use crate::lanes::{isa_variants, Isa};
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

/// The bins' values as columns of plain numbers (re and im apart), so that a loop over the bins with
/// one order's constants vectorises: ω, (iω)^k, e^{−iωΔ}, 1/F(ω).
struct BinColumns {
    omega: Vec<f64>,
    num: (Vec<f64>, Vec<f64>),
    step_back: (Vec<f64>, Vec<f64>),
    over_force: (Vec<f64>, Vec<f64>),
}

fn columns(x: impl Iterator<Item = C>) -> (Vec<f64>, Vec<f64>) {
    x.map(|z| (z.re, z.im)).unzip()
}

impl BinColumns {
    fn new(bins: &Bins<'_>, power: u32) -> BinColumns {
        BinColumns {
            omega: bins.omega.to_vec(),
            num: columns(bins.omega.iter().map(|&w| i_omega_power(w, power))),
            step_back: columns(bins.step_back.iter().copied()),
            over_force: columns(bins.over_force.iter().copied()),
        }
    }
}

/// Bins per block of the loop (its sums stay in the first-level cache).
const BLOCK: usize = 32;

/// One pole's constants: e^{pΔ}, A_p, s_p and its partials' factors ([`pole_factors`]).
#[derive(Clone, Copy)]
struct Pole {
    decay: C,
    amplitude: C,
    slope: C,
    factors: [C; 4],
}

impl Pole {
    fn new(orders: &Orders<'_>, slope: &[C], j: usize) -> Pole {
        Pole {
            decay: orders.decay[j],
            amplitude: orders.amplitude[j],
            slope: slope.get(j).copied().unwrap_or_default(),
            factors: pole_factors(orders.root[j], orders.damping[j / 2]),
        }
    }
}

/// One order's value, ∂/∂ω_n² and ∂/∂(c/m) at every bin, re and im apart.
struct OrderTerms {
    parts: [(Vec<f64>, Vec<f64>); 3],
}

impl OrderTerms {
    fn new(n_bins: usize) -> OrderTerms {
        OrderTerms {
            parts: std::array::from_fn(|_| (vec![0.0; n_bins], vec![0.0; n_bins])),
        }
    }

    /// The value (0), ∂/∂ω_n² (1) or ∂/∂(c/m) (2): (re, im) over the bins.
    #[inline(always)]
    fn part(&self, which: usize, n_bins: usize) -> (&[f64], &[f64]) {
        let (re, im) = &self.parts[which];
        (&re[..n_bins], &im[..n_bins])
    }

    /// The order of ω_n² `k` and c_n/m `b` at every bin (the module's formulas); the partials only
    /// with `partials`. Every column is cut to the bins' length first, so that the loop indexes
    /// without bounds checks and vectorises.
    #[inline(always)]
    fn fill(
        &mut self,
        bins: &BinColumns,
        k: f64,
        b: f64,
        poles: &[Pole; 2],
        record: Record,
        partials: bool,
    ) {
        if partials {
            self.fill_with::<true>(bins, k, b, poles, record);
        } else {
            self.fill_with::<false>(bins, k, b, poles, record);
        }
    }

    #[inline(always)]
    fn fill_with<const PARTIALS: bool>(
        &mut self,
        bins: &BinColumns,
        k: f64,
        b: f64,
        poles: &[Pole; 2],
        record: Record,
    ) {
        let n = bins.omega.len();
        let omega = &bins.omega[..n];
        let (z_re, z_im) = (&bins.step_back.0[..n], &bins.step_back.1[..n]);
        let (f_re, f_im) = (&bins.over_force.0[..n], &bins.over_force.1[..n]);
        let (n_re, n_im) = (&bins.num.0[..n], &bins.num.1[..n]);
        let [(v_re, v_im), (k_re, k_im), (c_re, c_im)] = &mut self.parts;
        let (v_re, v_im) = (&mut v_re[..n], &mut v_im[..n]);
        let (k_re, k_im) = (&mut k_re[..n], &mut k_im[..n]);
        let (c_re, c_im) = (&mut c_re[..n], &mut c_im[..n]);
        for f in 0..n {
            let w = omega[f];
            let z = C::new(z_re[f], z_im[f]);
            let over_f = C::new(f_re[f], f_im[f]);
            let num = C::new(n_re[f], n_im[f]);
            let den = C::new(k - w * w, w * b);
            let over_den = reciprocal(den);
            let direct = record.gain * (num * over_den);
            let mut tail = C::new(0.0, 0.0);
            let (mut tail_k, mut tail_c) = (C::new(0.0, 0.0), C::new(0.0, 0.0));
            for pole in poles {
                let ez = pole.decay * z;
                let one_less = reciprocal(1.0 - ez);
                let t = pole.amplitude * one_less;
                tail += t;
                if PARTIALS {
                    let g = pole.slope + record.dt * ez * one_less;
                    let [dp_k, dq_k, dp_c, dq_c] = pole.factors;
                    tail_k += t * (g * dp_k - dq_k);
                    tail_c += t * (g * dp_c - dq_c);
                }
            }
            let value = direct - tail * over_f;
            (v_re[f], v_im[f]) = (value.re, value.im);
            if PARTIALS {
                let d_direct = -direct * over_den;
                let d_k = d_direct - tail_k * over_f;
                let d_c = d_direct * C::new(0.0, w) - tail_c * over_f;
                (k_re[f], k_im[f]) = (d_k.re, d_k.im);
                (c_re[f], c_im[f]) = (d_c.re, d_c.im);
            }
        }
    }
}

isa_variants! {
    /// One block's sums over the orders (ω_n², c_n/m and the poles of each in `order_constants`):
    /// each order's terms ([`OrderTerms::fill`]) times each plane's weights, added into `sums`
    /// (plane by plane and channel by channel, a row over the block's bins each, re then im), in the
    /// orders' order whatever the instruction set.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn block_sums(
        isa: Isa,
        columns: &BinColumns,
        order_constants: (&[f64], &[f64], &[[Pole; 2]]),
        record: Record,
        partials: bool,
        matrices: &[(&[f64], usize)],
        channels: usize,
        terms: &mut OrderTerms,
        sums: &mut [f64]
    ) {
        let (stiffness, damping, poles) = order_constants;
        let (n_orders, nb) = (stiffness.len(), columns.omega.len());
        for (n, poles) in poles.iter().enumerate() {
            terms.fill(columns, stiffness[n], damping[n], poles, record, partials);
            for (p, &(weights, which)) in matrices.iter().enumerate() {
                let (t_re, t_im) = terms.part(which, nb);
                for c in 0..channels {
                    let s = weights[c * n_orders + n];
                    let row = &mut sums[(p * channels + c) * 2 * nb..(p * channels + c + 1) * 2 * nb];
                    let (re, im) = row.split_at_mut(nb);
                    for ((acc, &t), (acc_i, &t_i)) in re.iter_mut().zip(t_re).zip(im.iter_mut().zip(t_im)) {
                        *acc += t * s;
                        *acc_i += t_i * s;
                    }
                }
            }
        }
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
    let cell = channels * n_orders;
    let matrices: Vec<(&[f64], usize)> = std::iter::once((shapes.value, 0))
        .chain(shapes.stiffness.chunks_exact(cell).map(|m| (m, 1)))
        .chain(shapes.damping.chunks_exact(cell).map(|m| (m, 2)))
        .collect();
    let plane = n_bins * channels;
    let isa = Isa::detect();
    let poles: Vec<[Pole; 2]> = (0..n_orders)
        .map(|n| [2 * n, 2 * n + 1].map(|j| Pole::new(orders, slope, j)))
        .collect();
    // the bins in blocks whose sums (plane by plane and channel by channel, a row over the block's
    // bins each, re then im) stay in the first-level cache while every order adds to them
    let mut sums = vec![0.0; planes * channels * 2 * BLOCK];
    let mut terms = OrderTerms::new(BLOCK);
    for f0 in (0..n_bins).step_by(BLOCK) {
        let f1 = (f0 + BLOCK).min(n_bins);
        let nb = f1 - f0;
        let block = Bins {
            omega: &bins.omega[f0..f1],
            step_back: &bins.step_back[f0..f1],
            over_force: &bins.over_force[f0..f1],
        };
        let columns = BinColumns::new(&block, record.power);
        let sums = &mut sums[..planes * channels * 2 * nb];
        sums.fill(0.0);
        let order_constants = (orders.stiffness, orders.damping, &poles[..]);
        block_sums(
            isa,
            &columns,
            order_constants,
            record,
            partials,
            &matrices,
            channels,
            &mut terms,
            sums,
        );
        for p in 0..planes {
            for c in 0..channels {
                let row = &sums[(p * channels + c) * 2 * nb..(p * channels + c + 1) * 2 * nb];
                let (re, im) = row.split_at(nb);
                for f in 0..nb {
                    out[p * plane + (f0 + f) * channels + c] = C::new(re[f], im[f]);
                }
            }
        }
    }
    Ok(())
}

/// The measured force's Laplace sums at the record's end, per pole p: L(p)·e^{p n_t} =
/// Σ_k c_k e^{p(ℓ₀ + kΔ)} and its derivative in p, Σ_k c'_k e^{p(ℓ₀ + kΔ)} (c'_k = ℓ_k c_k), over
/// the force's samples from the latest (lag ℓ₀ = n_t − t_last, k = 0) back, each times Δ; by
/// Horner's rule in e^{pΔ}, whose modulus is at most 1 for a damped pole, so the sums cannot
/// overflow however strongly a trial damps. Into `out`: two values a pole (the sum, the weighted
/// sum).
pub fn force_laplace_sums_into(
    poles: &[C],
    samples: &[f64],
    weighted: &[f64],
    first_lag: f64,
    dt: f64,
    out: &mut [C],
) -> Result<()> {
    check_len("weighted", weighted, samples.len(), "a force sample")?;
    check_len("out", out, 2 * poles.len(), "pair a pole")?;
    if !(first_lag.is_finite() && dt.is_finite()) {
        return invalid("the first lag and the step must be finite");
    }
    for (&p, pair) in poles.iter().zip(out.chunks_exact_mut(2)) {
        let z = (p * dt).exp();
        let (mut sum, mut moment) = (C::new(0.0, 0.0), C::new(0.0, 0.0));
        for (&c, &w) in samples.iter().zip(weighted).rev() {
            sum = sum * z + c;
            moment = moment * z + w;
        }
        let start = (p * first_lag).exp();
        pair[0] = sum * start;
        pair[1] = moment * start;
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

        fn bins(&self) -> Bins<'_> {
            Bins {
                omega: &self.omega,
                step_back: &self.step_back,
                over_force: &self.over_force,
            }
        }

        /// The orders, with the poles' slopes where the partials are asked for.
        fn orders(&self, partials: bool) -> Orders<'_> {
            Orders {
                stiffness: &self.stiffness,
                damping: &self.damping,
                root: &self.root,
                decay: &self.decay,
                amplitude: &self.amplitude,
                slope: partials.then_some(&self.slope[..]),
            }
        }

        fn run(&self, partials: bool) -> Vec<C> {
            let (bins, orders) = (self.bins(), self.orders(partials));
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
    fn force_sums_are_the_direct_sums() {
        let dt = 1.0 / 8192.0;
        let samples: Vec<f64> = (0..81).map(|k| (0.04 * k as f64).sin() * dt).collect();
        let first_lag = 0.25;
        let lags: Vec<f64> = (0..81).map(|k| first_lag + k as f64 * dt).collect();
        let weighted: Vec<f64> = samples.iter().zip(&lags).map(|(c, l)| c * l).collect();
        let poles = [
            C::new(-20.0, 900.0),
            C::new(-20.0, -900.0),
            C::new(-3e3, 5e3),
        ];
        let mut out = [C::new(0.0, 0.0); 6];
        force_laplace_sums_into(&poles, &samples, &weighted, first_lag, dt, &mut out).unwrap();
        for (j, &p) in poles.iter().enumerate() {
            let direct: C = samples
                .iter()
                .zip(&lags)
                .map(|(&c, &l)| c * (p * l).exp())
                .sum();
            let moment: C = weighted
                .iter()
                .zip(&lags)
                .map(|(&c, &l)| c * (p * l).exp())
                .sum();
            assert!(
                (out[2 * j] - direct).norm() <= 1e-13 * direct.norm().max(1e-300),
                "{j}"
            );
            assert!(
                (out[2 * j + 1] - moment).norm() <= 1e-13 * moment.norm().max(1e-300),
                "{j}"
            );
        }
        let mut short = [C::new(0.0, 0.0); 5];
        assert!(
            force_laplace_sums_into(&poles, &samples, &weighted, first_lag, dt, &mut short)
                .is_err()
        );
        assert!(
            force_laplace_sums_into(&poles, &samples, &weighted[..3], first_lag, dt, &mut out)
                .is_err()
        );
        assert!(
            force_laplace_sums_into(&poles, &samples, &weighted, f64::NAN, dt, &mut out).is_err()
        );
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let case = Case::new(1.0);
        let (bins, orders) = (case.bins(), case.orders(false));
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
