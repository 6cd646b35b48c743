//! What [`Stepping::Events`] adds to the tick loop: the windows of a planned segment
//! checked once whole, the clear stretches measured when the vehicle leaves them, and
//! the forward ray cast once down a line ([`LineRay`]) so that a tick's reading is
//! computed against one obstacle, bit for bit the full cast.

use geometry::Segment;
use sensor::World;

use super::{Flight, Mode, Stepping};
use crate::interface::Planner;

/// What [`Stepping::Events`] knows of the current path: a window of one segment
/// (segment index, metres along it up to which) checked whole and found to clear every
/// obstacle, or found not to (its ticks are then checked one by one), the stretch
/// flown in clear windows since it was last measured, and the forward ray of the line
/// being flown.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Deferred {
    pub(super) clear: Option<(usize, f64)>,
    pub(super) crowded: Option<(usize, f64)>,
    /// (segment index, the segment, metres along it from, to, the time the vehicle
    /// was at `from`).
    pub(super) pending: Option<(usize, Segment, f64, f64, f64)>,
    /// The forward ray cast once down the line segment being flown.
    ray: Option<LineRay>,
    /// Among moving obstacles, the window of the line (segment index, heading bits,
    /// metres along it up to which) whose rays can only meet the movers in
    /// `Flight::near_movers`.
    near: Option<(usize, u64, f64)>,
}

/// Ticks of travel a [`Stepping::Events`] window covers: long enough that the
/// per-tick queries become a few per hundred ticks, short enough that one window's
/// query stays local (a 2 km line is not one query over every obstacle beside it).
const WINDOW_TICKS: f64 = 100.0;

/// One ray cast from where the vehicle entered a line segment, along it, as far as
/// the segment's end plus the sensor range (and a margin): every later tick's forward
/// ray on that line starts on this ray with nothing between (the vehicle flew there
/// without contact), so it can only hit this ray's first obstacle. A tick whose ray
/// cannot reach it reads nothing; one that may is cast against that one obstacle
/// from its own origin, the very computation the world's cast ends in, so the
/// readings are bit for bit those of a full cast.
#[derive(Debug, Clone, Copy)]
struct LineRay {
    segment: usize,
    /// The bits of the heading it was cast along.
    heading: u64,
    origin: geometry::DVec2,
    direction: geometry::DVec2,
    hit: Option<sensor::RayHit>,
}

/// Relative slack on a [`LineRay`]'s reach and on the test whether a tick's ray can
/// reach its hit: far above the round-off of the distances (~1e-14), so that the
/// decision to skip a tick's cast is never a close call.
const REACH_MARGIN: f64 = 1e-6;

impl Deferred {
    /// A [`WINDOW_TICKS`]-tick window of segment `i` from `t0` (the vehicle there at
    /// `time`, flying `step` metres a tick at `speed`), queried once whole for a
    /// contact (`contact` metres) and recorded as clear or crowded: in a clear one the
    /// ticks' stretches are measured together when the vehicle leaves it, in a crowded
    /// one each tick is checked.
    pub(super) fn check_window(
        &mut self,
        world: &World,
        (i, segment): (usize, &Segment),
        (t0, time): (f64, f64),
        (speed, step, contact): (f64, f64, f64),
    ) {
        let until = (t0 + WINDOW_TICKS * step).min(segment.length());
        let window = segment.slice(t0, until);
        // Only a contact matters here; the moving check never reads above the true
        // distance, so a clear window is.
        let nearest = world.swept_clearance(&window, time, speed, contact);
        if nearest.map_or(f64::INFINITY, |(_, c)| c) >= contact {
            self.clear = Some((i, until));
        } else {
            self.crowded = Some((i, until));
        }
    }

    /// Measures the pending stretch, flown at `speed`, into `min_clearance` (among
    /// moving obstacles, where they are as it is flown).
    pub(super) fn flush(&mut self, world: &World, speed: f64, min_clearance: &mut f64) {
        let Some((_, segment, t0, t1, time)) = self.pending.take() else { return };
        // Moving obstacles that stay farther than the clearance so far change nothing
        // (static ones are measured whatever the limit).
        if let Some((_, d)) = world.swept_clearance(&segment.slice(t0, t1), time, speed, *min_clearance) {
            *min_clearance = min_clearance.min(d);
        }
    }
}

impl<'w, P: Planner> Flight<'w, P> {
    /// Whether [`Stepping::Events`] is on (among moving obstacles its windows are
    /// checked where the obstacles are as they are flown, and every tick is sensed).
    pub(super) fn events(&self) -> bool {
        self.setup.stepping == Stepping::Events
    }

    /// With [`Stepping::Events`], the paper's sensor (one forward ray, no noise or
    /// dropout, so no generator draws to keep in step) on a line segment of the
    /// planned path: the readings from the segment's one [`LineRay`]. Returns whether
    /// it sensed.
    pub(super) fn sense_along_line(&mut self) -> bool {
        let c = *self.sensor.config();
        // The slack on every reach below (see [`REACH_MARGIN`]).
        let margin = REACH_MARGIN * (1.0 + c.range);
        if !self.events() || c.rays != 1 || c.noise_std != 0.0 || c.dropout != 0.0 || c.range_rate {
            return false;
        }
        let Mode::Follow { path, s } = &self.mode else { return false };
        let Some((i, t, _)) = path.spans(*s, *s).next() else { return false };
        let Segment::Line(line) = path.segments()[i] else { return false };
        let bearing = c.bearing(0);
        let heading = self.pose.heading + bearing;
        // On a line the heading is one number: the ray (and its direction) is made once.
        let ray = match self.deferred.ray {
            Some(r) if r.segment == i && r.heading == heading.to_bits() => r,
            _ => {
                let direction = geometry::direction(heading);
                let reach = (line.length - t).max(0.0) + c.range + margin;
                let hit = self.world.cast_ray_static(self.pose.position, direction, reach);
                let r = LineRay { segment: i, heading: heading.to_bits(), origin: self.pose.position, direction, hit };
                self.deferred.ray = Some(r);
                r
            }
        };
        let direction = ray.direction;
        self.readings.clear();
        let mut first = None;
        if let Some(h) = ray.hit {
            let ahead = h.distance - (self.pose.position - ray.origin).dot(direction);
            if ahead <= c.range + margin
                && let Some((distance, normal)) =
                    self.world.obstacle(h.obstacle).cast_ray(self.pose.position, direction, c.range)
            {
                let point = self.pose.position + distance * direction;
                first = Some(sensor::RayHit { distance, point, obstacle: h.obstacle, normal, velocity: h.velocity });
            }
        }
        if !self.world.is_static() {
            // The movers this window's rays can meet: the rest cannot change the hit.
            let inside =
                matches!(self.deferred.near, Some((j, bits, until)) if j == i && bits == ray.heading && t <= until);
            if !inside {
                let speed = self.setup.vehicle.speed;
                let until = (t + WINDOW_TICKS * speed * self.dt).min(line.length);
                let far = line.point_at(until) + (c.range + margin) * direction;
                let corridor = (self.pose.position.min(far), self.pose.position.max(far));
                let times = (self.time, self.time + (until - t) / speed);
                self.near_movers.clear();
                let world = self.world;
                self.near_movers
                    .extend(world.movers().filter(|id| world.mover_may_enter(*id, corridor, times, margin)));
                self.deferred.near = Some((i, ray.heading, until));
            }
            let movers = self.near_movers.iter().copied();
            first = self.world.cast_ray_among(self.time, self.pose.position, direction, c.range, first, movers);
        }
        if let Some(hit) = first {
            self.readings.push(sensor::Reading { bearing, hit, range_rate: None });
        }
        true
    }
}
