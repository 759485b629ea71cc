//! The one error type of the kernel. Every failure a caller can provoke is a value of [`Error`];
//! the Python layer maps each variant to an exception of the same meaning.

use std::fmt;

/// Why a kernel call failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// Bad input: the message names the parameter, the value and what is allowed.
    InvalidParameter(String),
    /// The step exceeds the integrator's stability limit for this ring.
    UnstableStep {
        integrator: &'static str,
        dt: f64,
        /// The largest stable step, s (0 when no step is stable).
        limit: f64,
        advice: String,
    },
    /// A run produced a non-finite value or left the physically possible range.
    Divergence {
        step: u64,
        time: f64,
        detail: String,
    },
    /// The request needs more memory than the machine can give.
    TooLarge { bytes: u128, available: u128 },
    /// The caller asked the run to stop (Ctrl-C).
    Cancelled,
}

/// Result with the kernel's error.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn invalid<T>(message: impl Into<String>) -> Result<T> {
    Err(Error::InvalidParameter(message.into()))
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter(m) => write!(f, "{m}"),
            Error::UnstableStep {
                integrator,
                dt,
                limit,
                advice,
            } => {
                if *limit > 0.0 {
                    write!(
                        f,
                        "dt = {dt:.6e} s is not below the stability limit {limit:.6e} s of \
                         {integrator} for this tyre; {advice}"
                    )
                } else {
                    write!(
                        f,
                        "{integrator} is unstable for every dt on this tyre; {advice}"
                    )
                }
            }
            Error::Divergence { step, time, detail } => {
                write!(
                    f,
                    "the run diverged at step {step} (t = {time:.6e} s): {detail}"
                )
            }
            Error::TooLarge { bytes, available } => write!(
                f,
                "the request needs about {:.3} GiB of memory but only {:.3} GiB is available; \
                 record less (record_every, snapshot_every, fewer sensors) or split the batch",
                *bytes as f64 / 1073741824.0,
                *available as f64 / 1073741824.0
            ),
            Error::Cancelled => write!(f, "the run was cancelled"),
        }
    }
}

impl std::error::Error for Error {}
