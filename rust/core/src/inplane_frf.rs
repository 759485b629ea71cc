//! The in-plane ring's dynamic compliance per unit mass, order by order at many bins: the hot loop of
//! the in-plane fit (`python/tyre_ring/identify/inplane_fit.py`, which sums it over the orders with
//! the sensors' shapes). docs/rotating.md, "The equations, order by order": per order n the dynamic
//! stiffness per unit mass is the 2×2 matrix [[a, i x], [−i x, d]] with
//! a = K_ww − ω² + iωC_ww, d = K_vv − ω² + iωC_vv and x = Im K_wv, so its inverse's ww entry is
//! ww = d / (a d − x²), and ∂ww/∂a = −ww², ∂ww/∂d = −(x/det)², ∂ww/∂x = 2 x ww/det.
//!
//! Arrays are row-major (n_bins × n_orders), real and imaginary parts apart (what the sum over orders,
//! a real matrix product each, takes).

use crate::error::{invalid, Result};

/// The order matrices' entries per unit mass, one value per order: K_ww, K_vv, Im K_wv, C_ww, C_vv.
#[derive(Debug, Clone, Copy)]
pub struct OrderEntries<'a> {
    pub k_ww: &'a [f64],
    pub k_vv: &'a [f64],
    pub k_wv: &'a [f64],
    pub c_ww: &'a [f64],
    pub c_vv: &'a [f64],
}

impl OrderEntries<'_> {
    /// The number of orders, or an error when the five entries differ in length.
    pub fn orders(&self) -> Result<usize> {
        let n = self.k_ww.len();
        let lengths = [
            self.k_vv.len(),
            self.k_wv.len(),
            self.c_ww.len(),
            self.c_vv.len(),
        ];
        if lengths.iter().any(|&m| m != n) {
            return invalid(format!(
                "the order entries must have one value per order each: got lengths {n}, {lengths:?}"
            ));
        }
        Ok(n)
    }
}

/// ww per bin and order, (re, im), each n_bins × n_orders.
#[derive(Debug, Clone, PartialEq)]
pub struct Compliance {
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

/// ww and its partial derivatives: `ww` as in [`compliance`]; `partial_re`/`partial_im` are
/// n_bins × 3 n_orders, each row ∂ww/∂a of every order, then ∂ww/∂d, then ∂ww/∂x.
#[derive(Debug, Clone, PartialEq)]
pub struct CompliancePartials {
    pub ww: Compliance,
    pub partial_re: Vec<f64>,
    pub partial_im: Vec<f64>,
}

/// One order at one bin ω from its entries [K_ww, K_vv, Im K_wv, C_ww, C_vv]: (ww, 1/det) as (re, im)
/// pairs.
#[inline]
fn order_at(w: f64, [k_ww, k_vv, x, c_ww, c_vv]: [f64; 5]) -> ((f64, f64), (f64, f64)) {
    let w2 = w * w;
    let (ar, ai) = (k_ww - w2, w * c_ww);
    let (dr, di) = (k_vv - w2, w * c_vv);
    let det_re = ar * dr - ai * di - x * x;
    let det_im = ar * di + ai * dr;
    let scale = 1.0 / (det_re * det_re + det_im * det_im);
    let (ir, ii) = (det_re * scale, -det_im * scale);
    ((dr * ir - di * ii, dr * ii + di * ir), (ir, ii))
}

impl OrderEntries<'_> {
    /// Order n's five entries (n below [`OrderEntries::orders`]).
    #[inline]
    fn at(&self, n: usize) -> [f64; 5] {
        [
            self.k_ww[n],
            self.k_vv[n],
            self.k_wv[n],
            self.c_ww[n],
            self.c_vv[n],
        ]
    }
}

fn check_omega(omega: &[f64]) -> Result<()> {
    if omega.iter().any(|w| !w.is_finite()) {
        return invalid("the angular frequencies must be finite");
    }
    Ok(())
}

fn check_out(name: &str, out: &[f64], len: usize) -> Result<()> {
    if out.len() != len {
        return invalid(format!(
            "{name} holds {} values for {len} (n_bins × n_orders, or × 3 n_orders for the partials)",
            out.len()
        ));
    }
    Ok(())
}

/// ww = d / (a d − x²) for every bin of `omega` (rad/s) and every order of `entries`, written to
/// `re` and `im` (n_bins × n_orders each).
pub fn compliance_into(
    omega: &[f64],
    entries: &OrderEntries<'_>,
    re: &mut [f64],
    im: &mut [f64],
) -> Result<()> {
    let n_orders = entries.orders()?;
    check_omega(omega)?;
    let cells = omega.len() * n_orders;
    check_out("ww_re", re, cells)?;
    check_out("ww_im", im, cells)?;
    if n_orders == 0 {
        return Ok(());
    }
    let rows = re
        .chunks_exact_mut(n_orders)
        .zip(im.chunks_exact_mut(n_orders));
    for ((re, im), &w) in rows.zip(omega) {
        for (n, (r, i)) in re.iter_mut().zip(im.iter_mut()).enumerate() {
            ((*r, *i), _) = order_at(w, entries.at(n));
        }
    }
    Ok(())
}

/// [`compliance_into`], allocating.
pub fn compliance(omega: &[f64], entries: &OrderEntries<'_>) -> Result<Compliance> {
    let cells = omega.len() * entries.orders()?;
    let (mut re, mut im) = (vec![0.0; cells], vec![0.0; cells]);
    compliance_into(omega, entries, &mut re, &mut im)?;
    Ok(Compliance { re, im })
}

/// The buffers [`compliance_partials_into`] writes: ww (n_bins × n_orders, re and im) and its
/// partials (n_bins × 3 n_orders, re and im).
pub struct PartialsOut<'a> {
    pub ww_re: &'a mut [f64],
    pub ww_im: &'a mut [f64],
    pub partial_re: &'a mut [f64],
    pub partial_im: &'a mut [f64],
}

/// [`compliance_into`] and the partial derivatives of ww in a, d and x (the module's formulas): each
/// row of the partials holds ∂ww/∂a of every order, then ∂ww/∂d, then ∂ww/∂x.
pub fn compliance_partials_into(
    omega: &[f64],
    entries: &OrderEntries<'_>,
    out: PartialsOut<'_>,
) -> Result<()> {
    let n_orders = entries.orders()?;
    check_omega(omega)?;
    let cells = omega.len() * n_orders;
    check_out("ww_re", out.ww_re, cells)?;
    check_out("ww_im", out.ww_im, cells)?;
    check_out("partial_re", out.partial_re, 3 * cells)?;
    check_out("partial_im", out.partial_im, 3 * cells)?;
    if n_orders == 0 {
        return Ok(());
    }
    let rows = out
        .ww_re
        .chunks_exact_mut(n_orders)
        .zip(out.ww_im.chunks_exact_mut(n_orders))
        .zip(out.partial_re.chunks_exact_mut(3 * n_orders))
        .zip(out.partial_im.chunks_exact_mut(3 * n_orders));
    for ((((re, im), pre), pim), &w) in rows.zip(omega) {
        let (pa_re, rest_re) = pre.split_at_mut(n_orders);
        let (pd_re, px_re) = rest_re.split_at_mut(n_orders);
        let (pa_im, rest_im) = pim.split_at_mut(n_orders);
        let (pd_im, px_im) = rest_im.split_at_mut(n_orders);
        for n in 0..n_orders {
            let e = entries.at(n);
            let ((wr, wi), (ir, ii)) = order_at(w, e);
            re[n] = wr;
            im[n] = wi;
            // ∂ww/∂a = −ww²
            pa_re[n] = -(wr * wr - wi * wi);
            pa_im[n] = -(2.0 * wr * wi);
            // ∂ww/∂d = −(x/det)²
            let (xr, xi) = (e[2] * ir, e[2] * ii);
            pd_re[n] = -(xr * xr - xi * xi);
            pd_im[n] = -(2.0 * xr * xi);
            // ∂ww/∂x = 2 x ww/det
            px_re[n] = 2.0 * (xr * wr - xi * wi);
            px_im[n] = 2.0 * (xr * wi + xi * wr);
        }
    }
    Ok(())
}

/// [`compliance_partials_into`], allocating.
pub fn compliance_partials(
    omega: &[f64],
    entries: &OrderEntries<'_>,
) -> Result<CompliancePartials> {
    let cells = omega.len() * entries.orders()?;
    let (mut re, mut im) = (vec![0.0; cells], vec![0.0; cells]);
    let (mut pre, mut pim) = (vec![0.0; 3 * cells], vec![0.0; 3 * cells]);
    let out = PartialsOut {
        ww_re: &mut re,
        ww_im: &mut im,
        partial_re: &mut pre,
        partial_im: &mut pim,
    };
    compliance_partials_into(omega, entries, out)?;
    Ok(CompliancePartials {
        ww: Compliance { re, im },
        partial_re: pre,
        partial_im: pim,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    type C = Complex<f64>;

    struct Case {
        omega: Vec<f64>,
        k: [Vec<f64>; 3],
        c: [Vec<f64>; 2],
    }

    impl Case {
        fn new() -> Case {
            let n = 7;
            let order = |scale: f64, power: i32| -> Vec<f64> {
                (0..n)
                    .map(|i| scale * (1.0 + (i as f64).powi(power)))
                    .collect()
            };
            Case {
                omega: (1..40)
                    .map(|k| 2.0 * std::f64::consts::PI * 13.0 * k as f64)
                    .collect(),
                k: [order(3e5, 2), order(1e5, 2), order(2e4, 1)],
                c: [order(60.0, 0), order(40.0, 0)],
            }
        }

        fn entries(&self) -> OrderEntries<'_> {
            OrderEntries {
                k_ww: &self.k[0],
                k_vv: &self.k[1],
                k_wv: &self.k[2],
                c_ww: &self.c[0],
                c_vv: &self.c[1],
            }
        }

        /// The module's formulas in complex arithmetic: (ww, ∂ww/∂a, ∂ww/∂d, ∂ww/∂x).
        fn direct(&self, k: usize, n: usize) -> [C; 4] {
            let w = self.omega[k];
            let i = C::new(0.0, 1.0);
            let a = C::new(self.k[0][n] - w * w, 0.0) + i * w * self.c[0][n];
            let d = C::new(self.k[1][n] - w * w, 0.0) + i * w * self.c[1][n];
            let x = self.k[2][n];
            let det = a * d - x * x;
            let ww = d / det;
            [ww, -ww * ww, -(x / det) * (x / det), 2.0 * x * ww / det]
        }
    }

    fn close(got: (f64, f64), want: C) -> bool {
        (C::new(got.0, got.1) - want).norm() <= 1e-13 * want.norm()
    }

    #[test]
    fn compliance_is_the_inverse_dynamic_stiffness() {
        let case = Case::new();
        let e = case.entries();
        let got = compliance(&case.omega, &e).unwrap();
        let with = compliance_partials(&case.omega, &e).unwrap();
        assert_eq!(got, with.ww, "both paths give the same bits");
        let n = case.k[0].len();
        for k in 0..case.omega.len() {
            for j in 0..n {
                let want = case.direct(k, j);
                let cell = k * n + j;
                assert!(
                    close((got.re[cell], got.im[cell]), want[0]),
                    "ww at {k}, {j}"
                );
                for (p, wanted) in want[1..].iter().enumerate() {
                    let at = 3 * k * n + p * n + j;
                    let pair = (with.partial_re[at], with.partial_im[at]);
                    assert!(close(pair, *wanted), "partial {p} at {k}, {j}");
                }
            }
        }
    }

    #[test]
    fn partials_are_the_derivatives() {
        // central differences of ww in K_ww (a), K_vv (d) and Im K_wv (x), each entry of one order
        let mut case = Case::new();
        let (k, n) = (11, 3);
        let base = compliance_partials(&case.omega, &case.entries()).unwrap();
        let n_orders = case.k[0].len();
        for entry in 0..3 {
            let h = 1e-6 * case.k[entry][n].abs();
            let mut ww = [C::new(0.0, 0.0); 2];
            for (slot, sign) in [(0, 1.0), (1, -1.0)] {
                case.k[entry][n] += sign * h;
                let c = compliance(&case.omega, &case.entries()).unwrap();
                ww[slot] = C::new(c.re[k * n_orders + n], c.im[k * n_orders + n]);
                case.k[entry][n] -= sign * h;
            }
            let numeric = (ww[0] - ww[1]) / (2.0 * h);
            let at = 3 * k * n_orders + entry * n_orders + n;
            let analytic = C::new(base.partial_re[at], base.partial_im[at]);
            assert!(
                (numeric - analytic).norm() <= 1e-6 * analytic.norm(),
                "entry {entry}"
            );
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let case = Case::new();
        let short = [1.0];
        let e = OrderEntries {
            c_vv: &short,
            ..case.entries()
        };
        assert!(compliance(&case.omega, &e).is_err());
        assert!(compliance_partials(&case.omega, &e).is_err());
        assert!(compliance(&[f64::NAN], &case.entries()).is_err());
        let mut small = [0.0; 3];
        let mut other = [0.0; 3];
        assert!(compliance_into(&case.omega, &case.entries(), &mut small, &mut other).is_err());
        let empty = compliance(&[], &case.entries()).unwrap();
        assert!(empty.re.is_empty() && empty.im.is_empty());
    }
}
