//! tyre-ring-core: the ring model of tyre vibration (Semsey 1992) in pure Rust.
//!
//! A ring of N radial mass elements tied to a rigid rim and to their neighbours by springs and
//! dampers (docs/physics.md §1). This crate holds the physics and the hot loops: ring parameters and their
//! validation, the integrators `euler`, `symplectic_euler` and `exact`, excitations, recording, the
//! wave-front detector and batched parallel runs. It knows nothing of Python.

pub mod control;
pub mod detector;
pub mod error;
pub mod exact;
pub mod excitation;
mod forcing;
pub mod inplane_frf;
pub mod integrator;
pub mod lanes;
pub mod memory;
pub mod modal;
pub mod radial_frf;
pub mod ring;
pub mod ring_integrator;
pub mod rolling;
pub mod rotating;
pub mod rotating_branches;
pub mod simulate;
pub mod stability;
pub mod stepper;
pub mod trig;

pub use control::Control;
pub use detector::FrontDetection;
pub use error::{Error, Result};
pub use excitation::Excitation;
pub use integrator::Integrator;
pub use ring::{Ring, Uniform};
pub use simulate::{
    simulate, simulate_batch, BatchOutput, Kernel, Plan, Quantity, Record, RunConfig, Series,
};
pub use stability::{default_dt, stability_limit};
