//! The re-mesh by repair (edge flips on the previous Delaunay triangulation
//! of the nodes and a far frame, `src/mesh/repair.rs`) gives spade's mesh of
//! the moved nodes: at every step of moving clouds (random points, so no
//! cocircular quad decides; the hysteresis tolerance is set to 1e-9 rad) the
//! kept triangles are spade's, and so is every Delaunay triangle with a
//! circumradius below a tenth of the cloud (only hull triangles that reach
//! the frame may differ), including steps where nodes cross edges (the
//! repair gives up and spade triangulates from scratch).

use std::collections::BTreeSet;

use nspfem::mesh::Mesh;

mod rng_common;
use rng_common::SplitMix64 as Rng;

fn set(tris: &[[u32; 3]]) -> BTreeSet<[u32; 3]> {
    tris.iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect()
}

fn circumradius(x: &[[f64; 2]], t: &[u32; 3]) -> f64 {
    let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
    let l = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs();
    l(a, b) * l(b, c) * l(c, a) / (4.0 * area)
}

/// Moves the cloud `steps` times by `motion` and checks every repaired or
/// rebuilt mesh against a fresh spade triangulation. Returns the number of
/// repaired steps.
fn follow(
    name: &str,
    mut x: Vec<[f64; 2]>,
    h: f64,
    steps: usize,
    mut motion: impl FnMut(usize, &mut [[f64; 2]]),
) -> usize {
    let tol = 1e-9;
    let alpha = 1.5;
    let mut prev = Mesh::build(&x, h, alpha).unwrap();
    let mut next = Mesh::default();
    let mut repaired = 0;
    for k in 0..steps {
        motion(k, &mut x);
        next.rebuild_from(&x, h, alpha, Some((&prev, tol))).unwrap();
        let fresh = Mesh::build(&x, h, alpha).unwrap();
        assert_eq!(
            set(next.triangles()),
            set(fresh.triangles()),
            "{name}, step {k}: kept triangles differ from spade's (repaired: {})",
            next.repaired()
        );
        let small = |tris: &[[u32; 3]]| -> BTreeSet<[u32; 3]> {
            set(tris)
                .into_iter()
                .filter(|t| circumradius(&x, t) < 0.1)
                .collect()
        };
        let (a, b) = (
            small(next.delaunay_triangles()),
            small(fresh.delaunay_triangles()),
        );
        assert!(
            a == b,
            "{name}, step {k}: {} Delaunay triangles differ from spade's (repaired: {})",
            a.symmetric_difference(&b).count(),
            next.repaired()
        );
        if next.repaired() {
            repaired += 1;
        }
        std::mem::swap(&mut prev, &mut next);
    }
    eprintln!("{name}: {repaired} of {steps} steps repaired, the rest rebuilt by spade");
    repaired
}

#[test]
fn repaired_mesh_is_spades_delaunay_triangulation() {
    let n = 3000;
    let h = 1.0 / (n as f64).sqrt();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let x: Vec<[f64; 2]> = (0..n).map(|_| [rng.uniform(), rng.uniform()]).collect();

    // Slow shear and rotation with a random jitter of 2 % of h per step. A
    // random cloud has pairs of nodes far closer than h, which swap places
    // within a step: those steps fall back to spade.
    let mut r = Rng(12345);
    let shear = move |x: &mut [[f64; 2]], r: &mut Rng, jitter: f64| {
        for p in x.iter_mut() {
            let (px, py) = (p[0], p[1]);
            p[0] = px + 0.002 * py + jitter * (r.uniform() - 0.5);
            p[1] = py + 0.002 * px + jitter * (r.uniform() - 0.5);
        }
    };
    follow("random cloud, shear + jitter", x.clone(), h, 40, |_, x| {
        shear(x, &mut r, 0.02 * h)
    });
    // A node set with a minimum spacing (a triangular lattice jittered by
    // 30 % of h, as a generator or gmsh gives): every step after the first
    // (which builds the frame) is a repair.
    let hl = 0.02;
    let mut lat = Vec::new();
    let mut r = Rng(31);
    for j in 0..60 {
        for i in 0..50 {
            let x0 = (i as f64 + 0.5 * (j % 2) as f64) * hl;
            let y0 = j as f64 * hl * 0.75f64.sqrt();
            lat.push([
                x0 + 0.3 * hl * (r.uniform() - 0.5),
                y0 + 0.3 * hl * (r.uniform() - 0.5),
            ]);
        }
    }
    let mut r = Rng(5);
    let repaired = follow("jittered lattice, shear + jitter", lat, hl, 40, |_, x| {
        shear(x, &mut r, 0.02 * hl)
    });
    assert_eq!(repaired, 39, "only {repaired} of 40 steps repaired");

    // Jitter of 60 % of h: nodes cross edges, the repair gives up at some
    // steps and spade rebuilds.
    let mut r = Rng(777);
    let repaired = follow("large jitter", x.clone(), h, 10, |_, x| {
        for p in x.iter_mut() {
            p[0] += 0.6 * h * (r.uniform() - 0.5);
            p[1] += 0.6 * h * (r.uniform() - 0.5);
        }
    });
    assert!(repaired < 10, "large jitter never fell back to spade");

    // The hull shrinks and grows: every node scaled about the centre, the
    // boundary nodes jittered outward and inward.
    let mut r = Rng(4242);
    follow("breathing hull", x, h, 40, |k, x| {
        let f = if (k / 10) % 2 == 0 {
            1.003
        } else {
            1.0 / 1.003
        };
        for p in x.iter_mut() {
            let edge = p[0].min(p[1]).min(1.0 - p[0]).min(1.0 - p[1]) < 2.0 * h;
            let j = if edge { 0.05 } else { 0.01 };
            p[0] = 0.5 + f * (p[0] - 0.5) + j * h * (r.uniform() - 0.5);
            p[1] = 0.5 + f * (p[1] - 0.5) + j * h * (r.uniform() - 0.5);
        }
    });
}

/// On a jittered square lattice (near-cocircular quads everywhere) with the
/// default hysteresis, the repaired mesh keeps every edge within the
/// tolerance of Delaunay and keeps the previous diagonals where they are.
#[test]
fn repair_keeps_lattice_diagonals_within_the_hysteresis() {
    let (nx, ny, h) = (60, 30, 0.1);
    let mut rng = Rng(99);
    let mut x = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            x.push([i as f64 * h, j as f64 * h]);
        }
    }
    let tol = nspfem::mesh::DEFAULT_FLIP_HYSTERESIS;
    let mut prev = Mesh::build(&x, h, 1.5).unwrap();
    let first = set(prev.triangles());
    let mut next = Mesh::default();
    for step in 0..20 {
        for p in x.iter_mut() {
            p[0] += 1e-4 * h * (rng.uniform() - 0.5);
            p[1] += 1e-4 * h * (rng.uniform() - 0.5);
        }
        next.rebuild_from(&x, h, 1.5, Some((&prev, tol))).unwrap();
        // The first rebuild after Mesh::build triangulates with the frame.
        assert_eq!(next.repaired(), step > 0, "step {step}");
        // Every interior edge: opposite angles sum to at most π + tol.
        let t = next.delaunay_triangles();
        let mut worst = f64::NEG_INFINITY;
        let mut by_edge = std::collections::HashMap::new();
        for (k, v) in t.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (v[(e + 1) % 3], v[(e + 2) % 3]);
                by_edge.insert((a, b), (k, v[e]));
            }
        }
        let ang = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
            let (u, w) = ([a[0] - o[0], a[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
            (u[0] * w[1] - u[1] * w[0])
                .abs()
                .atan2(u[0] * w[0] + u[1] * w[1])
        };
        for (&(a, b), &(_, c)) in &by_edge {
            if let Some(&(_, d)) = by_edge.get(&(b, a)) {
                let p = |i: u32| x[i as usize];
                let s = ang(p(c), p(a), p(b)) + ang(p(d), p(a), p(b));
                worst = worst.max(s - std::f64::consts::PI);
            }
        }
        assert!(worst <= tol, "an edge violates Delaunay by {worst} rad");
        std::mem::swap(&mut prev, &mut next);
    }
    assert_eq!(
        set(prev.triangles()),
        first,
        "the lattice diagonals changed"
    );
}
