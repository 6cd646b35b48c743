//! A track's velocity (design §10.2, §10.3): from the range rates of its detections, or, without
//! range rates, from the circles a fan's hits of one tick fit, followed over ticks; and
//! the rule that makes a track whose detections do not fit one moving circle static.
//!
//! Both estimates are made from a window of the latest detections (a second of range
//! rates, twenty ticks of circle fits), so that a detection costs the same whatever
//! the track's length and an obstacle that turns is followed:
//!
//! - [`RateSums`] over a [`RateWindow`] of the last [`RATE_MEMORY`] seconds: each
//!   detection with a range rate `rr` along its ray direction `d` adds to a ridge
//!   least squares, `Σ (u·d − rr)² + λ |u|²` with
//!   `λ = RIDGE n + (σ / s)²` ([`RateModel`]: `σ` the sensor's range-rate noise, `s`
//!   a prior spread of obstacle speeds, the vehicle's own speed): the maximum a
//!   posteriori velocity under a Gaussian prior, which is exact for exact rates
//!   however narrow the rays' spread, and takes a component no ray has measured as
//!   zero rather than guessed. The track does not fit one moving obstacle when the
//!   root-mean-square residual exceeds [`RATE_MISFIT`] plus three times `σ` (two
//!   obstacles moving differently in one track, say).
//! - [`CentreSums`]: each tick with at least [`TICK_HITS`] of the track's hits adds
//!   the circle they fit (Taubin's fit, when the hits lie on it: [`TickFit`]) and its
//!   time; the velocity is the least-squares line through the centres of the latest
//!   [`CENTRE_WINDOW`] fits over time. It counts once [`MIN_FITS`] ticks have fitted; the track does not fit
//!   one moving circle when a tick in the window fitted no circle of radius at most
//!   `R_max` (a flat face, hits of two obstacles), or when the centres'
//!   root-mean-square distance from their line or the radii's from their mean exceeds
//!   [`CENTRE_MISFIT`] (a polygon whose visible faces change, a second obstacle taken
//!   into the track, range noise); and the velocity counts as zero unless it is
//!   significant at [`SIGNIFICANCE`]: `|u|² Sₜₜ / (2 s²)`, with `s²` the residual
//!   variance per coordinate estimated from the same fit and `Sₜₜ` the spread of the
//!   fit times, follows F(2, 2(n − 2)) for a standing obstacle, so the velocity counts
//!   when it exceeds that distribution's 99% point ([`significance_threshold`]).
//!
//! [`track_velocity`] picks: the range rates when the track has any, else the fitted
//! centres; zero (static) on a misfit, with too little evidence, or below [`STILL`].

use std::collections::VecDeque;

use geometry::{Circle, DVec2, fit_circle};

/// A velocity estimate below this speed counts as static, m/s.
pub const STILL: f64 = 0.05;

/// The least ridge weight of the range-rate least squares, per detection: a velocity
/// component no ray has measured is taken as zero rather than guessed (a weight that
/// would shrink a measured one is the noise's, [`RateModel`]).
pub const RIDGE: f64 = 1e-9;

/// What the range-rate least squares assumes of the sensor and the obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateModel {
    /// The range rates' noise (standard deviation), m/s.
    pub noise: f64,
    /// The prior spread of an obstacle's speed, m/s (the vehicle's own speed).
    pub prior_speed: f64,
}

impl RateModel {
    /// The ridge weight of `count` detections: `RIDGE count + (noise / prior_speed)²`.
    pub fn ridge(&self, count: usize) -> f64 {
        let prior = if self.prior_speed > 0.0 { (self.noise / self.prior_speed).powi(2) } else { 0.0 };
        RIDGE * count as f64 + if prior.is_finite() { prior } else { 0.0 }
    }
}

impl Default for RateModel {
    /// Exact range rates, obstacles about as fast as a 1 m/s vehicle.
    fn default() -> Self {
        RateModel { noise: 0.0, prior_speed: 1.0 }
    }
}

/// Range-rate residuals (root mean square) above this plus three times the sensor's
/// range-rate noise: the track is not one obstacle moving at one velocity, m/s.
pub const RATE_MISFIT: f64 = 1.0;

/// Fitted centres farther than this (root mean square) from their line: the track is
/// not one moving circle, metres.
pub const CENTRE_MISFIT: f64 = 1.0;

/// Ticks whose hits must have fitted a circle before the centres give a velocity.
pub const MIN_FITS: usize = 3;

/// The level at which a velocity from fitted centres counts: a standing obstacle
/// passes the test with this probability per test.
pub const SIGNIFICANCE: f64 = 0.01;

/// The threshold of `|u|² Sₜₜ / s²` for `n` fits: twice the upper [`SIGNIFICANCE`]
/// point of F(2, m), m = 2(n − 2), which has the closed form
/// `(m / 2)(SIGNIFICANCE^(−2/m) − 1)` (F with two numerator degrees of freedom has the
/// survival function `(1 + 2x/m)^(−m/2)`). 198 at three fits, 36 at four, 10.50 at
/// twenty (χ²₂'s 9.21 as `n` grows). Infinite below three fits.
pub fn significance_threshold(n: usize) -> f64 {
    if n < 3 {
        return f64::INFINITY;
    }
    let m = 2.0 * (n as f64 - 2.0);
    2.0 * (m / 2.0) * (SIGNIFICANCE.powf(-2.0 / m) - 1.0)
}

/// The running sums of a ridge least-squares velocity from range rates: each
/// detection adds its ray direction `d` and range rate `rr`; [`RateSums::velocity`]
/// minimises `Σ (u·d − rr)² + λ |u|²` ([`RateModel::ridge`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RateSums {
    /// `Σ d_x², Σ d_x d_y, Σ d_y², Σ d_x rr, Σ d_y rr, Σ rr²`.
    sums: [f64; 6],
    /// Detections added.
    count: usize,
}

impl RateSums {
    /// Adds one detection.
    pub fn add(&mut self, d: DVec2, rr: f64) {
        let terms = [d.x * d.x, d.x * d.y, d.y * d.y, d.x * rr, d.y * rr, rr * rr];
        for (sum, term) in self.sums.iter_mut().zip(terms) {
            *sum += term;
        }
        self.count += 1;
    }

    /// How many detections were added.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The least-squares velocity, m/s (zero with no detection, or if the solve is
    /// not finite).
    pub fn velocity(&self, model: &RateModel) -> DVec2 {
        if self.count == 0 {
            return DVec2::ZERO;
        }
        let [xx, xy, yy, bx, by, _] = self.sums;
        let lambda = model.ridge(self.count);
        let (a, b, c) = (xx + lambda, xy, yy + lambda);
        let u = DVec2::new(c * bx - b * by, a * by - b * bx) / (a * c - b * b);
        if u.is_finite() { u } else { DVec2::ZERO }
    }

    /// The root-mean-square residual `(u·d − rr)` of velocity `u` over the detections,
    /// m/s (zero with none).
    pub fn residual(&self, u: DVec2) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let [xx, xy, yy, bx, by, rr] = self.sums;
        let sse = rr - 2.0 * (u.x * bx + u.y * by) + u.x * u.x * xx + 2.0 * u.x * u.y * xy + u.y * u.y * yy;
        (sse.max(0.0) / self.count as f64).sqrt()
    }
}

/// Seconds of a track's range rates its velocity is made from: the latest ones, so that
/// an obstacle that turns (a bounce) is followed within that time rather than averaged
/// with its past (a reversal at under 1 m/s would not even misfit).
pub const RATE_MEMORY: f64 = 1.0;

/// A track's range rates of the last [`RATE_MEMORY`] seconds (the buffer is kept, so
/// that a tick allocates nothing once it has grown to a second's detections).
#[derive(Debug, Clone, Default)]
pub struct RateWindow {
    /// (time, ray direction, range rate), oldest first.
    entries: VecDeque<(f64, DVec2, f64)>,
}

impl RateWindow {
    /// Adds a detection's range rate at time `t`, seconds, and forgets those more than
    /// [`RATE_MEMORY`] older.
    pub fn add(&mut self, t: f64, d: DVec2, rr: f64) {
        self.entries.push_back((t, d, rr));
        while self.entries.front().is_some_and(|(t0, ..)| t - t0 > RATE_MEMORY) {
            self.entries.pop_front();
        }
    }

    /// Forgets every detection.
    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// The least-squares sums of the detections in the window.
    pub fn sums(&self) -> RateSums {
        let mut s = RateSums::default();
        for (_, d, rr) in &self.entries {
            s.add(*d, *rr);
        }
        s
    }
}

/// Ticks of circle fits a track's centre velocity is made from: the latest ones (a
/// track that has taken in a second obstacle misfits within a window's time).
pub const CENTRE_WINDOW: usize = 20;

/// One tick's fit: where and when, or a tick whose hits fitted no circle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Fitted {
    t: f64,
    /// `None`: at least [`TICK_HITS`] hits that fit no bounded circle.
    circle: Option<Circle>,
}

/// The latest [`CENTRE_WINDOW`] ticks' circle fits of a track, for a least-squares
/// line through the centres over time (fixed storage: a tick allocates nothing).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CentreSums {
    ring: [Fitted; CENTRE_WINDOW],
    /// Fits added in all (the ring holds the latest).
    added: usize,
}

/// What the centres of a track say about its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CentreVelocity {
    /// Fewer than [`MIN_FITS`] fits, or all at one time.
    TooFew,
    /// The fits are not one moving circle: a tick's hits fitted none, or the centres'
    /// root-mean-square distance from their line, or the radii's from their mean,
    /// exceeds [`CENTRE_MISFIT`] (the larger of the two, metres; infinite for a tick
    /// that fitted none).
    Misfit(f64),
    /// The velocity, m/s: zero when not significant.
    Velocity(DVec2),
}

impl CentreSums {
    /// Adds the circle fitted at time `t`, seconds (`None`: the tick's hits, at least
    /// [`TICK_HITS`], fitted no bounded circle).
    pub fn add(&mut self, t: f64, circle: Option<Circle>) {
        self.ring[self.added % CENTRE_WINDOW] = Fitted { t, circle };
        self.added += 1;
    }

    /// How many fits were added (the velocity reads the latest [`CENTRE_WINDOW`]).
    pub fn count(&self) -> usize {
        self.added
    }

    /// The least-squares velocity over the window, or why there is none.
    pub fn velocity(&self) -> CentreVelocity {
        let window = &self.ring[..self.added.min(CENTRE_WINDOW)];
        if window.len() < MIN_FITS {
            return CentreVelocity::TooFew;
        }
        if window.iter().any(|f| f.circle.is_none()) {
            return CentreVelocity::Misfit(f64::INFINITY);
        }
        // Offsets from the first fit in the ring, so that the sums stay small.
        let (t0, c0) = (window[0].t, window[0].circle.map_or(DVec2::ZERO, |c| c.center));
        let n = window.len() as f64;
        let (mut st, mut stt, mut sq, mut stq, mut sqq, mut sr, mut srr) =
            (0.0, 0.0, DVec2::ZERO, DVec2::ZERO, 0.0, 0.0, 0.0);
        for f in window {
            let Some(c) = f.circle else { continue };
            let (tau, q) = (f.t - t0, c.center - c0);
            st += tau;
            stt += tau * tau;
            sq += q;
            stq += q * tau;
            sqq += q.length_squared();
            sr += c.radius;
            srr += c.radius * c.radius;
        }
        let (t_mean, q_mean, r_mean) = (st / n, sq / n, sr / n);
        let s_tt = stt - n * t_mean * t_mean;
        // Also catches a NaN spread.
        if s_tt.is_nan() || s_tt <= 0.0 {
            return CentreVelocity::TooFew;
        }
        let s_tq = stq - q_mean * (n * t_mean);
        let s_qq = sqq - n * q_mean.length_squared();
        let u = s_tq / s_tt;
        // Residual sum of squares over both coordinates, and its variance per
        // coordinate with two parameters fitted in each.
        let sse = (s_qq - s_tq.length_squared() / s_tt).max(0.0);
        let rms = (sse / n).sqrt();
        let radius_rms = ((srr / n - r_mean * r_mean).max(0.0)).sqrt();
        let misfit = rms.max(radius_rms);
        if !u.is_finite() || misfit.is_nan() || misfit > CENTRE_MISFIT {
            return CentreVelocity::Misfit(misfit);
        }
        let variance = sse / (2.0 * (n - 2.0));
        let significant = u.length_squared() * s_tt >= significance_threshold(window.len()) * variance;
        CentreVelocity::Velocity(if significant { u } else { DVec2::ZERO })
    }
}

/// The hits of one tick a circle is fitted to, at least: three points lie on a circle
/// whatever they are, so that a fourth is what tells a circle from a polygon's corner.
pub const TICK_HITS: usize = 4;

/// A tick's hits fit a circle when their root-mean-square distance from it is at most
/// this fraction of its radius, plus [`FIT_ABSOLUTE`] and three times the range noise.
pub const FIT_RELATIVE: f64 = 0.01;

/// The absolute part of a tick fit's tolerance, metres.
pub const FIT_ABSOLUTE: f64 = 0.02;

/// The circle fitted to one tick's hits of a track (the buffer is kept, so that a tick
/// allocates nothing once it has grown to the fan's size).
#[derive(Debug, Clone, Default)]
pub struct TickFit {
    points: Vec<DVec2>,
}

impl TickFit {
    /// Forgets the hits.
    pub fn clear(&mut self) {
        self.points.clear();
    }

    /// Adds a hit.
    pub fn push(&mut self, p: DVec2) {
        self.points.push(p);
    }

    /// Whether there are at least [`TICK_HITS`] hits.
    pub fn is_enough(&self) -> bool {
        self.points.len() >= TICK_HITS
    }

    /// The circle the hits fit (Taubin's fit), if there are at least [`TICK_HITS`], it is
    /// finite, its radius is at most `max_radius` (a nearly flat face fits a huge
    /// circle whose centre says nothing about the obstacle's) and the hits lie on it:
    /// root-mean-square distance at most [`FIT_RELATIVE`] of its radius plus
    /// [`FIT_ABSOLUTE`] plus three times `range_noise` (a polygon's corner does not).
    pub fn circle(&self, max_radius: f64, range_noise: f64) -> Option<Circle> {
        if !self.is_enough() {
            return None;
        }
        let c = fit_circle(&self.points).ok().filter(|c| c.center.is_finite() && c.radius <= max_radius)?;
        let sse: f64 = self.points.iter().map(|p| (p.distance(c.center) - c.radius).powi(2)).sum();
        let rms = (sse / self.points.len() as f64).sqrt();
        (rms <= FIT_RELATIVE * c.radius + FIT_ABSOLUTE + 3.0 * range_noise).then_some(c)
    }
}

/// A track's velocity: from its range rates when it has any (zero when they misfit
/// by more than [`RATE_MISFIT`] plus three times the model's noise), else from its
/// fitted centres (zero while too few, on a misfit or when not significant); zero
/// below [`STILL`].
pub fn track_velocity(rates: &RateSums, model: &RateModel, centres: &CentreSums) -> DVec2 {
    let u = if rates.count() > 0 {
        let u = rates.velocity(model);
        if rates.residual(u) > RATE_MISFIT + 3.0 * model.noise { DVec2::ZERO } else { u }
    } else {
        match centres.velocity() {
            CentreVelocity::Velocity(u) => u,
            CentreVelocity::TooFew | CentreVelocity::Misfit(_) => DVec2::ZERO,
        }
    };
    if u.length() >= STILL { u } else { DVec2::ZERO }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rates_of(u: DVec2, bearings: &[f64]) -> RateSums {
        let mut s = RateSums::default();
        for b in bearings {
            let d = geometry::direction(*b);
            s.add(d, u.dot(d));
        }
        s
    }

    #[test]
    fn rates_of_one_velocity_fit_it() {
        let u = DVec2::new(1.5, -0.7);
        let m = RateModel::default();
        let s = rates_of(u, &[0.1, 0.5, 1.0, 1.4, -0.3]);
        assert!((s.velocity(&m) - u).length() < 1e-6);
        assert!(s.residual(s.velocity(&m)) < 1e-6);
        assert_eq!(track_velocity(&s, &m, &CentreSums::default()), s.velocity(&m));
    }

    #[test]
    fn exact_rates_over_a_narrow_spread_give_the_whole_velocity() {
        // A fan's rays to an obstacle crossing at 45 degrees, 4 degrees apart: the
        // component across the rays is barely measured, and still exact.
        let u = DVec2::new(0.0, -2.0);
        let s = rates_of(u, &[0.765, 0.835]);
        assert!((s.velocity(&RateModel::default()) - u).length() < 1e-4, "{}", s.velocity(&RateModel::default()));
        // With noisy rates the prior shrinks what the spread cannot carry.
        let noisy = RateModel { noise: 0.5, prior_speed: 2.0 };
        assert!(s.velocity(&noisy).length() < 1.9);
        // One direction only: the unmeasured component is zero.
        let s = rates_of(u, &[0.8, 0.8, 0.8]);
        let v = s.velocity(&RateModel::default());
        assert!((v.dot(geometry::direction(0.8)) - u.dot(geometry::direction(0.8))).abs() < 1e-6);
        assert!(v.perp_dot(geometry::direction(0.8)).abs() < 1e-6);
    }

    #[test]
    fn rates_of_two_velocities_misfit_and_fall_back_to_static() {
        let mut s = rates_of(DVec2::new(2.0, 0.0), &[0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        for b in [0.0, 0.2, 0.4, 0.6, 0.8, 1.0] {
            let d = geometry::direction(b);
            s.add(d, DVec2::new(-2.0, 1.0).dot(d));
        }
        let m = RateModel::default();
        assert!(s.residual(s.velocity(&m)) > RATE_MISFIT);
        assert_eq!(track_velocity(&s, &m, &CentreSums::default()), DVec2::ZERO);
        // The same residual within three times a large noise is accepted.
        let noisy = RateModel { noise: 1.0, prior_speed: 2.0 };
        assert_ne!(track_velocity(&s, &noisy, &CentreSums::default()), DVec2::ZERO);
    }

    #[test]
    fn the_rate_window_follows_a_bounce() {
        // 0.8 m/s along the rays, reversed at t = 1 s: averaged over the whole track the
        // halves nearly cancel (and misfit by less than the threshold); the window holds
        // only the new velocity a memory later.
        let (mut w, mut all) = (RateWindow::default(), RateSums::default());
        let m = RateModel::default();
        for i in 0..42 {
            let t = 0.05 * f64::from(i);
            let u = if t < 1.0 { DVec2::new(0.8, 0.0) } else { DVec2::new(-0.8, 0.0) };
            for b in [-0.2, 0.0, 0.2] {
                let d = geometry::direction(b);
                w.add(t, d, u.dot(d));
                all.add(d, u.dot(d));
            }
        }
        assert!(all.velocity(&m).length() < 0.05 && all.residual(all.velocity(&m)) < RATE_MISFIT);
        let v = w.sums().velocity(&m);
        assert!((v - DVec2::new(-0.8, 0.0)).length() < 1e-6, "{v}");
        w.clear();
        assert_eq!(w.sums().count(), 0);
    }

    #[test]
    fn centres_on_a_line_give_its_velocity() {
        let u = DVec2::new(-1.2, 0.8);
        let at = |i: u32| Some(Circle::new(DVec2::new(100.0, -30.0) + u * (0.05 * f64::from(i)), 4.0));
        let mut c = CentreSums::default();
        for i in 0..2 {
            c.add(10.0 + 0.05 * f64::from(i), at(i));
        }
        assert_eq!(c.velocity(), CentreVelocity::TooFew);
        for i in 2..50 {
            c.add(10.0 + 0.05 * f64::from(i), at(i));
        }
        let CentreVelocity::Velocity(v) = c.velocity() else { panic!("{:?}", c.velocity()) };
        assert!((v - u).length() < 1e-9, "{v}");
        assert_eq!(track_velocity(&RateSums::default(), &RateModel::default(), &c), v);
        // A tick whose hits fit no circle makes the track static until it leaves the
        // window.
        c.add(12.5, None);
        assert_eq!(c.velocity(), CentreVelocity::Misfit(f64::INFINITY));
        for i in 51..(51 + CENTRE_WINDOW as u32 - 1) {
            c.add(10.0 + 0.05 * f64::from(i), at(i));
            assert_eq!(track_velocity(&RateSums::default(), &RateModel::default(), &c), DVec2::ZERO);
        }
        c.add(20.0, Some(Circle::new(DVec2::new(100.0, -30.0) + u * 10.0, 4.0)));
        assert!(matches!(c.velocity(), CentreVelocity::Velocity(v) if (v - u).length() < 1e-9));
        // A second obstacle taken into the track: the radii disagree.
        for i in 0..5 {
            c.add(20.05 + 0.05 * f64::from(i), Some(Circle::new(DVec2::new(100.0, -30.0) + u * 10.0, 12.0)));
        }
        assert!(matches!(c.velocity(), CentreVelocity::Misfit(m) if m > CENTRE_MISFIT));
    }

    #[test]
    fn scattered_centres_misfit_and_noise_is_not_motion() {
        // Alternating 3 m either side of a standing point: no one moving circle.
        let mut c = CentreSums::default();
        for i in 0..10 {
            let side = if i % 2 == 0 { 3.0 } else { -3.0 };
            c.add(0.05 * f64::from(i), Some(Circle::new(DVec2::new(side, 0.0), 4.0)));
        }
        assert!(matches!(c.velocity(), CentreVelocity::Misfit(rms) if rms > 2.9));
        assert_eq!(track_velocity(&RateSums::default(), &RateModel::default(), &c), DVec2::ZERO);
        // A standing circle fitted with 0.3 m of jitter over half a second: the drift
        // the jitter makes is not significant.
        let mut c = CentreSums::default();
        let jitter = [0.3, -0.2, 0.1, -0.3, 0.25, -0.1, 0.0, 0.2, -0.25, 0.3];
        for (i, j) in jitter.iter().enumerate() {
            c.add(0.05 * i as f64, Some(Circle::new(DVec2::new(*j, -*j), 4.0)));
        }
        assert_eq!(c.velocity(), CentreVelocity::Velocity(DVec2::ZERO));
    }

    #[test]
    fn significance_thresholds_are_the_f_distribution_points() {
        // Twice the 99% points of F(2, m): F(2, 2) = 99, F(2, 4) = 18, F(2, 36) = 5.2479;
        // and towards χ²₂'s 9.21 for many fits.
        assert!((significance_threshold(3) - 198.0).abs() < 1e-9);
        assert!((significance_threshold(4) - 36.0).abs() < 1e-9);
        assert!((significance_threshold(20) - 10.4958).abs() < 1e-3, "{}", significance_threshold(20));
        assert!((significance_threshold(100_000) - 9.2103).abs() < 1e-3);
        assert!(significance_threshold(2).is_infinite());
        // The survival function at the threshold is the level.
        for n in [3usize, 5, 11, 40] {
            let m = 2.0 * (n as f64 - 2.0);
            let x = significance_threshold(n) / 2.0;
            assert!(((1.0 + 2.0 * x / m).powf(-m / 2.0) - SIGNIFICANCE).abs() < 1e-12);
        }
    }

    #[test]
    fn a_tick_fit_needs_four_hits_on_a_bounded_circle() {
        let mut f = TickFit::default();
        let circle = Circle::new(DVec2::new(20.0, 5.0), 4.0);
        for a in [2.5, 3.0, 3.25] {
            f.push(circle.center + geometry::direction(a) * circle.radius);
        }
        assert!(f.circle(50.0, 0.0).is_none());
        f.push(circle.center + geometry::direction(3.5) * circle.radius);
        let fit = f.circle(50.0, 0.0).unwrap();
        assert!((fit.center - circle.center).length() < 1e-9 && (fit.radius - 4.0).abs() < 1e-9);
        assert!(f.circle(3.9, 0.0).is_none());
        // A flat face (collinear hits) fits no circle.
        f.clear();
        for y in [0.0, 1.0, 2.0, 3.0] {
            f.push(DVec2::new(10.0, y));
        }
        assert!(f.circle(50.0, 0.0).is_none());
        // A corner seen on two faces fits a circle the hits do not lie on, unless the
        // range noise could explain it.
        f.clear();
        for i in 0..5 {
            f.push(DVec2::new(10.0, f64::from(i)));
            f.push(DVec2::new(10.0 + f64::from(i + 1), 0.0));
        }
        assert!(f.circle(50.0, 0.0).is_none());
        assert!(f.circle(50.0, 1.0).is_some());
    }
}
