//! Near-degenerate node clouds and exact checks of a mesh's Delaunay
//! triangulation, shared by `tests/mesh_degenerate.rs` (the repair against
//! spade) and `tests/mesh_cgal.rs` (against CGAL). Exact predicates are the
//! `robust` crate's (adaptive exact, Shewchuk's).
#![allow(dead_code)]

use std::collections::{BTreeSet, HashMap};
use std::f64::consts::PI;

use nspfem::mesh::Mesh;

use super::rng_common::SplitMix64;

/// Below this hysteresis tolerance (rad) the repair decides on exact
/// predicates only (`HYSTERESIS_RESOLUTION` of `src/mesh/repair.rs`).
pub const RESOLUTION: f64 = 1e-12;

pub fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let p = |q: [f64; 2]| robust::Coord { x: q[0], y: q[1] };
    robust::orient2d(p(a), p(b), p(c))
}

/// Positive when `d` is strictly inside the circumcircle of the CCW `abc`.
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let p = |q: [f64; 2]| robust::Coord { x: q[0], y: q[1] };
    robust::incircle(p(a), p(b), p(c), p(d))
}

fn sym(r: &mut SplitMix64, a: f64) -> f64 {
    if a == 0.0 {
        0.0
    } else {
        r.range(-a, a)
    }
}

/// `nx × ny` square lattice of spacing `h`, each coordinate moved by a
/// uniform offset in `[-jitter, jitter]`.
pub fn square(nx: usize, ny: usize, h: f64, jitter: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut r = SplitMix64(seed);
    let mut x = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            x.push([
                i as f64 * h + sym(&mut r, jitter),
                j as f64 * h + sym(&mut r, jitter),
            ]);
        }
    }
    x
}

/// Triangular (equilateral) lattice of spacing `h`, jittered; with
/// `straight_sides` the first and last rows and columns are left
/// unjittered (a hull without long thin triangles, which the repair's
/// frame may take: see `Mesh::delaunay_triangles`).
pub fn triangular(
    nx: usize,
    ny: usize,
    h: f64,
    jitter: f64,
    straight_sides: bool,
    seed: u64,
) -> Vec<[f64; 2]> {
    let mut r = SplitMix64(seed);
    let dy = h * 0.75f64.sqrt();
    let mut x = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let side = j == 0 || j == ny - 1 || i == 0 || i == nx - 1;
            let jit = if straight_sides && side { 0.0 } else { jitter };
            x.push([
                (i as f64 + 0.5 * (j % 2) as f64) * h + sym(&mut r, jit),
                j as f64 * dy + sym(&mut r, jit),
            ]);
        }
    }
    x
}

/// A rectangle `1 × 0.6` whose sides carry nodes at `h / 4` (exactly
/// collinear on `x = 0`, `y = 0`, `y = 0.6` and `x = 1`), a horizontal
/// interior run at `h / 3` on `y = 0.25`, and a lattice jittered by `0.2 h`
/// between (kept `0.4 h` off the interior run), `h = 0.02`.
pub fn collinear_runs(seed: u64) -> (Vec<[f64; 2]>, f64) {
    let h = 0.02;
    let mut r = SplitMix64(seed);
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
                x.push([p[0] + sym(&mut r, 0.2 * h), p[1] + sym(&mut r, 0.2 * h)]);
            }
        }
    }
    (x, h)
}

/// A nearly coincident partner: `(anchor, distance, direction)`.
pub type Partner = (usize, f64, f64);

/// A triangular lattice (interior jittered by `0.1 h`, straight sides) with 24 nodes given a partner at `1e-6 h`, `1e-9 h` and
/// `1e-12 h` (8 each, random directions). Returns the cloud, `h` and the
/// partners as `(anchor, distance, direction)`, the partner of entry `m`
/// being node `base + m` (`base` the lattice's node count).
pub fn close_pairs(seed: u64) -> (Vec<[f64; 2]>, f64, Vec<Partner>) {
    let h = 0.02;
    let mut r = SplitMix64(seed);
    let mut x = triangular(40, 30, h, 0.1 * h, true, seed + 1);
    let mut partner = Vec::new();
    for (m, d) in [1e-6, 1e-9, 1e-12].iter().enumerate() {
        for q in 0..8 {
            // Anchors off the hull: rows 2..28, columns 2..38.
            let k = 8 * m + q;
            let i = (2 + (7 * k) % 26) * 40 + 2 + (11 * k) % 36;
            let a = 2.0 * PI * r.uniform();
            x.push([x[i][0] + d * h * a.cos(), x[i][1] + d * h * a.sin()]);
            partner.push((i, d * h, a));
        }
    }
    (x, h, partner)
}

/// Even steps: a translation exact in floating point for coordinates on a
/// grid of `2^-7` below 2^40 (keeps exact cocircularity and collinearity);
/// odd steps: a rotation by 0.7 mrad about the centre of the box and a
/// jitter of `1e-15 h`.
pub fn rigid(h: f64, seed: u64) -> impl FnMut(usize, &mut [[f64; 2]]) {
    let mut r = SplitMix64(seed);
    move |step, x| {
        if step % 2 == 0 {
            for p in x.iter_mut() {
                p[0] += 0.0078125;
                p[1] -= 0.00390625;
            }
        } else {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in x.iter() {
                for c in 0..2 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
            let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
            let (s, co) = 7e-4f64.sin_cos();
            for p in x.iter_mut() {
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                p[0] = c[0] + co * dx - s * dy + sym(&mut r, 1e-15 * h);
                p[1] = c[1] + s * dx + co * dy + sym(&mut r, 1e-15 * h);
            }
        }
    }
}

/// Area of the convex hull of `x` (monotone chain, exact orientation).
pub fn hull_area(x: &[[f64; 2]]) -> f64 {
    let mut p: Vec<[f64; 2]> = x.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && orient(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let m = hull.len();
    (0..m)
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % m]);
            0.5 * (a[0] * b[1] - b[0] * a[1])
        })
        .sum()
}

fn angle(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (u, w) = ([a[0] - o[0], a[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
    (u[0] * w[1] - u[1] * w[0])
        .abs()
        .atan2(u[0] * w[0] + u[1] * w[1])
}

fn circumradius(x: &[[f64; 2]], t: [u32; 3]) -> f64 {
    let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
    let l = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs();
    l(a, b) * l(b, c) * l(c, a) / (4.0 * area)
}

/// What [`check_triangulation`] found.
#[derive(Debug, Default)]
pub struct Found {
    pub triangles: usize,
    pub interior_edges: usize,
    /// Interior edges with `incircle = 0` exactly.
    pub cocircular: usize,
    /// Interior edges with `incircle > 0`, within the tolerance.
    pub kept: usize,
    /// Largest `α + β − π` of those (rad).
    pub worst: f64,
    /// The vertices of their quads.
    pub kept_vertices: BTreeSet<u32>,
    /// Σ triangle areas and the convex hull's area.
    pub area: f64,
    pub hull: f64,
    /// Interior edges with `incircle < 0` whose two triangles have a
    /// circumradius below `r_small` (sorted vertex pairs).
    pub strict_small: BTreeSet<(u32, u32)>,
}

/// Asserts that `tris` is a valid triangulation of the nodes `x` covering
/// their convex hull (every triangle strictly CCW by the exact predicate,
/// every directed edge once, so each edge in at most two triangles with
/// opposite orientations, areas summing to the hull's to `1e-12`
/// relative), and Delaunay: every edge shared by two triangles has exact
/// `incircle ≤ 0`, or, when `tol` is at least [`RESOLUTION`], opposite
/// angles summing to at most `π + tol` (a diagonal the hysteresis kept).
pub fn check_triangulation(
    name: &str,
    x: &[[f64; 2]],
    tris: &[[u32; 3]],
    tol: f64,
    r_small: f64,
) -> Found {
    let p = |i: u32| x[i as usize];
    let mut f = Found {
        triangles: tris.len(),
        ..Found::default()
    };
    let mut dir: HashMap<(u32, u32), (u32, usize)> = HashMap::with_capacity(3 * tris.len());
    for (k, t) in tris.iter().enumerate() {
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        assert!(orient(a, b, c) > 0.0, "{name}: triangle {t:?} is not CCW");
        f.area += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
        for e in 0..3 {
            let key = (t[(e + 1) % 3], t[(e + 2) % 3]);
            assert!(
                dir.insert(key, (t[e], k)).is_none(),
                "{name}: directed edge {key:?} in two triangles"
            );
        }
    }
    for (&(a, b), &(c, tc)) in &dir {
        if a > b {
            continue;
        }
        let Some(&(d, td)) = dir.get(&(b, a)) else {
            continue;
        };
        f.interior_edges += 1;
        let s = incircle(p(c), p(a), p(b), p(d));
        if s < 0.0 {
            if circumradius(x, tris[tc]) < r_small && circumradius(x, tris[td]) < r_small {
                f.strict_small.insert((a, b));
            }
        } else if s == 0.0 {
            f.cocircular += 1;
        } else {
            let excess = angle(p(c), p(a), p(b)) + angle(p(d), p(a), p(b)) - PI;
            assert!(
                tol >= RESOLUTION && excess <= tol + 1e-12,
                "{name}: edge ({a}, {b}) is not Delaunay: α + β − π = {excess:e} rad \
                 (hysteresis {tol})"
            );
            f.kept += 1;
            f.worst = f.worst.max(excess);
            f.kept_vertices.extend([a, b, c, d]);
        }
    }
    f.hull = hull_area(x);
    assert!(
        (f.area - f.hull).abs() <= 1e-12 * f.hull,
        "{name}: Σ triangle areas {:e} vs hull area {:e}",
        f.area,
        f.hull
    );
    f
}

pub fn sorted_set(tris: &[[u32; 3]]) -> BTreeSet<[u32; 3]> {
    tris.iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect()
}

/// Σ areas of the kept triangles of `mesh`.
pub fn kept_area(mesh: &Mesh) -> f64 {
    mesh.triangle_areas().iter().sum()
}
