//! The `exact` integrator on a batch of uniform rings, [`LANES`] tyres at a time (docs/physics.md
//! §4).
//!
//! Each tyre is carried in its modal coordinates, the real Fourier basis x = Q q of
//! [`crate::modal::fourier_basis`]. Column c of every tyre of a group is one row `[f64; LANES]`, and
//! a step is the closed-form 2×2 damped-oscillator map of each column with the force held over the
//! step (zero-order hold): the arithmetic of [`crate::exact::ModalPropagator`], operation by
//! operation, on eight tyres at once. Columns that nothing excites (no initial state and no force
//! projecting on them, such as the sine columns of a hammer on element 0) stay exactly zero and are
//! skipped. Element values are synthesised from the modes only where they are read: the sensors at
//! record steps, and, while the wave-front detector still waits, its tracked elements and the hit
//! element. Once the detector is done and nothing more is recorded, the run stops stepping.
//!
//! The detector (docs/physics.md §5) is evaluated in continuous time. Between two steps every
//! watched element follows the cubic Hermite interpolant of its exact x and v at both ends, which
//! screens the step for a new peak of the hit element and for a threshold crossing; where one may
//! be, the closed-form response inside the step (the oscillator maps at a sub-step time) places it
//! with a Newton step. So `exact` can step as coarsely as the records allow: where the step is
//! longer than 1/ω_max, the detector's screening runs on sub-steps of at most 1/ω_max while it
//! waits, the held force unchanged over the whole step.
//!
//! Groups are fixed by batch order and each is run by one thread: results do not depend on the
//! number of threads. No fused multiply-add anywhere: every instruction set gives the same bits.
//!
//! [`LANES`]: crate::lanes::LANES

// columns and lanes index several arrays at once: a range reads better than zipped iterators
#![allow(clippy::needless_range_loop)]

mod basis;
mod front;
mod group;
mod kernels;
mod runner;

pub(super) use basis::ModalBasis;
pub(super) use runner::ModalRun;
