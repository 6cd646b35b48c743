//! The exact fallback of [`crate::DubinsPath`]: all six words in double-double
//! arithmetic, in the start pose's frame, with no tolerance but the last bits of
//! double-double.
//!
//! Why a second solver: the Dubins length is discontinuous or has a square-root
//! singularity exactly where `f64` loses the decision. Circles that nearly coincide
//! leave the tangent's direction to round-off (a sweep of 0 or of 2π); circles
//! that nearly touch (inner tangents at `|D| = 2r`) or nearly reach the CCC limit
//! `|D| = 4r` put a square root on a difference that cancels (2.8e-6 m of length for
//! 1e-12 m of position). The `f64` solver flags those queries and hands them here.
//!
//! The formulation: the goal in the start frame, `(x, y)` from the exact difference
//! of the positions (two-sum) rotated by the start heading, and the relative heading
//! `φ = θ1 - θ0` (exact two-sum) with its sine and cosine in double-double. The
//! start circles are then `(0, ±r)` exactly and the centre offsets of the four circle
//! pairs are `(x - s1 r sin φ, y + s1 r cos φ - s0 r)`, computed without the
//! cancellation of subtracting two rounded centres. The tangent direction is
//! `(l D - k perp D) / |D|²` with `l = sqrt(|D|² - k²)` (as in [`crate::tangent`]),
//! the CCC middle circles are at `c0 + D/2 ± sqrt(4r² - |D|²/4) perp(D/|D|)`, and each
//! sweep is decided by the sign of a double-double cross product. A quantity is taken
//! as exactly zero only below [`ZERO`] of its scale (2^-93): coincident circles (the
//! single-arc path), a zero-length tangent, a zero sweep. Both CCC middle circles are
//! tried.

use glam::DVec2;

use crate::angle::Turn;
use crate::dd::{Dd, sin_cos};
use crate::dubins::DubinsWord;
use crate::pose::Pose;

/// Relative size below which a double-double quantity counts as zero (about 1e-28,
/// some 400 times its rounding error).
const ZERO: f64 = 1.0e-28;

/// A 2-vector of double-doubles.
#[derive(Debug, Clone, Copy)]
struct V {
    x: Dd,
    y: Dd,
}

impl V {
    fn new(x: Dd, y: Dd) -> V {
        V { x, y }
    }
    fn add(self, o: V) -> V {
        V::new(self.x + o.x, self.y + o.y)
    }
    fn sub(self, o: V) -> V {
        V::new(self.x - o.x, self.y - o.y)
    }
    fn scale(self, f: Dd) -> V {
        V::new(self.x * f, self.y * f)
    }
    fn perp(self) -> V {
        V::new(-self.y, self.x)
    }
    fn dot(self, o: V) -> Dd {
        self.x * o.x + self.y * o.y
    }
    fn cross(self, o: V) -> Dd {
        self.x * o.y - self.y * o.x
    }
    fn norm2(self) -> Dd {
        self.dot(self)
    }
}

/// The exact winner: its word, the three sweeps (radians; the middle one zero for
/// CSC), the straight length, and the directions and middle centre in the world
/// frame for building the path.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Exact {
    pub(crate) word: DubinsWord,
    pub(crate) sweeps: [f64; 3],
    pub(crate) line: f64,
    pub(crate) enter: DVec2,
    pub(crate) leave: DVec2,
    pub(crate) middle: DVec2,
    pub(crate) length: f64,
}

/// The angle swept turning `turn` from unit `a` to unit `b`, in `[0, 2π)`, decided by
/// the double-double cross product (zero below [`ZERO`]).
fn sweep(a: V, b: V, turn: Turn) -> f64 {
    let cross = a.cross(b).scale(turn.sign());
    let dot = a.dot(b);
    if cross.hi.abs() <= ZERO {
        return if dot.hi > 0.0 { 0.0 } else { std::f64::consts::PI };
    }
    let angle = cross.to_f64().atan2(dot.to_f64());
    if angle < 0.0 { angle + std::f64::consts::TAU } else { angle }
}

/// The query in the start frame.
struct Frame {
    r: Dd,
    /// Goal position.
    x: Dd,
    y: Dd,
    /// Goal direction (cos φ, sin φ).
    goal: V,
    /// Size of the coordinates, for the zero tests.
    scale: f64,
    /// The start heading's cosine and sine, to rotate results back.
    c0: Dd,
    s0: Dd,
    origin: DVec2,
}

impl Frame {
    fn new(start: Pose, goal: Pose, r: f64) -> Frame {
        let dx = Dd::sum(goal.position.x, -start.position.x);
        let dy = Dd::sum(goal.position.y, -start.position.y);
        let (s0, c0) = sin_cos(Dd::new(start.heading));
        let (sp, cp) = sin_cos(Dd::sum(goal.heading, -start.heading));
        let x = c0 * dx + s0 * dy;
        let y = c0 * dy - s0 * dx;
        let scale = dx.hi.abs().max(dy.hi.abs()) + r;
        Frame { r: Dd::new(r), x, y, goal: V::new(cp, sp), scale, c0, s0, origin: start.position }
    }

    /// Centre of the start circle turning `s0` (sign) to the goal circle turning `s1`.
    fn offset(&self, s0: f64, s1: f64) -> V {
        let (cp, sp) = (self.goal.x, self.goal.y);
        let gx = self.x - (sp * self.r).scale(s1);
        let gy = self.y + (cp * self.r).scale(s1) - self.r.scale(s0);
        V::new(gx, gy)
    }

    /// A start-frame vector in the world frame.
    fn world(&self, v: V) -> DVec2 {
        let x = self.c0 * v.x - self.s0 * v.y;
        let y = self.s0 * v.x + self.c0 * v.y;
        DVec2::new(x.to_f64(), y.to_f64())
    }

    fn unit(&self, v: V) -> DVec2 {
        self.world(v).normalize_or(DVec2::X)
    }

    fn csc(&self, word: DubinsWord) -> Option<Exact> {
        let (t0, t1) = word.end_turns();
        let (s0, s1) = (t0.sign(), t1.sign());
        let d = self.offset(s0, s1);
        let k = self.r.scale(s1 - s0);
        let d2 = d.norm2();
        let h = V::new(Dd::ONE, Dd::ZERO);
        let tiny = ZERO * self.scale;
        if d2.hi <= tiny * tiny {
            // Coincident circles: a single arc when they turn the same way.
            if k.hi != 0.0 {
                return None;
            }
            let first = sweep(h, self.goal, t0);
            let g = self.unit(self.goal);
            let length = self.r.hi * first;
            return Some(Exact {
                word,
                sweeps: [first, 0.0, 0.0],
                line: 0.0,
                enter: g,
                leave: g,
                middle: DVec2::ZERO,
                length,
            });
        }
        let mut l2 = d2 - k * k;
        if l2.hi < 0.0 {
            if l2.hi < -ZERO * self.scale * self.scale {
                return None;
            }
            l2 = Dd::ZERO;
        }
        let l = l2.sqrt();
        let u = d.scale(l).sub(d.perp().scale(k)).scale(Dd::ONE.div(d2));
        let (first, last) = (sweep(h, u, t0), sweep(u, self.goal, t1));
        let line = l.to_f64();
        let e = self.unit(u);
        let length = self.r.hi * (first + last) + line;
        Some(Exact { word, sweeps: [first, 0.0, last], line, enter: e, leave: e, middle: DVec2::ZERO, length })
    }

    fn ccc(&self, word: DubinsWord) -> Option<Exact> {
        let (t0, t1) = word.end_turns();
        let s = t0.sign();
        let d = self.offset(s, s);
        let d2 = d.norm2();
        let r2 = self.r * self.r;
        let mut half2 = r2.scale(4.0) - d2.scale(0.25);
        if half2.hi < 0.0 {
            if half2.hi < -ZERO * self.scale * self.scale {
                return None;
            }
            half2 = Dd::ZERO;
        }
        let half = half2.sqrt();
        let h = V::new(Dd::ONE, Dd::ZERO);
        let tiny = ZERO * self.scale;
        let dist = d2.sqrt();
        // Coincident end circles: any axis; the start heading's, as the f64 solver.
        let axis = if dist.hi <= tiny { h } else { d.scale(Dd::ONE.div(dist)) };
        let c0 = V::new(Dd::ZERO, self.r.scale(s));
        let c1 = c0.add(d);
        let mid = c0.add(d.scale(Dd::new(0.5)));
        let to_unit = Dd::new(s).div(self.r.scale(2.0));
        let mut best: Option<Exact> = None;
        for side in [1.0, -1.0] {
            let middle = mid.add(axis.perp().scale(half.scale(side)));
            let enter = middle.sub(c0).scale(to_unit).perp();
            let leave = middle.sub(c1).scale(to_unit).perp();
            let sweeps = [sweep(h, enter, t0), sweep(enter, leave, t0.opposite()), sweep(leave, self.goal, t1)];
            let length = self.r.hi * (sweeps[0] + sweeps[1] + sweeps[2]);
            if best.is_none_or(|b| length < b.length) {
                let centre = self.origin + self.world(middle);
                best = Some(Exact {
                    word,
                    sweeps,
                    line: 0.0,
                    enter: self.unit(enter),
                    leave: self.unit(leave),
                    middle: centre,
                    length,
                });
            }
        }
        best
    }
}

impl Frame {
    /// The frame of a query, `None` when its arithmetic overflows.
    fn of(start: Pose, goal: Pose, r: f64) -> Option<Frame> {
        let frame = Frame::new(start, goal, r);
        (frame.x.is_finite() && frame.y.is_finite() && (frame.scale * frame.scale).is_finite()).then_some(frame)
    }

    fn word(&self, w: DubinsWord) -> Option<Exact> {
        let candidate = if w.is_ccc() { self.ccc(w) } else { self.csc(w) };
        candidate.filter(|c| c.length.is_finite())
    }
}

/// The path of `word` between validated poses at radius `r`, decided in
/// double-double; `None` when the word has none or the arithmetic overflowed.
pub(crate) fn word(start: Pose, goal: Pose, r: f64, word: DubinsWord) -> Option<Exact> {
    Frame::of(start, goal, r)?.word(word)
}

/// The path of each word (in the order of [`DubinsWord::ALL`], `None` where the
/// word has none) between validated poses at radius `r`, decided in double-double;
/// all `None` when the arithmetic overflowed.
pub(crate) fn each_word(start: Pose, goal: Pose, r: f64) -> [Option<Exact>; 6] {
    Frame::of(start, goal, r).map_or([None; 6], |frame| DubinsWord::ALL.map(|w| frame.word(w)))
}

/// The shortest of [`each_word`] (ties to the earlier word).
pub(crate) fn shortest(start: Pose, goal: Pose, r: f64) -> Option<Exact> {
    let mut best: Option<Exact> = None;
    for c in each_word(start, goal, r).into_iter().flatten() {
        if best.is_none_or(|b| c.length < b.length) {
            best = Some(c);
        }
    }
    best
}
