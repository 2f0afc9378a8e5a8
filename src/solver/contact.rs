//! Frictional contact with rigid boundaries (method.md, "Frictional contact
//! with rigid boundaries"): predictor–corrector, no penalty, no effect on Δt.
//!
//! A [`RigidBody`] is a polyline of segments, open or closed, translating
//! with a prescribed velocity ([`Motion`]: fixed, constant or a time table)
//! and with its own Coulomb friction coefficient. Orientation:
//! - an **open** polyline has the material on its **left** (walking from the
//!   first point to the last), the rigid side on its right; e.g. a floor
//!   `(-10, 0) → (10, 0)` holds material above it;
//! - a **closed** polygon is a solid rigid region (the material is outside),
//!   whatever the order of its points.
//!
//! # The correction (step 7 of method.md)
//! After the second half-step velocity update, for every node and body: the
//! signed normal gap `g` to the body (closest segment, or the segment its path
//! crossed during the step) and the relative velocity `v_rel = v − v_body` with
//! `v_n = v_rel·n`, `v_t = v_rel·t` (`n` into the material). A node is in
//! contact when `g ≤ tol` and `v_n < 0`. The normal approach is removed
//! (`Δv_n = −v_n`) and the tangential correction is bounded by Coulomb.
//!
//! **The friction bound sees the whole normal velocity change of the step.**
//! The previous step's correction left a contact acceleration `a_c` in the
//! nodal acceleration (its normal part cancels the approaching normal
//! acceleration, its tangential part is the step's mean friction force per
//! unit mass); half of it was applied by this step's first half-kick. The
//! contact impulse of the step per unit mass is therefore
//! `J = ½Δt·a_c^n + Δv_end`, and Coulomb is imposed on it,
//! `|J_t| ≤ μ J_n`. With the paper's bound `|Δv_t| ≤ μ|Δv_n|` on the end
//! correction alone, the bound sees only half the normal impulse of a
//! resting node while the tangential correction is applied 1.5 times, an
//! effective friction of ¾μ (method.md's measured +5 % on the slip
//! cylinder: 0.22 instead of 0.3). Measured with this code on the slip
//! cylinder of `tests/contact_rolling.rs` (2 s, analytic 14.32 m): the
//! paper's bound gives 15.11 m (+5.5 %), the whole-step bound 14.39 m
//! (+0.46 %; the stress-free example +0.07 %).
//!
//! The new contact acceleration is `a_c = max(0, −a_n)·n + clamp(J_t/Δt,
//! ±μ a_c,n)·t` (normal acceleration removed, tangential velocity change as
//! an acceleration) and is added to the nodal acceleration. Prescribed
//! degrees of freedom are never changed.
//!
//! # Reactions
//! The reaction of a body over a step is `Σ m J / Δt` over its nodes: the
//! mean contact force of the step exerted **by the body on the material**
//! (N per metre; the force on the body is its opposite), with its normal and
//! tangential sums.
//!
//! # Ends, corners, deep penetration and tunnelling
//! - A node is treated once per body, against one feature: the segment its
//!   path (relative to the body) crossed first during the step, or else the
//!   closest segment or vertex. At a vertex the normal is the direction from
//!   the vertex to the node (the vertex pseudo-normal when they coincide), so
//!   a convex corner is neither missed nor corrected twice. Past a free end of
//!   an open polyline there is no contact.
//! - A node within `push` of a convex vertex lies on (or just behind) both
//!   faces meeting there: it is in contact with the face it approaches
//!   (`v_rel·n < 0`), the face of its last step's contact if that one still
//!   qualifies, else the one approached fastest. So the corner node of a
//!   face that pushes (an anchor's top face moving up under it, a footing's
//!   base) is carried by that face until it has slid more than `push` past
//!   the face's end, instead of being released because it also lies on the
//!   side face's line with a zero normal velocity. Measured on the strip
//!   anchor (h = 0.1 m): Nc 4.81 with this rule, 4.29 without it (the top
//!   face acted h/2 narrower).
//! - A node that ends deeper than `push` (a hundredth of the node spacing)
//!   inside a body, e.g. after crossing a thin body within one step, or
//!   when a moving body runs into it, is moved back onto the surface (its
//!   position and displacement; the mesh of the step is kept) besides the
//!   velocity correction.

use crate::error::{Error, Result};

/// Contact detection tolerance on the normal gap, relative to the node
/// spacing: a node is in contact when `g ≤ GAP_TOLERANCE · h`.
pub const GAP_TOLERANCE: f64 = 1e-4;

/// Penetration depth (relative to the node spacing) beyond which a node is
/// moved back onto the surface.
pub const PUSH_DEPTH: f64 = 1e-2;

/// Depth (relative to the node spacing) behind an open polyline below which
/// a node is not in contact with it (unless its path crossed it).
pub const OPEN_DEPTH: f64 = 1.0;

/// How a rigid body moves (translation only).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Motion {
    /// Does not move.
    Fixed,
    /// Constant velocity, m/s.
    Velocity([f64; 2]),
    /// Velocity (m/s) interpolated linearly in a table of `(t, [vx, vy])`
    /// with increasing times; constant before the first and after the last.
    Table(Vec<(f64, [f64; 2])>),
}

impl Motion {
    /// Velocity at time `t`, m/s.
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        match self {
            Motion::Fixed => [0.0; 2],
            Motion::Velocity(v) => *v,
            Motion::Table(tab) => {
                let (t0, v0) = tab[0];
                if t <= t0 {
                    return v0;
                }
                for w in tab.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t <= tb {
                        let s = (t - ta) / (tb - ta);
                        return [va[0] + s * (vb[0] - va[0]), va[1] + s * (vb[1] - va[1])];
                    }
                }
                tab[tab.len() - 1].1
            }
        }
    }

    /// Acceleration at time `t` (the slope of the table on the interval
    /// ending at `t`), m/s².
    pub fn acceleration(&self, t: f64) -> [f64; 2] {
        match self {
            Motion::Table(tab) => {
                for w in tab.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t > ta && t <= tb {
                        let d = tb - ta;
                        return [(vb[0] - va[0]) / d, (vb[1] - va[1]) / d];
                    }
                }
                [0.0; 2]
            }
            _ => [0.0; 2],
        }
    }

    /// Displacement from time 0 to time `t`, `∫₀ᵗ v`, m.
    pub fn displacement(&self, t: f64) -> [f64; 2] {
        match self {
            Motion::Fixed => [0.0; 2],
            Motion::Velocity(v) => [v[0] * t, v[1] * t],
            Motion::Table(_) => {
                // Integral of a piecewise-linear function: exact with the
                // trapezoidal rule on the breakpoints inside [0, t].
                let mut knots: Vec<f64> = vec![0.0, t];
                if let Motion::Table(tab) = self {
                    knots.extend(tab.iter().map(|p| p.0));
                }
                let (lo, hi) = (t.min(0.0), t.max(0.0));
                knots.retain(|&k| k >= lo && k <= hi);
                knots.sort_by(f64::total_cmp);
                let mut d = [0.0; 2];
                for w in knots.windows(2) {
                    let (va, vb) = (self.velocity(w[0]), self.velocity(w[1]));
                    let h = w[1] - w[0];
                    d[0] += 0.5 * h * (va[0] + vb[0]);
                    d[1] += 0.5 * h * (va[1] + vb[1]);
                }
                if t < 0.0 {
                    [-d[0], -d[1]]
                } else {
                    d
                }
            }
        }
    }

    fn check(&self) -> Result<()> {
        let finite = |v: &[f64; 2]| v[0].is_finite() && v[1].is_finite();
        match self {
            Motion::Fixed => Ok(()),
            Motion::Velocity(v) if finite(v) => Ok(()),
            Motion::Velocity(v) => Err(Error::invalid(format!(
                "rigid body velocity {v:?} is not finite"
            ))),
            Motion::Table(tab) => {
                if tab.is_empty() {
                    return Err(Error::invalid("rigid body velocity table is empty"));
                }
                for (i, (t, v)) in tab.iter().enumerate() {
                    if !(t.is_finite() && finite(v)) {
                        return Err(Error::invalid(format!(
                            "rigid body velocity table row {i} ({t}, {v:?}) is not finite"
                        )));
                    }
                    if i > 0 && *t <= tab[i - 1].0 {
                        return Err(Error::invalid(format!(
                            "rigid body velocity table: times must increase, row {i} has t = {t} after {}",
                            tab[i - 1].0
                        )));
                    }
                }
                Ok(())
            }
        }
    }
}

#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
struct Segment {
    /// Start point (reference position), m.
    p: [f64; 2],
    /// Unit tangent.
    t: [f64; 2],
    /// Unit normal into the material (left of `t`).
    n: [f64; 2],
    /// Length, m.
    len: f64,
}

/// A rigid boundary: segments, a motion, a friction coefficient.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RigidBody {
    name: String,
    /// Points as given, at time `t_ref`.
    points: Vec<[f64; 2]>,
    closed: bool,
    friction: f64,
    motion: Motion,
    /// Time at which `points` are the body's position (set when added).
    t_ref: f64,
    segments: Vec<Segment>,
    /// Pseudo-normal at the start vertex of each segment (closed: every
    /// vertex; open: the first is the first segment's normal).
    vertex_normal: Vec<[f64; 2]>,
    /// Bounding box of the reference points.
    bbox: [f64; 4],
}

/// Contact force of one step on one rigid body: the impulse the body gave
/// the material over the step, divided by the step's length. The nodes it
/// is summed over are those that received an impulse from the body in the
/// step: the nodes in contact with it at the end of the step (the first
/// half-kick of their contact acceleration and the end-of-step correction)
/// and the nodes released in the step (the first half-kick of their last
/// contact). Each node's impulse is split on its contact frame (the face it
/// touches, or for a released node the face of its last contact), so
/// `force` is exactly the vector sum of the `normal` and `tangential` parts
/// of every node; each node's normal part is ≥ 0 and its tangential part at
/// most `friction` times it, so `normal ≥ 0` and `|tangential| ≤ μ·normal`.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reaction {
    /// Total force exerted by the body on the material, N/m (mean over the
    /// step). The force on the body is its opposite.
    pub force: [f64; 2],
    /// Sum of the nodes' normal parts (≥ 0: pressing), N/m.
    pub normal: f64,
    /// Sum of the nodes' tangential parts (along each contact face's
    /// tangent, the face's direction), N/m.
    pub tangential: f64,
    /// Number of nodes in contact at the end of the step.
    pub contacts: usize,
    /// Number of nodes moved back onto the surface in the step.
    pub pushed: usize,
}

impl Reaction {
    /// Adds the body's impulse on a node of mass `m` over a step of `dt`,
    /// given by its normal and tangential parts `jn`, `jt` (velocity
    /// changes, m/s) on the contact frame `(n, t)`.
    fn add(&mut self, m: f64, jn: f64, jt: f64, dt: f64, n: [f64; 2], t: [f64; 2]) {
        let (fn_, ft) = (m * jn / dt, m * jt / dt);
        self.force[0] += fn_ * n[0] + ft * t[0];
        self.force[1] += fn_ * n[1] + ft * t[1];
        self.normal += fn_;
        self.tangential += ft;
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn tangent_of(n: [f64; 2]) -> [f64; 2] {
    // n is the left normal of t: n = (−t_y, t_x) ⇒ t = (n_y, −n_x).
    [n[1], -n[0]]
}

/// Where a node touches a body.
#[derive(Debug, Clone, Copy)]
struct Hit {
    /// Signed gap (negative: inside), m.
    gap: f64,
    n: [f64; 2],
    t: [f64; 2],
    /// The segment whose face the node touches (`NONE`: a vertex, with the
    /// normal from the vertex to the node).
    seg: u32,
    /// The vertex (index of the segment it starts) within `push` of the
    /// node, if any: the node may touch either face meeting there.
    vertex: Option<usize>,
}

impl RigidBody {
    /// A rigid body named `name` through `points` (m, their position at the
    /// time the body is added to a model), closed or open, with friction
    /// coefficient `friction` (≥ 0; 0: frictionless) and motion `motion`.
    pub fn new(
        name: &str,
        points: Vec<[f64; 2]>,
        closed: bool,
        friction: f64,
        motion: Motion,
    ) -> Result<RigidBody> {
        if !(friction.is_finite() && friction >= 0.0) {
            return Err(Error::invalid(format!(
                "rigid body `{name}`: friction must be a non-negative number, got {friction}"
            )));
        }
        motion
            .check()
            .map_err(|e| Error::invalid(format!("rigid body `{name}`: {e}")))?;
        let need = if closed { 3 } else { 2 };
        if points.len() < need {
            return Err(Error::invalid(format!(
                "rigid body `{name}`: {} needs at least {need} points, got {}",
                if closed {
                    "a closed polygon"
                } else {
                    "an open polyline"
                },
                points.len()
            )));
        }
        if let Some(i) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(Error::invalid(format!(
                "rigid body `{name}`: point {i} {:?} is not finite",
                points[i]
            )));
        }
        let mut pts = points.clone();
        if closed {
            // Clockwise, so that the outside (the material) is on the left.
            let area: f64 = (0..pts.len())
                .map(|i| {
                    let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum();
            if area.abs() < 1e-300 {
                return Err(Error::invalid(format!(
                    "rigid body `{name}`: the closed polygon has zero area"
                )));
            }
            if area > 0.0 {
                pts.reverse();
            }
        }
        let ns = if closed { pts.len() } else { pts.len() - 1 };
        let mut segments = Vec::with_capacity(ns);
        for k in 0..ns {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            let d = sub(b, a);
            let len = dot(d, d).sqrt();
            if len <= 0.0 {
                return Err(Error::invalid(format!(
                    "rigid body `{name}`: points {k} and {} coincide at {a:?}",
                    (k + 1) % pts.len()
                )));
            }
            let t = [d[0] / len, d[1] / len];
            segments.push(Segment {
                p: a,
                t,
                n: [-t[1], t[0]],
                len,
            });
        }
        let vertex_normal = (0..ns)
            .map(|k| {
                let prev = if k > 0 {
                    Some(k - 1)
                } else if closed {
                    Some(ns - 1)
                } else {
                    None
                };
                let n = segments[k].n;
                match prev {
                    Some(p) => {
                        let m = [n[0] + segments[p].n[0], n[1] + segments[p].n[1]];
                        let l = dot(m, m).sqrt();
                        if l > 1e-12 {
                            [m[0] / l, m[1] / l]
                        } else {
                            n
                        }
                    }
                    None => n,
                }
            })
            .collect();
        let mut bbox = [f64::INFINITY, f64::INFINITY, -f64::INFINITY, -f64::INFINITY];
        for p in &pts {
            bbox[0] = bbox[0].min(p[0]);
            bbox[1] = bbox[1].min(p[1]);
            bbox[2] = bbox[2].max(p[0]);
            bbox[3] = bbox[3].max(p[1]);
        }
        Ok(RigidBody {
            name: name.to_string(),
            points,
            closed,
            friction,
            motion,
            t_ref: 0.0,
            segments,
            vertex_normal,
            bbox,
        })
    }

    /// A fixed open polyline.
    pub fn fixed(name: &str, points: Vec<[f64; 2]>, friction: f64) -> Result<RigidBody> {
        RigidBody::new(name, points, false, friction, Motion::Fixed)
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Whether the polyline is closed.
    pub fn closed(&self) -> bool {
        self.closed
    }
    /// Friction coefficient.
    pub fn friction(&self) -> f64 {
        self.friction
    }
    /// Motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }
    /// The points as given (their position when the body was added).
    pub fn reference_points(&self) -> &[[f64; 2]] {
        &self.points
    }
    /// Displacement of the body at time `t` since it was added, m.
    pub fn displacement(&self, t: f64) -> [f64; 2] {
        let (a, b) = (
            self.motion.displacement(t),
            self.motion.displacement(self.t_ref),
        );
        [a[0] - b[0], a[1] - b[1]]
    }
    /// Velocity at time `t`, m/s.
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        self.motion.velocity(t)
    }
    /// The points at time `t`, m.
    pub fn points_at(&self, t: f64) -> Vec<[f64; 2]> {
        let d = self.displacement(t);
        self.points
            .iter()
            .map(|p| [p[0] + d[0], p[1] + d[1]])
            .collect()
    }

    pub(crate) fn set_reference_time(&mut self, t: f64) {
        self.t_ref = t;
    }

    /// How deep `p` (at the reference time) lies inside the closed body: its
    /// distance to the body's boundary, m; `None` outside it, or for an open
    /// polyline.
    pub fn depth_inside(&self, p: [f64; 2]) -> Option<f64> {
        if !self.closed || !self.inside_polygon(p) {
            return None;
        }
        Some(
            self.segments
                .iter()
                .map(|s| {
                    let r = sub(p, s.p);
                    let u = dot(r, s.t).clamp(0.0, s.len);
                    let d = sub(p, [s.p[0] + u * s.t[0], s.p[1] + u * s.t[1]]);
                    dot(d, d).sqrt()
                })
                .fold(f64::INFINITY, f64::min),
        )
    }

    fn inside_polygon(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        for s in &self.segments {
            let a = s.p;
            let b = [s.p[0] + s.len * s.t[0], s.p[1] + s.len * s.t[1]];
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Closest feature of the body to `p` (reference frame).
    fn closest(&self, p: [f64; 2], end_tol: f64, open_depth: f64, vertex_tol: f64) -> Option<Hit> {
        let mut best = (f64::INFINITY, 0usize, 0.0f64);
        for (k, s) in self.segments.iter().enumerate() {
            let r = sub(p, s.p);
            let u = dot(r, s.t).clamp(0.0, s.len);
            let q = [s.p[0] + u * s.t[0], s.p[1] + u * s.t[1]];
            let d = sub(p, q);
            let d2 = dot(d, d);
            // Prefer an interior projection on ties (a vertex is shared).
            let interior = u > 0.0 && u < s.len;
            if d2 < best.0 * (1.0 - 1e-12) || (d2 <= best.0 && interior) {
                best = (d2, k, u);
            }
        }
        let (d2, k, u) = best;
        let s = &self.segments[k];
        let dist = d2.sqrt();
        let last = self.segments.len() - 1;
        if !self.closed {
            // Past a free end: no contact.
            let r = sub(p, s.p);
            if (k == 0 && u <= 0.0 && dot(r, s.t) < -end_tol)
                || (k == last && u >= s.len && dot(r, s.t) > s.len + end_tol)
            {
                return None;
            }
        }
        let interior = u > 0.0 && u < s.len;
        // Vertex: the start of segment k (u = 0) or of segment k+1 (u = len).
        let vertex_n = if u <= 0.0 {
            self.vertex_normal[k]
        } else if k < last {
            self.vertex_normal[k + 1]
        } else if self.closed {
            self.vertex_normal[0]
        } else {
            s.n
        };
        let q = [s.p[0] + u * s.t[0], s.p[1] + u * s.t[1]];
        let side = if self.closed {
            if self.inside_polygon(p) {
                -1.0
            } else {
                1.0
            }
        } else if interior {
            if dot(sub(p, s.p), s.n) < 0.0 {
                -1.0
            } else {
                1.0
            }
        } else if dot(sub(p, q), vertex_n) < 0.0 {
            -1.0
        } else {
            1.0
        };
        let gap = side * dist;
        if !self.closed && gap < -open_depth {
            return None;
        }
        let n = if interior {
            s.n
        } else if dist > 1e-9 * s.len {
            let d = sub(p, q);
            [side * d[0] / dist, side * d[1] / dist]
        } else {
            vertex_n
        };
        // The vertex nearest the closest point, when it is within
        // `vertex_tol` of the node (an interior projection close to an end
        // included): a convex corner whose faces both qualify.
        let ns = self.segments.len();
        let vertex = if u <= 0.5 * s.len {
            (self.closed || k > 0).then_some(k)
        } else {
            (self.closed || k < last).then_some((k + 1) % ns)
        }
        .filter(|&v| {
            let d = sub(p, self.segments[v].p);
            dot(d, d) <= vertex_tol * vertex_tol
        });
        Some(Hit {
            gap,
            n,
            t: tangent_of(n),
            seg: if interior { k as u32 } else { NONE },
            vertex,
        })
    }

    /// The face of segment `k` as seen from `p`: its signed distance to the
    /// segment's line, if `p` projects onto the segment within `ext` of its
    /// ends.
    fn face(&self, k: usize, p: [f64; 2], ext: f64) -> Option<Hit> {
        let s = &self.segments[k];
        let r = sub(p, s.p);
        let u = dot(r, s.t);
        (u >= -ext && u <= s.len + ext).then(|| Hit {
            gap: dot(r, s.n),
            n: s.n,
            t: s.t,
            seg: k as u32,
            vertex: None,
        })
    }

    /// At a vertex (a node within `push` of it), the face the node is in
    /// contact with: of the two faces meeting there, those the node is on
    /// or behind (gap ≤ `tol`) and approaching (`v_rel·n < 0`); the face of
    /// the last step's contact `prev` if it is one of them, else the one
    /// approached fastest. A node resting on the corner of a moving body
    /// (the corner node of a footing or an anchor's top face) is carried by
    /// the face it lies on, not released because it lies on the other
    /// face's line too. `None`: neither face qualifies (keep the closest
    /// feature).
    fn vertex_face(
        &self,
        v: usize,
        p: [f64; 2],
        v_rel: [f64; 2],
        prev: u32,
        tol: f64,
        push: f64,
    ) -> Option<Hit> {
        let ns = self.segments.len();
        let before = if v > 0 { v - 1 } else { ns - 1 };
        let mut best: Option<(f64, Hit)> = None;
        for k in [before, v] {
            let Some(h) = self.face(k, p, push) else {
                continue;
            };
            let vn = dot(v_rel, h.n);
            if h.gap > tol || vn >= 0.0 {
                continue;
            }
            if k as u32 == prev {
                return Some(h);
            }
            if !matches!(best, Some((b, _)) if b <= vn) {
                best = Some((vn, h));
            }
        }
        best.map(|b| b.1)
    }

    /// The first segment the path `p0 → p1` (reference frame) crosses from
    /// the material side to deeper than `push` on the rigid side.
    fn crossing(&self, p0: [f64; 2], p1: [f64; 2], push: f64, tol: f64) -> Option<Hit> {
        let mut best: Option<(f64, Hit)> = None;
        for (k, s) in self.segments.iter().enumerate() {
            let (a, b) = (dot(sub(p0, s.p), s.n), dot(sub(p1, s.p), s.n));
            if !(a >= -push && b < -push) {
                continue;
            }
            let lam = (a / (a - b)).clamp(0.0, 1.0);
            let c = [p0[0] + lam * (p1[0] - p0[0]), p0[1] + lam * (p1[1] - p0[1])];
            let u = dot(sub(c, s.p), s.t);
            if u < -tol || u > s.len + tol {
                continue;
            }
            if !matches!(best, Some((l, _)) if l <= lam) {
                best = Some((
                    lam,
                    Hit {
                        gap: b,
                        n: s.n,
                        t: s.t,
                        seg: k as u32,
                        vertex: None,
                    },
                ));
            }
        }
        best.map(|b| b.1)
    }
}

/// The rigid bodies of a model and the contact state of its nodes.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct RigidBodies {
    bodies: Vec<RigidBody>,
    /// Contact acceleration of each node left by the last committed step.
    a_c: Vec<[f64; 2]>,
    /// Body of `a_c` (`u32::MAX`: none).
    a_c_body: Vec<u32>,
    /// Segment of that body whose face the node touched (`u32::MAX`: a
    /// vertex or none).
    a_c_seg: Vec<u32>,
    /// Unit normal of that contact (the frame its reaction is split on when
    /// the node is released).
    a_c_n: Vec<[f64; 2]>,
    /// That contact's acceleration before it was restricted to the node's
    /// free degrees of freedom: the push of the body, which a support takes
    /// in part at a prescribed degree of freedom.
    a_c_full: Vec<[f64; 2]>,
    reactions: Vec<Reaction>,
    next_a_c: Vec<[f64; 2]>,
    next_a_c_body: Vec<u32>,
    next_a_c_seg: Vec<u32>,
    next_a_c_n: Vec<[f64; 2]>,
    next_a_c_full: Vec<[f64; 2]>,
    next_reactions: Vec<Reaction>,
    /// Contact impulse of each body on the material since it was added.
    impulses: Vec<[f64; 2]>,
    next_impulses: Vec<[f64; 2]>,
    /// While set, every body stays where it is at this time (settling).
    frozen_at: Option<f64>,
}

const NONE: u32 = u32::MAX;

/// Nodal arrays of a step the contact reads and corrects.
pub(crate) struct StepNodes<'a> {
    /// Positions at the start of the step.
    pub x_start: &'a [[f64; 2]],
    /// Positions at the end of the step (corrected for deep penetration).
    pub x: &'a mut [[f64; 2]],
    /// Displacements at the end of the step.
    pub u: &'a mut [[f64; 2]],
    /// Velocities at the end of the step (corrected).
    pub v: &'a mut [[f64; 2]],
    /// Accelerations at the end of the step (corrected).
    pub a: &'a mut [[f64; 2]],
    pub mass: &'a [f64],
    pub prescribed: &'a [[bool; 2]],
}

impl RigidBodies {
    /// Adds `body`, whose points are its position at time `time`. Returns
    /// its index.
    pub fn add(&mut self, mut body: RigidBody, time: f64) -> Result<usize> {
        if self.bodies.iter().any(|b| b.name == body.name) {
            return Err(Error::invalid(format!(
                "rigid body `{}` is defined twice",
                body.name
            )));
        }
        body.set_reference_time(time);
        self.bodies.push(body);
        self.reactions.push(Reaction::default());
        self.next_reactions.push(Reaction::default());
        self.impulses.push([0.0; 2]);
        self.next_impulses.push([0.0; 2]);
        Ok(self.bodies.len() - 1)
    }

    /// Takes back the last [`RigidBodies::add`] (a body the model refused
    /// after adding it).
    pub(crate) fn remove_last(&mut self) {
        self.bodies.pop();
        self.reactions.pop();
        self.next_reactions.pop();
        self.impulses.pop();
        self.next_impulses.pop();
    }

    /// The bodies.
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }

    /// Reactions of the last committed step, one per body.
    pub fn reactions(&self) -> &[Reaction] {
        &self.reactions
    }

    /// Total contact impulse of each body on the material since it was
    /// added, N·s/m (`∫ force dt` of [`Reaction::force`]); the difference of
    /// two values divided by the time between them is the mean reaction.
    pub fn impulses(&self) -> &[[f64; 2]] {
        &self.impulses
    }

    /// Index of the body named `name`.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| {
                Error::invalid(format!(
                    "no rigid body named `{name}`; rigid bodies: [{}]",
                    self.bodies
                        .iter()
                        .map(|b| b.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    }

    /// Whether there is no body.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Contact correction of the step from `t0` to `t0 + dt` (the bodies are
    /// at their `t0 + dt` positions). Writes only `nodes` and the pending
    /// state; [`RigidBodies::commit`] makes it current.
    pub(crate) fn correct(&mut self, t0: f64, dt: f64, spacing: f64, nodes: StepNodes<'_>) {
        if self.bodies.is_empty() {
            return;
        }
        let n = nodes.x.len();
        self.a_c.resize(n, [0.0; 2]);
        self.a_c_body.resize(n, NONE);
        self.a_c_seg.resize(n, NONE);
        self.a_c_n.resize(n, [0.0; 2]);
        self.a_c_full.resize(n, [0.0; 2]);
        self.next_a_c.clear();
        self.next_a_c.resize(n, [0.0; 2]);
        self.next_a_c_body.clear();
        self.next_a_c_body.resize(n, NONE);
        self.next_a_c_seg.clear();
        self.next_a_c_seg.resize(n, NONE);
        self.next_a_c_n.clear();
        self.next_a_c_n.resize(n, [0.0; 2]);
        self.next_a_c_full.clear();
        self.next_a_c_full.resize(n, [0.0; 2]);
        let t1 = t0 + dt;
        let tol = GAP_TOLERANCE * spacing;
        let push = PUSH_DEPTH * spacing;
        let open_depth = OPEN_DEPTH * spacing;
        let StepNodes {
            x_start,
            x,
            u,
            v,
            a,
            mass,
            prescribed,
        } = nodes;
        for (bi, body) in self.bodies.iter().enumerate() {
            let (d0, d1, vb, ab) = match self.frozen_at {
                Some(tf) => {
                    let d = body.displacement(tf);
                    (d, d, [0.0; 2], [0.0; 2])
                }
                None => (
                    body.displacement(t0),
                    body.displacement(t1),
                    body.velocity(t1),
                    body.motion.acceleration(t1),
                ),
            };
            let mu = body.friction;
            let margin = open_depth + tol + push;
            let bb = [
                body.bbox[0] - margin,
                body.bbox[1] - margin,
                body.bbox[2] + margin,
                body.bbox[3] + margin,
            ];
            let mut r = Reaction::default();
            for j in 0..n {
                let free = [!prescribed[j][0], !prescribed[j][1]];
                // Contact impulse of the first half-kick from this body.
                let c = if self.a_c_body[j] == bi as u32 {
                    [0.5 * dt * self.a_c[j][0], 0.5 * dt * self.a_c[j][1]]
                } else {
                    [0.0; 2]
                };
                let m = mass[j];
                let p1 = sub(x[j], d1);
                let p0 = sub(x_start[j], d0);
                let outside_box = (p0[0].max(p1[0]) < bb[0])
                    || (p0[0].min(p1[0]) > bb[2])
                    || (p0[1].max(p1[1]) < bb[1])
                    || (p0[1].min(p1[1]) > bb[3]);
                let vr = sub(v[j], vb);
                let hit = if outside_box || !(free[0] || free[1]) {
                    None
                } else {
                    body.crossing(p0, p1, push, tol).or_else(|| {
                        let h = body.closest(p1, tol, open_depth, push)?;
                        let prev = if self.a_c_body[j] == bi as u32 {
                            self.a_c_seg[j]
                        } else {
                            NONE
                        };
                        Some(
                            h.vertex
                                .and_then(|k| body.vertex_face(k, p1, vr, prev, tol, push))
                                .unwrap_or(h),
                        )
                    })
                };
                if let Some(h) = hit.filter(|h| h.gap <= tol) {
                    if h.gap < -push {
                        let dx = [-h.gap * h.n[0], -h.gap * h.n[1]];
                        for d in 0..2 {
                            if free[d] {
                                x[j][d] += dx[d];
                                u[j][d] += dx[d];
                            }
                        }
                        r.pushed += 1;
                    }
                    // A first half-kick of the last contact that points
                    // into this face (the node changed faces) would be a
                    // pull: it is undone for a node in contact, so that its
                    // normal impulse over the step is never negative.
                    let c_in = dot(c, h.n).min(0.0);
                    let vn = dot(vr, h.n) - c_in;
                    if vn < 0.0 {
                        let (cn, ct) = (dot(c, h.n).max(0.0), dot(c, h.t));
                        let vt = dot(vr, h.t);
                        let dvn = -vn;
                        let jn = cn + dvn;
                        let jt_stick = ct - vt;
                        let jt = if jt_stick.abs() <= mu * jn {
                            jt_stick
                        } else {
                            mu * jn * jt_stick.signum()
                        };
                        let dvt = jt - ct;
                        let dvn_total = dvn - c_in;
                        let dv = [
                            dvn_total * h.n[0] + dvt * h.t[0],
                            dvn_total * h.n[1] + dvt * h.t[1],
                        ];
                        // Contact acceleration for the next step.
                        let arn = dot(sub(a[j], ab), h.n);
                        let acn = (-arn).max(0.0);
                        let act = (jt / dt).clamp(-mu * acn, mu * acn);
                        let ac = [acn * h.n[0] + act * h.t[0], acn * h.n[1] + act * h.t[1]];
                        for d in 0..2 {
                            if free[d] {
                                v[j][d] += dv[d];
                                a[j][d] += ac[d];
                                self.next_a_c[j][d] = ac[d];
                            }
                        }
                        self.next_a_c_body[j] = bi as u32;
                        self.next_a_c_seg[j] = h.seg;
                        self.next_a_c_n[j] = h.n;
                        self.next_a_c_full[j] = ac;
                        r.contacts += 1;
                        // The body's impulse on the node: what was applied
                        // at its free degrees of freedom, and at a
                        // prescribed one what its support took.
                        r.add(m, jn, jt, dt, h.n, h.t);
                        continue;
                    }
                }
                if self.a_c_body[j] == bi as u32 {
                    // Released this step: the first half-kick of its last
                    // contact still pushed, along that contact's frame.
                    let (n_prev, full) = (self.a_c_n[j], self.a_c_full[j]);
                    let t_prev = tangent_of(n_prev);
                    let half = [0.5 * dt * full[0], 0.5 * dt * full[1]];
                    r.add(m, dot(half, n_prev), dot(half, t_prev), dt, n_prev, t_prev);
                }
            }
            self.next_reactions[bi] = r;
            self.next_impulses[bi] = [
                self.impulses[bi][0] + r.force[0] * dt,
                self.impulses[bi][1] + r.force[1] * dt,
            ];
        }
    }

    /// Adds the contact accelerations of the last committed step to `a`
    /// (after the accelerations were recomputed from the forces alone).
    pub(crate) fn restore_accelerations(&self, a: &mut [[f64; 2]], prescribed: &[[bool; 2]]) {
        for ((a, c), p) in a.iter_mut().zip(&self.a_c).zip(prescribed) {
            for d in 0..2 {
                if !p[d] {
                    a[d] += c[d];
                }
            }
        }
    }

    /// Holds every body where it is at time `t` (`Some`), or lets them move
    /// again (`None`), e.g. while a model settles before its run.
    pub(crate) fn freeze(&mut self, t: Option<f64>) {
        self.frozen_at = t;
    }

    /// Sets the accumulated contact impulses to zero (the pending ones are
    /// recomputed from these by the next correction).
    pub(crate) fn reset_impulses(&mut self) {
        self.impulses.iter_mut().for_each(|i| *i = [0.0; 2]);
    }

    /// The first body whose pending reaction (of the step being computed)
    /// is not finite.
    pub(crate) fn non_finite_reaction(&self) -> Option<usize> {
        self.next_reactions.iter().position(|r| {
            !(r.force[0].is_finite()
                && r.force[1].is_finite()
                && r.normal.is_finite()
                && r.tangential.is_finite())
        })
    }

    /// Renumbers the nodes' contact state after node insertion and removal:
    /// new node `k` takes the state of old node `from[k]`, or none (a new
    /// node: not in contact until the next step's correction finds it).
    pub(crate) fn remap_nodes(&mut self, from: &[Option<usize>]) {
        fn remap<T: Copy>(v: &mut Vec<T>, from: &[Option<usize>], none: T) {
            if v.is_empty() {
                return;
            }
            *v = from
                .iter()
                .map(|f| f.and_then(|j| v.get(j).copied()).unwrap_or(none))
                .collect();
        }
        remap(&mut self.a_c, from, [0.0; 2]);
        remap(&mut self.a_c_body, from, NONE);
        remap(&mut self.a_c_seg, from, NONE);
        remap(&mut self.a_c_n, from, [0.0; 2]);
        remap(&mut self.a_c_full, from, [0.0; 2]);
    }

    /// Makes the state of the last [`RigidBodies::correct`] current.
    pub(crate) fn commit(&mut self) {
        if self.bodies.is_empty() {
            return;
        }
        std::mem::swap(&mut self.a_c, &mut self.next_a_c);
        std::mem::swap(&mut self.a_c_body, &mut self.next_a_c_body);
        std::mem::swap(&mut self.a_c_seg, &mut self.next_a_c_seg);
        std::mem::swap(&mut self.a_c_n, &mut self.next_a_c_n);
        std::mem::swap(&mut self.a_c_full, &mut self.next_a_c_full);
        std::mem::swap(&mut self.reactions, &mut self.next_reactions);
        std::mem::swap(&mut self.impulses, &mut self.next_impulses);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_motion_integrates_exactly() {
        let m = Motion::Table(vec![
            (0.0, [0.0, 0.0]),
            (1.0, [0.0, 2.0]),
            (3.0, [0.0, 2.0]),
        ]);
        assert_eq!(m.velocity(0.5), [0.0, 1.0]);
        let d = m.displacement(2.0);
        assert!((d[1] - 3.0).abs() < 1e-12, "{d:?}");
        let d = m.displacement(5.0);
        assert!((d[1] - 9.0).abs() < 1e-12, "{d:?}");
        assert_eq!(m.acceleration(0.5), [0.0, 2.0]);
    }

    #[test]
    fn closed_polygon_normals_point_out() {
        // Counter-clockwise square: reversed internally.
        let b = RigidBody::new(
            "sq",
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            true,
            0.0,
            Motion::Fixed,
        )
        .unwrap();
        let h = b.closest([0.5, 0.9], 1e-6, 1.0, 0.0).unwrap();
        assert!(
            (h.gap + 0.1).abs() < 1e-12 && (h.n[1] - 1.0).abs() < 1e-12,
            "{h:?}"
        );
        let h = b.closest([0.5, -0.2], 1e-6, 1.0, 0.0).unwrap();
        assert!(
            (h.gap - 0.2).abs() < 1e-12 && (h.n[1] + 1.0).abs() < 1e-12,
            "{h:?}"
        );
        // Outside a corner: normal along the diagonal, positive gap.
        let h = b.closest([1.1, 1.1], 1e-6, 1.0, 0.0).unwrap();
        let s = 0.5f64.sqrt();
        assert!(
            (h.n[0] - s).abs() < 1e-12 && (h.n[1] - s).abs() < 1e-12,
            "{h:?}"
        );
        assert!(h.gap > 0.0);
    }

    #[test]
    fn open_polyline_has_free_ends() {
        let b = RigidBody::fixed("floor", vec![[0.0, 0.0], [1.0, 0.0]], 0.3).unwrap();
        assert!(b.closest([1.5, -0.01], 1e-6, 1.0, 0.0).is_none());
        let h = b.closest([0.5, -0.01], 1e-6, 1.0, 0.0).unwrap();
        assert!((h.gap + 0.01).abs() < 1e-12);
        assert!(b.closest([0.5, -2.0], 1e-6, 1.0, 0.0).is_none());
    }

    #[test]
    fn corner_node_is_carried_by_the_face_it_approaches() {
        let b = RigidBody::new(
            "anchor",
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.2], [0.0, 0.2]],
            true,
            0.3,
            Motion::Fixed,
        )
        .unwrap();
        let (tol, push) = (1e-8, 1e-3);
        // Just below the top-right corner, on the side face's line (the body
        // moved up by 1e-6 m under a node that sat on the corner).
        let p = [1.0, 0.2 - 1e-6];
        let h = b.closest(p, tol, 1.0, push).unwrap();
        assert!(h.n[0] > 0.99 && h.gap.abs() < 1e-12, "closest: side {h:?}");
        let v = h.vertex.expect("near a vertex");
        // Relative motion into the top face: carried by the top face.
        let f = b.vertex_face(v, p, [0.0, -1.0], NONE, tol, push).unwrap();
        assert!(
            (f.n[1] - 1.0).abs() < 1e-12 && (f.gap + 1e-6).abs() < 1e-12,
            "{f:?}"
        );
        let top = f.seg;
        // Moving away from both faces: neither.
        assert!(b.vertex_face(v, p, [1.0, 0.5], NONE, tol, push).is_none());
        // Approaching both: the face of the last step's contact is kept,
        // else the one approached faster.
        let faster = b.vertex_face(v, p, [-1.0, -0.1], NONE, tol, push).unwrap();
        assert!(faster.n[0] > 0.99, "{faster:?}");
        let kept = b.vertex_face(v, p, [-1.0, -0.1], top, tol, push).unwrap();
        assert_eq!(kept.seg, top);
        // Slid off the top face's end by more than push: no longer on it.
        let off = [1.0 + 2e-3, 0.2 - 1e-6];
        assert!(b.closest(off, tol, 1.0, push).unwrap().vertex.is_none());
        // Far from the corners: no vertex.
        assert!(b
            .closest([0.5, 0.3], tol, 1.0, push)
            .unwrap()
            .vertex
            .is_none());
    }

    #[test]
    fn crossing_a_thin_body_is_found() {
        let b = RigidBody::new(
            "plate",
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.01], [0.0, 0.01]],
            true,
            0.0,
            Motion::Fixed,
        )
        .unwrap();
        // Passed right through from above: the top face is hit.
        let h = b.crossing([0.5, 0.05], [0.5, -0.05], 1e-4, 1e-6).unwrap();
        assert!(
            (h.n[1] - 1.0).abs() < 1e-12 && (h.gap + 0.06).abs() < 1e-12,
            "{h:?}"
        );
        // The end point alone would see the bottom face with a positive gap.
        assert!(b.closest([0.5, -0.05], 1e-6, 1.0, 0.0).unwrap().gap > 0.0);
    }
}
