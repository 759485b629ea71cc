//! What acts on a ring at each step of a run: the hammer's pulse, the moving load's penalty contact
//! or force footprint (an external force), or its prescribed patch (a constraint after each step).
//! The time loop asks [`Forcing`] for the force at t_k and lets it hold the patch; it knows no
//! excitation itself.

use crate::excitation::Excitation;
use crate::ring::Ring;
use crate::ring_integrator::RingIntegrator;
use crate::rolling::{
    element_sin_cos, Contact, FootprintConstants, MovingLoad, PatchConstants, RoadState,
};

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
    /// A footprint's constants and window, a patch's (a moving load of that contact only).
    footprint: Option<FootprintConstants>,
    patch: Option<PatchConstants>,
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
        let load = excitation.moving_load();
        Forcing {
            excitation,
            load,
            force: vec![0.0; ring.n()],
            forced: false,
            theta: match load {
                Some(_) => (0..ring.n()).map(|i| element_sin_cos(ring, i)).collect(),
                None => Vec::new(),
            },
            footprint: load.and_then(|l| l.footprint_constants(ring.n())),
            patch: load.and_then(|l| l.patch_constants(ring)),
        }
    }

    /// The force at time t on the integration's current state.
    pub fn at(&mut self, ring: &Ring, integration: &RingIntegrator<'_>, t: f64) -> Now<'_> {
        let n = ring.n();
        let road = self.load.map(|l| l.road(ring, t));
        let mut normal_force = f64::NAN;
        match (
            self.load.map(|l| (l, l.contact)),
            road.as_ref(),
            self.footprint,
        ) {
            (Some((l, Contact::Penalty { stiffness, damping })), Some(road), _) => {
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
            // a footprint's constants are there exactly when its contact is a force
            (Some((_, Contact::Force { .. })), Some(road), Some(fp)) => {
                self.forced = false;
                // the footprint is exactly zero outside its half-angle: evaluate only its window
                self.force.iter_mut().for_each(|f| *f = 0.0);
                let (force, forced) = (&mut self.force, &mut self.forced);
                fp.each(n, road, |i, f| {
                    force[i] = f;
                    *forced |= f != 0.0;
                });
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
        let (Some(load), Some(patch)) = (self.load, self.patch) else {
            return;
        };
        let road = load.road(ring, t);
        // (the state still goes through element coordinates, as it always has, so that no
        // integrator's bits change)
        integration.constrain(|x, v| {
            patch.each_held(ring.n(), ring.radius(), &road, |i, xr, vr| {
                x[i] = xr;
                v[i] = vr;
            });
        });
    }
}
