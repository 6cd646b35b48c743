//! A path: a chain of exact segments with a continuous heading.

use crate::pose::Pose;
use crate::segment::Segment;

/// A chain of [`Segment`]s, each starting where the previous one ends.
///
/// The heading is carried as a continuous scalar from `start_heading` (arcs add their
/// signed sweep), so it never jumps by 2π along the path; positions and directions
/// come from the segments' exact unit vectors.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Path {
    segments: Vec<Segment>,
    /// Arc length at the start of each segment, metres.
    offsets: Vec<f64>,
    /// Heading at the start of each segment, radians.
    headings: Vec<f64>,
    start_heading: f64,
    length: f64,
}

impl Path {
    /// The path made of `segments`, its heading starting at `start_heading` radians.
    ///
    /// Zero-length segments are dropped. The caller guarantees continuity (each
    /// segment starts where the previous one ends, in its direction); the path does
    /// not re-check it.
    pub fn new(start_heading: f64, segments: impl IntoIterator<Item = Segment>) -> Path {
        let mut path = Path { start_heading, ..Path::default() };
        for segment in segments {
            path.push(segment);
        }
        path
    }

    /// Appends `segment` (dropped if of zero length).
    pub fn push(&mut self, segment: Segment) {
        let length = segment.length();
        if length <= 0.0 {
            return;
        }
        let heading = match self.segments.last() {
            Some(last) => self.headings[self.headings.len() - 1] + last.heading_change(),
            None => self.start_heading,
        };
        self.offsets.push(self.length);
        self.headings.push(heading);
        self.segments.push(segment);
        self.length += length;
    }

    /// Total length, metres.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Whether the path has no segment (start equals goal).
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// The pose `s` metres along, `s` clamped to `[0, length]`. `None` only for an
    /// empty path, which has no positions of its own.
    pub fn pose_at(&self, s: f64) -> Option<Pose> {
        if self.segments.is_empty() {
            return None;
        }
        let s = s.clamp(0.0, self.length);
        let i = self.offsets.partition_point(|&o| o <= s).saturating_sub(1);
        let segment = &self.segments[i];
        let t = (s - self.offsets[i]).min(segment.length());
        Some(segment_pose(segment, self.headings[i], t))
    }

    /// Poses every `ds` metres from the start, the last one at the end of the path.
    /// A non-positive or non-finite `ds` gives the two end poses.
    pub fn sample(&self, ds: f64) -> impl Iterator<Item = Pose> + '_ {
        let steps = if ds > 0.0 && ds.is_finite() { (self.length / ds).ceil() as usize } else { 1 };
        let steps = steps.max(1);
        (0..=steps).filter_map(move |i| {
            let s = if i == steps { self.length } else { i as f64 * ds };
            if self.is_empty() && i > 0 { None } else { self.pose_at(s) }
        })
    }
    /// The start pose, `None` for an empty path.
    pub fn start_pose(&self) -> Option<Pose> {
        self.pose_at(0.0)
    }

    /// The end pose, `None` for an empty path.
    pub fn end_pose(&self) -> Option<Pose> {
        self.pose_at(self.length)
    }

    /// The pieces of the path between `s0` and `s1` metres along (clamped), each with
    /// its heading at its start: what a vehicle flies between two ticks. Allocates
    /// nothing.
    pub fn pieces(&self, s0: f64, s1: f64) -> impl Iterator<Item = (Segment, f64)> + '_ {
        self.spans(s0, s1).map(|(i, t0, t1)| {
            let segment = &self.segments[i];
            (segment.slice(t0, t1), self.headings[i] + segment.heading_change_at(t0))
        })
    }

    /// The same stretch as [`Path::pieces`], as `(segment index, t0, t1)`: the metres
    /// along each segment it covers. Allocates nothing.
    pub fn spans(&self, s0: f64, s1: f64) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        let s0 = s0.clamp(0.0, self.length);
        let s1 = s1.clamp(s0, self.length);
        let first = self.offsets.partition_point(|&o| o <= s0).saturating_sub(1);
        (first..self.segments.len()).map_while(move |i| {
            let offset = self.offsets[i];
            if offset >= s1 && i > first {
                return None;
            }
            let segment = &self.segments[i];
            Some((i, (s0 - offset).max(0.0), (s1 - offset).min(segment.length())))
        })
    }

    /// The heading at the start, radians.
    pub fn start_heading(&self) -> f64 {
        self.start_heading
    }
}

/// The pose `t` metres along `segment`, whose start heading is `heading`.
#[inline]
pub(crate) fn segment_pose(segment: &Segment, heading: f64, t: f64) -> Pose {
    Pose::from_position(segment.point_at(t), heading + segment.heading_change_at(t))
}
