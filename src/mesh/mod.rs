//! The NSPFEM mesh, rebuilt at every step (method.md, "Mesh, rebuilt at every
//! step"): Delaunay triangulation of all nodes (spade), alpha-shape filter,
//! boundary nodes, nodal smoothing areas `Ã_j`, smoothed strain–displacement
//! operators `B̃_j` and the smallest altitude that sets the time step.
//!
//! A rebuild that follows the previous mesh ([`Mesh::rebuild_from`], what
//! the solver does at every step) repairs the previous Delaunay
//! triangulation by edge flips when no triangle inverted (`repair.rs`),
//! which gives the same kept triangles as spade's triangulation from
//! scratch at a fraction of its cost; spade triangulates when the repair
//! cannot.
//!
//! # `B̃_j` without storing it
//! `B̃_j` couples node `j` to the nodes of its patch only (the nodes of the
//! kept triangles around `j`, `j` included; [`Mesh::patch`]). Since
//! `Ã_j B̃_j = Σ_k (A_k/3) B_k` over the triangles `k` of node `j`, the strain
//! increment of node `j` and the internal force of node `i` are sums over
//! the node's own triangles ([`Mesh::strain_increments`],
//! [`Mesh::internal_forces`]): the mesh keeps the node → triangle lists and
//! the positions of its rebuild, and [`Mesh::patch_gradients`] gives the
//! `[gx, gy]` of the 3×2 blocks of `B̃_j` on demand. All buffers are kept
//! between rebuilds and refilled.
//!
//! # Regions without material
//! Closed polygons set by [`Mesh::set_excluded_regions`] (the solver's closed
//! rigid bodies) hold no kept triangle (`exclusion.rs`).

mod exclusion;
mod quality;
mod repair;
mod triangulation;

pub use exclusion::TOLERANCE as EXCLUSION_TOLERANCE;
pub use quality::MeshQuality;
pub use triangulation::{close_pair, duplicate_nodes};

use rayon::prelude::*;

use crate::error::{Error, Result};

/// Default alpha-shape parameter α (method.md: typically 1.2–1.6).
pub const DEFAULT_ALPHA: f64 = 1.5;

/// Triangles with an area at or below this value (m²) are dropped.
pub const MIN_TRIANGLE_AREA: f64 = 1e-10;

/// Default tolerance (radians) of the diagonal hysteresis of
/// [`Mesh::rebuild_from`]: 0.02 rad ≈ 1.1°.
pub const DEFAULT_FLIP_HYSTERESIS: f64 = 0.02;

/// Node count below which the per-node loops run sequentially.
pub(crate) const PAR_MIN: usize = 2048;

/// The mesh of the current node positions.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Mesh {
    n_nodes: usize,
    /// Characteristic node spacing `h`, m.
    spacing: f64,
    /// Alpha-shape parameter α.
    alpha: f64,
    /// Every Delaunay triangle (scratch buffer), counter-clockwise.
    delaunay: Vec<[u32; 3]>,
    /// The [`repair::Kinetic::version`] `delaunay` was taken from (0: none
    /// or unknown).
    #[serde(skip)]
    delaunay_version: u64,
    delaunay_keep: Vec<bool>,
    /// Kept triangles (the physical domain), counter-clockwise.
    triangles: Vec<[u32; 3]>,
    /// Area of each kept triangle, m².
    triangle_area: Vec<f64>,
    /// Node → kept triangles (CSR).
    node_tri_offsets: Vec<usize>,
    node_tri: Vec<u32>,
    /// `true` for a node on a kept edge that belongs to one kept triangle only,
    /// and for an isolated node.
    boundary: Vec<bool>,
    /// `Ã_j`, m².
    smoothing_area: Vec<f64>,
    /// Patch CSR offsets, length `n_nodes + 1`.
    patch_offsets: Vec<usize>,
    /// Patch neighbour indices (the node itself is the first entry).
    patch_nodes: Vec<u32>,
    /// The node positions of the last rebuild (the configuration the
    /// strain and force operators refer to), m.
    positions: Vec<[f64; 2]>,
    /// Closed polygons that hold no kept triangle.
    #[serde(skip)]
    exclusions: Vec<exclusion::Region>,
    /// Per chunk of [`Mesh::alpha_filter`]: where its kept triangles start,
    /// its smallest altitude and that triangle (scratch).
    #[serde(skip)]
    filter_chunks: Vec<(usize, f64, usize)>,
    /// Smallest altitude of the kept triangles, m.
    h_min: f64,
    /// The kept triangle with the smallest altitude.
    h_min_triangle: usize,
    #[serde(skip)]
    last_triangulation: std::time::Duration,
    flips: usize,
    /// The Delaunay triangulation of the nodes and a far frame, kept for
    /// the next rebuild's repair (valid when `kinetic_valid`).
    kinetic: repair::Kinetic,
    kinetic_valid: bool,
    /// Whether the last rebuild repaired the previous triangulation.
    repaired: bool,
    /// Whether the last rebuild kept the previous mesh's topology (same
    /// Delaunay and kept triangles: patches, boundary and node → triangle
    /// lists copied, only areas and gradients recomputed).
    #[serde(skip)]
    topology_reused: bool,
    /// Identity of the kept triangles and their node → triangle lists:
    /// shared by the meshes whose topology is the same by reuse, fresh
    /// (never seen before in this process) for every other rebuild; 0 (a
    /// deserialised mesh) matches nothing.
    #[serde(skip)]
    topology_id: u64,
}

/// Source of [`Mesh::topology_id`] values.
static NEXT_TOPOLOGY_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl Mesh {
    /// Builds the mesh of `x` (one `[x, y]` per node, m) with node spacing
    /// `spacing` (m) and alpha-shape parameter `alpha`.
    pub fn build(x: &[[f64; 2]], spacing: f64, alpha: f64) -> Result<Mesh> {
        let mut mesh = Mesh::default();
        mesh.rebuild(x, spacing, alpha)?;
        Ok(mesh)
    }

    /// Rebuilds the mesh at positions `x`, reusing the buffers.
    ///
    /// Fails (and leaves the mesh in an unspecified but memory-safe state; the
    /// solver rebuilds into a second mesh so that a failure loses nothing) when
    /// a coordinate is not finite or no triangle is kept.
    pub fn rebuild(&mut self, x: &[[f64; 2]], spacing: f64, alpha: f64) -> Result<()> {
        self.rebuild_from(x, spacing, alpha, None)
    }

    /// [`Mesh::rebuild`] that keeps the diagonal of `previous` in the
    /// near-cocircular quadrilaterals (within `tolerance` radians, see
    /// [`DEFAULT_FLIP_HYSTERESIS`]), so that the mesh of a regular lattice
    /// does not switch diagonals from one step to the next.
    pub fn rebuild_from(
        &mut self,
        x: &[[f64; 2]],
        spacing: f64,
        alpha: f64,
        previous: Option<(&Mesh, f64)>,
    ) -> Result<()> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::invalid(format!(
                "node spacing must be a positive number of metres, got {spacing}"
            )));
        }
        if !(alpha.is_finite() && alpha > 0.0) {
            return Err(Error::invalid(format!(
                "alpha must be a positive number, got {alpha}"
            )));
        }
        if let Some(i) = x
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(Error::Node {
                node: i,
                what: format!("non-finite coordinates ({}, {})", x[i][0], x[i][1]),
            });
        }
        if x.len() > u32::MAX as usize {
            return Err(Error::invalid("more than 2^32 - 1 nodes"));
        }
        self.n_nodes = x.len();
        self.spacing = spacing;
        self.alpha = alpha;
        // The topology these buffers hold (unknown from here until this
        // rebuild completes).
        let held = std::mem::take(&mut self.topology_id);
        self.positions.resize(x.len(), [0.0; 2]);
        if x.len() >= PAR_MIN {
            self.positions
                .par_chunks_mut(4096)
                .zip(x.par_chunks(4096))
                .for_each(|(a, b)| a.copy_from_slice(b));
        } else {
            self.positions.copy_from_slice(x);
        }
        let t0 = std::time::Instant::now();
        let had_edge = |a: u32, b: u32| -> bool {
            let prev = previous.expect("only called with a previous mesh").0;
            (a as usize) < prev.n_nodes
                && prev
                    .triangles_of(a as usize)
                    .iter()
                    .any(|&k| prev.triangles[k as usize].contains(&b))
        };
        let keep = match previous {
            Some((prev, tol)) if tol > 0.0 && prev.n_nodes == x.len() => {
                Some((tol, &had_edge as &dyn Fn(u32, u32) -> bool))
            }
            _ => None,
        };
        // Repair the previous triangulation by flips (nodes moved without
        // inverting a triangle); else triangulate from scratch: with the
        // frame (spade) when there is a previous mesh to follow, so that the
        // next rebuild can repair, plainly (spade) for a first mesh or
        // without hysteresis.
        self.repaired = false;
        self.kinetic_valid = false;
        if let Some((prev, tol)) = previous {
            if tol > 0.0 && prev.kinetic_valid && prev.kinetic.n == x.len() {
                self.kinetic.copy_from(&prev.kinetic);
                if let Some(f) = self.kinetic.repair(x, tol) {
                    self.flips = f;
                    self.repaired = true;
                    self.kinetic_valid = true;
                }
            }
        }
        if !self.repaired {
            if let Some((tol, had_edge)) = keep {
                let reach = alpha * spacing;
                let b = repair::bbox(x);
                let size = (b[2] - b[0]).max(b[3] - b[1]);
                let (frame, inner) =
                    repair::Kinetic::frame_for(b, (0.25 * size).max(10.0 * reach), 3.0 * reach);
                let k = &mut self.kinetic;
                k.invalidate();
                k.n = x.len();
                k.frame = frame;
                k.inner = inner;
                if triangulation::delaunay_framed(x, &frame, &mut k.tris)? && k.link() {
                    self.flips = k.keep_previous(x, tol, had_edge);
                    self.kinetic_valid = true;
                }
            }
        }
        if self.kinetic_valid {
            // Unchanged since this buffer was taken from it: nothing to do.
            let v = self.kinetic.version();
            if v == 0 || v != self.delaunay_version {
                self.kinetic.node_triangles(&mut self.delaunay);
                self.delaunay_version = v;
            }
        } else {
            // A first mesh, no hysteresis, or a frame that failed (a node
            // coincides with another): spade on the nodes alone, with the
            // same hysteresis flips (not kept for a repair: the triangulation
            // lacks the coincident nodes).
            self.delaunay_version = 0;
            triangulation::delaunay(x, &mut self.delaunay)?;
            self.flips = 0;
            if let Some((tol, had_edge)) = keep {
                let k = &mut self.kinetic;
                k.invalidate();
                k.n = x.len();
                k.tris.clone_from(&self.delaunay);
                if k.link() {
                    self.flips = k.keep_previous(x, tol, had_edge);
                    k.node_triangles(&mut self.delaunay);
                }
            }
        }
        self.last_triangulation = t0.elapsed();
        self.alpha_filter(x);
        if self.triangles.is_empty() {
            return Err(Error::Mesh(format!(
                "no triangle is kept: {} nodes, spacing {spacing} m, alpha {alpha} \
                 (fewer than three non-collinear nodes, or a spacing far too small for the node set)",
                x.len()
            )));
        }
        // Most steps move the nodes without changing which triangles are
        // kept: then everything but the areas and gradients is the previous
        // mesh's.
        self.topology_reused = previous.is_some_and(|(p, _)| {
            p.n_nodes == self.n_nodes
                && !p.triangles.is_empty()
                && p.delaunay_keep == self.delaunay_keep
                && ((p.delaunay_version != 0 && p.delaunay_version == self.delaunay_version)
                    || p.delaunay == self.delaunay)
        });
        if let (true, Some((p, _))) = (self.topology_reused, previous) {
            self.topology_id = if p.topology_id == 0 {
                NEXT_TOPOLOGY_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            } else {
                p.topology_id
            };
            // A solver's spare mesh often holds that topology already.
            if held == 0 || held != p.topology_id {
                self.node_tri_offsets.clone_from(&p.node_tri_offsets);
                self.node_tri.clone_from(&p.node_tri);
                self.boundary.clone_from(&p.boundary);
                self.patch_offsets.clone_from(&p.patch_offsets);
                self.patch_nodes.clone_from(&p.patch_nodes);
            }
            self.update_smoothing_areas();
            return Ok(());
        }
        self.topology_id = NEXT_TOPOLOGY_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.build_node_triangles();
        self.find_boundary();
        self.build_patches();
        Ok(())
    }

    /// Smoothing areas `Ã_j` on the node → triangle lists already in place
    /// (the topology of the previous mesh).
    fn update_smoothing_areas(&mut self) {
        let n = self.n_nodes;
        let areas = &self.triangle_area;
        let off = &self.node_tri_offsets;
        let nt = &self.node_tri;
        let area = |j: usize| smoothing_area_of(&nt[off[j]..off[j + 1]], areas);
        self.smoothing_area.resize(n, 0.0);
        if n >= PAR_MIN {
            self.smoothing_area
                .par_iter_mut()
                .with_min_len(1024)
                .enumerate()
                .for_each(|(j, a)| *a = area(j));
        } else {
            for (j, a) in self.smoothing_area.iter_mut().enumerate() {
                *a = area(j);
            }
        }
    }

    /// Closed polygons whose interiors hold no material (the closed rigid
    /// bodies), each as its points and a translation, m: from the next
    /// rebuild on, the alpha filter also drops every triangle inside one or
    /// passing through its boundary (`exclusion.rs`, tolerance
    /// [`EXCLUSION_TOLERANCE`] h). Replaces the previous regions, reusing
    /// their buffers.
    pub fn set_excluded_regions<'a>(
        &mut self,
        regions: impl IntoIterator<Item = (&'a [[f64; 2]], [f64; 2])>,
    ) {
        let mut k = 0;
        for (points, offset) in regions {
            if k == self.exclusions.len() {
                self.exclusions.push(exclusion::Region::default());
            }
            self.exclusions[k].set(points, offset);
            k += 1;
        }
        self.exclusions.truncate(k);
    }

    /// [`Mesh::rebuild`], returning the wall time of the triangulation and of
    /// the rest (alpha filter, boundary, `Ã`, `B̃`).
    pub fn rebuild_timed(
        &mut self,
        x: &[[f64; 2]],
        spacing: f64,
        alpha: f64,
        previous: Option<(&Mesh, f64)>,
    ) -> Result<(std::time::Duration, std::time::Duration)> {
        let t0 = std::time::Instant::now();
        self.rebuild_from(x, spacing, alpha, previous)?;
        let total = t0.elapsed();
        Ok((
            self.last_triangulation,
            total.saturating_sub(self.last_triangulation),
        ))
    }

    /// Alpha-shape filter: keeps the Delaunay triangles whose circumradius is
    /// below `α·h` and whose area is above [`MIN_TRIANGLE_AREA`], in their
    /// order, with their areas and the smallest altitude (the first such
    /// triangle on ties). Per chunk of [`FILTER_CHUNK`] triangles in
    /// parallel: the filter and a count, then (at the counts' running sums)
    /// the kept triangles, their areas and the chunk's smallest altitude.
    fn alpha_filter(&mut self, x: &[[f64; 2]]) {
        let r_max = self.alpha * self.spacing;
        let tris = &self.delaunay;
        let nc = tris.len().div_ceil(FILTER_CHUNK);
        self.delaunay_keep.resize(tris.len(), false);
        self.filter_chunks.clear();
        self.filter_chunks.resize(nc + 1, (0, f64::INFINITY, 0));
        let (exclusions, tol) = (&self.exclusions, exclusion::TOLERANCE * self.spacing);
        let excluded = |t: &[u32; 3]| {
            !exclusions.is_empty() && {
                let p = [x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]];
                exclusions.iter().any(|e| e.excludes(&p, tol))
            }
        };
        // Per chunk: the filter, the number kept, their smallest altitude
        // and (within the chunk's kept ones) the first that has it.
        let count = |(keep, t): (&mut [bool], &[[u32; 3]]), c: &mut (usize, f64, usize)| {
            let (mut kept, mut h_min, mut at) = (0, f64::INFINITY, 0);
            for (k, t) in keep.iter_mut().zip(t) {
                let a = signed_area(x, t);
                let l = edge_lengths(x, t);
                let r = if a > 0.0 {
                    l[0] * l[1] * l[2] / (4.0 * a)
                } else {
                    f64::INFINITY
                };
                *k = a > MIN_TRIANGLE_AREA && r < r_max && !excluded(t);
                if *k {
                    let hm = 2.0 * a / l[0].max(l[1]).max(l[2]);
                    if hm < h_min {
                        h_min = hm;
                        at = kept;
                    }
                    kept += 1;
                }
            }
            *c = (kept, h_min, at);
        };
        let chunks = &mut self.filter_chunks[..nc];
        if tris.len() >= PAR_MIN {
            self.delaunay_keep
                .par_chunks_mut(FILTER_CHUNK)
                .zip(tris.par_chunks(FILTER_CHUNK))
                .zip(chunks.par_iter_mut())
                .for_each(|(kt, c)| count(kt, c));
        } else {
            self.delaunay_keep
                .chunks_mut(FILTER_CHUNK)
                .zip(tris.chunks(FILTER_CHUNK))
                .zip(chunks.iter_mut())
                .for_each(|(kt, c)| count(kt, c));
        }
        // Running sums: chunk c's kept triangles start at `filter_chunks[c].0`
        // (and `filter_chunks[nc].0` is their number).
        let mut total = 0;
        for c in self.filter_chunks.iter_mut() {
            let kept = c.0;
            c.0 = total;
            c.2 += total;
            total += kept;
        }
        let kept = total;
        self.triangles.resize(kept, [0; 3]);
        self.triangle_area.resize(kept, 0.0);
        let ctx = CompactCtx {
            x,
            tris,
            keep: &self.delaunay_keep,
        };
        compact(
            &ctx,
            0,
            nc,
            &self.filter_chunks[..nc],
            &mut self.triangles,
            &mut self.triangle_area,
        );
        // The first smallest altitude over the chunks in order, as one pass
        // over the triangles finds it.
        self.h_min = f64::INFINITY;
        for c in &self.filter_chunks[..nc] {
            if c.1 < self.h_min {
                self.h_min = c.1;
                self.h_min_triangle = c.2;
            }
        }
    }

    fn build_node_triangles(&mut self) {
        let n = self.n_nodes;
        self.node_tri_offsets.clear();
        self.node_tri_offsets.resize(n + 1, 0);
        for t in &self.triangles {
            for &v in t {
                self.node_tri_offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            self.node_tri_offsets[i + 1] += self.node_tri_offsets[i];
        }
        self.node_tri.resize(self.node_tri_offsets[n], 0);
        // Fill using the offsets as moving cursors, then shift back.
        for (k, t) in self.triangles.iter().enumerate() {
            for &v in t {
                let c = &mut self.node_tri_offsets[v as usize];
                self.node_tri[*c] = k as u32;
                *c += 1;
            }
        }
        for i in (1..=n).rev() {
            self.node_tri_offsets[i] = self.node_tri_offsets[i - 1];
        }
        self.node_tri_offsets[0] = 0;
    }

    fn find_boundary(&mut self) {
        let tris = &self.triangles;
        let off = &self.node_tri_offsets;
        let nt = &self.node_tri;
        let one = |j: usize| -> bool {
            let around = &nt[off[j]..off[j + 1]];
            if around.is_empty() {
                return true;
            }
            // Edge j→next (CCW in one triangle) is interior iff another kept
            // triangle around j has the edge next→j, i.e. `next` as its prev.
            around.iter().any(|&k| {
                let next = next_after(&tris[k as usize], j as u32);
                !around
                    .iter()
                    .any(|&k2| prev_before(&tris[k2 as usize], j as u32) == next)
            })
        };
        self.boundary.resize(self.n_nodes, false);
        if self.n_nodes >= PAR_MIN {
            self.boundary
                .par_iter_mut()
                .enumerate()
                .for_each(|(j, b)| *b = one(j));
        } else {
            for (j, b) in self.boundary.iter_mut().enumerate() {
                *b = one(j);
            }
        }
    }

    /// Smoothing areas and patches (method.md, items 3–4 of the mesh; the
    /// gradients of `B̃_j` are not stored: see [`Mesh::strain_increments`]).
    fn build_patches(&mut self) {
        let n = self.n_nodes;
        let tris = &self.triangles;
        let areas = &self.triangle_area;
        let off = &self.node_tri_offsets;
        let nt = &self.node_tri;

        // Smoothing areas and patch sizes.
        self.smoothing_area.resize(n, 0.0);
        self.patch_offsets.resize(n + 1, 0);
        let per_node = |j: usize| -> (f64, usize) {
            let around = &nt[off[j]..off[j + 1]];
            if around.is_empty() {
                return (0.0, 0);
            }
            let area = smoothing_area_of(around, areas);
            // Patch = j plus the distinct other vertices of its triangles,
            // collected in a small buffer (a node has a dozen at most but in
            // degenerate clouds; more take the quadratic count below).
            let mut buf = [0u32; 32];
            let mut used = 0;
            let fits = around.iter().all(|&k| {
                tris[k as usize].iter().all(|&v| {
                    if v as usize == j || buf[..used].contains(&v) {
                        true
                    } else if used < buf.len() {
                        buf[used] = v;
                        used += 1;
                        true
                    } else {
                        false
                    }
                })
            });
            if fits {
                return (area, used + 1);
            }
            let mut count = 1;
            for (a, &k) in around.iter().enumerate() {
                for &v in &tris[k as usize] {
                    if v as usize == j {
                        continue;
                    }
                    let seen = around[..a].iter().any(|&k2| tris[k2 as usize].contains(&v));
                    if !seen {
                        count += 1;
                    }
                }
            }
            (area, count)
        };
        {
            let sizes = &mut self.patch_offsets[1..];
            if n >= PAR_MIN {
                self.smoothing_area
                    .par_iter_mut()
                    .zip(sizes.par_iter_mut())
                    .enumerate()
                    .for_each(|(j, (a, s))| (*a, *s) = per_node(j));
            } else {
                for (j, (a, s)) in self
                    .smoothing_area
                    .iter_mut()
                    .zip(sizes.iter_mut())
                    .enumerate()
                {
                    (*a, *s) = per_node(j);
                }
            }
        }
        self.patch_offsets[0] = 0;
        for i in 0..n {
            self.patch_offsets[i + 1] += self.patch_offsets[i];
        }
        let total = self.patch_offsets[n];
        self.patch_nodes.resize(total, 0);
        let ctx = PatchCtx {
            tris,
            off,
            nt,
            patch_offsets: &self.patch_offsets,
        };
        fill_patches(&ctx, 0, n, &mut self.patch_nodes);
    }

    /// Checks the lengths and indices of the mesh's arrays against its
    /// node count (for a mesh read back from a checkpoint).
    pub(crate) fn check_consistency(&self) -> std::result::Result<(), String> {
        let n = self.n_nodes;
        let bad = |w: &str| Err(format!("mesh: {w}"));
        if [
            self.boundary.len(),
            self.smoothing_area.len(),
            self.positions.len(),
        ]
        .iter()
        .any(|&l| l != n)
            || self.patch_offsets.len() != n + 1
            || self.node_tri_offsets.len() != n + 1
        {
            return bad("per-node arrays of the wrong length");
        }
        let nt = self.triangles.len();
        if self.triangle_area.len() != nt
            || self.triangles.iter().flatten().any(|&v| v as usize >= n)
        {
            return bad("a kept triangle refers to a node out of range");
        }
        let np = self.patch_nodes.len();
        let monotone = |o: &[usize], end: usize| {
            o.first() == Some(&0) && o.last() == Some(&end) && o.windows(2).all(|w| w[0] <= w[1])
        };
        if !monotone(&self.patch_offsets, np) || self.patch_nodes.iter().any(|&v| v as usize >= n) {
            return bad("patch arrays out of range");
        }
        if !monotone(&self.node_tri_offsets, self.node_tri.len())
            || self.node_tri.iter().any(|&t| t as usize >= nt)
        {
            return bad("node-to-triangle arrays out of range");
        }
        if self.kinetic_valid && !self.kinetic.is_consistent(n) {
            return bad("the kept Delaunay triangulation refers to vertices out of range");
        }
        Ok(())
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.n_nodes
    }
    /// Node spacing `h`, m.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }
    /// Alpha-shape parameter α.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Kept triangles, counter-clockwise node indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Areas of the kept triangles, m².
    pub fn triangle_areas(&self) -> &[f64] {
        &self.triangle_area
    }
    /// Boundary flags, one per node (isolated nodes count as boundary).
    pub fn boundary(&self) -> &[bool] {
        &self.boundary
    }
    /// Nodal smoothing areas `Ã_j`, m² (0 for an isolated node).
    pub fn smoothing_areas(&self) -> &[f64] {
        &self.smoothing_area
    }
    /// At the last rebuild: the diagonals kept from the previous mesh by the
    /// hysteresis (spade rebuild), or the edge flips of the repair (see
    /// [`Mesh::repaired`]).
    pub fn kept_diagonals(&self) -> usize {
        self.flips
    }
    /// Whether the last rebuild kept the previous mesh's topology (the same
    /// kept triangles; only areas and gradients recomputed).
    pub fn topology_reused(&self) -> bool {
        self.topology_reused
    }
    /// Whether the last rebuild repaired the previous Delaunay triangulation
    /// by edge flips (nodes moved without inverting a triangle) instead of
    /// triangulating from scratch.
    pub fn repaired(&self) -> bool {
        self.repaired
    }
    /// Smallest altitude over the kept triangles, m.
    pub fn h_min(&self) -> f64 {
        self.h_min
    }
    /// The nodes of the kept triangle whose altitude is [`Mesh::h_min`].
    pub fn h_min_triangle(&self) -> Option<[u32; 3]> {
        self.triangles.get(self.h_min_triangle).copied()
    }
    /// `true` when node `j` belongs to no kept triangle.
    pub fn is_isolated(&self, j: usize) -> bool {
        self.node_tri_offsets[j] == self.node_tri_offsets[j + 1]
    }
    /// Identity of the kept triangles and node → triangle lists: equal for
    /// two meshes when both are the same triangles in the same order, the
    /// one built from the other by topology reuse (0: unknown, after
    /// deserialisation; it matches no cache).
    pub(crate) fn topology_id(&self) -> u64 {
        self.topology_id
    }
    /// Offsets of the node → kept triangle lists: node `j`'s triangles are
    /// entries `o[j]..o[j + 1]` of the concatenation of the
    /// [`Mesh::triangles_of`] lists.
    pub(crate) fn node_triangle_offsets(&self) -> &[usize] {
        &self.node_tri_offsets
    }
    /// Offsets of the patches: node `j`'s patch is entries
    /// `o[j]..o[j + 1]` of the concatenated [`Mesh::patch`] lists.
    pub(crate) fn patch_offsets(&self) -> &[usize] {
        &self.patch_offsets
    }
    /// Indices of the kept triangles around node `j`.
    pub fn triangles_of(&self, j: usize) -> &[u32] {
        &self.node_tri[self.node_tri_offsets[j]..self.node_tri_offsets[j + 1]]
    }
    /// Patch of node `j`: the nodes of its kept triangles, node `j` first
    /// (empty for an isolated node).
    pub fn patch(&self, j: usize) -> &[u32] {
        &self.patch_nodes[self.patch_offsets[j]..self.patch_offsets[j + 1]]
    }

    /// The `[gx, gy]` of each 3×2 block of `B̃_j` (1/m), in the order of
    /// [`Mesh::patch`]: computed on demand, for inspection and tests (the
    /// step works on the triangles directly, see
    /// [`Mesh::strain_increments`]).
    pub fn patch_gradients(&self, j: usize) -> Vec<[f64; 2]> {
        let pn = self.patch(j);
        let mut g = vec![[0.0; 2]; pn.len()];
        if !pn.is_empty() {
            let around = &self.node_tri[self.node_tri_offsets[j]..self.node_tri_offsets[j + 1]];
            add_gradients(
                (&self.positions, &self.triangles, around),
                self.smoothing_area[j],
                &mut g,
                |v| {
                    pn.iter()
                        .position(|&w| w == v)
                        .expect("the patch holds every vertex of its triangles")
                },
            );
        }
        g
    }
    /// All Delaunay triangles of the last rebuild, before the alpha filter.
    /// After a rebuild that follows a previous mesh these are the triangles
    /// among nodes of the Delaunay triangulation of the nodes and a far
    /// frame: spade's triangles of the nodes but for hull triangles whose
    /// circumcircle reaches the frame (none the alpha filter keeps).
    pub fn delaunay_triangles(&self) -> &[[u32; 3]] {
        &self.delaunay
    }

    /// Strain increments `Δε_j = B̃_j Δu` as engineering components
    /// `[Δε_xx, Δε_yy, Δγ_xy]`, one per node (zero at an isolated node).
    pub fn strain_increments(&self, du: &[[f64; 2]], out: &mut [[f64; 3]]) {
        self.increments(du, false, out);
    }

    /// Incrementally objective strain increments: the symmetric part of
    /// the displacement-increment gradient on the mid-step configuration
    /// (Hughes & Winget 1980): with `L = ∇Δu` the smoothed gradient on the
    /// start-of-step mesh, `L_½ = L (I + L/2)⁻¹` and `Δε = sym(L_½)`, exact
    /// zero for a rigid rotation of any angle; [`Mesh::strain_increments`]
    /// gives `Δε = sym(L)`, which a rotation by `Δθ` strains by `−Δθ²/2`
    /// (method.md, as in the paper).
    pub fn objective_strain_increments(&self, du: &[[f64; 2]], out: &mut [[f64; 3]]) {
        self.increments(du, true, out);
    }

    fn increments(&self, du: &[[f64; 2]], midpoint: bool, out: &mut [[f64; 3]]) {
        debug_assert_eq!(du.len(), self.n_nodes);
        debug_assert_eq!(out.len(), self.n_nodes);
        let one = |j: usize| -> [f64; 3] {
            let around = self.triangles_of(j);
            if around.is_empty() {
                return [0.0; 3];
            }
            // L = [[l00, l01], [l10, l11]], l_ab = ∂Δu_a/∂x_b: the sum over
            // the node's triangles of (A_k/3) ∇Δu on triangle k, over Ã_j
            // (the 1/6 of `third_gradient` taken out of the sum).
            let mut l = [0.0; 4];
            for &k in around {
                let t = &self.triangles[k as usize];
                let p = self.corners(t);
                for (a, &v) in t.iter().enumerate() {
                    let g = six_third_gradient(&p, a);
                    let d = du[v as usize];
                    l[0] += g[0] * d[0];
                    l[1] += g[1] * d[0];
                    l[2] += g[0] * d[1];
                    l[3] += g[1] * d[1];
                }
            }
            let inv = 1.0 / (6.0 * self.smoothing_area[j]);
            l.iter_mut().for_each(|v| *v *= inv);
            if !midpoint {
                return [l[0], l[3], l[1] + l[2]];
            }
            // (I + L/2)⁻¹ = adj / det.
            let (a, b, c, d) = (1.0 + 0.5 * l[0], 0.5 * l[1], 0.5 * l[2], 1.0 + 0.5 * l[3]);
            let det = a * d - b * c;
            if det > 0.0 {
                let inv = [d / det, -b / det, -c / det, a / det];
                l = [
                    l[0] * inv[0] + l[1] * inv[2],
                    l[0] * inv[1] + l[1] * inv[3],
                    l[2] * inv[0] + l[3] * inv[2],
                    l[2] * inv[1] + l[3] * inv[3],
                ];
            }
            [l[0], l[3], l[1] + l[2]]
        };
        if self.n_nodes >= PAR_MIN {
            out.par_iter_mut()
                .with_min_len(512)
                .enumerate()
                .for_each(|(j, o)| *o = one(j));
        } else {
            for (j, o) in out.iter_mut().enumerate() {
                *o = one(j);
            }
        }
    }

    /// The positions of triangle `t`'s vertices at the last rebuild.
    fn corners(&self, t: &[u32; 3]) -> [[f64; 2]; 3] {
        let x = &self.positions;
        [x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]]
    }

    /// Internal forces `f_int,i = Σ_j Ã_j B̃_jiᵀ σ_j` (N per metre of
    /// thickness), with `stress[j] = [σ_xx, σ_yy, σ_xy]` in Pa. With
    /// `Ã_j B̃_j = Σ_k (A_k/3) B_k` over the triangles `k` of node `j`, the
    /// sum is one over node `i`'s own triangles:
    /// `f_int,i = Σ_k (A_k/3) B_kiᵀ (σ_a + σ_b + σ_c)` (`a, b, c` the
    /// triangle's nodes). Gathered per node, so it runs in parallel and is
    /// deterministic.
    pub fn internal_forces(&self, stress: &[[f64; 3]], out: &mut [[f64; 2]]) {
        debug_assert_eq!(stress.len(), self.n_nodes);
        debug_assert_eq!(out.len(), self.n_nodes);
        let one = |i: usize| -> [f64; 2] {
            let mut f = [0.0; 2];
            for &k in self.triangles_of(i) {
                let t = &self.triangles[k as usize];
                let a = t.iter().position(|&v| v as usize == i).unwrap_or(0);
                let g = six_third_gradient(&self.corners(t), a);
                let (s0, s1, s2) = (
                    stress[t[0] as usize],
                    stress[t[1] as usize],
                    stress[t[2] as usize],
                );
                let s = [
                    s0[0] + s1[0] + s2[0],
                    s0[1] + s1[1] + s2[1],
                    s0[2] + s1[2] + s2[2],
                ];
                f[0] += g[0] * s[0] + g[1] * s[2];
                f[1] += g[1] * s[1] + g[0] * s[2];
            }
            [f[0] / 6.0, f[1] / 6.0]
        };
        if self.n_nodes >= PAR_MIN {
            out.par_iter_mut()
                .with_min_len(512)
                .enumerate()
                .for_each(|(i, o)| *o = one(i));
        } else {
            for (i, o) in out.iter_mut().enumerate() {
                *o = one(i);
            }
        }
    }

    /// Mesh-quality figures of the kept triangles.
    pub fn quality(&self, x: &[[f64; 2]]) -> MeshQuality {
        MeshQuality::of(x, &self.triangles, self.h_min)
    }
}

/// What [`fill_patches`] reads.
struct PatchCtx<'a> {
    tris: &'a [[u32; 3]],
    off: &'a [usize],
    nt: &'a [u32],
    patch_offsets: &'a [usize],
}

/// Fills the patches of nodes `lo..hi` into `nodes` (which starts at
/// `patch_offsets[lo]`): node `j`, then the other vertices of its triangles
/// in the order of first appearance; split for rayon without allocating.
fn fill_patches(c: &PatchCtx<'_>, lo: usize, hi: usize, nodes: &mut [u32]) {
    if hi - lo > 1024 {
        let mid = lo + (hi - lo) / 2;
        let (n1, n2) = nodes.split_at_mut(c.patch_offsets[mid] - c.patch_offsets[lo]);
        rayon::join(
            || fill_patches(c, lo, mid, n1),
            || fill_patches(c, mid, hi, n2),
        );
        return;
    }
    let base = c.patch_offsets[lo];
    for j in lo..hi {
        let r = c.patch_offsets[j] - base..c.patch_offsets[j + 1] - base;
        if r.is_empty() {
            continue;
        }
        let pn = &mut nodes[r];
        pn[0] = j as u32;
        let mut used = 1;
        for &k in &c.nt[c.off[j]..c.off[j + 1]] {
            for &v in &c.tris[k as usize] {
                if !pn[..used].contains(&v) {
                    debug_assert!(used < pn.len());
                    pn[used] = v;
                    used += 1;
                }
            }
        }
        debug_assert_eq!(used, pn.len());
    }
}

/// `Ã_j` of a node from the areas of its kept triangles `around`.
fn smoothing_area_of(around: &[u32], areas: &[f64]) -> f64 {
    around.iter().map(|&k| areas[k as usize] / 3.0).sum()
}

/// Zeroes node `j`'s gradients `pg` (its patch, in slot order) and adds the
/// `(A_k/3) B_k / Ã_j` blocks of each of its triangles, in triangle and
/// vertex order, at the slot `slot(vertex)` names: the one sum that a
/// full rebuild and a rebuild on the previous topology both compute.
fn add_gradients(
    (x, tris, around): (&[[f64; 2]], &[[u32; 3]], &[u32]),
    smoothing_area: f64,
    pg: &mut [[f64; 2]],
    mut slot: impl FnMut(u32) -> usize,
) {
    pg.iter_mut().for_each(|g| *g = [0.0; 2]);
    let inv = 1.0 / smoothing_area;
    for &k in around {
        let t = &tris[k as usize];
        let p = [x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]];
        for (a, &v) in t.iter().enumerate() {
            let g = third_gradient(&p, a);
            let s = slot(v);
            pg[s][0] += g[0] * inv;
            pg[s][1] += g[1] * inv;
        }
    }
}

/// `(A_k/3) B_k` of vertex `a` of a triangle with corners `p`
/// (counter-clockwise): `[(y_{a+1} − y_{a+2}) / 6, (x_{a+2} − x_{a+1}) / 6]`,
/// m (the gradient of the vertex's linear shape function times a third of
/// the triangle's area).
fn third_gradient(p: &[[f64; 2]; 3], a: usize) -> [f64; 2] {
    let g = six_third_gradient(p, a);
    [g[0] / 6.0, g[1] / 6.0]
}

/// Six times [`third_gradient`]: `[y_{a+1} − y_{a+2}, x_{a+2} − x_{a+1}]`
/// (the step's sums take the 1/6 out).
fn six_third_gradient(p: &[[f64; 2]; 3], a: usize) -> [f64; 2] {
    let (p1, p2) = (p[(a + 1) % 3], p[(a + 2) % 3]);
    [p1[1] - p2[1], p2[0] - p1[0]]
}

/// Runs `f(j, out_j)` for every node `j` in `lo..hi`, where `out_j` is node
/// `j`'s CSR range of `out` (which starts at `offsets[lo]`), in parallel.
pub(crate) fn split_fill<T: Send, F: Fn(usize, &mut [T]) + Sync>(
    offsets: &[usize],
    lo: usize,
    hi: usize,
    out: &mut [T],
    f: &F,
) {
    if hi - lo > 1024 {
        let mid = lo + (hi - lo) / 2;
        let (a, b) = out.split_at_mut(offsets[mid] - offsets[lo]);
        rayon::join(
            || split_fill(offsets, lo, mid, a, f),
            || split_fill(offsets, mid, hi, b, f),
        );
        return;
    }
    let base = offsets[lo];
    for j in lo..hi {
        f(j, &mut out[offsets[j] - base..offsets[j + 1] - base]);
    }
}

/// Triangles per chunk of [`Mesh::alpha_filter`].
const FILTER_CHUNK: usize = 4096;

/// What [`compact`] reads.
struct CompactCtx<'a> {
    x: &'a [[f64; 2]],
    tris: &'a [[u32; 3]],
    keep: &'a [bool],
}

/// The kept triangles of chunks `lo..hi` (`chunks[c]`: where chunk `c`'s
/// first one goes, relative to `chunks[0]`, the start of `out`) with their
/// areas.
fn compact(
    c: &CompactCtx<'_>,
    lo: usize,
    hi: usize,
    chunks: &[(usize, f64, usize)],
    out: &mut [[u32; 3]],
    area: &mut [f64],
) {
    if hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        let cut = chunks[mid - lo].0 - chunks[0].0;
        let (c1, c2) = chunks.split_at(mid - lo);
        let (o1, o2) = out.split_at_mut(cut);
        let (a1, a2) = area.split_at_mut(cut);
        rayon::join(
            || compact(c, lo, mid, c1, o1, a1),
            || compact(c, mid, hi, c2, o2, a2),
        );
        return;
    }
    if hi == lo {
        return;
    }
    let r = lo * FILTER_CHUNK..((lo + 1) * FILTER_CHUNK).min(c.tris.len());
    let kept = c.tris[r.clone()].iter().zip(&c.keep[r]).filter(|(_, &k)| k);
    for ((o, a), (t, _)) in out.iter_mut().zip(area.iter_mut()).zip(kept) {
        *o = *t;
        *a = signed_area(c.x, t);
    }
}

fn next_after(t: &[u32; 3], v: u32) -> u32 {
    let a = t.iter().position(|&w| w == v).expect("vertex of triangle");
    t[(a + 1) % 3]
}

fn prev_before(t: &[u32; 3], v: u32) -> u32 {
    let a = t.iter().position(|&w| w == v).expect("vertex of triangle");
    t[(a + 2) % 3]
}

/// Signed area of triangle `t` (positive when counter-clockwise), m².
pub fn signed_area(x: &[[f64; 2]], t: &[u32; 3]) -> f64 {
    let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

fn edge_lengths(x: &[[f64; 2]], t: &[u32; 3]) -> [f64; 3] {
    let d = |i: usize, j: usize| {
        let (p, q) = (x[t[i] as usize], x[t[j] as usize]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
    };
    [d(1, 2), d(2, 0), d(0, 1)]
}

/// Area and circumradius `R = abc / (4A)` of triangle `t`.
pub fn area_circumradius(x: &[[f64; 2]], t: &[u32; 3]) -> (f64, f64) {
    let a = signed_area(x, t);
    let l = edge_lengths(x, t);
    let r = if a > 0.0 {
        l[0] * l[1] * l[2] / (4.0 * a)
    } else {
        f64::INFINITY
    };
    (a, r)
}
