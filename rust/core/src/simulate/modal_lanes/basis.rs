//! The real Fourier basis of a batch's rings.

use crate::modal::{fourier_basis, order_sin2};
use nalgebra::{DMatrix, DVector};

/// The real Fourier basis of rings of N elements, shared by every group of a batch.
#[derive(Debug, Clone)]
pub(in crate::simulate) struct ModalBasis {
    pub(super) n: usize,
    pub(super) matrix: DMatrix<f64>,
    pub(super) orders: Vec<usize>,
    /// sin²(πk/N) of the order of each column.
    pub(super) sin2: Vec<f64>,
}

impl ModalBasis {
    pub(in crate::simulate) fn new(n: usize) -> ModalBasis {
        let (matrix, orders) = fourier_basis(n);
        let sin2 = orders.iter().map(|&k| order_sin2(n, k)).collect();
        ModalBasis {
            n,
            matrix,
            orders,
            sin2,
        }
    }

    /// Qᵀ x with the arithmetic of [`crate::exact::ModalPropagator::set_state`]; a vector with a
    /// single non-zero entry (a hammer's velocity) directly as that entry times the basis row.
    pub(super) fn project(&self, x: &[f64], out: &mut [f64]) {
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
