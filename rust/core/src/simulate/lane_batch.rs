//! What the two lane kernels share: the batch their groups come from and how a group stops.

use super::config::RunConfig;
use super::output::RingOut;
use super::plan::{excitation_of, Plan};
use crate::control::Control;
use crate::excitation::Excitation;
use crate::lanes::{Isa, LANES};
use crate::ring::{Ring, Uniform};

/// What the lane groups of a batch share (the lane kernel's and the modal kernel's).
pub(crate) struct LaneBatch<'r> {
    pub rings: &'r [Ring],
    pub excitations: &'r [Excitation],
    pub cfg: &'r RunConfig,
    pub plan: &'r Plan,
    pub control: &'r Control,
    pub isa: Isa,
}

impl LaneBatch<'_> {
    /// The batch index of each lane of a group (a short group repeats its last ring in the
    /// spare lanes, which record nothing) and the lanes' uniform parameters.
    pub fn lanes(&self, members: &[(usize, RingOut<'_>)]) -> ([usize; LANES], [Uniform; LANES]) {
        let m = members.len();
        let index: [usize; LANES] = std::array::from_fn(|l| members[l.min(m - 1)].0);
        let uniform = std::array::from_fn(|l| {
            self.rings[index[l]]
                .as_uniform()
                .expect("lane groups hold uniform rings")
        });
        (index, uniform)
    }

    /// The hammer's force at time t on each lane (element, N), or None.
    pub fn hammer_forces(&self, index: &[usize; LANES], t: f64) -> [Option<(usize, f64)>; LANES] {
        if let [shared] = self.excitations {
            [shared.hammer_force(t); LANES]
        } else {
            std::array::from_fn(|l| excitation_of(self.excitations, index[l]).hammer_force(t))
        }
    }
}

/// Why a group of a lane kernel stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupStop {
    Cancelled,
    /// A state stopped being finite or grew past the passive bound: each ring of the group is rerun
    /// alone, for the error the scalar path reports.
    Diverged,
}
