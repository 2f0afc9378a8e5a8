//! Delaunay triangulation of the node cloud with spade.

use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

use crate::error::{Error, Result};

/// A spade vertex that remembers which node it is.
#[derive(Clone, Copy, Debug)]
struct NodeVertex {
    p: Point2<f64>,
    id: u32,
}

impl HasPosition for NodeVertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// Hysteresis of [`delaunay`]: the tolerance (radians) and whether the
/// previous mesh had the edge between two nodes.
/// Buffers of [`delaunay`] kept between rebuilds.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    slot: Vec<u32>,
    flipped: Vec<bool>,
}

pub(crate) type KeepEdge<'a> = (f64, &'a dyn Fn(u32, u32) -> bool);

/// Delaunay triangles of `x` (counter-clockwise node indices) into `out`.
///
/// spade merges coincident points: a node that coincides with another one is
/// left out of every triangle (the solver treats it as isolated for this step).
/// The zero-area triangles spade puts along a straight stretch of its hull
/// (collinear nodes) are left out.
///
/// With `keep_edge = Some((tolerance, had_edge))`, an interior edge whose two
/// triangles are cocircular to within `tolerance` (radians: the sum of the two
/// angles opposite the edge is within `tolerance` of π) is flipped to the other
/// diagonal when the previous mesh had that diagonal and not this one. On a
/// regular lattice this stops the arbitrary choice between the two equally
/// Delaunay diagonals from changing at every step.
///
/// Returns the number of diagonals kept.
pub(crate) fn delaunay(
    x: &[[f64; 2]],
    out: &mut Vec<[u32; 3]>,
    keep_edge: Option<KeepEdge<'_>>,
    scratch: &mut Scratch,
) -> Result<usize> {
    let dt = bulk_load(x.iter())?;
    out.clear();
    out.reserve(dt.num_inner_faces());
    let slot = &mut scratch.slot;
    slot.clear();
    slot.resize(dt.num_all_faces(), u32::MAX);
    for f in dt.inner_faces() {
        let v = f.vertices();
        let t = [v[0].data().id, v[1].data().id, v[2].data().id];
        // spade fills a straight stretch of its hull with zero-area
        // triangles of collinear nodes: they are no part of the mesh.
        let p = |i: u32| x[i as usize];
        if orient(p(t[0]), p(t[1]), p(t[2])) <= 0.0 {
            continue;
        }
        slot[f.fix().index()] = out.len() as u32;
        out.push(t);
    }
    let Some((tol, had_edge)) = keep_edge else {
        return Ok(0);
    };
    let flipped = &mut scratch.flipped;
    flipped.clear();
    flipped.resize(out.len(), false);
    let mut flips = 0;
    for e in dt.undirected_edges() {
        let d = e.as_directed();
        let (f1, f2) = (d.face(), d.rev().face());
        let (Some(f1), Some(f2)) = (f1.as_inner(), f2.as_inner()) else {
            continue;
        };
        let (k1, k2) = (slot[f1.fix().index()], slot[f2.fix().index()]);
        if k1 == u32::MAX || k2 == u32::MAX {
            continue;
        }
        let (k1, k2) = (k1 as usize, k2 as usize);
        if flipped[k1] || flipped[k2] {
            continue;
        }
        let (a, b) = (d.from().data().id, d.to().data().id);
        let (Some(c), Some(e2)) = (d.opposite_vertex(), d.rev().opposite_vertex()) else {
            continue;
        };
        let (c, dd) = (c.data().id, e2.data().id);
        // Most edges were already in the previous mesh: test that first.
        if had_edge(a, b) || !had_edge(c, dd) {
            continue;
        }
        let p = |i: u32| x[i as usize];
        let margin = angle(p(c), p(a), p(b)) + angle(p(dd), p(a), p(b)) - std::f64::consts::PI;
        if margin.abs() >= tol {
            continue;
        }
        // Quad a → dd → b → c (counter-clockwise); diagonal c–dd.
        let t1 = [a, dd, c];
        let t2 = [dd, b, c];
        if orient(p(t1[0]), p(t1[1]), p(t1[2])) <= 0.0
            || orient(p(t2[0]), p(t2[1]), p(t2[2])) <= 0.0
        {
            continue;
        }
        out[k1] = t1;
        out[k2] = t2;
        flipped[k1] = true;
        flipped[k2] = true;
        flips += 1;
    }
    Ok(flips)
}

/// Delaunay triangles of the nodes `x` and the four `frame` points (indices
/// `x.len()..x.len() + 4`), counter-clockwise, into `out`. Returns whether
/// every point is a vertex and every triangle has a positive area (else
/// `out` is no triangulation of all of them).
pub(crate) fn delaunay_framed(
    x: &[[f64; 2]],
    frame: &[[f64; 2]; 4],
    out: &mut Vec<[u32; 3]>,
) -> Result<bool> {
    let n = x.len();
    let dt = bulk_load(x.iter().chain(frame.iter()))?;
    let p = |i: u32| {
        let i = i as usize;
        if i < n {
            x[i]
        } else {
            frame[i - n]
        }
    };
    out.clear();
    out.reserve(dt.num_inner_faces());
    let mut positive = true;
    for f in dt.inner_faces() {
        let v = f.vertices();
        let t = [v[0].data().id, v[1].data().id, v[2].data().id];
        positive &= orient(p(t[0]), p(t[1]), p(t[2])) > 0.0;
        out.push(t);
    }
    Ok(positive && dt.num_vertices() == n + 4)
}

/// spade's Delaunay triangulation of `points`, each vertex remembering its
/// index. spade takes its vertices by value and builds its own structure:
/// these two allocations per triangulation are spade's; every other buffer
/// is reused.
fn bulk_load<'a>(
    points: impl Iterator<Item = &'a [f64; 2]>,
) -> Result<DelaunayTriangulation<NodeVertex>> {
    let vertices: Vec<NodeVertex> = points
        .enumerate()
        .map(|(i, p)| NodeVertex {
            p: Point2::new(flush(p[0]), flush(p[1])),
            id: i as u32,
        })
        .collect();
    DelaunayTriangulation::bulk_load(vertices)
        .map_err(|e| Error::Mesh(format!("Delaunay triangulation failed: {e:?}")))
}

/// spade refuses coordinates of magnitude below about 1e-142 other than
/// zero; a node that drifts by 1e-200 from 0 is put at 0 for the
/// triangulation (the node itself keeps its position).
fn flush(v: f64) -> f64 {
    if v.abs() < 1e-100 {
        0.0
    } else {
        v
    }
}

/// Angle at `o` between `o→a` and `o→b`, radians.
fn angle(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let u = [a[0] - o[0], a[1] - o[1]];
    let v = [b[0] - o[0], b[1] - o[1]];
    (u[0] * v[1] - u[1] * v[0])
        .abs()
        .atan2(u[0] * v[0] + u[1] * v[1])
}

pub(crate) fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

/// Indices of nodes that coincide exactly with an earlier node, as
/// `(duplicate, first)` pairs.
pub fn duplicate_nodes(x: &[[f64; 2]]) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| {
        x[a][0]
            .total_cmp(&x[b][0])
            .then(x[a][1].total_cmp(&x[b][1]))
            .then(a.cmp(&b))
    });
    let mut dups = Vec::new();
    let mut first = 0;
    for w in 1..order.len() {
        let (p, q) = (x[order[w - 1]], x[order[w]]);
        if p == q {
            dups.push((order[w], order[first]));
        } else {
            first = w;
        }
    }
    dups.sort();
    dups
}
