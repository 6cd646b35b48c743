//! Dubins paths: the shortest curves of bounded curvature between two poses.
//!
//! All six words are built from directed circles: the four CSC words from the one
//! tangent routine of [`crate::tangent`] (equal radii), the two CCC words from a middle
//! circle touching both end circles. For a goal far enough away, [`DubinsPath::shortest`]
//! builds only the one or two words the query's class leaves (Shkel and Lumelsky's
//! classification, in `dubins/classify.rs`). Otherwise it prunes the six with cheap
//! lower bounds (tangent lengths and trig-free arc bounds), so that it usually
//! evaluates the arcs of only one or two words exactly.
//!
//! Degenerate inputs are exact: the `f64` pass flags a query where round-off could
//! pick the wrong branch (nearly coincident or touching circles, the CCC limit, an arc
//! within a hair of zero or a full turn; see [`FRAGILE`]) and the double-double solver
//! of [`crate::dubins_dd`] decides it. Equal start and goal give length 0, and both CCC
//! middle circles are tried so that the answer for each word is its own shortest.

use std::cmp::Ordering;
use std::fmt;
use std::str::FromStr;

use glam::DVec2;

use crate::angle::{Turn, fast_angle, sweep_angle, sweep_lower_bound};
use crate::error::{GeometryError, check_radius};
use crate::path::{Path, segment_pose};
use crate::pose::{DirectedCircle, Pose};
use crate::segment::{Arc, Line, Segment};
use crate::tangent::TangentSetup;

mod classify;

/// Relative slack on the CCC existence test `|c1 - c0| <= 4r`, so that end circles
/// exactly 4r apart (middle circle touching both in one point) are not lost to
/// round-off.
const CCC_EPS: f64 = 1e-12;

/// A query goes to the double-double solver ([`crate::dubins_dd`]) when a quantity that
/// decides it is within this fraction of the squared coordinate scale of zero: the
/// squared tangent length of some CSC word (circles nearly coinciding or touching),
/// or `|D|²/4 - 4r²` of a CCC word (near its feasibility limit). Centres carry
/// round-off of ~1e-16 of the scale, so below 1e-10 of it `f64` may pick the wrong
/// branch or lose more than 1e-9 of length to the square root; above, it cannot.
const FRAGILE: f64 = 1e-10;

/// Sweeps within this of zero or of a full turn (radians) also go to the
/// double-double solver: with the tangent direction good to ~1e-11 rad away from the
/// [`FRAGILE`] cases, only there can round-off turn a zero sweep into a full circle
/// or back.
const FRAGILE_SWEEP: f64 = 1e-9;

/// Whether an `f64` answer's arcs leave its word in doubt.
fn sweeps_fragile(word: DubinsWord, sweeps: [f64; 3]) -> bool {
    let near = |a: f64| !(FRAGILE_SWEEP..=std::f64::consts::TAU - FRAGILE_SWEEP).contains(&a);
    near(sweeps[0]) || near(sweeps[2]) || (word.is_ccc() && near(sweeps[1]))
}

/// The six Dubins words: L = left turn, R = right turn, S = straight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[allow(clippy::upper_case_acronyms)]
pub enum DubinsWord {
    /// Left, straight, left.
    LSL,
    /// Right, straight, right.
    RSR,
    /// Left, straight, right.
    LSR,
    /// Right, straight, left.
    RSL,
    /// Right, left, right.
    RLR,
    /// Left, right, left.
    LRL,
}

impl DubinsWord {
    /// All six words, in a fixed order (ties between equally long words go to the
    /// earlier one).
    pub const ALL: [DubinsWord; 6] =
        [DubinsWord::LSL, DubinsWord::RSR, DubinsWord::LSR, DubinsWord::RSL, DubinsWord::RLR, DubinsWord::LRL];

    /// The turn of the first and of the last arc.
    pub fn end_turns(self) -> (Turn, Turn) {
        use Turn::{Left as L, Right as R};
        match self {
            DubinsWord::LSL | DubinsWord::LRL => (L, L),
            DubinsWord::RSR | DubinsWord::RLR => (R, R),
            DubinsWord::LSR => (L, R),
            DubinsWord::RSL => (R, L),
        }
    }

    /// Whether the middle piece is an arc (RLR, LRL) rather than a line.
    pub fn is_ccc(self) -> bool {
        matches!(self, DubinsWord::RLR | DubinsWord::LRL)
    }
}

impl fmt::Display for DubinsWord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            DubinsWord::LSL => "LSL",
            DubinsWord::RSR => "RSR",
            DubinsWord::LSR => "LSR",
            DubinsWord::RSL => "RSL",
            DubinsWord::RLR => "RLR",
            DubinsWord::LRL => "LRL",
        };
        f.write_str(s)
    }
}

impl FromStr for DubinsWord {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        DubinsWord::ALL
            .into_iter()
            .find(|w| w.to_string().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown Dubins word {s:?} (expected one of LSL, RSR, LSR, RSL, RLR, LRL)"))
    }
}

/// A Dubins path: three exact pieces (some possibly of zero length) from a start pose
/// to a goal pose at a fixed turning radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DubinsPath {
    start: Pose,
    turn_radius: f64,
    word: DubinsWord,
    segments: [Segment; 3],
    length: f64,
}

/// The validated ends of a query and their four turning circles.
struct Ends {
    start: Pose,
    goal_direction: DVec2,
    start_direction: DVec2,
    /// The angles of the two directions, approximate, for pruning bounds only.
    start_angle: f64,
    goal_angle: f64,
    radius: f64,
    /// `[start or goal][left or right]`.
    circles: [[DirectedCircle; 2]; 2],
    /// The size of the coordinates and the radius, which sets the round-off of the
    /// circle centres.
    scale: f64,
}

impl Ends {
    fn new(start: Pose, goal: Pose, radius: f64) -> Result<Ends, GeometryError> {
        check_radius(radius)?;
        start.validate()?;
        goal.validate()?;
        let h0 = start.direction();
        let h1 = goal.direction();
        let circle = |p: DVec2, h: DVec2, turn| DirectedCircle::through(p, h, radius, turn);
        Ok(Ends {
            start,
            start_direction: h0,
            goal_direction: h1,
            start_angle: fast_angle(h0),
            goal_angle: fast_angle(h1),
            radius,
            circles: [
                [circle(start.position, h0, Turn::Left), circle(start.position, h0, Turn::Right)],
                [circle(goal.position, h1, Turn::Left), circle(goal.position, h1, Turn::Right)],
            ],
            scale: start.position.abs().max_element().max(goal.position.abs().max_element()) + radius,
        })
    }

    fn circle(&self, end: usize, turn: Turn) -> DirectedCircle {
        self.circles[end][match turn {
            Turn::Left => 0,
            Turn::Right => 1,
        }]
    }
}

/// One candidate path: arcs on the first circle from the start direction to `enter`,
/// then a line of `line` metres along `enter` (CSC, `enter == leave`) or an arc on
/// the middle circle about `middle` from `enter` to `leave` (CCC), then an arc on the
/// last circle from `leave` to the goal direction. A single arc (start and goal on
/// one circle) is the CSC shape with `enter == leave` = the goal direction and a line
/// of length zero.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    word: DubinsWord,
    enter: DVec2,
    leave: DVec2,
    middle: DVec2,
    line: f64,
    lower_bound: f64,
}

impl Candidate {
    const NONE: Candidate = Candidate {
        word: DubinsWord::LSL,
        enter: DVec2::X,
        leave: DVec2::X,
        middle: DVec2::ZERO,
        line: 0.0,
        lower_bound: f64::INFINITY,
    };

    /// The swept angles of the three pieces (the middle one zero for CSC) and the
    /// exact length, metres.
    #[inline]
    fn evaluate(&self, ends: &Ends) -> ([f64; 3], f64) {
        let (t0, t1) = self.word.end_turns();
        let first = sweep_angle(ends.start_direction, self.enter, t0);
        let last = sweep_angle(self.leave, ends.goal_direction, t1);
        let middle = if self.word.is_ccc() { sweep_angle(self.enter, self.leave, t0.opposite()) } else { 0.0 };
        let sweeps = [first, middle, last];
        (sweeps, ends.radius * (first + middle + last) + self.line)
    }

    /// The path itself, from the angles [`Candidate::evaluate`] found.
    #[inline(always)]
    fn into_path(self, ends: &Ends, sweeps: [f64; 3]) -> DubinsPath {
        let (t0, t1) = self.word.end_turns();
        let (first, last) = (ends.circle(0, t0), ends.circle(1, t1));
        let arc = |circle, start_direction, sweep| Segment::Arc(Arc::new(circle, start_direction, sweep));
        let middle = if self.word.is_ccc() {
            let circle = DirectedCircle { center: self.middle, radius: ends.radius, turn: t0.opposite() };
            arc(circle, self.enter, sweeps[1])
        } else {
            let start = first.point_with_direction(self.enter);
            Segment::Line(Line { start, direction: self.enter, length: self.line })
        };
        let segments = [arc(first, ends.start_direction, sweeps[0]), middle, arc(last, self.leave, sweeps[2])];
        let length = self.path_length(ends, sweeps);
        debug_assert_eq!(length.to_bits(), segments.iter().map(Segment::length).sum::<f64>().to_bits());
        DubinsPath { start: ends.start, turn_radius: ends.radius, word: self.word, segments, length }
    }

    /// The length of [`Candidate::into_path`]'s path, without building it: the sum
    /// of its three pieces' lengths in order, as the path sums them.
    #[inline(always)]
    fn path_length(&self, ends: &Ends, sweeps: [f64; 3]) -> f64 {
        let middle = if self.word.is_ccc() { ends.radius * sweeps[1] } else { self.line };
        ends.radius * sweeps[0] + middle + ends.radius * sweeps[2]
    }
}

/// The candidates of one query: one per CSC word, one or two per CCC word.
struct Candidates {
    items: [Candidate; 8],
    len: usize,
    /// Whether some candidate sits where `f64` cannot decide (see [`FRAGILE`]).
    fragile: bool,
}

impl Candidates {
    fn new() -> Candidates {
        Candidates { items: [Candidate::NONE; 8], len: 0, fragile: false }
    }

    #[inline]
    fn push(&mut self, candidate: Candidate) {
        self.items[self.len] = candidate;
        self.len += 1;
    }

    /// Adds the candidate of a CSC `word` (an infeasible one gets an infinite bound).
    #[inline(always)]
    fn add_csc(&mut self, ends: &Ends, word: DubinsWord) {
        let candidate = self.csc(ends, word);
        self.push(candidate);
    }

    /// The candidate of a CSC `word` (an infeasible one gets an infinite bound),
    /// noting whether it is fragile. Inlined into each call so that the word's turns
    /// fold into constants.
    #[inline(always)]
    fn csc(&mut self, ends: &Ends, word: DubinsWord) -> Candidate {
        let (t0, t1) = word.end_turns();
        let first = ends.circle(0, t0);
        let last = ends.circle(1, t1);
        let (a0, a1, r) = (ends.start_angle, ends.goal_angle, ends.radius);
        let setup = TangentSetup::new(&first, &last);
        // Near-coincident circles (outer words) or near-touching ones (inner words):
        // the tangent's direction or existence is round-off.
        self.fragile |= setup.length_sq.abs() <= FRAGILE * ends.scale * ends.scale;
        if setup.is_degenerate(&first, &last) {
            let h1 = ends.goal_direction;
            let lower_bound = r * sweep_lower_bound(a0, a1, t0);
            Candidate { word, enter: h1, leave: h1, line: 0.0, lower_bound, ..Candidate::NONE }
        } else {
            match setup.direction_and_length() {
                Some((u, line)) => {
                    let au = fast_angle(u);
                    let lower_bound = line + r * (sweep_lower_bound(a0, au, t0) + sweep_lower_bound(au, a1, t1));
                    Candidate { word, enter: u, leave: u, line, lower_bound, ..Candidate::NONE }
                }
                None => Candidate { word, ..Candidate::NONE },
            }
        }
    }

    /// Adds the candidates of a CCC `word`: its two middle circles, or with
    /// `optimal_only` the one whose middle arc exceeds a half turn.
    fn add_ccc(&mut self, ends: &Ends, word: DubinsWord, optimal_only: bool) {
        let (t0, t1) = word.end_turns();
        let first = ends.circle(0, t0);
        let last = ends.circle(1, t1);
        let (a0, a1, r) = (ends.start_angle, ends.goal_angle, ends.radius);
        // A middle circle of radius r, opposite turn, touching both end circles, so
        // its centre is 2r from both centres.
        let d = last.center - first.center;
        let d2 = d.length_squared();
        let reach = 4.0 * r;
        // Near the limit |D| = 4r the middle circle's position is a square root of a
        // difference that cancels.
        self.fragile |= (0.25 * d2 - 4.0 * r * r).abs() <= FRAGILE * ends.scale * ends.scale;
        if d2 > reach * reach * (1.0 + CCC_EPS) {
            return;
        }
        let dist = d2.sqrt();
        // With coincident end circles any axis works; the heading is as good as any.
        let axis = if dist > 0.0 { d / dist } else { ends.start_direction };
        let half_chord = (4.0 * r * r - d2 / 4.0).max(0.0).sqrt();
        let mid = first.center + 0.5 * d;
        let middle_turn = t0.opposite();
        let to_unit = t0.sign() / (2.0 * r);
        // The middle circle on side `side` of the centre line sweeps the long way
        // (more than π) exactly when `side` is the sign of the end turns (the cross
        // product of the centre offsets seen from the middle centre has the sign of
        // `side`, and the middle arc turns the other way). Dubins proved an optimal
        // CCC path has its middle arc above π, so `optimal_only` keeps that side.
        let sides: &[f64] = if optimal_only || half_chord == 0.0 { &[t0.sign()][..] } else { &[1.0, -1.0][..] };
        for &side in sides {
            let middle = mid + side * half_chord * axis.perp();
            let enter = ((middle - first.center) * to_unit).perp();
            let leave = ((middle - last.center) * to_unit).perp();
            let (ae, al) = (fast_angle(enter), fast_angle(leave));
            let lower_bound = r
                * (sweep_lower_bound(a0, ae, t0)
                    + sweep_lower_bound(ae, al, middle_turn)
                    + sweep_lower_bound(al, a1, t1));
            self.push(Candidate { word, enter, leave, middle, line: 0.0, lower_bound });
        }
    }

    /// Evaluates candidates in order of lower bound until no bound can beat `best`,
    /// which it updates; ties go to the earlier word.
    fn improve(&mut self, ends: &Ends, best: &mut Option<(f64, [f64; 3], Candidate)>) {
        let items = &mut self.items[..self.len];
        loop {
            let mut next = 0;
            let mut next_bound = f64::INFINITY;
            for (i, c) in items.iter().enumerate() {
                if c.lower_bound < next_bound {
                    next_bound = c.lower_bound;
                    next = i;
                }
            }
            // An infinite bound is an infeasible or consumed candidate.
            if next_bound == f64::INFINITY || best.is_some_and(|(best_len, ..)| next_bound > best_len) {
                break;
            }
            let candidate = items[next];
            items[next].lower_bound = f64::INFINITY;
            let (sweeps, length) = candidate.evaluate(ends);
            let wins = match *best {
                None => length.is_finite(),
                Some((best_len, _, b)) => match length.total_cmp(&best_len) {
                    Ordering::Less => true,
                    Ordering::Equal => candidate.word < b.word,
                    Ordering::Greater => false,
                },
            };
            if wins {
                *best = Some((length, sweeps, candidate));
            }
        }
    }
}

impl DubinsPath {
    /// The shortest path of bounded curvature from `start` to `goal` with minimum
    /// turning radius `turn_radius` metres: the shortest of the six Dubins words.
    ///
    /// # Errors
    /// [`GeometryError::InvalidRadius`] for a radius that is not finite and positive,
    /// [`GeometryError::NonFinite`] for a pose with a NaN or infinite coordinate or
    /// heading, [`GeometryError::NotRepresentable`] when the answer overflows `f64`.
    ///
    /// ```
    /// use geometry::{DubinsPath, Pose};
    /// use std::f64::consts::FRAC_PI_2;
    /// // A quarter turn on one circle: no needless loop.
    /// let path = DubinsPath::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 1.0, FRAC_PI_2), 1.0)?;
    /// assert!((path.length() - FRAC_PI_2).abs() < 1e-12);
    /// // Straight ahead.
    /// let path = DubinsPath::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(5.0, 0.0, 0.0), 1.0)?;
    /// assert_eq!((path.length(), path.word().to_string().as_str()), (5.0, "LSL"));
    /// # Ok::<(), geometry::GeometryError>(())
    /// ```
    pub fn shortest(start: Pose, goal: Pose, turn_radius: f64) -> Result<DubinsPath, GeometryError> {
        shortest_by(start, goal, turn_radius, true)
    }

    /// [`DubinsPath::shortest`] without the classification of long queries: every
    /// query searched over all six words (for tests and measurements).
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`].
    #[doc(hidden)]
    pub fn shortest_of_all_six(start: Pose, goal: Pose, turn_radius: f64) -> Result<DubinsPath, GeometryError> {
        shortest_by(start, goal, turn_radius, false)
    }

    /// Whether `DubinsPath::shortest` decides this query by its class, building only
    /// the words the class leaves (for tests and measurements).
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`].
    #[doc(hidden)]
    pub fn is_classified(start: Pose, goal: Pose, turn_radius: f64) -> Result<bool, GeometryError> {
        let ends = Ends::new(start, goal, turn_radius)?;
        Ok(classify::add_long_case_words(&ends, goal.position, &mut Candidates::new()))
    }

    /// The length of [`DubinsPath::shortest`]'s path, bit for bit, without building
    /// the path: for searches that bound by it.
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`].
    pub fn shortest_length(start: Pose, goal: Pose, turn_radius: f64) -> Result<f64, GeometryError> {
        let ends = Ends::new(start, goal, turn_radius)?;
        if let Some((sweeps, c)) = fast_best(&ends, goal, true) {
            let length = c.path_length(&ends, sweeps);
            if representable(start, goal, length) {
                return Ok(length);
            }
            // As `fast_shortest`: an answer `f64` cannot represent goes to the
            // double-double solver.
        }
        exact(&ends, goal).map(|p| p.length()).ok_or(GeometryError::NotRepresentable)
    }

    /// Whether [`DubinsPath::shortest`] decides this query in `f64`, without the
    /// double-double fallback (for tests and measurements).
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`].
    #[doc(hidden)]
    pub fn decided_in_f64(start: Pose, goal: Pose, turn_radius: f64) -> Result<bool, GeometryError> {
        let ends = Ends::new(start, goal, turn_radius)?;
        Ok(fast_shortest(&ends, goal, true).is_some())
    }

    /// [`DubinsPath::shortest`] decided in double-double arithmetic whatever the
    /// query (the fallback it takes where `f64` cannot decide), for tests and
    /// comparisons.
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`].
    #[doc(hidden)]
    pub fn shortest_double_double(start: Pose, goal: Pose, turn_radius: f64) -> Result<DubinsPath, GeometryError> {
        let ends = Ends::new(start, goal, turn_radius)?;
        exact(&ends, goal).ok_or(GeometryError::NotRepresentable)
    }

    /// The shortest path of one given word.
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`], and [`GeometryError::WordInfeasible`] when the word
    /// has no path between these poses at this radius.
    pub fn with_word(start: Pose, goal: Pose, turn_radius: f64, word: DubinsWord) -> Result<DubinsPath, GeometryError> {
        let ends = Ends::new(start, goal, turn_radius)?;
        let path = match fast_word(&ends, goal, word) {
            Some(answer) => answer,
            None => crate::dubins_dd::word(start, goal, turn_radius, word).and_then(|e| exact_path(&ends, goal, e)),
        };
        path.ok_or(GeometryError::WordInfeasible { word })
    }

    /// The path of each word, in the order of [`DubinsWord::ALL`], `None` for words
    /// with no path.
    ///
    /// # Errors
    /// As [`DubinsPath::shortest`].
    pub fn each_word(start: Pose, goal: Pose, turn_radius: f64) -> Result<[Option<DubinsPath>; 6], GeometryError> {
        let ends = Ends::new(start, goal, turn_radius)?;
        let fast = DubinsWord::ALL.map(|w| fast_word(&ends, goal, w));
        if fast.iter().all(Option::is_some) {
            return Ok(fast.map(Option::flatten));
        }
        // One double-double pass serves every word the f64 pass could not decide.
        let exact = crate::dubins_dd::each_word(start, goal, turn_radius);
        let mut out = [None; 6];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = match fast[i] {
                Some(answer) => answer,
                None => exact[i].and_then(|e| exact_path(&ends, goal, e)),
            };
        }
        Ok(out)
    }

    /// Total length, metres.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The word of this path.
    pub fn word(&self) -> DubinsWord {
        self.word
    }

    /// The turning radius, metres.
    pub fn turn_radius(&self) -> f64 {
        self.turn_radius
    }

    /// The start pose.
    pub fn start(&self) -> Pose {
        self.start
    }

    /// The three pieces (a zero-length piece is kept, so a CSC path always has an arc,
    /// a line and an arc).
    pub fn segments(&self) -> &[Segment; 3] {
        &self.segments
    }

    /// The lengths of the three pieces, metres.
    pub fn segment_lengths(&self) -> [f64; 3] {
        self.segments.map(|s| s.length())
    }

    /// The pose `s` metres along (clamped to `[0, length]`), heading continuous from
    /// the start heading.
    pub fn pose_at(&self, s: f64) -> Pose {
        let mut s = s.clamp(0.0, self.length);
        let mut heading = self.start.heading;
        for (i, segment) in self.segments.iter().enumerate() {
            let len = segment.length();
            if s <= len || i == 2 {
                return segment_pose(segment, heading, s.min(len));
            }
            s -= len;
            heading += segment.heading_change();
        }
        unreachable!("a Dubins path has three segments")
    }

    /// The pose at the end of the path (the goal up to round-off).
    pub fn end_pose(&self) -> Pose {
        self.pose_at(self.length)
    }

    /// This path as a general [`Path`] (zero-length pieces dropped).
    pub fn to_path(&self) -> Path {
        Path::new(self.start.heading, self.segments)
    }
}

/// [`DubinsPath::shortest`], with (`by_class`) or without the classification of
/// long queries; the double-double solver decides where `f64` cannot.
#[inline(always)]
fn shortest_by(start: Pose, goal: Pose, turn_radius: f64, by_class: bool) -> Result<DubinsPath, GeometryError> {
    let ends = Ends::new(start, goal, turn_radius)?;
    // Matched rather than chained through Option combinators, which copy the path.
    match fast_shortest(&ends, goal, by_class) {
        Some(path) => Ok(path),
        None => exact(&ends, goal).ok_or(GeometryError::NotRepresentable),
    }
}

/// The shortest path decided in `f64`: `None` when some word sits where `f64`
/// cannot decide (see [`FRAGILE`]) or the answer is not [`representable`].
///
/// With `by_class`, a query in the long case builds only the words its class leaves
/// ([`classify`]); without, every query is searched over all six words (the
/// reference the classification is tested against).
#[inline(always)]
fn fast_shortest(ends: &Ends, goal: Pose, by_class: bool) -> Option<DubinsPath> {
    let (sweeps, c) = fast_best(ends, goal, by_class)?;
    let path = c.into_path(ends, sweeps);
    representable(path.start, goal, path.length).then_some(path)
}

/// The shortest word's candidate and swept angles decided in `f64` (`None` as for
/// [`fast_shortest`], but before the representability test).
#[inline(always)]
fn fast_best(ends: &Ends, goal: Pose, by_class: bool) -> Option<([f64; 3], Candidate)> {
    let mut candidates = Candidates::new();
    let long = by_class && classify::add_long_case_words(ends, goal.position, &mut candidates);
    if !long {
        candidates.add_csc(ends, DubinsWord::LSL);
        candidates.add_csc(ends, DubinsWord::RSR);
        candidates.add_csc(ends, DubinsWord::LSR);
        candidates.add_csc(ends, DubinsWord::RSL);
    }
    let mut best = None;
    candidates.improve(ends, &mut best);
    // An optimal CCC path has a middle arc above π, so it is longer than πr: when
    // a CSC path is no longer, the CCC words cannot win and are not built. In the
    // long case no CCC word can win.
    if !long && best.is_none_or(|(len, ..)| len > std::f64::consts::PI * ends.radius) {
        candidates.add_ccc(ends, DubinsWord::RLR, true);
        candidates.add_ccc(ends, DubinsWord::LRL, true);
        candidates.improve(ends, &mut best);
    }
    // LSL always has a candidate (the outer tangent of two circles of one radius
    // turning the same way always exists, of zero length when they coincide); none
    // comes out only when the arithmetic overflowed.
    let (_, sweeps, c) = best.filter(|(_, sweeps, c)| !candidates.fragile && !sweeps_fragile(c.word, *sweeps))?;
    Some((sweeps, c))
}

/// The `f64` answer for one word: `Some(path or None for an infeasible word)` when
/// the `f64` pass decides it, `None` when the double-double solver must.
fn fast_word(ends: &Ends, goal: Pose, word: DubinsWord) -> Option<Option<DubinsPath>> {
    let mut candidates = Candidates::new();
    if word.is_ccc() {
        candidates.add_ccc(ends, word, false);
    } else {
        candidates.add_csc(ends, word);
    }
    let mut best = None;
    candidates.improve(ends, &mut best);
    if candidates.fragile {
        return None;
    }
    match best {
        None => Some(None),
        Some((_, sweeps, _)) if sweeps_fragile(word, sweeps) => None,
        Some((_, sweeps, c)) => {
            let path = c.into_path(ends, sweeps);
            representable(path.start, goal, path.length).then_some(Some(path))
        }
    }
}

/// A double-double answer as a path (`None` if `f64` cannot hold it).
fn exact_path(ends: &Ends, goal: Pose, e: crate::dubins_dd::Exact) -> Option<DubinsPath> {
    let candidate = Candidate {
        word: e.word,
        enter: e.enter,
        leave: e.leave,
        middle: e.middle,
        line: e.line,
        lower_bound: e.length,
    };
    let path = candidate.into_path(ends, e.sweeps);
    representable(path.start, goal, path.length).then_some(path)
}

/// The shortest path decided in double-double (`None`: an overflow).
fn exact(ends: &Ends, goal: Pose) -> Option<DubinsPath> {
    exact_path(ends, goal, crate::dubins_dd::shortest(ends.start, goal, ends.radius)?)
}

/// Relative slack of the final sanity check `length >= |goal - start|`.
const CHORD_EPS: f64 = 1e-9;

/// Whether `f64` could represent the answer: not an overflow, and no shorter than the
/// chord (the `f64` pass's circle centres lost the positions' digits, as when the
/// radius dwarfs the distance by ~1e16; such a query then goes to the double-double
/// solver, which works from the exact position difference).
fn representable(start: Pose, goal: Pose, length: f64) -> bool {
    let chord = start.position.distance(goal.position);
    length.is_finite() && length >= chord * (1.0 - CHORD_EPS)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: zero lengths, snapped angles
mod tests {
    use std::f64::consts::{FRAC_PI_2, PI, TAU};

    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn straight_ahead_is_a_line() {
        let p = DubinsPath::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(10.0, 0.0, 0.0), 1.0).unwrap();
        assert!(close(p.length(), 10.0));
        assert_eq!(p.segment_lengths()[0], 0.0);
        assert_eq!(p.segment_lengths()[2], 0.0);
    }

    // The length-only query on the degenerate cases the fallback decides.
    #[test]
    fn shortest_length_is_the_paths_length_on_degenerate_queries() {
        let cases = [
            (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.0, 0.0), 1.0),
            (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 1.0, FRAC_PI_2), 1.0),
            (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 4.0, PI), 2.0),
            (Pose::new(0.0, 0.0, 0.0), Pose::new(10.0, 0.0, 0.0), 1.0),
            (Pose::new(0.0, 0.0, 0.0), Pose::new(0.5, 0.0, PI), 1.0),
            (Pose::new(1e6, -1e6, 0.3), Pose::new(1e6 + 1e-9, -1e6, 0.3), 1e-3),
        ];
        for (a, b, r) in cases {
            let path = DubinsPath::shortest(a, b, r).unwrap();
            assert_eq!(DubinsPath::shortest_length(a, b, r).unwrap().to_bits(), path.length().to_bits(), "{a:?} {b:?}");
        }
        assert!(DubinsPath::shortest_length(Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0), -1.0).is_err());
    }

    #[test]
    fn start_equal_to_goal_has_length_zero() {
        for heading in [0.0, 1.0, -3.0, 1e8] {
            let pose = Pose::new(3.0, -2.0, heading);
            let p = DubinsPath::shortest(pose, pose, 2.5).unwrap();
            assert_eq!(p.length(), 0.0, "heading {heading}");
        }
    }

    // The quarter turn to heading fl(π/2), which is 6.1e-17 short of the tangent.
    // Taken exactly, LSL must then loop (5π/2: its last arc turns 2π - 3e-17) and
    // LSR's squared tangent length is -3.7e-33 (a product of two round-offs): within
    // the double-double solver's zero band, so LSR counts as tangent and the shortest
    // is the quarter turn. (The classic C implementation answers 5π/2 for the
    // shortest: its zero first arc comes out as mod2pi(-ε) = 2π - ε.)
    #[test]
    fn quarter_turn_has_no_extra_loop() {
        let (a, b) = (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 1.0, FRAC_PI_2));
        let p = DubinsPath::shortest(a, b, 1.0).unwrap();
        assert!(close(p.length(), FRAC_PI_2), "{}", p.length());
        let lsl = DubinsPath::with_word(a, b, 1.0, DubinsWord::LSL).unwrap();
        assert!(close(lsl.length(), 2.5 * PI), "{}", lsl.length());
    }

    #[test]
    fn u_turn_hand_computed() {
        // Reverse direction 2r to the left: a half circle, length πr.
        // (Several words tie within 1e-15 here: LSL, RLR and LSR at its tangency.)
        let p = DubinsPath::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 4.0, PI), 2.0).unwrap();
        assert!(close(p.length(), 2.0 * PI));
        let lsl =
            DubinsPath::with_word(Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 4.0, PI), 2.0, DubinsWord::LSL).unwrap();
        assert!(close(lsl.length(), 2.0 * PI) || close(lsl.length(), 3.0 * 2.0 * PI), "{}", lsl.length());
    }

    #[test]
    fn rsl_hand_computed() {
        // Start (0,0) heading +y, goal (4,8) heading +y, r = 2, the word RSL.
        let r = 2.0;
        let p =
            DubinsPath::with_word(Pose::new(0.0, 0.0, FRAC_PI_2), Pose::new(4.0, 8.0, FRAC_PI_2), r, DubinsWord::RSL)
                .unwrap();
        // RSL: R centre (2,0), L goal centre (2,8): distance 8, inner tangent length
        // sqrt(64 - 16); both arcs turn by the same angle asin(4/8)... computed below.
        let l = (64.0f64 - 16.0).sqrt();
        // Tangent direction makes angle phi with the centre line where tan(phi) = 4/l.
        let phi = (4.0f64).atan2(l);
        let expect = l + 2.0 * r * phi;
        assert!(close(p.length(), expect), "{} vs {expect}", p.length());
    }

    #[test]
    fn ccc_both_branches_and_endpoint() {
        // Goal close behind, facing back: a CCC word is shortest.
        let start = Pose::new(0.0, 0.0, 0.0);
        let goal = Pose::new(0.5, 0.0, PI);
        let p = DubinsPath::shortest(start, goal, 1.0).unwrap();
        let end = p.end_pose();
        assert!(end.position.distance(goal.position) < 1e-12);
        assert!(end.heading_error(&goal) < 1e-12);
        for w in DubinsWord::ALL {
            if let Ok(q) = DubinsPath::with_word(start, goal, 1.0, w) {
                assert!(p.length() <= q.length() + 1e-12);
            }
        }
    }

    #[test]
    fn rejects_bad_inputs() {
        let a = Pose::new(0.0, 0.0, 0.0);
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(DubinsPath::shortest(a, a, r), Err(GeometryError::InvalidRadius { .. })));
        }
        let bad = Pose::new(f64::NAN, 0.0, 0.0);
        assert!(matches!(DubinsPath::shortest(bad, a, 1.0), Err(GeometryError::NonFinite { what: "x", .. })));
        let bad = Pose::new(0.0, 0.0, f64::INFINITY);
        assert!(matches!(DubinsPath::shortest(a, bad, 1.0), Err(GeometryError::NonFinite { what: "heading", .. })));
        let huge = Pose::new(1e308, -1e308, 0.0);
        assert!(matches!(DubinsPath::shortest(huge, a, 1.0), Err(GeometryError::NotRepresentable)));
    }

    #[test]
    fn infeasible_word_is_typed() {
        // Opposite-turn circles overlap when the goal is right beside the start.
        let err = DubinsPath::with_word(Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.1, 0.0), 1.0, DubinsWord::LSR);
        assert!(matches!(err, Err(GeometryError::WordInfeasible { word: DubinsWord::LSR })));
    }

    #[test]
    fn word_parses_and_prints() {
        for w in DubinsWord::ALL {
            assert_eq!(w.to_string().parse::<DubinsWord>().unwrap(), w);
        }
        assert!("LLL".parse::<DubinsWord>().is_err());
    }

    #[test]
    fn huge_heading_matches_wrapped_heading() {
        let goal = Pose::new(3.0, 4.0, 1.0);
        let a = DubinsPath::shortest(Pose::new(0.0, 0.0, 1e8), goal, 1.5).unwrap();
        let b = DubinsPath::shortest(Pose::new(0.0, 0.0, 1e8f64.rem_euclid(TAU)), goal, 1.5).unwrap();
        assert!((a.length() - b.length()).abs() < 1e-6, "{} {}", a.length(), b.length());
        assert!(a.length() < 4.0 * PI * 1.5 + 5.0);
    }
}
