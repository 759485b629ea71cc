//! What the two lane kernels share: the batch their groups come from and how a group stops.

use super::config::RunConfig;
use super::health::{CONTROL_EVERY, GROUP_HEALTH_EVERY};
use super::output::{Cadence, RingOut};
use super::plan::{excitation_of, Plan};
use crate::control::Control;
use crate::excitation::Excitation;
use crate::lanes::{Isa, LaneState, Row, LANES};
use crate::ring::{Ring, Uniform};

/// What the lane groups of a batch share (the lane kernel's and the modal kernel's).
pub(crate) struct LaneBatch<'r> {
    pub rings: &'r [Ring],
    /// Each ring's [`Ring::as_uniform`], found once for the batch.
    pub uniforms: &'r [Option<Uniform>],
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
            self.uniforms[index[l]].expect("lane groups hold uniform rings")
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

/// What the explicit lane loops (hammer and moving load) do alike at each step.
impl LaneBatch<'_> {
    /// Record each member's sensors (record `rec`): x and v from the state, the acceleration of
    /// lane l at element e from `acceleration(l, e)`.
    pub fn record_sensors(
        &self,
        members: &mut [(usize, RingOut<'_>)],
        rec: usize,
        state: &LaneState,
        acceleration: impl Fn(usize, usize) -> f64,
    ) {
        let record = self.cfg.record;
        let row = rec * self.plan.sensors.len();
        // a sensor's row is read once and spread over the members (a tenth of the batch's time went
        // to this loop when it read the row again for each member)
        for (s, &e) in self.plan.sensors.iter().enumerate() {
            if record.displacement {
                let x = state.x(e);
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    out.displacement[row + s] = x[l];
                }
            }
            if record.velocity {
                let v = state.v(e);
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    out.velocity[row + s] = v[l];
                }
            }
        }
        if record.acceleration {
            for (l, (_, out)) in members.iter_mut().enumerate() {
                for (s, &e) in self.plan.sensors.iter().enumerate() {
                    out.acceleration[row + s] = acceleration(l, e);
                }
            }
        }
    }

    /// Record `rec` of each member from rows a pass kept: `x[s]` and `v[s]` are the rows of
    /// sensor s (empty for a quantity not recorded; the steps that keep rows record no
    /// acceleration). Each row is spread over the members, as [`LaneBatch::record_sensors`] does.
    pub fn record_kept(
        &self,
        members: &mut [(usize, RingOut<'_>)],
        rec: usize,
        x: &[Row],
        v: &[Row],
    ) {
        let row = rec * self.plan.sensors.len();
        for (s, x) in x.iter().enumerate() {
            for (l, (_, out)) in members.iter_mut().enumerate() {
                out.displacement[row + s] = x[l];
            }
        }
        for (s, v) in v.iter().enumerate() {
            for (l, (_, out)) in members.iter_mut().enumerate() {
                out.velocity[row + s] = v[l];
            }
        }
    }

    /// Record each member's snapshot `snap` of the whole ring, with lane l's load angle.
    pub fn record_snapshot(
        &self,
        members: &mut [(usize, RingOut<'_>)],
        snap: usize,
        state: &LaneState,
        load_angle: impl Fn(usize) -> f64,
    ) {
        let n = self.plan.n_elements;
        for (l, (_, out)) in members.iter_mut().enumerate() {
            for (i, s) in out.snapshots[snap * n..(snap + 1) * n]
                .iter_mut()
                .enumerate()
            {
                *s = state.x(i)[l];
            }
            out.snapshot_load_angle[snap] = load_angle(l);
        }
    }

    /// At step k (every [`GROUP_HEALTH_EVERY`] and the last), whether any of the first m lanes
    /// is not finite or has grown past its bound (when growth is checked): a lane that goes wrong
    /// is rerun alone, which finds the step it went wrong at, so the group need not look as often.
    pub fn diverged(&self, k: u64, state: &LaneState, m: usize, bound: &[f64; LANES]) -> bool {
        if !k.is_multiple_of(GROUP_HEALTH_EVERY) && k != self.plan.n_steps {
            return false;
        }
        let check_growth = !self.cfg.allow_unstable;
        let (big, finite) = state.health(self.isa);
        (0..m).any(|l| !finite[l] || (check_growth && big[l] > bound[l]))
    }

    /// How many steps from step k can run back to back, unchecked: up to the next health check
    /// ([`LaneBatch::diverged`]'s), the next snapshot and the last step.
    pub fn steps_to_next_check(&self, k: u64, snapshots: Option<&Cadence>) -> u64 {
        let to_check = GROUP_HEALTH_EVERY - k % GROUP_HEALTH_EVERY;
        let to_snapshot = snapshots.map_or(u64::MAX, |c| c.quiet_steps() as u64 + 1);
        to_check.min(to_snapshot).min(self.plan.n_steps - k)
    }

    /// Count a step of the group's m rings: every [`CONTROL_EVERY`] steps report the progress and
    /// stop if the run was cancelled.
    pub fn progress(&self, since_control: &mut u64, m: usize) -> Result<(), GroupStop> {
        *since_control += 1;
        if *since_control == CONTROL_EVERY {
            self.control.add_steps(*since_control * m as u64);
            *since_control = 0;
            if self.control.is_cancelled() {
                return Err(GroupStop::Cancelled);
            }
        }
        Ok(())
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
