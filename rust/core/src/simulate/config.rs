//! How to run: the configuration of a batch and the names users write for its choices.

use crate::detector::FrontDetection;
use crate::error::{invalid, Result};
use crate::integrator::Integrator;

/// How to run: every field in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Simulated time, s (>= 0). The run makes round(duration/dt) steps.
    pub duration: f64,
    /// Time step, s; None picks a safe default (see [`default_dt`](crate::stability::default_dt)).
    pub dt: Option<f64>,
    pub integrator: Integrator,
    /// Elements recorded every `record_every` steps; None is [0, N/4, N/2, 3N/4] (the paper's four
    /// accelerometers).
    pub sensors: Option<Vec<usize>>,
    /// Record the sensors every this many steps (>= 1).
    pub record_every: usize,
    /// Record the whole ring's displacement every this many steps; None records no snapshots.
    pub snapshot_every: Option<usize>,
    /// The wave-front threshold as a fraction of the hit element's peak (0 < fraction < 1).
    pub front_fraction: f64,
    /// Run even above the stability limit (to watch an unstable integrator blow up).
    pub allow_unstable: bool,
    /// Which quantities of the sensors are recorded (the others come back empty).
    pub record: Record,
    /// Which stepping code runs (every choice gives the same bits).
    pub kernel: Kernel,
    /// How the wave-front detector reads the state.
    pub front_detection: FrontDetection,
}

/// The quantities recorded at the sensors. A quantity left out is not allocated: its output is empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Record {
    pub displacement: bool,
    pub velocity: bool,
    pub acceleration: bool,
}

impl Default for Record {
    fn default() -> Record {
        Record {
            displacement: true,
            velocity: true,
            acceleration: true,
        }
    }
}

impl Record {
    /// How many quantities are recorded.
    pub fn count(&self) -> usize {
        [self.displacement, self.velocity, self.acceleration]
            .iter()
            .filter(|&&q| q)
            .count()
    }
}

/// A quantity recorded at the sensors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Displacement, m.
    Displacement,
    /// Velocity, m/s.
    Velocity,
    /// Acceleration, m/s².
    Acceleration,
}

impl Quantity {
    /// Every quantity, in the order they are documented.
    pub const ALL: [Quantity; 3] = [
        Quantity::Displacement,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];

    /// The name users write: "displacement", "velocity", "acceleration".
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::Displacement => "displacement",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        }
    }
}

impl Record {
    /// Record exactly these quantities.
    pub fn of(quantities: &[Quantity]) -> Record {
        Record {
            displacement: quantities.contains(&Quantity::Displacement),
            velocity: quantities.contains(&Quantity::Velocity),
            acceleration: quantities.contains(&Quantity::Acceleration),
        }
    }
}

/// The stepping code of a batch. Every choice gives bit-identical results; they differ in speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The lane kernel where a run allows it (explicit integrators, uniform rings, four rings or
    /// more; no moving load, or only force footprints and prescribed patches), the batched modal
    /// kernel for `exact` on uniform rings without a moving load (any number), else each ring alone.
    #[default]
    Auto,
    /// Each ring stepped alone: the straightforward path, the reference of the others.
    Scalar,
    /// [`LANES`] rings stepped together (structure-of-arrays over the batch) where the run allows
    /// it, else each ring alone.
    ///
    /// [`LANES`]: crate::lanes::LANES
    Lanes,
}

impl Kernel {
    /// Every kernel choice, in the order they are documented.
    pub const ALL: [Kernel; 3] = [Kernel::Auto, Kernel::Scalar, Kernel::Lanes];

    /// The name users write: "auto", "scalar", "lanes".
    pub fn name(&self) -> &'static str {
        match self {
            Kernel::Auto => "auto",
            Kernel::Scalar => "scalar",
            Kernel::Lanes => "lanes",
        }
    }

    pub fn from_name(name: &str) -> Result<Kernel> {
        Kernel::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .map_or_else(
                || {
                    invalid(format!(
                        "unknown kernel '{name}': choose 'auto', 'scalar' or 'lanes'"
                    ))
                },
                Ok,
            )
    }
}

impl Default for RunConfig {
    fn default() -> RunConfig {
        RunConfig {
            duration: 0.05,
            dt: None,
            integrator: Integrator::SymplecticEuler,
            sensors: None,
            record_every: 1,
            snapshot_every: None,
            front_fraction: 0.05,
            allow_unstable: false,
            record: Record::default(),
            kernel: Kernel::default(),
            front_detection: FrontDetection::default(),
        }
    }
}
