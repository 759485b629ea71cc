//! The wave-front detector in continuous time, and the sampled detectors fed synthesised rows.

use super::group::ModalGroup;
use crate::detector::{FrontDetector, LaneFrontDetector};
use crate::lanes::Row;

/// A step is examined closely when its interpolant comes within this share of the threshold (the
/// cubic's error is below 0.3 % of the signal at ω·h = 1, so nothing the closed form would find
/// above the threshold escapes).
const SCREEN_MARGIN: f64 = 0.02;

/// The cubic Hermite interpolant over one step, on u ∈ [0, 1]: H(u) = a₀ + a₁u + a₂u² + a₃u³.
#[derive(Debug, Clone, Copy)]
struct Cubic([f64; 4]);

impl Cubic {
    fn new(x0: f64, v0: f64, x1: f64, v1: f64, h: f64) -> Cubic {
        let (d0, d1) = (h * v0, h * v1);
        Cubic([
            x0,
            d0,
            3.0 * (x1 - x0) - 2.0 * d0 - d1,
            2.0 * (x0 - x1) + d0 + d1,
        ])
    }

    /// max |H| ≤ max(|x₀|, |x₁|) + (4/27)(|h v₀| + |h v₁|) (the Hermite basis' bounds).
    fn bound(x0: f64, v0: f64, x1: f64, v1: f64, h: f64) -> f64 {
        x0.abs().max(x1.abs()) + (4.0 / 27.0) * h * (v0.abs() + v1.abs())
    }

    fn at(&self, u: f64) -> f64 {
        let [a0, a1, a2, a3] = self.0;
        ((a3 * u + a2) * u + a1) * u + a0
    }

    /// The stationary points inside (0, 1), ascending; NaN where there are fewer.
    fn turns(&self) -> [f64; 2] {
        let [_, a1, a2, a3] = self.0;
        // H'(u) = 3a₃u² + 2a₂u + a₁
        let (a, b, c) = (3.0 * a3, 2.0 * a2, a1);
        let mut r = [f64::NAN; 2];
        let scale = a.abs().max(b.abs()).max(c.abs());
        if scale == 0.0 {
            return r;
        }
        if a.abs() <= 1e-12 * scale {
            if b != 0.0 {
                r[0] = -c / b;
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let sq = disc.sqrt();
                let t = -0.5 * (b + b.signum() * sq);
                let (u1, u2) = (t / a, if t != 0.0 { c / t } else { -b / a });
                r = [u1.min(u2), u1.max(u2)];
            }
        }
        r.map(|u| if u > 0.0 && u < 1.0 { u } else { f64::NAN })
    }

    /// The first u in [0, 1] where |H(u)| reaches `level`, given |H(0)| < level; None if it does
    /// not. On each monotone piece between turning points |H| reaches it at most once per sign.
    fn first_reach(&self, level: f64) -> Option<f64> {
        let t = self.turns();
        let mut ends = [0.0, 1.0, 1.0, 1.0];
        let mut m = 1;
        for u in t.into_iter().filter(|u| !u.is_nan()) {
            ends[m] = u;
            m += 1;
        }
        ends[m] = 1.0;
        for w in ends[..=m].windows(2) {
            let (ua, ub) = (w[0], w[1]);
            let yb = self.at(ub);
            if yb.abs() >= level {
                let target = level.copysign(yb);
                // bisection on the monotone piece (H − target changes sign on [ua, ub]) to 1e-9 of
                // the step: the closed form's Newton step that follows takes it to rounding
                let (mut lo, mut hi) = (ua, ub);
                for _ in 0..32 {
                    let mid = 0.5 * (lo + hi);
                    if (self.at(mid) - target) * (yb - target) > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    if hi - lo <= 1e-9 {
                        break;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
        }
        None
    }
}

/// The wave-front detector of one tyre, in continuous time (docs/physics.md §5).
pub(super) struct LaneFront {
    pub(super) fraction: f64,
    /// Index of the hit element in the group's watched list.
    pub(super) hit: usize,
    /// Index in the watched list of each tracked element (sensors, then the opposite point).
    pub(super) tracked: Vec<usize>,
    pub(super) arrival: Vec<f64>,
    pub(super) pending: usize,
    pub(super) peak: f64,
}

/// The detectors of [`FrontDetection::Steps`]: those of the scalar path, fed the synthesised rows.
///
/// [`FrontDetection::Steps`]: crate::detector::FrontDetection::Steps
pub(super) enum Sampled {
    None,
    /// Every lane (spare ones too) hit on the same element.
    Shared(LaneFrontDetector),
    Each(Vec<Option<FrontDetector>>),
}

impl Sampled {
    pub(super) fn waiting(&self) -> bool {
        match self {
            Sampled::None => false,
            Sampled::Shared(d) => !d.done(),
            Sampled::Each(each) => each.iter().flatten().any(|d| !d.done()),
        }
    }

    /// The state at t; `rows[slot_of[e]]` is element e of every lane.
    pub(super) fn update(&mut self, t: f64, dt: f64, rows: &[Row], slot_of: &[usize]) {
        match self {
            Sampled::None => {}
            Sampled::Shared(d) => d.update(t, dt, |i| &rows[slot_of[i]]),
            Sampled::Each(each) => {
                for (l, d) in each.iter_mut().enumerate() {
                    if let Some(d) = d {
                        d.update(t, dt, |i| rows[slot_of[i]][l]);
                    }
                }
            }
        }
    }
}

/// Values of the watched elements at both ends of the current (sub-)step.
pub(super) struct Watch<'w> {
    pub(super) x0: &'w [Row],
    pub(super) v0: &'w [Row],
    pub(super) x1: &'w [Row],
    pub(super) v1: &'w [Row],
}

impl LaneFront {
    /// At t = 0: the peak so far is |x_hit(0)|; an element already at the threshold arrives at 0.
    pub(super) fn start(&mut self, l: usize, x: &[Row]) {
        self.peak = x[self.hit][l].abs();
        let threshold = self.fraction * self.peak;
        if self.peak > 0.0 {
            for (e, &w) in self.tracked.iter().enumerate() {
                if x[w][l].abs() >= threshold {
                    self.arrival[e] = 0.0;
                    self.pending -= 1;
                }
            }
        }
    }

    /// Look for a new peak and the crossings in the (sub-)step from t0 to t0 + h.
    pub(super) fn update(
        &mut self,
        group: &ModalGroup,
        l: usize,
        watched: &[usize],
        w: &Watch<'_>,
        t0: f64,
        h: f64,
    ) {
        let hit = self.hit;
        let (hx0, hv0, hx1, hv1) = (w.x0[hit][l], w.v0[hit][l], w.x1[hit][l], w.v1[hit][l]);
        // the hit element's peak
        let mut peak = self.peak.max(hx1.abs());
        if Cubic::bound(hx0, hv0, hx1, hv1, h) > peak * (1.0 - SCREEN_MARGIN) {
            let cubic = Cubic::new(hx0, hv0, hx1, hv1, h);
            for u in cubic.turns().into_iter().filter(|u| !u.is_nan()) {
                if cubic.at(u).abs() > peak * (1.0 - SCREEN_MARGIN) {
                    peak = peak.max(true_extremum(group, l, watched[self.hit], u * h, h).1);
                }
            }
        }
        self.peak = peak;
        if peak <= 0.0 {
            return;
        }
        let threshold = self.fraction * peak;
        let screen = threshold * (1.0 - SCREEN_MARGIN);
        for e in 0..self.tracked.len() {
            if !self.arrival[e].is_nan() {
                continue;
            }
            let i = self.tracked[e];
            // an element tracked twice (a sensor at the opposite point) arrives once
            if let Some(first) = self.tracked[..e].iter().position(|&j| j == i) {
                if !self.arrival[first].is_nan() {
                    self.arrival[e] = self.arrival[first];
                    self.pending -= 1;
                }
                continue;
            }
            let (a0, b0, a1, b1) = (w.x0[i][l], w.v0[i][l], w.x1[i][l], w.v1[i][l]);
            if a1.abs() < screen && Cubic::bound(a0, b0, a1, b1, h) < screen {
                continue;
            }
            if let Some(tau) = crossing(
                group,
                l,
                watched[i],
                Cubic::new(a0, b0, a1, b1, h),
                threshold,
                a1,
                h,
            ) {
                self.arrival[e] = (t0 + tau).max(0.0);
                self.pending -= 1;
            }
        }
    }
}

/// Where x of element e (lane l) turns near u·h inside the step: (τ, |x| there), one Newton step
/// on the closed-form velocity.
fn true_extremum(group: &ModalGroup, l: usize, e: usize, tau: f64, h: f64) -> (f64, f64) {
    let (x, v, a) = group.inside(l, e, tau);
    if a != 0.0 {
        let d = -v / a;
        if d.abs() <= 0.5 * h && (tau + d) >= 0.0 && (tau + d) <= h {
            return (tau + d, (x + v * d + 0.5 * a * d * d).abs());
        }
    }
    (tau, x.abs())
}

/// The first time τ in the step at which |x| of element e reaches the threshold, if it does: the
/// cubic places it, the closed form refines it (one Newton step); a graze the cubic misses by a
/// little is checked on the closed form at its turning point.
fn crossing(
    group: &ModalGroup,
    l: usize,
    e: usize,
    cubic: Cubic,
    threshold: f64,
    x_end: f64,
    h: f64,
) -> Option<f64> {
    if let Some(u) = cubic.first_reach(threshold) {
        let tau = u * h;
        let (x, v, _) = group.inside(l, e, tau);
        let s = x.signum();
        let d = if v != 0.0 {
            -(s * x - threshold) / (s * v)
        } else {
            0.0
        };
        let refined = if d.abs() <= 0.25 * h { tau + d } else { tau };
        return Some(refined.clamp(0.0, h));
    }
    if x_end.abs() >= threshold {
        // the cubic must reach the threshold where the end sample does
        return Some(h);
    }
    for u in cubic.turns().into_iter().filter(|u| !u.is_nan()) {
        if cubic.at(u).abs() >= threshold * (1.0 - SCREEN_MARGIN) {
            let (tau, top) = true_extremum(group, l, e, u * h, h);
            if top >= threshold {
                // just before a turning point |x| ≈ top − ½|a|(τ* − τ)²
                let a = group.inside(l, e, tau).2.abs();
                let back = if a > 0.0 {
                    (2.0 * (top - threshold) / a).sqrt()
                } else {
                    0.0
                };
                return Some((tau - back).clamp(0.0, h));
            }
        }
    }
    None
}
