//! The ring tyre (docs/physics.md §1): N radial mass elements tied to the rim and to their neighbours.

use crate::error::{invalid, Result};
use nalgebra::DMatrix;

/// Parameters of a ring. SI units throughout; every array has one entry per element (mass, s_f, d_f)
/// or per link (s_n, d_n: link i joins elements i and i+1 mod N).
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    /// Outer diameter D of the tyre, m.
    pub diameter: f64,
    /// Mass of each element m_i, kg (> 0).
    pub mass: Vec<f64>,
    /// Element-to-rim stiffness S_f,i, N/m (>= 0).
    pub s_f: Vec<f64>,
    /// Element-to-rim damping D_f,i, N·s/m (>= 0).
    pub d_f: Vec<f64>,
    /// Link stiffness S_n,i between elements i and i+1, N/m (>= 0).
    pub s_n: Vec<f64>,
    /// Link damping D_n,i between elements i and i+1, N·s/m (>= 0).
    pub d_n: Vec<f64>,
    /// Bending stiffness S_b coupling second neighbours (discrete fourth difference), N/m (>= 0).
    pub s_b: f64,
}

/// The scalar parameters of a uniform ring: the fast path of the kernels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    pub mass: f64,
    pub s_f: f64,
    pub d_f: f64,
    pub s_n: f64,
    pub d_n: f64,
    pub s_b: f64,
}

fn check_array(name: &str, unit: &str, values: &[f64], n: usize, positive: bool) -> Result<()> {
    if values.len() != n {
        return invalid(format!(
            "{name} has {} entries but the ring has {n} elements",
            values.len()
        ));
    }
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return invalid(format!("{name}[{i}] = {v} is not finite"));
        }
        if positive && v <= 0.0 {
            return invalid(format!("{name}[{i}] = {v} {unit} must be positive"));
        }
        if v < 0.0 {
            return invalid(format!("{name}[{i}] = {v} {unit} must not be negative"));
        }
    }
    Ok(())
}

impl Ring {
    /// Checked constructor: every parameter finite, masses positive, stiffness and damping not negative,
    /// N >= 3, and some stiffness somewhere (a ring of free masses has nothing to vibrate).
    pub fn new(
        diameter: f64,
        mass: Vec<f64>,
        s_f: Vec<f64>,
        d_f: Vec<f64>,
        s_n: Vec<f64>,
        d_n: Vec<f64>,
        s_b: f64,
    ) -> Result<Ring> {
        let n = mass.len();
        if n < 3 {
            return invalid(format!("a ring needs at least 3 elements, got {n}"));
        }
        if !(diameter.is_finite() && diameter > 0.0) {
            return invalid(format!(
                "diameter = {diameter} m must be positive and finite"
            ));
        }
        check_array("mass", "kg", &mass, n, true)?;
        check_array("s_f", "N/m", &s_f, n, false)?;
        check_array("d_f", "N·s/m", &d_f, n, false)?;
        check_array("s_n", "N/m", &s_n, n, false)?;
        check_array("d_n", "N·s/m", &d_n, n, false)?;
        if !(s_b.is_finite() && s_b >= 0.0) {
            return invalid(format!("s_b = {s_b} N/m must be finite and not negative"));
        }
        if s_f.iter().all(|&v| v == 0.0) && s_n.iter().all(|&v| v == 0.0) && s_b == 0.0 {
            return invalid(
                "the ring has no stiffness at all (s_f, s_n and s_b all zero): nothing would vibrate",
            );
        }
        Ok(Ring {
            diameter,
            mass,
            s_f,
            d_f,
            s_n,
            d_n,
            s_b,
        })
    }

    /// A uniform ring of `n` elements.
    pub fn uniform(n: usize, diameter: f64, p: Uniform) -> Result<Ring> {
        Ring::new(
            diameter,
            vec![p.mass; n],
            vec![p.s_f; n],
            vec![p.d_f; n],
            vec![p.s_n; n],
            vec![p.d_n; n],
            p.s_b,
        )
    }

    /// Number of elements N.
    pub fn n(&self) -> usize {
        self.mass.len()
    }

    /// Radius R = D/2, m.
    pub fn radius(&self) -> f64 {
        0.5 * self.diameter
    }

    /// Arc length between neighbouring elements, Δ = πD/N, m.
    pub fn spacing(&self) -> f64 {
        std::f64::consts::PI * self.diameter / self.n() as f64
    }

    /// Angle of element i, θ_i = 2πi/N, rad.
    pub fn angle(&self, i: usize) -> f64 {
        2.0 * std::f64::consts::PI * i as f64 / self.n() as f64
    }

    /// Arc distance along the ring between elements a and b (the shorter way round), m.
    pub fn arc_distance(&self, a: usize, b: usize) -> f64 {
        let n = self.n();
        let d = a.abs_diff(b) % n;
        d.min(n - d) as f64 * self.spacing()
    }

    /// The scalar parameters when every element and link is the same (bit-equal), else None.
    pub fn as_uniform(&self) -> Option<Uniform> {
        // no early exit: the compiler compares a vector of elements at a time
        let same = |v: &[f64]| v.iter().fold(true, |all, &x| all & (x == v[0]));
        (same(&self.mass)
            && same(&self.s_f)
            && same(&self.d_f)
            && same(&self.s_n)
            && same(&self.d_n))
        .then_some(Uniform {
            mass: self.mass[0],
            s_f: self.s_f[0],
            d_f: self.d_f[0],
            s_n: self.s_n[0],
            d_n: self.d_n[0],
            s_b: self.s_b,
        })
    }

    /// True when the ring has no damping at all.
    pub fn is_undamped(&self) -> bool {
        self.d_f.iter().chain(&self.d_n).all(|&c| c == 0.0)
    }

    /// The internal force on element i (springs and dampers only), N.
    pub fn element_force(&self, i: usize, x: &[f64], v: &[f64]) -> f64 {
        let n = self.n();
        let ip = (i + 1) % n;
        let im = (i + n - 1) % n;
        let mut force = -self.s_f[i] * x[i]
            - self.d_f[i] * v[i]
            - self.s_n[i] * (x[i] - x[ip])
            - self.s_n[im] * (x[i] - x[im])
            - self.d_n[i] * (v[i] - v[ip])
            - self.d_n[im] * (v[i] - v[im]);
        if self.s_b != 0.0 {
            let ipp = (i + 2) % n;
            let imm = (i + n - 2) % n;
            force -= self.s_b * (x[imm] - 4.0 * x[im] + 6.0 * x[i] - 4.0 * x[ip] + x[ipp]);
        }
        force
    }

    /// Stiffness matrix K (N×N, symmetric): internal force = −K x − C v.
    pub fn stiffness_matrix(&self) -> DMatrix<f64> {
        let n = self.n();
        let mut k = DMatrix::zeros(n, n);
        for i in 0..n {
            let ip = (i + 1) % n;
            k[(i, i)] += self.s_f[i];
            // link i between i and i+1
            k[(i, i)] += self.s_n[i];
            k[(ip, ip)] += self.s_n[i];
            k[(i, ip)] -= self.s_n[i];
            k[(ip, i)] -= self.s_n[i];
            if self.s_b != 0.0 {
                let stencil = [1.0, -4.0, 6.0, -4.0, 1.0];
                for (o, w) in stencil.iter().enumerate() {
                    let j = (i + n + o - 2) % n;
                    k[(i, j)] += self.s_b * w;
                }
            }
        }
        k
    }

    /// Damping matrix C (N×N, symmetric).
    pub fn damping_matrix(&self) -> DMatrix<f64> {
        let n = self.n();
        let mut c = DMatrix::zeros(n, n);
        for i in 0..n {
            let ip = (i + 1) % n;
            c[(i, i)] += self.d_f[i] + self.d_n[i];
            c[(ip, ip)] += self.d_n[i];
            c[(i, ip)] -= self.d_n[i];
            c[(ip, i)] -= self.d_n[i];
        }
        c
    }
}

/// The force law chosen once per run: scalar coefficients for the uniform ring, per-element arrays else.
#[derive(Debug, Clone, Copy)]
pub enum ForceLaw<'a> {
    Uniform(Uniform),
    General(&'a Ring),
}

impl<'a> ForceLaw<'a> {
    pub fn new(ring: &'a Ring) -> ForceLaw<'a> {
        match ring.as_uniform() {
            Some(u) => ForceLaw::Uniform(u),
            None => ForceLaw::General(ring),
        }
    }

    /// Acceleration of every element from the springs and dampers, plus f/m when a force is given.
    #[inline(always)]
    pub fn acceleration(
        &self,
        ring: &Ring,
        x: &[f64],
        v: &[f64],
        f: Option<&[f64]>,
        a: &mut [f64],
    ) {
        match self {
            ForceLaw::Uniform(u) => uniform_acceleration(u, x, v, a),
            ForceLaw::General(r) => {
                for (i, ai) in a.iter_mut().enumerate() {
                    *ai = r.element_force(i, x, v) / r.mass[i];
                }
            }
        }
        if let Some(f) = f {
            for ((ai, fi), mi) in a.iter_mut().zip(f).zip(&ring.mass) {
                *ai += fi / mi;
            }
        }
    }
}

/// The uniform ring's acceleration of one element from its neighbours: the one formula that every
/// path of the kernel evaluates (the scalar element loop, its vectorised interior and the lane kernel
/// of [`crate::lanes`]), so that they agree to the bit. `xmm`, `xpp` (second neighbours) only enter
/// when `BENDING` is true and `s_b` is not zero. Rust never contracts `a * b + c` into a fused
/// multiply-add, so vectorised copies of this code round exactly like the scalar one.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn uniform_formula<const BENDING: bool>(
    c: &Coefficients,
    xmm: f64,
    xm: f64,
    xi: f64,
    xp: f64,
    xpp: f64,
    vm: f64,
    vi: f64,
    vp: f64,
) -> f64 {
    let f =
        -c.s_f * xi - c.d_f * vi - c.s_n * (2.0 * xi - (xm + xp)) - c.d_n * (2.0 * vi - (vm + vp));
    let a = f * c.inv_m;
    if BENDING && c.s_b != 0.0 {
        let near = xm + xp;
        let far = xmm + xpp;
        a - c.s_b * (far - 4.0 * near + 6.0 * xi) * c.inv_m
    } else {
        a
    }
}

/// The coefficients of [`uniform_formula`]: those of a [`Uniform`] ring with 1/m computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Coefficients {
    pub s_f: f64,
    pub d_f: f64,
    pub s_n: f64,
    pub d_n: f64,
    pub s_b: f64,
    pub inv_m: f64,
}

impl Coefficients {
    pub fn of(u: &Uniform) -> Coefficients {
        Coefficients {
            s_f: u.s_f,
            d_f: u.d_f,
            s_n: u.s_n,
            d_n: u.d_n,
            s_b: u.s_b,
            inv_m: 1.0 / u.mass,
        }
    }
}

/// One element of [`uniform_acceleration`], neighbours by explicit wrap (small rings).
fn element_acceleration(c: &Coefficients, i: usize, x: &[f64], v: &[f64]) -> f64 {
    let n = x.len();
    let wrap = |j: usize| j % n;
    let (imm, im, ip, ipp) = (
        wrap(i + 2 * n - 2),
        wrap(i + n - 1),
        wrap(i + 1),
        wrap(i + 2),
    );
    uniform_formula::<true>(c, x[imm], x[im], x[i], x[ip], x[ipp], v[im], v[i], v[ip])
}

/// Elements a block of the interior loop evaluates at once: one AVX-512 register of f64.
const BLOCK: usize = 8;

/// The smallest ring [`uniform_acceleration`] evaluates in blocks: its interior (N − 4 elements)
/// holds one whole block, and the seam's eight elements are distinct.
const BLOCKED_FROM: usize = BLOCK + 4;

/// The uniform ring's acceleration: scalar coefficients, every element by `uniform_formula`.
/// Neighbours enter as sums (x_{i−1} + x_{i+1}), so mirror-symmetric states stay symmetric to the bit.
/// The interior runs in blocks of `BLOCK` elements (the last one overlapping its predecessor
/// rather than a scalar remainder: it writes the same values again), the four elements at the
/// seam from a copy of the eight around it, so that no element needs an index wrapped.
#[inline(always)]
pub fn uniform_acceleration(u: &Uniform, x: &[f64], v: &[f64], a: &mut [f64]) {
    let n = x.len();
    assert!(v.len() == n && a.len() == n);
    let c = Coefficients::of(u);
    if n < BLOCKED_FROM {
        for (i, ai) in a.iter_mut().enumerate() {
            *ai = element_acceleration(&c, i, x, v);
        }
        return;
    }
    // the seam: elements n−2, n−1, 0, 1 and their neighbours, in ring order
    let xs = [
        x[n - 4],
        x[n - 3],
        x[n - 2],
        x[n - 1],
        x[0],
        x[1],
        x[2],
        x[3],
    ];
    let vs = [v[n - 3], v[n - 2], v[n - 1], v[0], v[1], v[2]];
    let mut seam = [0.0; 4];
    for (l, sl) in seam.iter_mut().enumerate() {
        *sl = uniform_formula::<true>(
            &c,
            xs[l],
            xs[l + 1],
            xs[l + 2],
            xs[l + 3],
            xs[l + 4],
            vs[l],
            vs[l + 1],
            vs[l + 2],
        );
    }
    [a[n - 2], a[n - 1], a[0], a[1]] = seam;
    if u.s_b != 0.0 {
        interior::<true>(&c, x, v, a);
    } else {
        interior::<false>(&c, x, v, a);
    }
}

/// Elements 2..N−2 of [`uniform_acceleration`] (N ≥ [`BLOCKED_FROM`]), [`BLOCK`] at a time.
#[inline(always)]
fn interior<const BENDING: bool>(c: &Coefficients, x: &[f64], v: &[f64], a: &mut [f64]) {
    let end = x.len() - 2;
    let mut start = 2;
    loop {
        let s = start.min(end - BLOCK);
        let (xb, vb) = (&x[s - 2..s + BLOCK + 2], &v[s - 1..s + BLOCK + 1]);
        for (l, al) in a[s..s + BLOCK].iter_mut().enumerate() {
            *al = uniform_formula::<BENDING>(
                c,
                if BENDING { xb[l] } else { 0.0 },
                xb[l + 1],
                xb[l + 2],
                xb[l + 3],
                if BENDING { xb[l + 4] } else { 0.0 },
                vb[l],
                vb[l + 1],
                vb[l + 2],
            );
        }
        if s + BLOCK == end {
            return;
        }
        start += BLOCK;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(n: usize) -> Ring {
        let mass: Vec<f64> = (0..n).map(|i| 0.05 + 0.001 * i as f64).collect();
        let s_f: Vec<f64> = (0..n).map(|i| 1.0e4 + 10.0 * i as f64).collect();
        let d_f = vec![0.5; n];
        let s_n: Vec<f64> = (0..n).map(|i| 2.0e5 - 100.0 * i as f64).collect();
        let d_n = vec![1.0; n];
        Ring::new(0.6, mass, s_f, d_f, s_n, d_n, 50.0).unwrap()
    }

    #[test]
    fn element_force_equals_matrices() {
        for n in [3, 4, 5, 9] {
            let r = ring(n);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
            let v: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
            let k = r.stiffness_matrix();
            let c = r.damping_matrix();
            let xv = nalgebra::DVector::from_vec(x.clone());
            let vv = nalgebra::DVector::from_vec(v.clone());
            let f = -(&k * xv) - (&c * vv);
            for i in 0..n {
                let e = r.element_force(i, &x, &v);
                assert!((e - f[i]).abs() < 1e-9 * e.abs().max(1.0), "n={n} i={i}");
            }
            assert!((&k - k.transpose()).norm() == 0.0);
        }
    }

    #[test]
    fn uniform_fast_path_equals_general() {
        // every size around the blocked loop's limits (the seam, one block, an overlapping last
        // block), with and without bending: the general law to rounding, the element formula
        // with wrapped neighbours to the bit
        for s_b in [0.0, 30.0] {
            for n in 3..=40 {
                let p = Uniform {
                    mass: 0.05,
                    s_f: 1.2e4,
                    d_f: 0.3,
                    s_n: 2.0e5,
                    d_n: 0.7,
                    s_b,
                };
                let r = Ring::uniform(n, 0.6, p).unwrap();
                let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
                let v: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
                let mut a = vec![f64::NAN; n];
                uniform_acceleration(&p, &x, &v, &mut a);
                let c = Coefficients::of(&p);
                for (i, ai) in a.iter().enumerate() {
                    let g = r.element_force(i, &x, &v) / p.mass;
                    assert!((ai - g).abs() <= 1e-9 * g.abs().max(1.0), "n={n} i={i}");
                    let e = element_acceleration(&c, i, &x, &v);
                    assert_eq!(ai.to_bits(), e.to_bits(), "n={n} i={i} s_b={s_b}");
                }
            }
        }
    }

    #[test]
    fn refuses_bad_parameters() {
        let ok = |m: f64, sf: f64| {
            Ring::new(
                0.6,
                vec![m; 4],
                vec![sf; 4],
                vec![0.0; 4],
                vec![1.0; 4],
                vec![0.0; 4],
                0.0,
            )
        };
        assert!(ok(0.05, 1.0).is_ok());
        assert!(ok(0.0, 1.0).is_err());
        assert!(ok(-1.0, 1.0).is_err());
        assert!(ok(f64::NAN, 1.0).is_err());
        assert!(ok(0.05, -1.0).is_err());
        assert!(ok(0.05, f64::INFINITY).is_err());
        // (diameter, mass, s_f, d_f, s_n, d_n) per element: too few elements, lengths that differ,
        // no stiffness at all, a negative diameter
        let bad: [(f64, [&[f64]; 5]); 4] = [
            (0.6, [&[1.0; 2], &[1.0; 2], &[0.0; 2], &[1.0; 2], &[0.0; 2]]),
            (0.6, [&[1.0; 4], &[1.0; 3], &[0.0; 4], &[1.0; 4], &[0.0; 4]]),
            (0.6, [&[1.0; 4], &[0.0; 4], &[0.0; 4], &[0.0; 4], &[0.0; 4]]),
            (
                -0.6,
                [&[1.0; 4], &[1.0; 4], &[0.0; 4], &[1.0; 4], &[0.0; 4]],
            ),
        ];
        for (diameter, [m, sf, df, sn, dn]) in bad {
            let r = Ring::new(
                diameter,
                m.into(),
                sf.into(),
                df.into(),
                sn.into(),
                dn.into(),
                0.0,
            );
            assert!(r.is_err(), "{diameter} {m:?} {sf:?} {df:?} {sn:?} {dn:?}");
        }
    }
}
