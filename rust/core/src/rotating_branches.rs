//! The exact split of the rotating ring's state into its two branches (docs/rotating.md, "Which
//! front").
//!
//! Each Fourier order of the in-plane ring is a 2-degree-of-freedom system with four eigenvalues:
//! a forward and a backward wave of the flexural (radial) branch and of the extensional (membrane)
//! branch. Sorted by ω = −Im λ they come as [extensional backward, flexural backward, flexural
//! forward, extensional forward] (as in [`RotatingRing::order_waves`]). The spectral projector onto
//! the middle two splits any state z of the order into z = z_f + z_e, each part an invariant of the
//! free motion: stepped alone it stays in its branch, and the two parts stepped apart sum to the
//! whole. The eigenvectors come from the quadratic pencil Q(λ) = λ²M + λ(G + C) + K: the right one
//! is [u, λu] with Q(λ)u = 0, the left one [ℓ(λM + G + C), ℓM] with ℓQ(λ) = 0, and their product is
//! ℓQ′(λ)u. Radial only there is one branch, the flexural one.

use crate::error::{invalid, Result};
use crate::rotating::{RotatingRing, C64};
use nalgebra::{Complex, DMatrix};

/// The flexural and the extensional part of one state per order, each [W, V, Ẇ, V̇].
#[derive(Debug, Clone, PartialEq)]
pub struct BranchSplit {
    pub flexural: Vec<[C64; 4]>,
    pub extensional: Vec<[C64; 4]>,
}

fn zero() -> C64 {
    Complex::new(0.0, 0.0)
}

/// The pencil Q(λ) = λ²M + λB + K of one order and its derivative Q′(λ) = 2λM + B.
fn pencil(
    m: &DMatrix<C64>,
    b: &DMatrix<C64>,
    k: &DMatrix<C64>,
    lambda: C64,
) -> (DMatrix<C64>, DMatrix<C64>) {
    let q = m * (lambda * lambda) + b * lambda + k;
    let dq = m * (lambda * 2.0) + b;
    (q, dq)
}

fn det2(q: &DMatrix<C64>) -> C64 {
    q[(0, 0)] * q[(1, 1)] - q[(0, 1)] * q[(1, 0)]
}

impl RotatingRing {
    /// Split the state of every order 0..=n_max (each [W, V, Ẇ, V̇]) at spin Ω into its flexural
    /// and its extensional part (module docs). Order 0 stays real. An error where an order's
    /// eigenvalues are repeated (no projector exists there, e.g. a foundation-free rigid rotation).
    pub fn split_branches(&self, spin: f64, state: &[[C64; 4]]) -> Result<BranchSplit> {
        self.validate()?;
        if !spin.is_finite() {
            return invalid(format!("spin = {spin} rad/s must be finite"));
        }
        if state.len() != self.max_order + 1 {
            return invalid(format!(
                "the state has {} orders, expected max_order + 1 = {}",
                state.len(),
                self.max_order + 1
            ));
        }
        if !state
            .iter()
            .flatten()
            .all(|z| z.re.is_finite() && z.im.is_finite())
        {
            return invalid("the state must be finite");
        }
        if self.radial_only {
            return Ok(BranchSplit {
                flexural: state.to_vec(),
                extensional: vec![[zero(); 4]; state.len()],
            });
        }
        let mut flexural = Vec::with_capacity(state.len());
        let mut extensional = Vec::with_capacity(state.len());
        for (n, s) in state.iter().enumerate() {
            let (f, e) = self.split_order(n, spin, s)?;
            flexural.push(f);
            extensional.push(e);
        }
        Ok(BranchSplit {
            flexural,
            extensional,
        })
    }

    /// The two parts of one order's state (two degrees of freedom).
    fn split_order(&self, order: usize, spin: f64, s: &[C64; 4]) -> Result<([C64; 4], [C64; 4])> {
        let mats = self.order_matrices(order, spin);
        let (m, k) = (&mats.mass, &mats.stiffness);
        let b = &mats.gyroscopic + &mats.damping;
        let mut roots = self.eigenvalues(order, spin);
        // polish each root on det Q(λ) (Newton): the Schur form's error grows with the membrane
        // stiffness, the projector's with it
        for lambda in roots.iter_mut() {
            for _ in 0..3 {
                let (q, dq) = pencil(m, &b, k, *lambda);
                let f = det2(&q);
                let df = dq[(0, 0)] * q[(1, 1)] + q[(0, 0)] * dq[(1, 1)]
                    - dq[(0, 1)] * q[(1, 0)]
                    - q[(0, 1)] * dq[(1, 0)];
                if df.norm() == 0.0 || !f.re.is_finite() {
                    break;
                }
                let step = f / df;
                if step.re.is_finite() && step.im.is_finite() {
                    *lambda -= step;
                }
            }
        }
        roots.sort_by(|p, q| (-p.im).total_cmp(&(-q.im)));
        let scale = roots.iter().map(|l| l.norm()).fold(1.0, f64::max);
        for i in 0..roots.len() {
            for j in 0..i {
                if (roots[i] - roots[j]).norm() <= 1e-9 * scale {
                    return invalid(format!(
                        "order {order} has a repeated eigenvalue at spin {spin} rad/s: its \
                         flexural and extensional branches do not split there"
                    ));
                }
            }
        }
        let mut parts = [[zero(); 4], [zero(); 4]];
        for (rank, lambda) in roots.iter().enumerate() {
            let branch = if rank == 1 || rank == 2 { 0 } else { 1 };
            let (q, dq) = pencil(m, &b, k, *lambda);
            // right null vector from the larger row, left one from the larger column
            let (r0, r1) = (
                q[(0, 0)].norm() + q[(0, 1)].norm(),
                q[(1, 0)].norm() + q[(1, 1)].norm(),
            );
            let u = if r0 >= r1 {
                [-q[(0, 1)], q[(0, 0)]]
            } else {
                [q[(1, 1)], -q[(1, 0)]]
            };
            let (c0, c1) = (
                q[(0, 0)].norm() + q[(1, 0)].norm(),
                q[(0, 1)].norm() + q[(1, 1)].norm(),
            );
            let l = if c0 >= c1 {
                [-q[(1, 0)], q[(0, 0)]]
            } else {
                [q[(1, 1)], -q[(0, 1)]]
            };
            // y = [ℓ(λM + B), ℓM], z = [u, λu], y·z = ℓQ′(λ)u
            let lam_m_b = m * *lambda + &b;
            let row = |mat: &DMatrix<C64>, j: usize| l[0] * mat[(0, j)] + l[1] * mat[(1, j)];
            let y = [row(&lam_m_b, 0), row(&lam_m_b, 1), row(m, 0), row(m, 1)];
            let z = [u[0], u[1], *lambda * u[0], *lambda * u[1]];
            let norm = row(&dq, 0) * u[0] + row(&dq, 1) * u[1];
            let size =
                y.iter().map(|v| v.norm()).sum::<f64>() * z.iter().map(|v| v.norm()).sum::<f64>();
            if norm.norm() <= 1e-12 * size || !norm.norm().is_finite() {
                return invalid(format!(
                    "order {order} has a defective eigenvalue at spin {spin} rad/s: its branches \
                     do not split there"
                ));
            }
            let weight = (0..4).map(|i| y[i] * s[i]).sum::<C64>() / norm;
            for i in 0..4 {
                parts[branch][i] += z[i] * weight;
            }
        }
        if order == 0 {
            for part in parts.iter_mut() {
                for v in part.iter_mut() {
                    v.im = 0.0;
                }
            }
        }
        Ok((parts[0], parts[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotating::{RotatingIntegrator, RotatingRun};

    fn ring(membrane_stiffness: f64) -> RotatingRing {
        RotatingRing {
            radius: 0.3,
            mass_per_length: 1.91,
            membrane_stiffness,
            bending_stiffness: 0.0,
            pretension: 5.08e3,
            radial_stiffness: 6.45e5,
            tangential_stiffness: 3.23e5,
            radial_damping: 38.2,
            tangential_damping: 19.1,
            belt_damping: 0.101,
            centrifugal_share: 0.5,
            max_order: 12,
            radial_only: false,
        }
    }

    fn hit(ring: &RotatingRing) -> Vec<[C64; 4]> {
        (0..=ring.max_order)
            .map(|n| {
                let w = if n == 0 { 1.0 } else { 2.0 };
                [zero(), zero(), Complex::new(w, 0.0), zero()]
            })
            .collect()
    }

    #[test]
    fn the_parts_sum_to_the_state_and_each_stays_in_its_branch() {
        for ea in [5e6, 5e8] {
            let r = ring(ea);
            let spin = 100.0 / 3.6 / r.radius;
            let state = hit(&r);
            let split = r.split_branches(spin, &state).unwrap();
            for (n, s) in state.iter().enumerate() {
                for (i, whole) in s.iter().enumerate() {
                    let sum = split.flexural[n][i] + split.extensional[n][i];
                    assert!(
                        (sum - whole).norm() <= 1e-9 * 2.0,
                        "EA {ea} order {n}: {sum} vs {whole}"
                    );
                }
            }
            // a part is its own flexural part: the projector is idempotent
            let again = r.split_branches(spin, &split.flexural).unwrap();
            for n in 0..state.len() {
                for i in 0..4 {
                    let d = (again.flexural[n][i] - split.flexural[n][i]).norm();
                    let e = again.extensional[n][i].norm();
                    let size = split.flexural[n].iter().map(|v| v.norm()).sum::<f64>() + 1e-30;
                    assert!(
                        d <= 1e-8 * size && e <= 1e-8 * size,
                        "EA {ea} order {n}: {d}, {e}"
                    );
                }
            }
        }
    }

    #[test]
    fn stepped_apart_the_parts_sum_to_the_whole_run() {
        // linear and invariant: the two parts stepped apart add up to the whole run, record by
        // record, and the flexural part is still flexural at the end
        let r = RotatingRing {
            radial_damping: 0.0,
            tangential_damping: 0.0,
            belt_damping: 0.0,
            ..ring(5e6)
        };
        let state = hit(&r);
        let split = r.split_branches(0.0, &state).unwrap();
        let run = |initial: Vec<[C64; 4]>| {
            r.simulate(&RotatingRun {
                spin: 0.0,
                duration: 0.004,
                dt: 1e-5,
                integrator: RotatingIntegrator::Exact,
                record_every: 400,
                n_points: 8,
                initial,
                load: vec![],
                load_ramp: 0.0,
            })
            .unwrap()
        };
        let (whole, flex, ext) = (run(state), run(split.flexural), run(split.extensional));
        for (i, w) in whole.radial.iter().enumerate() {
            let sum = flex.radial[i] + ext.radial[i];
            assert!(
                (sum - w).abs() <= 1e-9 * (1.0 + w.abs()),
                "record {i}: {sum} vs {w}"
            );
        }
        // the final flexural state is still flexural (invariant under the motion)
        let after = r.split_branches(0.0, &flex.final_state).unwrap();
        for z in &after.extensional {
            for v in z {
                assert!(v.norm() <= 1e-8, "{v}");
            }
        }
    }

    #[test]
    fn radial_only_is_all_flexural_and_bad_states_are_refused() {
        let r = RotatingRing {
            radial_only: true,
            ..ring(5e6)
        };
        let state = hit(&r);
        let split = r.split_branches(0.0, &state).unwrap();
        assert_eq!(split.flexural, state);
        assert!(split.extensional.iter().flatten().all(|v| v.norm() == 0.0));
        let full = ring(5e6);
        assert!(full.split_branches(0.0, &state[..3]).is_err());
        assert!(full.split_branches(f64::NAN, &state).is_err());
        let mut nan = hit(&full);
        nan[2][1] = Complex::new(f64::NAN, 0.0);
        assert!(full.split_branches(0.0, &nan).is_err());
        // no tangential foundation at rest: order 0's rigid rotation is a double zero eigenvalue
        let free = RotatingRing {
            tangential_stiffness: 0.0,
            tangential_damping: 0.0,
            ..ring(5e6)
        };
        assert!(free.split_branches(0.0, &hit(&free)).is_err());
    }
}
