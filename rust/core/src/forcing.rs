//! What acts on a ring at each step of a run: the hammer's pulse, the moving load's penalty contact
//! or force footprint (an external force), or its prescribed patch (a constraint after each step).
//! The time loop asks [`Forcing`] for the force at t_k and lets it hold the patch; it knows no
//! excitation itself.

use crate::excitation::Excitation;
use crate::ring::Ring;
use crate::ring_integrator::RingIntegrator;
use crate::rolling::{element_sin_cos, Contact, MovingLoad, RoadState};

/// The per-step forcing of one ring by one excitation.
pub(crate) struct Forcing<'e> {
    excitation: &'e Excitation,
    load: Option<&'e MovingLoad>,
    /// The force on every element at the current step, N (zero where nothing pushes).
    force: Vec<f64>,
    /// Whether `force` holds anything but zeros.
    forced: bool,
    /// (sin θ_i, cos θ_i) of every element (a moving load only).
    theta: Vec<(f64, f64)>,
}

/// The forcing at one instant.
pub(crate) struct Now<'f> {
    /// The external force on every element, N; None when nothing pushes.
    pub force: Option<&'f [f64]>,
    /// Where the road is (a moving load only).
    pub road: Option<RoadState>,
    /// The road's total normal force, N (penalty contact only, else NaN).
    pub normal_force: f64,
}

impl<'e> Forcing<'e> {
    pub fn new(ring: &Ring, excitation: &'e Excitation) -> Forcing<'e> {
        Forcing {
            excitation,
            load: excitation.moving_load(),
            force: vec![0.0; ring.n()],
            forced: false,
            theta: match excitation.moving_load() {
                Some(_) => (0..ring.n()).map(|i| element_sin_cos(ring, i)).collect(),
                None => Vec::new(),
            },
        }
    }

    /// The force at time t on the integration's current state.
    pub fn at(&mut self, ring: &Ring, integration: &RingIntegrator<'_>, t: f64) -> Now<'_> {
        let n = ring.n();
        let road = self.load.map(|l| l.road(ring, t));
        let mut normal_force = f64::NAN;
        match (self.load.map(|l| (l, l.contact)), road.as_ref()) {
            (Some((l, Contact::Penalty { stiffness, damping })), Some(road)) => {
                normal_force = 0.0;
                self.forced = false;
                for (i, fi) in self.force.iter_mut().enumerate() {
                    let state = (integration.displacement(i), integration.velocity(i));
                    let (radial, normal) =
                        l.penalty_force_at(ring, self.theta[i], state, road, (stiffness, damping));
                    *fi = radial;
                    self.forced |= radial != 0.0;
                    normal_force += normal;
                }
            }
            (Some((l, Contact::Force { force, half_angle })), Some(road)) => {
                self.forced = false;
                // the footprint is exactly zero outside its half-angle: evaluate only near the contact
                self.force.iter_mut().for_each(|f| *f = 0.0);
                for i in near_contact(ring, road.angle, half_angle) {
                    let i = i % n;
                    self.force[i] = l.footprint_force(ring, i, road, force, half_angle);
                    self.forced |= self.force[i] != 0.0;
                }
            }
            _ => {
                if self.forced {
                    self.force.iter_mut().for_each(|f| *f = 0.0);
                    self.forced = false;
                }
                if let Some((i, value)) = self.excitation.hammer_force(t) {
                    self.force[i] = value;
                    self.forced = true;
                }
            }
        }
        Now {
            force: self.forced.then_some(self.force.as_slice()),
            road,
            normal_force,
        }
    }

    /// Hold the elements inside a prescribed patch on the road line at time t (docs/physics.md §4:
    /// after each step, and at the start); nothing for other excitations.
    pub fn hold(&self, ring: &Ring, integration: &mut RingIntegrator<'_>, t: f64) {
        let Some(load) = self.load.filter(|l| l.contact == Contact::Prescribed) else {
            return;
        };
        let road = load.road(ring, t);
        let r = ring.radius();
        // the patch: cos ψ > (R − δ)/R; none before the load comes on (the state still goes through
        // element coordinates, as it always has, so that no integrator's bits change)
        let window = if road.depth > 0.0 {
            near_contact(
                ring,
                road.angle,
                ((r - road.depth) / r).clamp(-1.0, 1.0).acos(),
            )
        } else {
            0..0
        };
        integration.constrain(|x, v| {
            for i in window.map(|i| i % ring.n()) {
                if let Some((xr, vr)) = load.prescribed_at(ring, self.theta[i], &road) {
                    x[i] = xr;
                    v[i] = vr;
                }
            }
        });
    }
}

/// The elements within `half` rad of the contact angle and a wide margin (0.01 rad and two
/// elements more): every element farther away is certainly outside a patch or footprint of that
/// half-angle, so the others need not be evaluated (their answer is "outside" anyway).
pub(crate) fn near_contact(ring: &Ring, angle: f64, half: f64) -> std::ops::Range<usize> {
    let n = ring.n();
    let spacing = 2.0 * std::f64::consts::PI / n as f64;
    let reach = ((half + 0.01) / spacing).ceil() + 1.0;
    let centre = (angle / spacing).floor();
    if !(reach.is_finite() && centre.is_finite()) || 2.0 * reach + 2.0 >= n as f64 {
        return 0..n;
    }
    // start of the window, as an element index; the caller wraps i % n
    let start = (centre - reach).rem_euclid(n as f64) as usize;
    start..start + 2 * reach as usize + 2
}
