//! Modal quantities: the closed forms of the uniform ring (docs/physics.md §2), the real Fourier basis that
//! diagonalises it, and eigen-solutions of a general ring.

use crate::ring::{Ring, Uniform};
use nalgebra::{Complex, DMatrix, SymmetricEigen};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

/// One Fourier order of a uniform ring as a single damped oscillator: m q̈ + c q̇ + s q = g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrderOscillator {
    /// Circumferential order n (number of waves round the ring).
    pub order: usize,
    /// Undamped circular frequency ω_n = √(s_n/m), rad/s.
    pub omega: f64,
    /// Decay rate σ_n = c_n/(2m), 1/s.
    pub sigma: f64,
}

impl OrderOscillator {
    /// Damping ratio ζ = σ/ω (infinite for a free mode with damping, 0 without).
    pub fn damping_ratio(&self) -> f64 {
        if self.omega > 0.0 {
            self.sigma / self.omega
        } else if self.sigma > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// Modal stiffness and damping of order n of a uniform ring of N elements:
/// s_n = S_f + 4 S_n sin²(πn/N) + 16 S_b sin⁴(πn/N), c_n = D_f + 4 D_n sin²(πn/N).
pub fn uniform_order(u: &Uniform, n_elements: usize, order: usize) -> OrderOscillator {
    uniform_order_at(u, order, order_sin2(n_elements, order))
}

/// sin²(πn/N) of order n on N elements.
pub fn order_sin2(n_elements: usize, order: usize) -> f64 {
    (PI * order as f64 / n_elements as f64).sin().powi(2)
}

/// [`uniform_order`] from the order's sin²(πn/N) (shared by every ring of N elements).
pub fn uniform_order_at(u: &Uniform, order: usize, s2: f64) -> OrderOscillator {
    let stiffness = u.s_f + 4.0 * u.s_n * s2 + 16.0 * u.s_b * s2 * s2;
    let damping = u.d_f + 4.0 * u.d_n * s2;
    OrderOscillator {
        order,
        omega: (stiffness / u.mass).sqrt(),
        sigma: damping / (2.0 * u.mass),
    }
}

/// sin²(πn/N) of every order 0..=N/2 of N elements ([`order_sin2`]'s values), made once per N: every
/// ring of N elements shares them, and a batch of a thousand rings would otherwise evaluate
/// N/2 + 1 sines per ring for its stability limits alone.
pub fn order_sin2_table(n_elements: usize) -> Arc<[f64]> {
    static TABLES: OnceLock<Mutex<HashMap<usize, Arc<[f64]>>>> = OnceLock::new();
    /// Enough for the ring sizes of a session; beyond it the tables start again.
    const KEEP: usize = 64;
    // a poisoned lock only means another caller panicked while inserting: the map is still whole
    let mut tables = TABLES
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(table) = tables.get(&n_elements) {
        return Arc::clone(table);
    }
    let table: Arc<[f64]> = (0..=n_elements / 2)
        .map(|k| order_sin2(n_elements, k))
        .collect();
    if tables.len() >= KEEP {
        tables.clear();
    }
    tables.insert(n_elements, Arc::clone(&table));
    table
}

/// Every distinct order 0..=N/2 of a uniform ring, without building a vector.
pub fn each_uniform_order(
    u: &Uniform,
    n_elements: usize,
) -> impl Iterator<Item = OrderOscillator> + '_ {
    let table = order_sin2_table(n_elements);
    (0..table.len()).map(move |k| uniform_order_at(u, k, table[k]))
}

/// Every distinct order 0..=N/2 of a uniform ring.
pub fn uniform_orders(u: &Uniform, n_elements: usize) -> Vec<OrderOscillator> {
    each_uniform_order(u, n_elements).collect()
}

/// The orthonormal real Fourier basis of N points: column 0 the constant, then cos and sin of each order
/// 1..⌈N/2⌉−1, and for even N the alternating column of order N/2. Returns (Q, order of each column).
/// Qᵀ diagonalises every circulant symmetric matrix, so it decouples the uniform ring into its orders.
pub fn fourier_basis(n: usize) -> (DMatrix<f64>, Vec<usize>) {
    let mut q = DMatrix::zeros(n, n);
    let mut orders = Vec::with_capacity(n);
    let norm0 = (1.0 / n as f64).sqrt();
    let norm = (2.0 / n as f64).sqrt();
    for i in 0..n {
        q[(i, 0)] = norm0;
    }
    orders.push(0);
    let mut col = 1;
    let mut k = 1;
    while col < n {
        if 2 * k == n {
            for i in 0..n {
                q[(i, col)] = if i % 2 == 0 { norm0 } else { -norm0 };
            }
            orders.push(k);
            col += 1;
        } else {
            for i in 0..n {
                // Index products reduced mod N keep the angles small and the basis accurate for any N.
                let theta = 2.0 * PI * ((i * k) % n) as f64 / n as f64;
                q[(i, col)] = norm * theta.cos();
                q[(i, col + 1)] = norm * theta.sin();
            }
            orders.push(k);
            orders.push(k);
            col += 2;
        }
        k += 1;
    }
    (q, orders)
}

/// Undamped modes of a general ring: the generalised symmetric problem K φ = ω² M φ.
#[derive(Debug, Clone)]
pub struct UndampedModes {
    /// Circular frequencies ω, rad/s, ascending.
    pub omega: Vec<f64>,
    /// Mass-normalised shapes (φᵀ M φ = 1), one column per mode.
    pub shapes: DMatrix<f64>,
    /// Dominant circumferential harmonic of each shape.
    pub order: Vec<usize>,
}

/// Solve K φ = ω² M φ through the symmetric matrix M^{-1/2} K M^{-1/2}.
pub fn undamped_modes(ring: &Ring) -> UndampedModes {
    let n = ring.n();
    let inv_sqrt_m: Vec<f64> = ring.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let mut a = ring.stiffness_matrix();
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] *= inv_sqrt_m[i] * inv_sqrt_m[j];
        }
    }
    let eig = SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
    let mut shapes = DMatrix::zeros(n, n);
    let mut omega = Vec::with_capacity(n);
    for (c, &k) in idx.iter().enumerate() {
        omega.push(eig.eigenvalues[k].max(0.0).sqrt());
        for i in 0..n {
            shapes[(i, c)] = eig.eigenvectors[(i, k)] * inv_sqrt_m[i];
        }
    }
    let order = dominant_orders(&shapes);
    UndampedModes {
        omega,
        shapes,
        order,
    }
}

/// The circumferential order carrying most of each column's energy (cos and sin parts together).
pub fn dominant_orders(shapes: &DMatrix<f64>) -> Vec<usize> {
    let n = shapes.nrows();
    let (q, orders) = fourier_basis(n);
    let coeff = q.transpose() * shapes;
    let max_order = n / 2;
    (0..shapes.ncols())
        .map(|c| {
            let mut energy = vec![0.0; max_order + 1];
            for (r, &k) in orders.iter().enumerate() {
                energy[k] += coeff[(r, c)].powi(2);
            }
            (0..=max_order)
                .max_by(|&a, &b| energy[a].total_cmp(&energy[b]))
                .unwrap_or(0)
        })
        .collect()
}

/// The first-order state matrix J of ż = J z, z = [x; v]: J = [[0, I], [−M⁻¹K, −M⁻¹C]].
pub fn state_matrix(ring: &Ring) -> DMatrix<f64> {
    let n = ring.n();
    let k = ring.stiffness_matrix();
    let c = ring.damping_matrix();
    let mut j = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        j[(i, n + i)] = 1.0;
        for l in 0..n {
            j[(n + i, l)] = -k[(i, l)] / ring.mass[i];
            j[(n + i, n + l)] = -c[(i, l)] / ring.mass[i];
        }
    }
    j
}

/// Eigenvalues λ of the damped system (the 2N roots of det(λ²M + λC + K) = 0).
pub fn damped_eigenvalues(ring: &Ring) -> Vec<Complex<f64>> {
    state_matrix(ring)
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect()
}

/// The highest undamped circular frequency of the ring, rad/s.
pub fn max_omega(ring: &Ring) -> f64 {
    match ring.as_uniform() {
        Some(u) => each_uniform_order(&u, ring.n())
            .map(|o| o.omega)
            .fold(0.0, f64::max),
        None => undamped_modes(ring).omega.into_iter().fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shared_sine_table_holds_each_orders_own_value() {
        // the same bits as order_sin2 for every order, and one table per N, handed out again
        for n in [3, 12, 72, 73] {
            let table = order_sin2_table(n);
            assert_eq!(table.len(), n / 2 + 1);
            for (k, &s2) in table.iter().enumerate() {
                assert_eq!(
                    s2.to_bits(),
                    order_sin2(n, k).to_bits(),
                    "N = {n}, order {k}"
                );
            }
            assert!(Arc::ptr_eq(&table, &order_sin2_table(n)));
        }
    }

    #[test]
    fn fourier_basis_is_orthonormal() {
        for n in [3, 4, 7, 72] {
            let (q, orders) = fourier_basis(n);
            let e = q.transpose() * &q - DMatrix::<f64>::identity(n, n);
            assert!(e.abs().max() < 1e-13, "n={n}");
            assert_eq!(orders.len(), n);
            assert_eq!(*orders.iter().max().unwrap(), n / 2);
        }
    }

    #[test]
    fn general_solver_matches_closed_form_on_uniform_ring() {
        let u = Uniform {
            mass: 0.05,
            s_f: 1.17e4,
            d_f: 0.0,
            s_n: 2.07e5,
            d_n: 0.0,
            s_b: 40.0,
        };
        let ring = Ring::uniform(24, 0.6, u).unwrap();
        let modes = undamped_modes(&ring);
        let mut closed: Vec<f64> = Vec::new();
        let (_, orders) = fourier_basis(24);
        for &k in &orders {
            closed.push(uniform_order(&u, 24, k).omega);
        }
        closed.sort_by(f64::total_cmp);
        for (a, b) in modes.omega.iter().zip(&closed) {
            assert!((a - b).abs() < 1e-9 * b, "{a} vs {b}");
        }
        // dominant order of each mode has the closed-form frequency
        for (c, &k) in modes.order.iter().enumerate() {
            let w = uniform_order(&u, 24, k).omega;
            assert!((modes.omega[c] - w).abs() < 1e-9 * w);
        }
    }
}

/// The modes of a ring: frequencies, damping and shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSet {
    /// Dominant circumferential order of each mode.
    pub order: Vec<usize>,
    /// Undamped circular frequency ω, rad/s.
    pub omega: Vec<f64>,
    /// Damped circular frequency √(ω²−σ²) (0 for an overdamped mode), rad/s.
    pub damped_omega: Vec<f64>,
    /// Damping ratio ζ.
    pub damping_ratio: Vec<f64>,
    /// 2 for the cosine/sine pairs of a uniform ring (listed once), else 1.
    pub multiplicity: Vec<usize>,
    /// Shapes, one column per mode, scaled to a largest |entry| of 1.
    pub shapes: DMatrix<f64>,
}

/// Modes of a ring. A uniform ring lists every order 0..=N/2 once, from the closed forms, with the
/// cosine shape; any other ring lists its N modes from the generalised symmetric problem, with
/// damping from the eigenvalues of the damped state equation matched by frequency.
pub fn modes(ring: &Ring) -> ModeSet {
    let n = ring.n();
    if let Some(u) = ring.as_uniform() {
        let orders = uniform_orders(&u, n);
        let mut shapes = DMatrix::zeros(n, orders.len());
        for (c, o) in orders.iter().enumerate() {
            for i in 0..n {
                shapes[(i, c)] = (2.0 * PI * ((i * o.order) % n) as f64 / n as f64).cos();
            }
        }
        return ModeSet {
            order: orders.iter().map(|o| o.order).collect(),
            omega: orders.iter().map(|o| o.omega).collect(),
            damped_omega: orders
                .iter()
                .map(|o| (o.omega * o.omega - o.sigma * o.sigma).max(0.0).sqrt())
                .collect(),
            damping_ratio: orders.iter().map(|o| o.damping_ratio()).collect(),
            multiplicity: orders
                .iter()
                .map(|o| {
                    if o.order == 0 || 2 * o.order == n {
                        1
                    } else {
                        2
                    }
                })
                .collect(),
            shapes,
        };
    }
    let undamped = undamped_modes(ring);
    let mut shapes = undamped.shapes.clone();
    for mut col in shapes.column_iter_mut() {
        let big = col.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let sign = col
            .iter()
            .find(|v| v.abs() > 1e-9 * big)
            .map_or(1.0, |v| v.signum());
        if big > 0.0 {
            col /= sign * big;
        }
    }
    let (zeta, damped) = damping_of(ring, &undamped);
    ModeSet {
        order: undamped.order.clone(),
        omega: undamped.omega.clone(),
        damped_omega: damped,
        damping_ratio: zeta,
        multiplicity: vec![1; n],
        shapes,
    }
}

/// Damping ratio and damped frequency of each undamped mode (in its order) from the eigenvalues of
/// the damped system. Underdamped eigenvalue pairs are matched to the modes by undamped frequency
/// |λ|; modes left over (overdamped ones) get the modal estimate ζ = φᵀCφ/(2ω).
fn damping_of(ring: &Ring, undamped: &UndampedModes) -> (Vec<f64>, Vec<f64>) {
    let n = ring.n();
    if ring.is_undamped() {
        return (vec![0.0; n], undamped.omega.clone());
    }
    let eig = damped_eigenvalues(ring);
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut pairs: Vec<(f64, f64, f64)> = eig
        .iter()
        .filter(|l| l.im > 1e-9 * scale)
        .map(|l| (l.norm(), -l.re / l.norm(), l.im))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    if pairs.len() == n {
        return (
            pairs.iter().map(|p| p.1).collect(),
            pairs.iter().map(|p| p.2).collect(),
        );
    }
    let c = ring.damping_matrix();
    let zeta: Vec<f64> = (0..n)
        .map(|k| {
            let phi = undamped.shapes.column(k);
            let w = undamped.omega[k];
            let modal_c = (phi.transpose() * &c * phi)[(0, 0)];
            if w > 0.0 {
                modal_c / (2.0 * w)
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let damped = (0..n)
        .map(|k| undamped.omega[k] * (1.0 - zeta[k] * zeta[k]).max(0.0).sqrt())
        .collect();
    (zeta, damped)
}
