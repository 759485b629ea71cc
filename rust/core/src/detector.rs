//! The wave-front detector (docs/physics.md §5), run inside the time loop.

use crate::lanes::{Row, LANES};
use crate::ring::Ring;

/// How the wave-front detector reads the state (docs/physics.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrontDetection {
    /// At every step, the crossing interpolated linearly between steps.
    #[default]
    Steps,
    /// In continuous time: the crossing (and the hit element's peak) located inside a step from
    /// the closed form of the modes, so a coarse step gives the fronts of a fine one. `exact` on
    /// uniform rings only (the modal lane kernel of [`crate::simulate`](mod@crate::simulate)).
    Continuous,
}

impl FrontDetection {
    /// Every choice, in the order they are documented.
    pub const ALL: [FrontDetection; 2] = [FrontDetection::Steps, FrontDetection::Continuous];

    /// The name users write: "steps", "continuous".
    pub fn name(&self) -> &'static str {
        match self {
            FrontDetection::Steps => "steps",
            FrontDetection::Continuous => "continuous",
        }
    }
}

/// Arrival of the hammer's wave front at tracked elements: the first time |x_e| reaches
/// `fraction` × the peak |x| seen so far at the hit element, interpolated linearly between steps.
#[derive(Debug, Clone)]
pub struct FrontDetector {
    hit: usize,
    fraction: f64,
    /// Sensors first, then the element(s) opposite the hit point.
    tracked: Vec<usize>,
    n_sensors: usize,
    previous: Vec<f64>,
    arrival: Vec<f64>,
    peak: f64,
    pending: usize,
}

/// What the detector found.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontSummary {
    /// Arrival time at each sensor, s (NaN where no front came).
    pub arrival_time: Vec<f64>,
    /// Least-squares slope of arc distance against arrival time over the sensors between the hit
    /// point and the opposite point, m/s (NaN with fewer than two distinct distances).
    pub front_speed: f64,
    /// Arrival time at the point opposite the hit point, s (NaN if the front did not get there).
    pub half_delay: f64,
}

impl FrontSummary {
    /// No front: what a run without a hammer (or with its detector not run) reports.
    pub fn none(n_sensors: usize) -> FrontSummary {
        FrontSummary {
            arrival_time: vec![f64::NAN; n_sensors],
            front_speed: f64::NAN,
            half_delay: f64::NAN,
        }
    }
}

impl FrontDetector {
    pub fn new(ring: &Ring, hit: usize, sensors: &[usize], fraction: f64) -> FrontDetector {
        let tracked = tracked_elements(ring.n(), hit, sensors);
        let len = tracked.len();
        FrontDetector {
            hit,
            fraction,
            tracked,
            n_sensors: sensors.len(),
            previous: vec![0.0; len],
            arrival: vec![f64::NAN; len],
            peak: 0.0,
            pending: len,
        }
    }

    /// Feed the state at step k (time t_k = k·dt); `x` gives the displacement of an element.
    pub fn update(&mut self, t: f64, dt: f64, x: impl Fn(usize) -> f64) {
        if self.pending == 0 {
            return;
        }
        self.peak = self.peak.max(x(self.hit).abs());
        let threshold = self.fraction * self.peak;
        for (e, &i) in self.tracked.iter().enumerate() {
            if !self.arrival[e].is_nan() {
                continue;
            }
            let now = x(i).abs();
            if self.peak > 0.0 && now >= threshold {
                let before = self.previous[e];
                let share = if now > before {
                    ((threshold - before) / (now - before)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                self.arrival[e] = (t - dt + share * dt).max(0.0);
                self.pending -= 1;
            }
            self.previous[e] = now;
        }
    }

    /// Whether every tracked element has arrived.
    pub fn done(&self) -> bool {
        self.pending == 0
    }

    /// The elements [`FrontDetector::update`] reads: the hit element, then the tracked ones.
    pub fn watched(&self) -> impl Iterator<Item = usize> + '_ {
        std::iter::once(self.hit).chain(self.tracked.iter().copied())
    }

    pub fn finish(&self, ring: &Ring) -> FrontSummary {
        summarize(
            ring,
            self.hit,
            &self.tracked[..self.n_sensors],
            &self.arrival,
        )
    }
}

/// [`FrontDetector`] for the rings of a lane group that share the hit element and the sensors: the
/// same arithmetic lane by lane, on rows of lanes (`[f64; LANES]`), so the test of a step is a few
/// vector operations for the whole group.
#[derive(Debug, Clone)]
pub struct LaneFrontDetector {
    hit: usize,
    fraction: f64,
    tracked: Vec<usize>,
    n_sensors: usize,
    previous: Vec<Row>,
    arrival: Vec<Row>,
    peak: Row,
    pending: usize,
}

impl LaneFrontDetector {
    pub fn new(n: usize, hit: usize, sensors: &[usize], fraction: f64) -> LaneFrontDetector {
        let tracked = tracked_elements(n, hit, sensors);
        let len = tracked.len();
        LaneFrontDetector {
            hit,
            fraction,
            tracked,
            n_sensors: sensors.len(),
            previous: vec![[0.0; LANES]; len],
            arrival: vec![[f64::NAN; LANES]; len],
            peak: [0.0; LANES],
            pending: len * LANES,
        }
    }

    /// Feed the state at step k (time t_k = k·dt); `x(i)` is the row of element i.
    pub fn update<'r>(&mut self, t: f64, dt: f64, x: impl Fn(usize) -> &'r Row) {
        if self.pending == 0 {
            return;
        }
        let hit = x(self.hit);
        let mut threshold = [0.0; LANES];
        for l in 0..LANES {
            // f64::max: a NaN sample leaves the peak as it was
            self.peak[l] = self.peak[l].max(hit[l].abs());
            threshold[l] = self.fraction * self.peak[l];
        }
        for (e, &i) in self.tracked.iter().enumerate() {
            let row = x(i);
            let (arrival, previous) = (&mut self.arrival[e], &mut self.previous[e]);
            let mut crossed = false;
            let mut now = [0.0; LANES];
            for l in 0..LANES {
                now[l] = row[l].abs();
                crossed |= arrival[l].is_nan() & (self.peak[l] > 0.0) & (now[l] >= threshold[l]);
            }
            if crossed {
                for l in 0..LANES {
                    if arrival[l].is_nan() && self.peak[l] > 0.0 && now[l] >= threshold[l] {
                        let before = previous[l];
                        let share = if now[l] > before {
                            ((threshold[l] - before) / (now[l] - before)).clamp(0.0, 1.0)
                        } else {
                            1.0
                        };
                        arrival[l] = (t - dt + share * dt).max(0.0);
                        self.pending -= 1;
                    }
                }
            }
            *previous = now;
        }
    }

    /// Whether every tracked element of every lane has arrived.
    pub fn done(&self) -> bool {
        self.pending == 0
    }

    /// The elements [`LaneFrontDetector::update`] reads: the hit element, then the tracked ones.
    pub fn watched(&self) -> impl Iterator<Item = usize> + '_ {
        std::iter::once(self.hit).chain(self.tracked.iter().copied())
    }

    /// The summary of lane l.
    pub fn finish(&self, ring: &Ring, l: usize) -> FrontSummary {
        let arrival: Vec<f64> = self.arrival.iter().map(|r| r[l]).collect();
        summarize(ring, self.hit, &self.tracked[..self.n_sensors], &arrival)
    }
}

/// The elements the detector follows on a ring of `n`: the sensors, then the element opposite the
/// hit point (for odd N the two nearest).
pub fn tracked_elements(n: usize, hit: usize, sensors: &[usize]) -> Vec<usize> {
    let mut tracked = sensors.to_vec();
    tracked.push((hit + n / 2) % n);
    if !n.is_multiple_of(2) {
        tracked.push((hit + n / 2 + 1) % n);
    }
    tracked
}

/// What the arrival times at [`tracked_elements`] (in that order) say: the sensors' arrivals, the
/// front speed and the half delay.
pub fn summarize(ring: &Ring, hit: usize, sensors: &[usize], arrival: &[f64]) -> FrontSummary {
    let n_sensors = sensors.len();
    let arrival_time = arrival[..n_sensors].to_vec();
    let opposite = &arrival[n_sensors..];
    let half_delay = opposite.iter().sum::<f64>() / opposite.len() as f64;
    let points = |with_hit: bool| -> Vec<(f64, f64)> {
        sensors
            .iter()
            .zip(&arrival_time)
            .filter(|(_, t)| t.is_finite())
            .map(|(&s, &t)| (t, ring.arc_distance(s, hit)))
            .filter(|&(_, d)| with_hit || d > 0.0)
            .collect()
    };
    let mut pts = points(false);
    if distinct_distances(&pts) < 2 {
        pts = points(true);
    }
    let front_speed = if distinct_distances(&pts) < 2 {
        f64::NAN
    } else {
        slope(&pts)
    };
    FrontSummary {
        arrival_time,
        front_speed,
        half_delay,
    }
}

fn distinct_distances(pts: &[(f64, f64)]) -> usize {
    let mut d: Vec<f64> = pts.iter().map(|p| p.1).collect();
    d.sort_by(f64::total_cmp);
    d.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1e-300));
    d.len()
}

/// Least-squares slope of y on t.
fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sty: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let stt: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    if stt > 0.0 {
        sty / stt
    } else {
        f64::NAN
    }
}
