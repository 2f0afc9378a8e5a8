//! Re-meshing moved nodes by repairing the previous Delaunay triangulation
//! with edge flips instead of triangulating from scratch.
//!
//! Between two steps the nodes move by a fraction of their spacing, so
//! nearly every triangle of the previous Delaunay triangulation is still
//! Delaunay. [`Kinetic`] keeps a Delaunay triangulation of the nodes and four
//! far "frame" points (the corners of a box around the nodes, so that the
//! convex hull is the frame's and never changes). At new positions, provided
//! no triangle is inverted and every node is still well inside the frame, it
//! flips every edge that is not locally Delaunay (Lawson's algorithm: it
//! ends with every edge locally Delaunay, which makes the triangulation
//! Delaunay), but for the edges the hysteresis keeps. Otherwise the caller
//! triangulates from scratch with spade.
//!
//! The tolerance is the diagonal hysteresis of [`super::Mesh::rebuild_from`]:
//! a quad within `tolerance` of cocircular (its two angles opposite the
//! diagonal sum to at most `π + tolerance`) keeps its diagonal, as the spade
//! rebuild with hysteresis does.
//!
//! # Exact predicates
//! Every decision that is not the hysteresis's rests on the adaptive exact
//! predicates of the `robust` crate (Shewchuk's, the ones spade uses): a
//! triangle is inverted or degenerate when `orient2d ≤ 0`, a flip is made
//! only when both new triangles have `orient2d > 0`, and an edge is flipped
//! when the opposite vertex is strictly inside the circumcircle
//! (`incircle > 0`) and the hysteresis does not keep it. So the repair gives
//! a valid triangulation (every triangle strictly counter-clockwise) that is
//! exactly Delaunay up to the quads the hysteresis keeps, whatever the
//! rounding: for exactly cocircular quads (`incircle = 0`, a regular lattice)
//! no diagonal is flipped, and nearly coincident or collinear nodes are
//! decided as spade decides them (the same predicates). The hysteresis
//! compares floating-point angles, accurate to about `2e-15` rad: a
//! tolerance below [`HYSTERESIS_RESOLUTION`] cannot be resolved and counts
//! as zero (exact Delaunay), also in [`Kinetic::keep_previous`].
//!
//! The triangles among nodes only are those of spade's Delaunay
//! triangulation of the nodes, but for the hull triangles whose circumcircle
//! reaches a frame point. The frame keeps a distance of at least `3 α h` to
//! every node, so no triangle the alpha filter keeps (circumradius below
//! `α h`) is among those: the kept triangles are spade's.
//! `tests/mesh_repair.rs` checks that at every step of moving clouds,
//! `tests/mesh_degenerate.rs` (against spade) and `tests/mesh_cgal.rs`
//! (against CGAL) on moving near-degenerate clouds, and the tests below on
//! the whole triangulation, frame included, with a tolerance of zero.

use rayon::prelude::*;

use super::triangulation::{incircle, orient};

/// No neighbour (an edge of the frame).
pub(crate) const NONE: u32 = u32::MAX;

/// Smallest hysteresis tolerance (rad) that is applied: the floating-point
/// angle sum of [`Kinetic::margin`] is accurate to about `20 ε ≈ 2e-15` rad,
/// so a smaller tolerance would decide on rounding; it counts as zero.
pub(crate) const HYSTERESIS_RESOLUTION: f64 = 1e-12;

/// [`Kinetic::repair`]'s marks of a triangle: bit `k` (of `START`), its
/// edge opposite vertex `k` starts on the stack; bit `3 + k` (of `FLIP`),
/// that edge was to be flipped before any flip; `DIRTY`, a flip changed the
/// triangle.
const START: u8 = 1;
const FLIP: u8 = 8;
const DIRTY: u8 = 64;

/// Source of [`Kinetic::version`] values.
static NEXT_VERSION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

fn fresh_version() -> u64 {
    NEXT_VERSION.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Neighbours of counter-clockwise triangles: `nbr[t][k]` is the triangle
/// across the edge of `t` opposite its vertex `k`, or [`NONE`] on the hull.
/// Fails (`None`) when an edge is shared by more than two triangles.
fn neighbours(
    tris: &[[u32; 3]],
    nbr: &mut Vec<[u32; 3]>,
    edges: &mut Vec<(u64, u32)>,
) -> Option<()> {
    edges.clear();
    for (t, v) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (v[(k + 1) % 3], v[(k + 2) % 3]);
            let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
            edges.push((key, (t as u32) * 3 + k as u32));
        }
    }
    edges.sort_unstable();
    nbr.clear();
    nbr.resize(tris.len(), [NONE; 3]);
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 {
            j += 1;
        }
        match j - i {
            1 => {}
            2 => {
                let (p, q) = (edges[i].1, edges[i + 1].1);
                nbr[(p / 3) as usize][(p % 3) as usize] = q / 3;
                nbr[(q / 3) as usize][(q % 3) as usize] = p / 3;
            }
            _ => return None,
        }
        i = j;
    }
    Some(())
}

/// A Delaunay triangulation of the nodes and a frame of four far points,
/// with triangle neighbours, kept from one rebuild to the next.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub(crate) struct Kinetic {
    /// Triangles, counter-clockwise; vertices `n..n + 4` are the frame.
    pub tris: Vec<[u32; 3]>,
    /// `nbr[t][k]`: the triangle across the edge opposite vertex `k`.
    pub nbr: Vec<[u32; 3]>,
    /// Number of nodes.
    pub n: usize,
    /// The frame's corners.
    pub frame: [[f64; 2]; 4],
    /// Box the nodes must stay in: `[x_min, y_min, x_max, y_max]`.
    pub inner: [f64; 4],
    /// Identity of the triangles and neighbours: equal for two `Kinetic`s
    /// only when one is a copy of the other, or a repair of it without a
    /// flip; fresh (never seen before in this process) for every other
    /// change; 0 (unknown: deserialised, or after a failed repair) matches
    /// nothing.
    #[serde(skip)]
    version: u64,
    #[serde(skip)]
    stack: Vec<(u32, u8)>,
    #[serde(skip)]
    marks: Vec<u8>,
}

/// Bounding box `[x_min, y_min, x_max, y_max]` of `x`.
pub(crate) fn bbox(x: &[[f64; 2]]) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in x {
        b[0] = b[0].min(p[0]);
        b[1] = b[1].min(p[1]);
        b[2] = b[2].max(p[0]);
        b[3] = b[3].max(p[1]);
    }
    b
}

impl Kinetic {
    /// The frame for nodes in the box `b`: its corners `margin` beyond `b`,
    /// and the box the nodes must stay in (`clearance` inside the frame).
    pub fn frame_for(b: [f64; 4], margin: f64, clearance: f64) -> ([[f64; 2]; 4], [f64; 4]) {
        let (x0, y0, x1, y1) = (b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin);
        (
            [[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
            [
                x0 + clearance,
                y0 + clearance,
                x1 - clearance,
                y1 - clearance,
            ],
        )
    }

    /// Position of vertex `i` (a node or a frame corner).
    fn pos(&self, x: &[[f64; 2]], i: u32) -> [f64; 2] {
        let i = i as usize;
        if i < self.n {
            x[i]
        } else {
            self.frame[i - self.n]
        }
    }

    /// Whether the triangles and neighbours refer to the `n` nodes and four
    /// frame vertices and to existing triangles only.
    pub fn is_consistent(&self, n: usize) -> bool {
        let nt = self.tris.len();
        self.n == n
            && self.nbr.len() == nt
            && self.tris.iter().flatten().all(|&v| (v as usize) < n + 4)
            && self
                .nbr
                .iter()
                .flatten()
                .all(|&t| t == u32::MAX || (t as usize) < nt)
    }

    /// Makes this a copy of `other`'s triangulation, reusing the buffers
    /// (the derived `clone_from` would allocate anew at every rebuild).
    /// Nothing is copied when this is already a copy of `other` (the same
    /// [`Kinetic::version`]), as a solver's spare mesh is on most steps.
    pub fn copy_from(&mut self, other: &Kinetic) {
        if self.version == 0 || self.version != other.version {
            self.tris.clone_from(&other.tris);
            self.nbr.clone_from(&other.nbr);
            self.version = other.version;
        }
        self.n = other.n;
        self.frame = other.frame;
        self.inner = other.inner;
    }

    /// The identity of the triangles and neighbours (see the field).
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Forgets the identity of the triangles: to be called before `tris`
    /// is written other than by the methods here.
    pub fn invalidate(&mut self) {
        self.version = 0;
    }

    /// Sets the neighbours of `tris` (false: not a triangulation). The edge
    /// list it sorts (16 bytes per edge) is freed again: this runs only
    /// after a triangulation from scratch.
    pub fn link(&mut self) -> bool {
        let mut edges = Vec::new();
        let ok = neighbours(&self.tris, &mut self.nbr, &mut edges).is_some();
        self.version = if ok { fresh_version() } else { 0 };
        ok
    }

    /// The triangles among nodes only, into `out`.
    pub fn node_triangles(&self, out: &mut Vec<[u32; 3]>) {
        let n = self.n as u32;
        out.clear();
        out.extend(self.tris.iter().filter(|t| t.iter().all(|&v| v < n)));
    }

    /// The vertex of triangle `u` that is not `a` or `b`, and its index.
    fn apex(&self, u: usize, a: u32, b: u32) -> Option<(usize, u32)> {
        (0..3)
            .find(|&i| self.tris[u][i] != a && self.tris[u][i] != b)
            .map(|i| (i, self.tris[u][i]))
    }

    /// `sin(α + β)` and `cos(α + β)` times the four edge lengths, for the
    /// edge of `t` opposite vertex `k`: `α` and `β` the angles opposite that
    /// edge in `t` and in its neighbour. The sine is negative when
    /// `α + β > π` (α, β in (0, π)). Also returns the four lengths'
    /// product, the neighbour and its apex index.
    fn margin(&self, x: &[[f64; 2]], t: usize, k: usize) -> Option<(f64, f64, f64, usize, usize)> {
        let u = self.nbr[t][k];
        if u == NONE {
            return None;
        }
        let u = u as usize;
        let (c, a, b) = (
            self.tris[t][k],
            self.tris[t][(k + 1) % 3],
            self.tris[t][(k + 2) % 3],
        );
        let (ku, d) = self.apex(u, a, b)?;
        let (pa, pb, pc, pd) = (
            self.pos(x, a),
            self.pos(x, b),
            self.pos(x, c),
            self.pos(x, d),
        );
        let ca = [pa[0] - pc[0], pa[1] - pc[1]];
        let cb = [pb[0] - pc[0], pb[1] - pc[1]];
        let da = [pa[0] - pd[0], pa[1] - pd[1]];
        let db = [pb[0] - pd[0], pb[1] - pd[1]];
        let sin_c = ca[0] * cb[1] - ca[1] * cb[0];
        let cos_c = ca[0] * cb[0] + ca[1] * cb[1];
        let sin_d = db[0] * da[1] - db[1] * da[0];
        let cos_d = db[0] * da[0] + db[1] * da[1];
        let norm = (ca[0] * ca[0] + ca[1] * ca[1]).sqrt()
            * (cb[0] * cb[0] + cb[1] * cb[1]).sqrt()
            * (da[0] * da[0] + da[1] * da[1]).sqrt()
            * (db[0] * db[0] + db[1] * db[1]).sqrt();
        let sin_sum = sin_c * cos_d + cos_c * sin_d;
        let cos_sum = cos_c * cos_d - sin_c * sin_d;
        Some((sin_sum, cos_sum, norm, u, ku))
    }

    /// Exact in-circle test of the edge of `t` opposite vertex `k`: positive
    /// when the apex of the neighbour across it lies strictly inside the
    /// circumcircle of `t` (the edge is not locally Delaunay), zero when the
    /// four points are cocircular. Also returns the neighbour and its apex
    /// index; `None` on the frame's edges.
    fn in_circle(&self, x: &[[f64; 2]], t: usize, k: usize) -> Option<(f64, usize, usize)> {
        let u = self.nbr[t][k];
        if u == NONE {
            return None;
        }
        let u = u as usize;
        let (c, a, b) = (
            self.tris[t][k],
            self.tris[t][(k + 1) % 3],
            self.tris[t][(k + 2) % 3],
        );
        let (ku, d) = self.apex(u, a, b)?;
        let s = incircle(
            self.pos(x, c),
            self.pos(x, a),
            self.pos(x, b),
            self.pos(x, d),
        );
        Some((s, u, ku))
    }

    /// Whether the edge of `t` opposite vertex `k` is to be flipped, and
    /// then the neighbour across it and its apex index: when it is not
    /// locally Delaunay by the exact in-circle test, unless the hysteresis
    /// keeps it (`sin_tol = sin(tolerance)`, `None` without): its quad's two
    /// angles opposite the edge sum to at most `π + tolerance`, in floating
    /// point, and to more than `π / 2` (cosine negative) so that a sum near
    /// `2π`, whose sine is as small, is not taken for one near `π`. The
    /// exact test comes first: its floating-point filter settles nearly
    /// every edge at less cost than the angle sums (four square roots).
    fn to_flip(
        &self,
        x: &[[f64; 2]],
        t: usize,
        k: usize,
        sin_tol: Option<f64>,
    ) -> Option<(usize, usize)> {
        let (ic, u, ku) = self.in_circle(x, t, k)?;
        if ic <= 0.0 {
            return None;
        }
        if let Some(sin_tol) = sin_tol {
            let (s, c, norm, _, _) = self.margin(x, t, k)?;
            if s >= -sin_tol * norm && c < 0.0 {
                return None;
            }
        }
        Some((u, ku))
    }

    /// Flips the edge of `t` opposite vertex `k` (shared with `u`, whose
    /// apex is at index `ku`) when both new triangles are counter-clockwise
    /// (exact orientation).
    fn flip(&mut self, x: &[[f64; 2]], t: usize, k: usize, u: usize, ku: usize) -> bool {
        // t = (c, a, b), u = (d, b, a) → t' = (c, a, d), u' = (d, b, c).
        let (c, a, b) = (
            self.tris[t][k],
            self.tris[t][(k + 1) % 3],
            self.tris[t][(k + 2) % 3],
        );
        let d = self.tris[u][ku];
        if orient(self.pos(x, c), self.pos(x, a), self.pos(x, d)) <= 0.0
            || orient(self.pos(x, d), self.pos(x, b), self.pos(x, c)) <= 0.0
        {
            return false;
        }
        let (Some(ia), Some(ib)) = (
            (0..3).find(|&i| self.tris[u][i] == a),
            (0..3).find(|&i| self.tris[u][i] == b),
        ) else {
            return false;
        };
        let n_ca = self.nbr[t][(k + 2) % 3];
        let n_bc = self.nbr[t][(k + 1) % 3];
        let n_ad = self.nbr[u][ib];
        let n_db = self.nbr[u][ia];
        self.tris[t] = [c, a, d];
        self.tris[u] = [d, b, c];
        self.nbr[t] = [n_ad, u as u32, n_ca];
        self.nbr[u] = [n_bc, t as u32, n_db];
        // n_ad moved from u to t, n_bc from t to u.
        for (w, from, to) in [(n_ad, u, t), (n_bc, t, u)] {
            if w != NONE {
                for slot in self.nbr[w as usize].iter_mut() {
                    if *slot == from as u32 {
                        *slot = to as u32;
                    }
                }
            }
        }
        true
    }

    /// Hysteresis after a triangulation from scratch: an edge whose quad is
    /// within `tolerance` of cocircular is flipped to the other diagonal when
    /// the previous mesh had that one and not this one (`had_edge`, nodes
    /// only). Returns the number of flips (none when `tolerance` is below
    /// [`HYSTERESIS_RESOLUTION`]).
    pub fn keep_previous(
        &mut self,
        x: &[[f64; 2]],
        tolerance: f64,
        had_edge: &dyn Fn(u32, u32) -> bool,
    ) -> usize {
        if tolerance < HYSTERESIS_RESOLUTION {
            return 0;
        }
        let n = self.n as u32;
        let sin_tol = tolerance.sin();
        let mut flips = 0;
        for t in 0..self.tris.len() {
            for k in 0..3 {
                let Some((s, c, norm, u, ku)) = self.margin(x, t, k) else {
                    continue;
                };
                // Within `tolerance` of cocircular: α + β near π (not near
                // 0, where the sine is small too).
                if u < t || s.abs() >= sin_tol * norm || c >= 0.0 {
                    continue;
                }
                let (a, b) = (self.tris[t][(k + 1) % 3], self.tris[t][(k + 2) % 3]);
                let (c, d) = (self.tris[t][k], self.tris[u][ku]);
                if a >= n || b >= n || c >= n || d >= n || had_edge(a, b) || !had_edge(c, d) {
                    continue;
                }
                if self.flip(x, t, k, u, ku) {
                    flips += 1;
                }
            }
        }
        if flips > 0 {
            self.version = fresh_version();
        }
        flips
    }

    /// Repairs the triangulation for the node positions `x`. Returns the
    /// number of flips, or `None` when it cannot (a triangle inverted or
    /// degenerate, a node too close to the frame, too many flips; the
    /// triangulation is then unspecified).
    ///
    /// Lawson's algorithm with a stack that starts with every interior edge
    /// (each once, from the triangle of lower index, in triangle order) and
    /// receives the four outer edges of every flip. Which of the starting
    /// edges are to be flipped as the triangulation stands is decided first,
    /// for all of them in parallel (with the orientation check); the stack
    /// is then worked through in its order, and a starting edge is looked at
    /// again only when it was to be flipped or one of its two triangles has
    /// been changed by a flip since (the decision depends on nothing else):
    /// the same flips in the same order as checking every entry, and no
    /// serial pass over the edges when none is to be flipped.
    pub fn repair(&mut self, x: &[[f64; 2]], tolerance: f64) -> Option<usize> {
        if x.len() != self.n {
            return None;
        }
        let version = self.version;
        self.version = 0;
        let b = bbox(x);
        let r = self.inner;
        if !(b[0] >= r[0] && b[1] >= r[1] && b[2] <= r[2] && b[3] <= r[3]) {
            return None;
        }
        // Below the resolution of the angle test: no hysteresis.
        let sin_tol = (tolerance >= HYSTERESIS_RESOLUTION).then(|| tolerance.sin());
        let nt = self.tris.len();
        let mut marks = std::mem::take(&mut self.marks);
        marks.clear();
        marks.resize(nt, 0);
        let this = &*self;
        // Per triangle: bit k, its edge opposite vertex k starts on the
        // stack; bit 3 + k, that edge is to be flipped now. `None`: a
        // triangle is not counter-clockwise.
        let mark = |t: usize, m: &mut u8| -> Option<bool> {
            let v = this.tris[t];
            if orient(this.pos(x, v[0]), this.pos(x, v[1]), this.pos(x, v[2])) <= 0.0 {
                return None;
            }
            for k in 0..3 {
                let u = this.nbr[t][k];
                if u != NONE && (u as usize) > t {
                    *m |= START << k;
                    if this.to_flip(x, t, k, sin_tol).is_some() {
                        *m |= FLIP << k;
                    }
                }
            }
            Some(*m & (FLIP * 7) != 0)
        };
        let any = |a: Option<bool>, b: Option<bool>| Some(a? | b?);
        let found = if nt >= super::PAR_MIN {
            marks
                .par_iter_mut()
                .with_min_len(1024)
                .enumerate()
                .map(|(t, m)| mark(t, m))
                .reduce(|| Some(false), any)
        } else {
            marks
                .iter_mut()
                .enumerate()
                .map(|(t, m)| mark(t, m))
                .fold(Some(false), any)
        };
        let result = match found {
            None => None,
            Some(false) => Some(0),
            Some(true) => self.flip_marked(x, sin_tol, &mut marks),
        };
        self.marks = marks;
        self.version = match result {
            Some(0) => version,
            Some(_) => fresh_version(),
            None => 0,
        };
        result
    }

    /// The serial part of [`Kinetic::repair`]: the starting edges in stack
    /// order (last triangle first), each followed by the edges its flips
    /// push. Returns the number of flips (`None`: too many).
    fn flip_marked(
        &mut self,
        x: &[[f64; 2]],
        sin_tol: Option<f64>,
        marks: &mut [u8],
    ) -> Option<usize> {
        let limit = 20 * self.tris.len() + 1000;
        let mut flips = 0;
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        let mut ok = true;
        'start: for t in (0..self.tris.len()).rev() {
            for k in (0..3).rev() {
                let m = marks[t];
                if m & (START << k) == 0 {
                    continue;
                }
                // As the parallel pass found it: not to be flipped.
                let u = self.nbr[t][k] as usize;
                let clean = |w: usize| marks.get(w).is_some_and(|&mw| mw & DIRTY == 0);
                if m & (FLIP << k) == 0 && clean(t) && clean(u) {
                    continue;
                }
                stack.push((t as u32, k as u8));
                while let Some((t, k)) = stack.pop() {
                    let (t, k) = (t as usize, k as usize);
                    // Within the hysteresis, or locally Delaunay (exactly;
                    // cocircular included): kept.
                    let Some((u, ku)) = self.to_flip(x, t, k, sin_tol) else {
                        continue;
                    };
                    if !self.flip(x, t, k, u, ku) {
                        continue;
                    }
                    marks[t] |= DIRTY;
                    marks[u] |= DIRTY;
                    // t' = (c, a, d), u' = (d, b, c): their outer edges are
                    // opposite c and d in t', opposite d and c in u'.
                    stack.extend([(t as u32, 0), (t as u32, 2), (u as u32, 0), (u as u32, 2)]);
                    flips += 1;
                    if flips > limit {
                        ok = false;
                        break 'start;
                    }
                }
            }
        }
        self.stack = stack;
        ok.then_some(flips)
    }
}

/// The repair on near-degenerate node sets, with the triangulation itself
/// (frame included, tolerance exactly zero) in reach: every repaired
/// triangulation is a valid triangulation of the frame's rectangle, exactly
/// Delaunay but for the quads the hysteresis keeps, and has spade's strictly
/// Delaunay edges. The same clouds are followed through the public mesh in
/// `tests/mesh_degenerate.rs`.
#[cfg(test)]
mod tests {
    use std::collections::{BTreeSet, HashMap};
    use std::f64::consts::PI;

    use super::super::triangulation::delaunay_framed;
    use super::*;

    const DEFAULT: f64 = super::super::DEFAULT_FLIP_HYSTERESIS;

    /// splitmix64.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn sym(&mut self, a: f64) -> f64 {
            a * (2.0 * self.uniform() - 1.0)
        }
    }

    /// The framed Delaunay triangulation of `x` from scratch (spade), as
    /// `Mesh::rebuild_from` builds it, with the alpha reach `1.5 h`.
    fn framed(x: &[[f64; 2]], h: f64) -> Kinetic {
        let reach = 1.5 * h;
        let b = bbox(x);
        let size = (b[2] - b[0]).max(b[3] - b[1]);
        let (frame, inner) = Kinetic::frame_for(b, (0.25 * size).max(10.0 * reach), 3.0 * reach);
        let mut k = Kinetic {
            n: x.len(),
            frame,
            inner,
            ..Kinetic::default()
        };
        assert!(delaunay_framed(x, &frame, &mut k.tris).unwrap());
        assert!(k.link());
        k
    }

    /// Re-framed triangulation of `x` with the frame of `k`.
    fn spade_with_frame_of(k: &Kinetic, x: &[[f64; 2]]) -> Vec<[u32; 3]> {
        let mut t = Vec::new();
        assert!(delaunay_framed(x, &k.frame, &mut t).unwrap());
        t
    }

    fn angle(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (u, w) = ([a[0] - o[0], a[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
        (u[0] * w[1] - u[1] * w[0])
            .abs()
            .atan2(u[0] * w[0] + u[1] * w[1])
    }

    #[derive(Debug, Default)]
    struct Found {
        interior_edges: usize,
        /// Interior edges with `incircle = 0` exactly.
        cocircular: usize,
        /// Interior edges with `incircle > 0` (the hysteresis kept them).
        kept: usize,
        /// Those among nodes only (no frame vertex in the quad).
        kept_nodes: usize,
        /// Largest `α + β − π` of those (rad).
        worst: f64,
        /// Interior edges with `incircle < 0`.
        strict: BTreeSet<(u32, u32)>,
    }

    /// Asserts that `tris` (over the nodes `x` and the frame of `k`) is a
    /// triangulation of the frame's rectangle: every triangle strictly
    /// counter-clockwise (exact), every vertex used, every directed edge
    /// once, every edge twice (opposite directions) but the frame's four
    /// sides, `2 (n + 4) − 6` triangles, areas summing to the rectangle's.
    /// Then that every interior edge is locally Delaunay (exact
    /// `incircle ≤ 0`) or, with a tolerance, within it of cocircular.
    fn check(name: &str, k: &Kinetic, tris: &[[u32; 3]], x: &[[f64; 2]], tol: f64) -> Found {
        let n = k.n as u32;
        let p = |i: u32| k.pos(x, i);
        let mut used = vec![false; k.n + 4];
        let mut area = 0.0;
        let mut dir: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * tris.len());
        for t in tris {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            assert!(orient(a, b, c) > 0.0, "{name}: {t:?} is not CCW");
            area += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
            for e in 0..3 {
                used[t[e] as usize] = true;
                let key = (t[(e + 1) % 3], t[(e + 2) % 3]);
                assert!(
                    dir.insert(key, t[e]).is_none(),
                    "{name}: directed edge {key:?} twice"
                );
            }
        }
        assert!(
            used.iter().all(|&u| u),
            "{name}: a vertex is in no triangle"
        );
        assert_eq!(tris.len(), 2 * k.n + 2, "{name}: triangle count");
        let mut found = Found::default();
        let mut sides = 0;
        for (&(a, b), &c) in &dir {
            let Some(&d) = dir.get(&(b, a)) else {
                // Only the frame's sides are on the hull.
                assert!(
                    a >= n && b >= n && (a - n + 1) % 4 == b - n,
                    "{name}: edge ({a}, {b}) has one triangle"
                );
                sides += 1;
                continue;
            };
            if a > b {
                continue;
            }
            found.interior_edges += 1;
            let s = incircle(p(c), p(a), p(b), p(d));
            if s < 0.0 {
                found.strict.insert((a, b));
            } else if s == 0.0 {
                found.cocircular += 1;
            } else {
                let excess = angle(p(c), p(a), p(b)) + angle(p(d), p(a), p(b)) - PI;
                assert!(
                    tol >= HYSTERESIS_RESOLUTION && excess <= tol + 1e-12,
                    "{name}: edge ({a}, {b}) is not Delaunay: α + β − π = {excess:e} (tolerance {tol})"
                );
                found.kept += 1;
                found.kept_nodes += (a.max(b).max(c).max(d) < n) as usize;
                found.worst = found.worst.max(excess);
            }
        }
        assert_eq!(sides, 4, "{name}: hull edges");
        let f = k.frame;
        let want = (f[2][0] - f[0][0]) * (f[2][1] - f[0][1]);
        assert!(
            (area - want).abs() <= 1e-13 * want,
            "{name}: Σ areas {area} vs the frame's {want}"
        );
        found
    }

    fn sorted(tris: &[[u32; 3]]) -> BTreeSet<[u32; 3]> {
        tris.iter()
            .map(|t| {
                let mut s = *t;
                s.sort_unstable();
                s
            })
            .collect()
    }

    /// Moves `x` by `motion` for `steps` steps; at each step repairs two
    /// copies of the triangulation, with tolerance 0 and with the default,
    /// checks both and compares them with spade's of the moved nodes.
    /// Returns what it found, summed over the steps.
    fn follow(
        name: &str,
        mut x: Vec<[f64; 2]>,
        h: f64,
        steps: usize,
        mut motion: impl FnMut(usize, &mut Vec<[f64; 2]>),
    ) -> Totals {
        let mut exact = framed(&x, h);
        let mut hyst = exact.clone();
        let mut sum = Totals::default();
        for step in 0..steps {
            motion(step, &mut x);
            let s = spade_with_frame_of(&exact, &x);
            let sf = check(&format!("{name}, step {step}, spade"), &exact, &s, &x, 0.0);
            for (k, tol) in [(&mut exact, 0.0), (&mut hyst, DEFAULT)] {
                let what = format!("{name}, step {step}, tolerance {tol}");
                match k.repair(&x, tol) {
                    Some(f) if tol == 0.0 => {
                        sum.repaired += 1;
                        sum.flips_exact += f;
                    }
                    Some(f) => {
                        sum.repaired_hyst += 1;
                        sum.flips_hyst += f;
                    }
                    // A triangle inverted: spade from scratch, as the mesh
                    // does (not expected with these motions but for the
                    // spinning pairs).
                    None => *k = framed(&x, h),
                }
                let tris = k.tris.clone();
                let kf = check(&what, k, &tris, &x, tol);
                // The neighbours the repair kept up to date are right.
                let mut relinked = k.clone();
                assert!(relinked.link());
                assert_eq!(relinked.nbr, k.nbr, "{what}: neighbours");
                if tol == 0.0 {
                    // Exact Delaunay: spade's strict edges, and spade's
                    // triangles where no quad is cocircular.
                    assert_eq!(kf.strict, sf.strict, "{what}: strict Delaunay edges");
                    assert_eq!(kf.kept, 0, "{what}");
                    if kf.cocircular == 0 && sf.cocircular == 0 {
                        assert_eq!(sorted(&tris), sorted(&s), "{what}: triangles");
                    }
                    sum.cocircular += kf.cocircular;
                } else if kf.kept == 0 {
                    // Nothing kept: a Delaunay triangulation.
                    assert_eq!(kf.strict, sf.strict, "{what}: strict Delaunay edges");
                } else {
                    // The quads the hysteresis kept are the only difference:
                    // an exact repair of this triangulation at the same
                    // positions ends with spade's strict edges.
                    sum.kept += kf.kept;
                    sum.kept_nodes += kf.kept_nodes;
                    let mut fixed = k.clone();
                    let f = fixed.repair(&x, 0.0).expect("an exact repair in place");
                    assert!(f >= 1, "{what}");
                    let tris = fixed.tris.clone();
                    let ff = check(&format!("{what}, then exact"), &fixed, &tris, &x, 0.0);
                    assert_eq!(ff.strict, sf.strict, "{what}: strict Delaunay edges");
                    sum.to_exact += f;
                }
            }
        }
        eprintln!("{name}, {steps} steps: {sum:?}");
        sum
    }

    /// What [`follow`] found, summed over the steps.
    #[derive(Debug, Default)]
    struct Totals {
        /// Steps repaired (not rebuilt), tolerance 0 and default.
        repaired: usize,
        repaired_hyst: usize,
        /// Flips of the repairs, tolerance 0 and default.
        flips_exact: usize,
        flips_hyst: usize,
        /// Exactly cocircular interior edges (tolerance 0).
        cocircular: usize,
        /// Non-Delaunay edges the hysteresis kept, and those among nodes.
        kept: usize,
        kept_nodes: usize,
        /// Flips of an exact repair after the hysteresis one.
        to_exact: usize,
    }

    fn square(nx: usize, ny: usize, h: f64, jitter: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut r = Rng(seed);
        let mut x = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                x.push([i as f64 * h + r.sym(jitter), j as f64 * h + r.sym(jitter)]);
            }
        }
        x
    }

    fn triangular(nx: usize, ny: usize, h: f64, jitter: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut r = Rng(seed);
        let dy = h * 0.75f64.sqrt();
        let mut x = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                x.push([
                    (i as f64 + 0.5 * (j % 2) as f64) * h + r.sym(jitter),
                    j as f64 * dy + r.sym(jitter),
                ]);
            }
        }
        x
    }

    /// Even steps: a translation exact in floating point for coordinates
    /// on a grid of `2^-7` (keeps exact cocircularity); odd steps: a
    /// rotation by 0.7 mrad about the centre and a jitter of `1e-15 h`.
    fn rigid(h: f64, seed: u64) -> impl FnMut(usize, &mut Vec<[f64; 2]>) {
        let mut r = Rng(seed);
        move |step, x| {
            if step % 2 == 0 {
                for p in x.iter_mut() {
                    p[0] += 0.0078125;
                    p[1] -= 0.00390625;
                }
            } else {
                let b = bbox(x);
                let c = [0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])];
                let (s, co) = 7e-4f64.sin_cos();
                for p in x.iter_mut() {
                    let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                    p[0] = c[0] + co * dx - s * dy + r.sym(1e-15 * h);
                    p[1] = c[1] + s * dx + co * dy + r.sym(1e-15 * h);
                }
            }
        }
    }

    #[test]
    fn repair_is_exactly_delaunay_on_cocircular_lattices() {
        // Square lattice on a binary grid: every square exactly cocircular,
        // before and after the exact translations.
        let h = 0.125;
        let s = follow(
            "square h = 1/8",
            square(40, 24, h, 0.0, 1),
            h,
            6,
            rigid(h, 2),
        );
        assert_eq!((s.repaired, s.repaired_hyst), (6, 6), "{s:?}");
        assert!(s.cocircular > 1000, "no exactly cocircular quad: {s:?}");
        // Square lattice of a decimal spacing: the rounded coordinates are
        // still a tensor grid (exact rectangles).
        let h = 0.02;
        let s = follow(
            "square h = 0.02",
            square(50, 40, h, 0.0, 1),
            h,
            6,
            rigid(h, 3),
        );
        assert_eq!((s.repaired, s.repaired_hyst), (6, 6), "{s:?}");
        // Jittered by 1e-15 h: nearly cocircular, decided by the exact
        // predicate (the floating-point angle sums are rounding).
        let x = square(50, 40, h, 1e-15 * h, 4);
        let s = follow("square jitter 1e-15 h", x, h, 6, rigid(h, 5));
        assert_eq!((s.repaired, s.repaired_hyst), (6, 6), "{s:?}");
        // Triangular lattices: no quad of nodes near cocircular, one
        // Delaunay triangulation of the nodes, the hysteresis keeps nothing
        // among them (only quads with a frame corner, next to the nearly
        // straight rows of the hull).
        for jitter in [0.0, 1e-15 * h] {
            let x = triangular(50, 40, h, jitter, 6);
            let s = follow(
                &format!("triangular, jitter {jitter:e}"),
                x,
                h,
                6,
                rigid(h, 7),
            );
            assert_eq!((s.repaired, s.repaired_hyst), (6, 6), "{s:?}");
            assert_eq!(s.kept_nodes, 0, "{s:?}");
        }
    }

    #[test]
    fn repair_handles_long_collinear_runs() {
        // A rectangle whose sides carry nodes at h / 4 (exactly collinear on
        // x = 0, y = 0 and y = 0.6; the right side x = 1.0 rounded), a
        // horizontal interior run at h / 3 and a jittered lattice between.
        let h = 0.02;
        let mut r = Rng(11);
        let mut x = Vec::new();
        for i in 0..=200 {
            let t = i as f64 * h / 4.0;
            x.push([t, 0.0]);
            x.push([t, 0.6]);
        }
        for j in 1..120 {
            let t = j as f64 * h / 4.0;
            x.push([0.0, t]);
            x.push([1.0, t]);
        }
        for i in 1..150 {
            x.push([i as f64 * h / 3.0, 0.25]);
        }
        for j in 1..30 {
            for i in 1..50 {
                let p = [i as f64 * h, j as f64 * h];
                if (p[1] - 0.25).abs() > 0.4 * h {
                    x.push([p[0] + r.sym(0.2 * h), p[1] + r.sym(0.2 * h)]);
                }
            }
        }
        let s = follow("collinear runs", x.clone(), h, 6, rigid(h, 12));
        assert_eq!((s.repaired, s.repaired_hyst), (6, 6), "{s:?}");
        // The runs stay collinear but move by a tiny jitter only.
        let mut r = Rng(13);
        let s = follow("collinear runs, jitter", x, h, 4, |_, x| {
            for p in x.iter_mut() {
                p[0] += r.sym(1e-15 * h);
                p[1] += r.sym(1e-15 * h);
            }
        });
        assert_eq!((s.repaired, s.repaired_hyst), (4, 4), "{s:?}");
    }

    #[test]
    fn repair_handles_nearly_coincident_pairs() {
        let h = 0.02;
        let mut r = Rng(21);
        let mut x = triangular(40, 30, h, 0.1 * h, 22);
        let base = x.len();
        let mut partner = Vec::new();
        for (m, d) in [1e-6, 1e-9, 1e-12].iter().enumerate() {
            for q in 0..8 {
                let i = 41 + 47 * (8 * m + q);
                let a = 2.0 * PI * r.uniform();
                x.push([x[i][0] + d * h * a.cos(), x[i][1] + d * h * a.sin()]);
                partner.push((i, d * h, a));
            }
        }
        // A node one unit in the last place from another.
        let i = 600;
        x.push([f64::from_bits(x[i][0].to_bits() + 1), x[i][1]]);
        let s = follow("nearly coincident pairs", x.clone(), h, 6, rigid(h, 23));
        assert_eq!((s.repaired, s.repaired_hyst), (6, 6), "{s:?}");
        // The pairs spin about their first node by 0.4 rad per step (the
        // rest jitters by 1e-15 h): the partners change neighbours.
        let mut r = Rng(24);
        let mut turn = 0.0;
        let s = follow("spinning pairs", x, h, 8, move |_, x| {
            turn += 0.4;
            for p in x[..base].iter_mut() {
                p[0] += r.sym(1e-15 * h);
                p[1] += r.sym(1e-15 * h);
            }
            for (m, &(i, d, a)) in partner.iter().enumerate() {
                let a = a + turn;
                x[base + m] = [x[i][0] + d * a.cos(), x[i][1] + d * a.sin()];
            }
        });
        assert!(s.flips_exact > 0 && s.repaired >= 6, "{s:?}");
    }

    /// Both apexes of an edge move next to its midpoint (without crossing
    /// it): the two opposite angles sum to nearly 2π, where the sine of the
    /// sum is as small as near π. The edge must flip.
    #[test]
    fn repair_flips_an_edge_whose_opposite_angles_sum_to_nearly_two_pi() {
        let mut x = vec![[-1.0, 0.0], [1.0, 0.0], [0.1, 1.2], [-0.1, -0.9]];
        let k = framed(&x, 0.1);
        // The edge (0, 1) is Delaunay at first: triangles (0, 1, 2), (0, 1, 3).
        let has = |k: &Kinetic, v: [u32; 3]| k.tris.iter().any(|t| v.iter().all(|i| t.contains(i)));
        assert!(has(&k, [0, 1, 2]) && has(&k, [0, 1, 3]));
        x[2] = [1e-4, 4e-3];
        x[3] = [-1e-4, -4e-3];
        for tol in [0.0, DEFAULT] {
            let mut k = k.clone();
            assert!(k.repair(&x, tol).is_some());
            let tris = k.tris.clone();
            let f = check("nearly 2π", &k, &tris, &x, tol);
            assert!(
                f.strict.contains(&(2, 3)) && !has(&k, [0, 1, 2]),
                "the edge was not flipped: {f:?}"
            );
        }
    }
}
