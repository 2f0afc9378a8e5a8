//! Re-meshing moved nodes by repairing the previous Delaunay triangulation
//! with edge flips instead of triangulating from scratch.
//!
//! Between two steps the nodes move by a fraction of their spacing, so
//! nearly every triangle of the previous Delaunay triangulation is still
//! Delaunay. [`Kinetic`] keeps a Delaunay triangulation of the nodes and four
//! far "frame" points (the corners of a box around the nodes, so that the
//! convex hull is the frame's and never changes). At new positions, provided
//! no triangle is inverted and every node is still well inside the frame, it
//! flips every edge whose two opposite angles sum to more than
//! `π + tolerance` (Lawson's algorithm: it ends with every edge locally
//! Delaunay to within `tolerance`, which makes the triangulation Delaunay).
//! Otherwise the caller triangulates from scratch with spade.
//!
//! The tolerance is the diagonal hysteresis of [`super::Mesh::rebuild_from`]:
//! a quad within `tolerance` of cocircular keeps its diagonal, as the spade
//! rebuild with hysteresis does.
//!
//! The triangles among nodes only are those of spade's Delaunay
//! triangulation of the nodes, but for the hull triangles whose circumcircle
//! reaches a frame point. The frame keeps a distance of at least `3 α h` to
//! every node, so no triangle the alpha filter keeps (circumradius below
//! `α h`) is among those: the kept triangles are spade's.
//! `tests/mesh_repair.rs` checks that at every step of moving clouds.

use super::triangulation::orient;

/// No neighbour (an edge of the frame).
pub(crate) const NONE: u32 = u32::MAX;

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
    #[serde(skip)]
    stack: Vec<(u32, u8)>,
    #[serde(skip)]
    edges: Vec<(u64, u32)>,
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

    /// Makes this a copy of `other`'s triangulation, reusing the buffers
    /// (the derived `clone_from` would allocate anew at every rebuild).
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

    pub fn copy_from(&mut self, other: &Kinetic) {
        self.tris.clone_from(&other.tris);
        self.nbr.clone_from(&other.nbr);
        self.n = other.n;
        self.frame = other.frame;
        self.inner = other.inner;
    }

    /// Sets the neighbours of `tris` (false: not a triangulation).
    pub fn link(&mut self) -> bool {
        neighbours(&self.tris, &mut self.nbr, &mut self.edges).is_some()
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

    /// Flips the edge of `t` opposite vertex `k` (shared with `u`, whose
    /// apex is at index `ku`) when both new triangles are counter-clockwise.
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
    /// only). Returns the number of flips.
    pub fn keep_previous(
        &mut self,
        x: &[[f64; 2]],
        tolerance: f64,
        had_edge: &dyn Fn(u32, u32) -> bool,
    ) -> usize {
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
        flips
    }

    /// Repairs the triangulation for the node positions `x`. Returns the
    /// number of flips, or `None` when it cannot (a triangle inverted or
    /// degenerate, a node too close to the frame, too many flips; the
    /// triangulation is then unspecified).
    pub fn repair(&mut self, x: &[[f64; 2]], tolerance: f64) -> Option<usize> {
        if x.len() != self.n {
            return None;
        }
        let b = bbox(x);
        let r = self.inner;
        if !(b[0] >= r[0] && b[1] >= r[1] && b[2] <= r[2] && b[3] <= r[3]) {
            return None;
        }
        for t in &self.tris {
            if orient(self.pos(x, t[0]), self.pos(x, t[1]), self.pos(x, t[2])) <= 0.0 {
                return None;
            }
        }
        let sin_tol = tolerance.sin();
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        for t in 0..self.tris.len() {
            for k in 0..3 {
                let u = self.nbr[t][k];
                if u != NONE && (u as usize) > t {
                    stack.push((t as u32, k as u8));
                }
            }
        }
        let limit = 20 * self.tris.len() + 1000;
        let mut flips = 0;
        let mut ok = true;
        while let Some((t, k)) = stack.pop() {
            let (t, k) = (t as usize, k as usize);
            let Some((s, _, norm, u, ku)) = self.margin(x, t, k) else {
                continue;
            };
            if s >= -sin_tol * norm || !self.flip(x, t, k, u, ku) {
                continue;
            }
            // t' = (c, a, d), u' = (d, b, c): their outer edges are opposite
            // c and d in t', opposite d and c in u'.
            stack.extend([(t as u32, 0), (t as u32, 2), (u as u32, 0), (u as u32, 2)]);
            flips += 1;
            if flips > limit {
                ok = false;
                break;
            }
        }
        self.stack = stack;
        ok.then_some(flips)
    }
}
