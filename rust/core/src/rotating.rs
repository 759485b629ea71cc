//! The rotating ring: a flexible ring on an elastic foundation with radial and tangential motion,
//! written in the frame that turns with the wheel at the spin Ω (docs/physics.md §7, docs/rotating.md).
//!
//! The ring is a continuum (radius R, mass per length μ) with membrane stiffness EA, bending
//! stiffness EI, an inflation pre-tension T₀ (with the pressure as a follower load), a hoop tension
//! α·μΩ²R² from the centrifugal load (α, the share the belt carries, is a parameter), and a radial
//! and a tangential foundation (k_r, k_t; dampers c_r, c_t) to the rim, which turns with the ring and
//! carries the rest of the centrifugal load, (1 − α)μΩ²R, with its geometric stiffness.
//! It is discretised by Fourier truncation: a uniform ring decouples exactly into its orders
//! n = 0..=n_max, each a 2-degree-of-freedom complex system for the amplitudes (W, V) of
//! w = Re Σ W_n e^{inθ}, v = Re Σ V_n e^{inθ} (θ the material angle):
//!
//!   M ü + (G + C) u̇ + K(Ω) u = f,   M = μ I,   G = 2μΩ [[0, −1], [1, 0]],
//!
//! so that each order's dispersion is exact. `radial_only` keeps w alone (v ≡ 0 and no membrane
//! term): a tensioned string on a foundation, the paper's model in the rotating frame.
//!
//! Everything is per unit length (forces in N/m, stiffness in N/m²).

use crate::error::{invalid, Error, Result};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// A complex number of f64.
pub type C64 = Complex<f64>;

const I: C64 = Complex { re: 0.0, im: 1.0 };

fn c(re: f64) -> C64 {
    Complex::new(re, 0.0)
}

/// Parameters of the rotating ring, SI units, per unit length of the belt.
#[derive(Debug, Clone, PartialEq)]
pub struct RotatingRing {
    /// Belt radius R, m.
    pub radius: f64,
    /// Mass per length μ, kg/m.
    pub mass_per_length: f64,
    /// Membrane (extensional) stiffness EA, N.
    pub membrane_stiffness: f64,
    /// Bending stiffness EI, N·m².
    pub bending_stiffness: f64,
    /// Pre-tension T₀ = p·b·R from the inflation pressure, N.
    pub pretension: f64,
    /// Radial foundation stiffness k_r, N/m².
    pub radial_stiffness: f64,
    /// Tangential foundation stiffness k_t, N/m².
    pub tangential_stiffness: f64,
    /// Radial foundation damping c_r, N·s/m².
    pub radial_damping: f64,
    /// Tangential foundation damping c_t, N·s/m².
    pub tangential_damping: f64,
    /// Belt damping c_b, N·s: a damping of the radial slope (force per length −c_b ẇ''/R²), the
    /// continuum form of the paper's link damper D_n.
    pub belt_damping: f64,
    /// The share α ∈ [0, 1] of the centrifugal hoop tension μΩ²R² that the belt carries.
    pub centrifugal_share: f64,
    /// Highest Fourier order kept, n_max ≥ 1.
    pub max_order: usize,
    /// Radial motion only (v ≡ 0, no membrane term): the tensioned string of the paper.
    pub radial_only: bool,
}

/// The undamped waves of one order at one spin, in the rotating frame.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderWaves {
    /// Order n.
    pub order: usize,
    /// Circular frequencies of the forward waves e^{i(nθ − ωt)}, ω > 0 (travelling with the
    /// rotation), rad/s, ascending: the radial (flexural) branch first, then the extensional one.
    pub forward: Vec<f64>,
    /// |ω| of the backward waves (travelling against the rotation), rad/s, ascending.
    pub backward: Vec<f64>,
    /// Decay rates σ = −Re λ of the forward and backward waves, 1/s (0 without damping).
    pub forward_decay: Vec<f64>,
    pub backward_decay: Vec<f64>,
    /// False when some eigenvalue grows (Re λ > 0): the spin has passed a divergence.
    pub stable: bool,
}

/// One order's matrices at spin Ω: M ü + (G + C) u̇ + K u = f (per length).
#[derive(Debug, Clone, PartialEq)]
pub struct OrderMatrices {
    pub mass: DMatrix<C64>,
    pub gyroscopic: DMatrix<C64>,
    pub damping: DMatrix<C64>,
    pub stiffness: DMatrix<C64>,
}

/// Time integrators of the rotating ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotatingIntegrator {
    /// Implicit midpoint (Crank–Nicolson) per order: unconditionally stable, second order, and it
    /// keeps the rotating-frame Hamiltonian of the undamped free ring to rounding.
    Midpoint,
    /// The exact propagator e^{A dt} per order, the force held at its mid-step value.
    Exact,
}

impl RotatingIntegrator {
    /// Every rotating-ring integrator, in the order they are documented.
    pub const ALL: [RotatingIntegrator; 2] =
        [RotatingIntegrator::Midpoint, RotatingIntegrator::Exact];

    /// The name users write: "midpoint" or "exact".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Midpoint => "midpoint",
            Self::Exact => "exact",
        }
    }

    /// The integrator of a name: "midpoint" or "exact".
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|i| i.name() == name)
            .map_or_else(
                || {
                    invalid(format!(
                        "unknown rotating-ring integrator {name:?}: choose 'midpoint' or 'exact'"
                    ))
                },
                Ok,
            )
    }
}

/// A time-stepped run of the rotating ring.
#[derive(Debug, Clone, PartialEq)]
pub struct RotatingRun {
    /// Spin Ω, rad/s (the ring turns toward increasing θ).
    pub spin: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    pub integrator: RotatingIntegrator,
    /// Record every this many steps (≥ 1); step 0 is always recorded.
    pub record_every: usize,
    /// Material points θ_j = 2πj/n_points at which w and v are recorded (≥ 1).
    pub n_points: usize,
    /// Initial state per order 0..=n_max: [W, V, Ẇ, V̇] (complex amplitudes; order 0 uses the real part).
    pub initial: Vec<[C64; 4]>,
    /// The ground-fixed radial load per order at full load: Q_n of q(φ) = Re Σ Q_n e^{inφ}, N/m,
    /// φ = θ + Ωt the ground angle (empty: no load).
    pub load: Vec<C64>,
    /// Seconds over which the load ramps on, (1 − cos)/2 (0: at once).
    pub load_ramp: f64,
}

/// What a run records.
#[derive(Debug, Clone, PartialEq)]
pub struct RotatingOutput {
    /// Record times, s.
    pub t: Vec<f64>,
    /// Radial displacement at the material points, row-major (n_records, n_points), m.
    pub radial: Vec<f64>,
    /// Tangential displacement, (n_records, n_points), m.
    pub tangential: Vec<f64>,
    /// The rotating-frame Hamiltonian (relative kinetic + effective potential energy), J.
    pub hamiltonian: Vec<f64>,
    /// Final state per order [W, V, Ẇ, V̇].
    pub final_state: Vec<[C64; 4]>,
    pub n_steps: u64,
}

fn finite_nonneg(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        invalid(format!("{name} = {value} must be finite and not negative"))
    }
}

impl RotatingRing {
    /// Check every parameter (positive R and μ; finite, non-negative stiffness and damping;
    /// α ∈ [0, 1]; 1 ≤ n_max ≤ 4096; some stiffness).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("radius", self.radius),
            ("mass_per_length", self.mass_per_length),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return invalid(format!("{name} = {v} must be positive and finite"));
            }
        }
        for (name, v) in [
            ("membrane_stiffness", self.membrane_stiffness),
            ("bending_stiffness", self.bending_stiffness),
            ("pretension", self.pretension),
            ("radial_stiffness", self.radial_stiffness),
            ("tangential_stiffness", self.tangential_stiffness),
            ("radial_damping", self.radial_damping),
            ("tangential_damping", self.tangential_damping),
            ("belt_damping", self.belt_damping),
        ] {
            finite_nonneg(name, v)?;
        }
        if !(self.centrifugal_share.is_finite() && (0.0..=1.0).contains(&self.centrifugal_share)) {
            return invalid(format!(
                "centrifugal_share = {} must lie in [0, 1] (the share of the centrifugal hoop \
                 tension μΩ²R² the belt carries)",
                self.centrifugal_share
            ));
        }
        if self.max_order == 0 || self.max_order > 4096 {
            return invalid(format!(
                "max_order = {} must lie in 1..=4096",
                self.max_order
            ));
        }
        let any = self.membrane_stiffness
            + self.bending_stiffness
            + self.pretension
            + self.radial_stiffness
            + self.tangential_stiffness;
        if any <= 0.0 {
            return invalid("the rotating ring needs some stiffness (every stiffness is zero)");
        }
        Ok(())
    }

    /// The centrifugal load per length the foundation carries in steady rotation, (1 − α)μΩ²R, N/m
    /// (the belt carries the rest as its hoop tension αμΩ²R²).
    pub fn foundation_preload(&self, spin: f64) -> f64 {
        (1.0 - self.centrifugal_share) * self.mass_per_length * spin * spin * self.radius
    }

    /// Degrees of freedom per order: 2 (w, v), or 1 when radial only.
    pub fn dof(&self) -> usize {
        if self.radial_only {
            1
        } else {
            2
        }
    }

    /// The matrices of order n at spin Ω (docs/rotating.md, "The equations").
    pub fn order_matrices(&self, order: usize, spin: f64) -> OrderMatrices {
        let n = order as f64;
        let r2 = self.radius * self.radius;
        let mu = self.mass_per_length;
        let nc = self.centrifugal_share * mu * spin * spin * r2; // centrifugal hoop tension
        let d = self.dof();
        let mass = DMatrix::from_diagonal_element(d, d, c(mu));
        let mut k = DMatrix::zeros(d, d);
        let mut damp = DMatrix::zeros(d, d);
        let mut g = DMatrix::zeros(d, d);
        // foundation, pressure pre-tension (with the follower pressure: (n² − 1) T₀/R² on w), softening
        k[(0, 0)] =
            c(self.radial_stiffness + self.pretension * (n * n - 1.0) / r2 - mu * spin * spin);
        damp[(0, 0)] = c(self.radial_damping + self.belt_damping * n * n / r2);
        if self.radial_only {
            // string: bending as a beam, the centrifugal tension on the slope
            k[(0, 0)] += c(self.bending_stiffness * n.powi(4) / (r2 * r2) + nc * n * n / r2);
        } else {
            k[(1, 1)] = c(self.tangential_stiffness - mu * spin * spin);
            damp[(1, 1)] = c(self.tangential_damping);
            // membrane strain ε = (w + v')/R → e = [1, in]/R; K += EA eᴴe
            let ea = self.membrane_stiffness / r2;
            k[(0, 0)] += c(ea);
            k[(0, 1)] += I * (ea * n);
            k[(1, 0)] -= I * (ea * n);
            k[(1, 1)] += c(ea * n * n);
            // bending κ = (v' − w'')/R² → e = [n², in]/R²
            let ei = self.bending_stiffness / (r2 * r2);
            k[(0, 0)] += c(ei * n.powi(4));
            k[(0, 1)] += I * (ei * n.powi(3));
            k[(1, 0)] -= I * (ei * n.powi(3));
            k[(1, 1)] += c(ei * n * n);
            // centrifugal hoop tension on the rotation of the element (w' − v)/R → e = [in, −1]/R
            let t = nc / r2;
            k[(0, 0)] += c(t * n * n);
            k[(0, 1)] += I * (t * n);
            k[(1, 0)] -= I * (t * n);
            k[(1, 1)] += c(t);
            // the foundation's pre-load (1 − α)μΩ²R points at the axle: turning with the displaced belt
            // point it gains a tangential component −(1 − α)μΩ²·v (docs/rotating.md, "The foundation's
            // pre-load"). Without it a rigid turn of the belt on the rim would soften by (1 − α)μΩ²
            k[(1, 1)] += c(self.foundation_preload(spin) / self.radius);
            // Coriolis
            g[(0, 1)] = c(-2.0 * mu * spin);
            g[(1, 0)] = c(2.0 * mu * spin);
        }
        OrderMatrices {
            mass,
            gyroscopic: g,
            damping: damp,
            stiffness: k,
        }
    }

    /// State matrix A of ż = A z, z = [u, u̇], and the input column of a radial force per length.
    fn state_matrix(&self, order: usize, spin: f64) -> (DMatrix<C64>, DVector<C64>) {
        let m = self.order_matrices(order, spin);
        let d = self.dof();
        let inv_mu = 1.0 / self.mass_per_length;
        let mut a = DMatrix::zeros(2 * d, 2 * d);
        for i in 0..d {
            a[(i, d + i)] = c(1.0);
            for j in 0..d {
                a[(d + i, j)] = -m.stiffness[(i, j)] * inv_mu;
                a[(d + i, d + j)] = -(m.gyroscopic[(i, j)] + m.damping[(i, j)]) * inv_mu;
            }
        }
        let mut b = DVector::zeros(2 * d);
        b[d] = c(inv_mu);
        (a, b)
    }

    /// Eigenvalues λ of order n at spin Ω (free motion e^{inθ + λt}), 2·dof of them.
    pub fn eigenvalues(&self, order: usize, spin: f64) -> Vec<C64> {
        let (a, _) = self.state_matrix(order, spin);
        let dim = a.nrows();
        match a.clone().schur().eigenvalues() {
            Some(v) => v.iter().copied().collect(),
            None => vec![Complex::new(f64::NAN, f64::NAN); dim],
        }
    }

    /// Forward and backward waves of order n at spin Ω, in the rotating frame.
    pub fn order_waves(&self, order: usize, spin: f64) -> OrderWaves {
        let mut roots: Vec<(f64, f64)> = self
            .eigenvalues(order, spin)
            .iter()
            .map(|l| (-l.im, -l.re))
            .collect();
        roots.sort_by(|p, q| p.0.total_cmp(&q.0));
        let d = self.dof();
        let stable = roots.iter().all(|r| r.1 >= -1e-9 * (1.0 + r.0.abs()));
        let backward: Vec<(f64, f64)> = roots[..d].iter().rev().copied().collect();
        let forward: Vec<(f64, f64)> = roots[d..].to_vec();
        OrderWaves {
            order,
            forward: forward.iter().map(|r| r.0).collect(),
            backward: backward.iter().map(|r| -r.0).collect(),
            forward_decay: forward.iter().map(|r| r.1).collect(),
            backward_decay: backward.iter().map(|r| r.1).collect(),
            stable,
        }
    }

    /// The dynamic stiffness of order n to a ground-fixed load, whose pattern e^{inφ} is seen in
    /// the rotating frame at e^{i(nθ + nΩt)}: D = K − μn²Ω² + inΩ(G + C).
    pub fn ground_load_stiffness(&self, order: usize, spin: f64, damped: bool) -> DMatrix<C64> {
        let m = self.order_matrices(order, spin);
        let nw = order as f64 * spin;
        let mut d = m.stiffness - m.mass * c(nw * nw);
        let b = if damped {
            m.gyroscopic + m.damping
        } else {
            m.gyroscopic
        };
        d += b * (I * nw);
        d
    }

    /// The lowest spin Ω > 0 at which a ground-fixed load resonates with order n (undamped): the
    /// backward wave stands still in the ground frame, det D(Ω) = 0. det D is a polynomial of degree
    /// dof in x = Ω², solved exactly. None if it never vanishes.
    pub fn standing_spin(&self, order: usize) -> Option<f64> {
        // D(x) = D0 + x D1: sample at x = 0, 1, 2 and fit the polynomial (exact: entries are linear in x)
        let det = |x: f64| -> f64 {
            let d = self.ground_load_stiffness(order, x.sqrt(), false);
            if d.nrows() == 1 {
                d[(0, 0)].re
            } else {
                (d[(0, 0)] * d[(1, 1)] - d[(0, 1)] * d[(1, 0)]).re
            }
        };
        let scale = self.mass_per_length; // x in units where the coefficients are O(1)
        let x1 = self.pretension.max(self.membrane_stiffness).max(1.0)
            / scale
            / (self.radius * self.radius);
        let (p0, p1, p2) = (det(0.0), det(x1), det(2.0 * x1));
        // p(x) = a + b (x/x1) + c (x/x1)²
        let a = p0;
        let cq = 0.5 * (p2 - 2.0 * p1 + p0);
        let b = p1 - p0 - cq;
        let mut roots = Vec::new();
        if self.dof() == 1 || cq.abs() <= 1e-12 * (a.abs() + b.abs()) {
            if b != 0.0 {
                roots.push(-a / b);
            }
        } else {
            let disc = b * b - 4.0 * a * cq;
            if disc >= 0.0 {
                let s = disc.sqrt();
                let q = -0.5 * (b + b.signum() * s);
                roots.push(q / cq);
                if q != 0.0 {
                    roots.push(a / q);
                }
            }
        }
        roots
            .into_iter()
            .filter(|u| u.is_finite() && *u > 0.0)
            .map(|u| (u * x1).sqrt())
            .min_by(|p, q| p.total_cmp(q))
    }

    /// Steady response (W_n, V_n) per order 0..=n_max to the ground-fixed radial load Q_n, N/m, at
    /// spin Ω, damped: stationary in the ground frame, w(φ) = Re Σ W_n e^{inφ}.
    pub fn steady_response(&self, spin: f64, load: &[C64]) -> Result<Vec<[C64; 2]>> {
        if load.len() != self.max_order + 1 {
            return invalid(format!(
                "load has {} orders, expected max_order + 1 = {}",
                load.len(),
                self.max_order + 1
            ));
        }
        let d = self.dof();
        let mut out = Vec::with_capacity(load.len());
        for (n, q) in load.iter().enumerate() {
            let q = if n == 0 { c(q.re) } else { *q };
            let dm = self.ground_load_stiffness(n, spin, true);
            let mut rhs = DVector::zeros(d);
            rhs[0] = q;
            match dm.lu().solve(&rhs) {
                Some(u) if u.iter().all(|z| z.re.is_finite() && z.im.is_finite()) => {
                    out.push([u[0], if d == 2 { u[1] } else { c(0.0) }]);
                }
                _ => {
                    return invalid(format!(
                        "order {n} is exactly at resonance with the ground-fixed load at spin {spin} rad/s \
                         (no damping): its steady response is unbounded"
                    ))
                }
            }
        }
        Ok(out)
    }

    /// The rotating-frame Hamiltonian of one order's state, J (weight 2πR for order 0, πR else).
    fn order_energy(&self, m: &OrderMatrices, order: usize, z: &[C64]) -> f64 {
        let d = self.dof();
        let w = if order == 0 { 2.0 * PI } else { PI } * self.radius;
        let mut e = 0.0;
        for i in 0..d {
            for j in 0..d {
                e += (z[d + i].conj() * m.mass[(i, j)] * z[d + j]).re;
                e += (z[i].conj() * m.stiffness[(i, j)] * z[j]).re;
            }
        }
        0.5 * w * e
    }

    /// Step the ring in time order by order (docs/rotating.md, "Time stepping").
    pub fn simulate(&self, run: &RotatingRun) -> Result<RotatingOutput> {
        self.validate()?;
        let nm = self.max_order + 1;
        if !(run.spin.is_finite()) {
            return invalid(format!("spin = {} rad/s must be finite", run.spin));
        }
        if !(run.duration.is_finite() && run.duration >= 0.0) {
            return invalid(format!(
                "duration = {} s must be finite and not negative",
                run.duration
            ));
        }
        if !(run.dt.is_finite() && run.dt > 0.0) {
            return invalid(format!("dt = {} s must be positive and finite", run.dt));
        }
        if run.record_every == 0 {
            return invalid("record_every must be at least 1");
        }
        if run.n_points == 0 || run.n_points > 1 << 16 {
            return invalid(format!("n_points = {} must lie in 1..=65536", run.n_points));
        }
        if run.initial.len() != nm {
            return invalid(format!(
                "the initial state has {} orders, expected max_order + 1 = {nm}",
                run.initial.len()
            ));
        }
        if !(run.load.is_empty() || run.load.len() == nm) {
            return invalid(format!(
                "the load has {} orders, expected 0 or max_order + 1 = {nm}",
                run.load.len()
            ));
        }
        if !(run.load_ramp.is_finite() && run.load_ramp >= 0.0) {
            return invalid(format!(
                "load_ramp = {} s must be finite and not negative",
                run.load_ramp
            ));
        }
        let finite = |z: &C64| z.re.is_finite() && z.im.is_finite();
        if !run.initial.iter().flatten().all(finite) || !run.load.iter().all(finite) {
            return invalid("the initial state and the load must be finite");
        }
        let steps_f = (run.duration / run.dt).round();
        if steps_f > 1e10 {
            return invalid(format!("{steps_f:.3e} steps are too many: raise dt"));
        }
        let n_steps = steps_f as u64;
        let n_records = (n_steps / run.record_every as u64 + 1) as usize;
        let bytes = 2.0 * n_records as f64 * run.n_points as f64 * 8.0;
        if bytes > 8e9 {
            return invalid(format!(
                "the records would take {:.2} GB: record less often (record_every) or at fewer points",
                bytes / 1e9
            ));
        }
        let d = self.dof();
        let dim = 2 * d;
        let h = run.dt;
        // per-order propagators z' = P z + Q f (f the radial force per length at mid-step)
        let mut props: Vec<(DMatrix<C64>, DVector<C64>)> = Vec::with_capacity(nm);
        let mut mats = Vec::with_capacity(nm);
        for n in 0..nm {
            let (a, b) = self.state_matrix(n, run.spin);
            let (p, q) = match run.integrator {
                RotatingIntegrator::Midpoint => {
                    let id = DMatrix::<C64>::identity(dim, dim);
                    let lhs = &id - &a * c(0.5 * h);
                    let rhs = &id + &a * c(0.5 * h);
                    let lu = lhs.lu();
                    let p = lu.solve(&rhs).ok_or_else(|| {
                        Error::InvalidParameter(format!(
                            "dt = {h} s hits an eigenvalue 2/dt of order {n}: choose another dt"
                        ))
                    })?;
                    let q = lu
                        .solve(&(b * c(h)))
                        .ok_or_else(|| Error::InvalidParameter("singular midpoint step".into()))?;
                    (p, q)
                }
                RotatingIntegrator::Exact => {
                    let mut aug = DMatrix::<C64>::zeros(dim + 1, dim + 1);
                    aug.view_mut((0, 0), (dim, dim)).copy_from(&(&a * c(h)));
                    for i in 0..dim {
                        aug[(i, dim)] = b[i] * h;
                    }
                    let e = aug.exp();
                    let p = e.view((0, 0), (dim, dim)).into_owned();
                    let q = DVector::from_iterator(dim, (0..dim).map(|i| e[(i, dim)]));
                    (p, q)
                }
            };
            props.push((p, q));
            mats.push(self.order_matrices(n, run.spin));
        }
        let mut state: Vec<Vec<C64>> = run
            .initial
            .iter()
            .enumerate()
            .map(|(n, s)| {
                let s: Vec<C64> = if n == 0 {
                    s.iter().map(|z| c(z.re)).collect()
                } else {
                    s.to_vec()
                };
                if d == 2 {
                    s
                } else {
                    vec![s[0], s[2]]
                }
            })
            .collect();
        // field basis e^{inθ_j}
        let np = run.n_points;
        let basis: Vec<C64> = (0..np)
            .flat_map(|j| {
                (0..nm).map(move |n| {
                    let ang = 2.0 * PI * ((j * n) % np) as f64 / np as f64;
                    Complex::new(ang.cos(), ang.sin())
                })
            })
            .collect();
        let mut out = RotatingOutput {
            t: Vec::with_capacity(n_records),
            radial: Vec::with_capacity(n_records * np),
            tangential: Vec::with_capacity(n_records * np),
            hamiltonian: Vec::with_capacity(n_records),
            final_state: Vec::new(),
            n_steps,
        };
        let record = |out: &mut RotatingOutput, state: &[Vec<C64>], t: f64| -> Result<()> {
            let mut energy = 0.0;
            for (n, z) in state.iter().enumerate() {
                energy += self.order_energy(&mats[n], n, z);
            }
            if !energy.is_finite() {
                return Err(Error::Divergence {
                    step: (t / h).round() as u64,
                    time: t,
                    detail:
                        "a non-finite value in the rotating ring's state (the spin may be past a \
                             divergence of the ring)"
                            .into(),
                });
            }
            out.t.push(t);
            out.hamiltonian.push(energy);
            for j in 0..np {
                let row = &basis[j * nm..(j + 1) * nm];
                let (mut w, mut v) = (0.0, 0.0);
                for (n, z) in state.iter().enumerate() {
                    w += (z[0] * row[n]).re;
                    if d == 2 {
                        v += (z[1] * row[n]).re;
                    }
                }
                out.radial.push(w);
                out.tangential.push(v);
            }
            Ok(())
        };
        record(&mut out, &state, 0.0)?;
        let mut next = vec![c(0.0); dim];
        for k in 0..n_steps {
            let tm = (k as f64 + 0.5) * h;
            let ramp = if run.load.is_empty() {
                0.0
            } else if run.load_ramp > 0.0 && tm < run.load_ramp {
                0.5 * (1.0 - (PI * tm / run.load_ramp).cos())
            } else {
                1.0
            };
            for (n, z) in state.iter_mut().enumerate() {
                let (p, q) = &props[n];
                let f = if ramp > 0.0 {
                    let phase = n as f64 * run.spin * tm;
                    let load = if n == 0 {
                        c(run.load[0].re)
                    } else {
                        run.load[n]
                    };
                    load * Complex::new(phase.cos(), phase.sin()) * ramp
                } else {
                    c(0.0)
                };
                for i in 0..dim {
                    let mut s = q[i] * f;
                    for j in 0..dim {
                        s += p[(i, j)] * z[j];
                    }
                    next[i] = s;
                }
                if n == 0 {
                    for v in next.iter_mut() {
                        v.im = 0.0;
                    }
                }
                z.copy_from_slice(&next);
            }
            if (k + 1) % run.record_every as u64 == 0 {
                record(&mut out, &state, (k + 1) as f64 * h)?;
            }
        }
        out.final_state = state
            .iter()
            .map(|z| {
                if d == 2 {
                    [z[0], z[1], z[2], z[3]]
                } else {
                    [z[0], c(0.0), z[1], c(0.0)]
                }
            })
            .collect();
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The preset-like ring (what tyre_ring.RotatingTyre.from_tyre gives for the paper's tyre, rounded).
    fn preset_like() -> RotatingRing {
        RotatingRing {
            radius: 0.3,
            mass_per_length: 1.91,
            membrane_stiffness: 5e6,
            bending_stiffness: 0.0,
            pretension: 5.08e3,
            radial_stiffness: 6.45e5,
            tangential_stiffness: 3.23e5,
            radial_damping: 0.0,
            tangential_damping: 0.0,
            belt_damping: 0.0,
            centrifugal_share: 1.0,
            max_order: 36,
            radial_only: false,
        }
    }

    /// A free, thin, nearly inextensible ring (Bryan's case).
    fn free_ring() -> RotatingRing {
        RotatingRing {
            radius: 0.3,
            mass_per_length: 1.0,
            membrane_stiffness: 1e10,
            bending_stiffness: 10.0,
            pretension: 0.0,
            radial_stiffness: 0.0,
            tangential_stiffness: 0.0,
            centrifugal_share: 1.0,
            ..preset_like()
        }
    }

    #[test]
    fn spin_zero_limit_is_continuous() {
        let ring = preset_like();
        for n in 1..=6 {
            let still = ring.order_waves(n, 0.0);
            for (f, b) in still.forward.iter().zip(&still.backward) {
                assert!((f - b).abs() <= 1e-9 * f, "order {n}: {f} vs {b} at rest");
            }
            let mut last = f64::INFINITY;
            for spin in [1e-1, 1e-2, 1e-3, 1e-4] {
                let w = ring.order_waves(n, spin);
                let err = (w.forward[0] - still.forward[0])
                    .abs()
                    .max((w.backward[0] - still.backward[0]).abs());
                assert!(err < last, "order {n}: no convergence at spin {spin}");
                assert!(
                    err <= 1.5 * spin * n as f64,
                    "order {n}: error {err} at spin {spin}"
                );
                last = err;
            }
        }
    }

    #[test]
    fn bryan_precession_of_the_inextensible_ring() {
        let ring = free_ring();
        let spin = 0.5;
        for n in 2..=5 {
            let w = ring.order_waves(n, spin);
            // standing pattern = forward + backward: it turns at (ω_f − ω_b)/(2n) relative to the ring
            let rate = (w.forward[0] - w.backward[0]) / (2.0 * n as f64);
            let nf = n as f64;
            let bryan = -2.0 * spin / (nf * nf + 1.0);
            assert!(
                ((rate - bryan) / bryan).abs() < 0.03,
                "order {n}: {rate} vs {bryan}"
            );
        }
        // a foundation leaves it (nearly) unchanged in the inextensible limit
        let founded = RotatingRing {
            radial_stiffness: 4e5,
            tangential_stiffness: 2e5,
            pretension: 7e3,
            ..free_ring()
        };
        let w = founded.order_waves(2, spin);
        let rate = (w.forward[0] - w.backward[0]) / 4.0;
        assert!(((rate + 0.4 * spin) / (0.4 * spin)).abs() < 0.03, "{rate}");
    }

    #[test]
    fn ground_frame_doppler_and_splitting() {
        let ring = preset_like();
        let spin = 100.0 / 3.6 / ring.radius;
        for n in 1..=6 {
            let w = ring.order_waves(n, spin);
            assert!(w.stable);
            // Coriolis splits: the backward wave is faster in the rotating frame
            assert!(w.backward[0] > w.forward[0], "order {n}");
            // the same waves seen from the ground are ω_f + nΩ and ω_b − nΩ. A ground-fixed load drives
            // order n at nΩ in the rotating frame, so its dynamic stiffness is the undamped quadratic
            // pencil at λ = nΩ, whose roots are the signed frequencies −ω_f and +ω_b:
            // det D = μ² Π (ω_f + nΩ)(ω_b − nΩ), the product of the ground-frame frequencies. Below
            // the standing speed none of them vanishes and the ground load does not resonate.
            let nw = n as f64 * spin;
            let d = ring.ground_load_stiffness(n, spin, false);
            assert_eq!(d.nrows(), 2);
            let det = d[(0, 0)] * d[(1, 1)] - d[(0, 1)] * d[(1, 0)];
            let mu = ring.mass_per_length;
            let mut product = mu * mu;
            for (f, b) in w.forward.iter().zip(&w.backward) {
                product *= (f + nw) * (b - nw);
            }
            // the frequencies come from an eigen-solve (~1e-10 each, four multiplied, against a
            // determinant whose terms cancel): agreement to 1e-7 still fails any wrong sign or shift
            assert!(
                (det.re - product).abs() <= 1e-7 * product.abs()
                    && det.im.abs() <= 1e-7 * product.abs(),
                "order {n}: det D = {det} against the ground frequencies' product {product}"
            );
            assert!(
                w.backward.iter().all(|b| b - nw > 0.0),
                "order {n}: below the standing speed"
            );
        }
    }

    #[test]
    fn standing_spin_is_a_root_of_the_dynamic_stiffness() {
        let ring = RotatingRing {
            centrifugal_share: 0.0,
            ..preset_like()
        };
        for n in 2..=9 {
            let spin = ring
                .standing_spin(n)
                .expect("a standing speed without centrifugal tension");
            let w = ring.order_waves(n, spin);
            // at that spin a backward wave has rotating-frame frequency nΩ: ground frequency zero
            let gap = w
                .backward
                .iter()
                .map(|b| (b - n as f64 * spin).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(gap < 1e-6 * spin * n as f64, "order {n}: gap {gap}");
        }
    }

    #[test]
    fn inextensible_ring_with_full_centrifugal_tension_has_no_standing_speed() {
        let ring = RotatingRing {
            membrane_stiffness: 1e12,
            ..preset_like()
        };
        for n in 2..=9 {
            if let Some(s) = ring.standing_spin(n) {
                assert!(s * ring.radius > 1e4, "order {n}: {s}");
            }
        }
    }

    fn hammer_state(ring: &RotatingRing) -> Vec<[C64; 4]> {
        (0..=ring.max_order)
            .map(|n| {
                let taper = (PI * n as f64 / (ring.max_order + 1) as f64).sin()
                    / (PI * n as f64 / (ring.max_order + 1) as f64);
                let t = if n == 0 { 1.0 } else { taper };
                [c(0.0), c(0.0), c(1e-3 * t), c(0.0)]
            })
            .collect()
    }

    #[test]
    fn hamiltonian_is_conserved_without_damping() {
        let ring = preset_like();
        for integrator in [RotatingIntegrator::Midpoint, RotatingIntegrator::Exact] {
            let run = RotatingRun {
                spin: 200.0 / 3.6 / ring.radius,
                duration: 0.05,
                dt: 2e-5,
                integrator,
                record_every: 50,
                n_points: 72,
                initial: hammer_state(&ring),
                load: vec![],
                load_ramp: 0.0,
            };
            let out = ring.simulate(&run).unwrap();
            let h0 = out.hamiltonian[0];
            assert!(h0 > 0.0);
            for h in &out.hamiltonian {
                assert!(((h - h0) / h0).abs() < 1e-9, "{integrator:?}: {h} vs {h0}");
            }
        }
    }

    #[test]
    fn midpoint_converges_to_exact() {
        let ring = preset_like();
        let base = RotatingRun {
            spin: 150.0 / 3.6 / ring.radius,
            duration: 0.01,
            dt: 1e-5,
            integrator: RotatingIntegrator::Exact,
            record_every: 1000,
            n_points: 16,
            initial: hammer_state(&RotatingRing {
                max_order: 8,
                ..ring.clone()
            }),
            load: vec![],
            load_ramp: 0.0,
        };
        let small = RotatingRing {
            max_order: 8,
            ..ring
        };
        let exact = small.simulate(&base).unwrap();
        let err = |dt: f64| {
            let run = RotatingRun {
                dt,
                integrator: RotatingIntegrator::Midpoint,
                record_every: (0.01 / dt).round() as usize,
                ..base.clone()
            };
            let out = small.simulate(&run).unwrap();
            let last = out.radial.len() - 16;
            (0..16)
                .map(|j| (out.radial[last + j] - exact.radial[exact.radial.len() - 16 + j]).abs())
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (err(4e-6), err(2e-6));
        let ratio = e1 / e2;
        assert!(
            (3.5..4.5).contains(&ratio),
            "order of convergence: ratio {ratio}"
        );
    }

    #[test]
    fn steady_load_matches_time_stepping() {
        let ring = RotatingRing {
            radial_damping: 200.0,
            tangential_damping: 200.0,
            max_order: 12,
            ..preset_like()
        };
        let spin = 100.0 / 3.6 / ring.radius;
        let load: Vec<C64> = (0..=ring.max_order)
            .map(|n| {
                c(if n == 0 {
                    -100.0
                } else {
                    -200.0 / (1.0 + n as f64)
                })
            })
            .collect();
        let steady = ring.steady_response(spin, &load).unwrap();
        let run = RotatingRun {
            spin,
            duration: 0.4,
            dt: 2e-5,
            integrator: RotatingIntegrator::Exact,
            record_every: 20000,
            n_points: 1,
            initial: vec![[c(0.0); 4]; ring.max_order + 1],
            load: load.clone(),
            load_ramp: 0.02,
        };
        let out = ring.simulate(&run).unwrap();
        for (n, (s, z)) in steady.iter().zip(&out.final_state).enumerate() {
            // final state in the rotating frame: W_n(t) = U_n e^{inΩt}
            let ph = n as f64 * spin * 0.4;
            let u = s[0] * Complex::new(ph.cos(), ph.sin());
            assert!(
                (u - z[0]).norm() <= 1e-3 * s[0].norm() + 1e-12,
                "order {n}: {u} vs {}",
                z[0]
            );
        }
    }

    #[test]
    fn bad_input_is_refused() {
        let bad = [
            RotatingRing {
                radius: 0.0,
                ..preset_like()
            },
            RotatingRing {
                mass_per_length: f64::NAN,
                ..preset_like()
            },
            RotatingRing {
                radial_stiffness: -1.0,
                ..preset_like()
            },
            RotatingRing {
                centrifugal_share: 1.5,
                ..preset_like()
            },
            RotatingRing {
                max_order: 0,
                ..preset_like()
            },
        ];
        for r in bad {
            assert!(matches!(r.validate(), Err(Error::InvalidParameter(_))));
        }
        assert!(RotatingIntegrator::from_name("euler").is_err());
    }
}
