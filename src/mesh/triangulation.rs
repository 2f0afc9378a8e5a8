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

/// Delaunay triangles of `x` (counter-clockwise node indices) into `out`.
///
/// spade merges coincident points: a node that coincides with another one is
/// left out of every triangle (the solver treats it as isolated for this step).
pub(crate) fn delaunay(x: &[[f64; 2]], out: &mut Vec<[u32; 3]>) -> Result<()> {
    let vertices: Vec<NodeVertex> = x
        .iter()
        .enumerate()
        .map(|(i, p)| NodeVertex {
            p: Point2::new(p[0], p[1]),
            id: i as u32,
        })
        .collect();
    let dt: DelaunayTriangulation<NodeVertex> = DelaunayTriangulation::bulk_load(vertices)
        .map_err(|e| Error::Mesh(format!("Delaunay triangulation failed: {e:?}")))?;
    out.clear();
    out.reserve(dt.num_inner_faces());
    for f in dt.inner_faces() {
        let v = f.vertices();
        out.push([v[0].data().id, v[1].data().id, v[2].data().id]);
    }
    Ok(())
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
