//! How a run is started or driven (docs/physics.md §5): a hammer hit, a mode shape, a given state.

use crate::error::{invalid, Result};
use crate::ring::Ring;
use crate::rolling::MovingLoad;
use std::f64::consts::PI;

/// What sets the ring in motion.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// A hammer on `element` with impulse `impulse` N·s. `duration` 0 s is an ideal impulse
    /// (v += J/m at t = 0); a positive duration τ is a half-sine force (πJ/2τ)·sin(πt/τ) on 0 ≤ t ≤ τ.
    /// Positive impulse pushes outward (x is positive outward); a real blow on the tread is inward.
    Hammer {
        element: usize,
        impulse: f64,
        duration: f64,
    },
    /// Start at rest in the shape x_i = amplitude·cos(order·θ_i − phase), m.
    ModeShape {
        order: usize,
        amplitude: f64,
        phase: f64,
    },
    /// Start from the given displacement x (m) and velocity v (m/s) of every element.
    InitialState { x: Vec<f64>, v: Vec<f64> },
    /// The road's contact moving round the still ring (docs/physics.md §6), starting from rest.
    MovingLoad(MovingLoad),
}

impl Excitation {
    /// Check the excitation against the ring it drives.
    pub fn validate(&self, ring: &Ring) -> Result<()> {
        let n = ring.n();
        match self {
            Excitation::Hammer {
                element,
                impulse,
                duration,
            } => {
                if *element >= n {
                    return invalid(format!(
                        "hammer element {element} is out of range: the ring has elements 0..{}",
                        n - 1
                    ));
                }
                if !impulse.is_finite() || *impulse == 0.0 {
                    return invalid(format!(
                        "hammer impulse = {impulse} N·s must be finite and non-zero"
                    ));
                }
                if !duration.is_finite() || *duration < 0.0 {
                    return invalid(format!(
                        "hammer duration = {duration} s must be finite and not negative \
                         (0 is an ideal impulse)"
                    ));
                }
            }
            Excitation::ModeShape {
                order,
                amplitude,
                phase,
            } => {
                if *order > n / 2 {
                    return invalid(format!(
                        "mode order {order} is out of range: a ring of {n} elements has orders 0..{}",
                        n / 2
                    ));
                }
                if !amplitude.is_finite() || !phase.is_finite() {
                    return invalid(format!(
                        "mode amplitude = {amplitude} m and phase = {phase} rad must be finite"
                    ));
                }
            }
            Excitation::MovingLoad(load) => load.validate(ring)?,
            Excitation::InitialState { x, v } => {
                for (name, a) in [("x", x), ("v", v)] {
                    if a.len() != n {
                        return invalid(format!(
                            "initial {name} has {} entries but the ring has {n} elements",
                            a.len()
                        ));
                    }
                    if let Some(i) = a.iter().position(|e| !e.is_finite()) {
                        return invalid(format!("initial {name}[{i}] = {} is not finite", a[i]));
                    }
                }
            }
        }
        Ok(())
    }

    /// The element hit by a hammer (the wave-front detector's reference), if any.
    pub fn hit_element(&self) -> Option<usize> {
        match self {
            Excitation::Hammer { element, .. } => Some(*element),
            _ => None,
        }
    }

    /// The shortest time the step must resolve, s: a hammer pulse, or the time the moving load
    /// takes to pass one element.
    pub fn time_scale(&self, ring: &Ring) -> Option<f64> {
        match self {
            Excitation::Hammer { duration, .. } if *duration > 0.0 => Some(*duration),
            Excitation::MovingLoad(load) => Some(ring.spacing() / load.speed),
            _ => None,
        }
    }

    /// The moving load, if this is one.
    pub fn moving_load(&self) -> Option<&MovingLoad> {
        match self {
            Excitation::MovingLoad(load) => Some(load),
            _ => None,
        }
    }

    /// Fill the state at t = 0.
    pub fn initial_state(&self, ring: &Ring, x: &mut [f64], v: &mut [f64]) {
        x.iter_mut().for_each(|e| *e = 0.0);
        v.iter_mut().for_each(|e| *e = 0.0);
        match self {
            Excitation::Hammer {
                element,
                impulse,
                duration,
            } => {
                if *duration == 0.0 {
                    v[*element] = impulse / ring.mass[*element];
                }
            }
            Excitation::ModeShape {
                order,
                amplitude,
                phase,
            } => {
                let n = ring.n();
                for (i, xi) in x.iter_mut().enumerate() {
                    let theta = 2.0 * PI * ((i * order) % n) as f64 / n as f64;
                    *xi = amplitude * (theta - phase).cos();
                }
            }
            Excitation::InitialState { x: x0, v: v0 } => {
                x.copy_from_slice(x0);
                v.copy_from_slice(v0);
            }
            Excitation::MovingLoad(_) => {}
        }
    }

    /// The hammer's force at time t on the one element it acts on: (element, N), if any. Once None
    /// at some t ≥ 0 it is None at every later t (the lane loop stops asking).
    pub fn hammer_force(&self, t: f64) -> Option<(usize, f64)> {
        match self {
            Excitation::Hammer {
                element,
                impulse,
                duration,
            } if *duration > 0.0 && t <= *duration => Some((
                *element,
                PI * impulse / (2.0 * duration) * (PI * t / duration).sin(),
            )),
            _ => None,
        }
    }

    /// An upper bound of the energy the excitation can put into a passive ring, J. An ideal impulse
    /// gives J²/2m; a force pulse of impulse J at most 2J²/m (work ∫f·v ≤ J·max v and E ≥ m v²/2).
    pub fn energy_bound(&self, ring: &Ring, x0: &[f64], v0: &[f64]) -> f64 {
        match self {
            Excitation::Hammer {
                element,
                impulse,
                duration,
            } => {
                let m = ring.mass[*element];
                if *duration == 0.0 {
                    impulse * impulse / (2.0 * m)
                } else {
                    2.0 * impulse * impulse / m
                }
            }
            Excitation::MovingLoad(load) => {
                // the road holds the patch at most δ deep: the stiffest ring energy that allows,
                // plus the road's work, stays within that of every element pushed δ in
                let k_max: f64 = (0..ring.n())
                    .map(|i| {
                        ring.s_f[i] + 2.0 * (ring.s_n[i] + ring.s_n[(i + ring.n() - 1) % ring.n()])
                    })
                    .fold(0.0, f64::max)
                    + 16.0 * ring.s_b;
                let scale = match load.contact {
                    crate::rolling::Contact::Penalty { stiffness, .. } => k_max + stiffness,
                    crate::rolling::Contact::Prescribed | crate::rolling::Contact::Force { .. } => {
                        k_max
                    }
                };
                // a generous bound: every element at four times the depth
                0.5 * scale * (4.0 * load.depth).powi(2) * ring.n() as f64
            }
            _ => {
                let kinetic: f64 = v0
                    .iter()
                    .zip(&ring.mass)
                    .map(|(v, m)| 0.5 * m * v * v)
                    .sum();
                let zero = vec![0.0; ring.n()];
                let potential: f64 = (0..ring.n())
                    .map(|i| -0.5 * x0[i] * ring.element_force(i, x0, &zero))
                    .sum();
                kinetic + potential.max(0.0)
            }
        }
    }
}
