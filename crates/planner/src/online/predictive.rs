//! What `prediction = "constant_velocity"` (design §10) adds to the paper's planner: a
//! velocity for the active track (from its range rates, else from the centres of the
//! circles each tick's hits fit), its estimate moved to where the track's points are
//! now, a replan when that velocity moves by more than [`VELOCITY_REPLAN`], and plans
//! that avoid the estimate where it will be when the vehicle passes it
//! ([`crate::predict`]). Without prediction none of this runs, and the paper's planner
//! in [`super`] is the whole algorithm.

use geometry::{Circle, DVec2, Path, Pose};

use super::{OnlinePlanner, PREDICTION_WINDOW, Plan, Prediction, VELOCITY_REPLAN};
use crate::estimator::{Estimate, TrackPoints};
use crate::flight::Vehicle;
use crate::predict::{Effort, MovingCircle, plan_moving};
use crate::velocity::{RateModel, TickFit, track_velocity};

/// The predictive state of one episode (idle without prediction).
#[derive(Debug)]
pub(super) struct Predictive {
    /// The velocity of each circle of the last plan and when it was planned (a
    /// detection is inside a moving circle where it is now).
    pub(super) planned_velocity: Vec<DVec2>,
    pub(super) planned_at: f64,
    /// The current estimate's velocity.
    pub(super) velocity: DVec2,
    /// Scratch for the predictive search.
    scratch: Vec<Circle>,
    /// Scratch for the predicted estimate's points.
    moved: TrackPoints,
    /// The vehicle's speed, m/s (the predictive search times the passes by it).
    pub(super) speed: f64,
    /// What the range-rate least squares assumes.
    pub(super) rates: RateModel,
    /// The sensor's range noise (standard deviation), m: the tolerance of a tick's
    /// circle fit.
    pub(super) range_noise: f64,
    /// The circle this tick's hits of the track fit.
    pub(super) tick_fit: TickFit,
}

impl Default for Predictive {
    fn default() -> Self {
        Predictive {
            planned_velocity: Vec::new(),
            planned_at: 0.0,
            velocity: DVec2::ZERO,
            scratch: Vec::new(),
            moved: TrackPoints::new(),
            speed: 1.0,
            rates: RateModel::default(),
            range_noise: 0.0,
            tick_fit: TickFit::default(),
        }
    }
}

impl OnlinePlanner {
    fn predicting(&self) -> bool {
        self.config.prediction == Prediction::ConstantVelocity
    }

    /// A detection `p` joined the track: its time, its place in this tick's circle
    /// fit, and its range rate (along unit ray direction `d`), if it has one.
    pub(super) fn observe_motion(&mut self, now: f64, p: DVec2, rate: Option<(DVec2, f64)>) {
        if !self.predicting() {
            return;
        }
        self.track.times.push(now);
        self.predictive.tick_fit.push(p);
        if let Some((d, rr)) = rate {
            self.track.rates.add(now, d, rr);
        }
    }

    /// At the end of a tick: the centre of the circle its hits of the track fit, if
    /// they are enough to fit one.
    pub(super) fn fit_tick_centre(&mut self, now: f64) {
        if self.predicting() && self.predictive.tick_fit.is_enough() {
            let fit = self.predictive.tick_fit.circle(self.config.estimator.r_max, self.predictive.range_noise);
            self.track.centres.add(now, fit);
        }
    }

    /// Whether the current track's velocity has moved by more than
    /// [`VELOCITY_REPLAN`] from the one its estimate was planned with (the same
    /// estimate `k` is then planned again where the new velocity takes it).
    pub(super) fn velocity_moved(&self) -> bool {
        self.predicting()
            && self.current.is_some_and(|(_, track)| track == self.track.id)
            && self.track.estimates > 0
            && self.track_velocity().distance(self.predictive.velocity) > VELOCITY_REPLAN
    }

    /// The track's velocity ([`track_velocity`]): from its range rates, else from its
    /// fitted centres; zero when they do not fit one moving obstacle.
    fn track_velocity(&self) -> DVec2 {
        track_velocity(&self.track.rates.sums(), &self.predictive.rates, &self.track.centres)
    }

    /// The velocity of the track and its estimate from its last [`PREDICTION_WINDOW`]
    /// points moved to where they are `now` at that velocity.
    pub(super) fn predicted_estimate(&mut self, now: f64, pose: Pose) -> (Estimate, DVec2) {
        let u = self.track_velocity();
        if u == DVec2::ZERO {
            return (self.make_estimate(pose), u);
        }
        let mut moved = std::mem::take(&mut self.predictive.moved);
        let n = self.track.points.len();
        let from = n.saturating_sub(PREDICTION_WINDOW);
        let points = self.track.points[from..].iter().zip(&self.track.times[from..]);
        moved.assign(points.map(|(p, t)| *p + u * (now - t)));
        let e = self.estimate_from(&moved, pose);
        self.predictive.moved = moved;
        (e, u)
    }

    /// The plan around the moving estimate `e` (it is `avoid[0]` and `planned[0]`;
    /// the remembered ones stay).
    pub(super) fn plan_moving_estimate(&mut self, e: &Estimate, pose: Pose, why: Plan) -> Option<Path> {
        let velocity = self.predictive.velocity;
        self.predictive.planned_velocity.push(velocity);
        let mover = MovingCircle { circle: e.circle, velocity };
        // Predictive plans keep a clearance, not the body radius: none is needed here.
        let vehicle = Vehicle { speed: self.predictive.speed, turn_radius: self.turn_radius, body_radius: 0.0 };
        let effort = if why == Plan::New { Effort::FULL } else { Effort::RETRY };
        plan_moving(
            &mut self.graph,
            (pose, self.goal),
            (vehicle, effort),
            &self.avoid[1..],
            &[mover],
            self.config.clearance,
            &mut self.predictive.scratch,
        )
    }
}
