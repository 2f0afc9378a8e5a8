//! The re-mesh by repair (`src/mesh/repair.rs`) on near-degenerate node
//! sets, through the public mesh (`Mesh::rebuild_from`; the model refuses
//! nodes closer than `1e-6 h`, the mesh does not): cocircular square and
//! triangular lattices (exact, rounded and jittered by `1e-15 h`), long
//! collinear runs and nearly coincident pairs, moved over several steps by
//! exact translations and rotations.
//!
//! At every step the Delaunay triangulation of the mesh must be a valid
//! triangulation of the nodes (every triangle strictly counter-clockwise by
//! the exact `orient2d`, every edge in at most two triangles with opposite
//! orientations, areas summing to the convex hull's) and Delaunay (exact
//! `incircle ≤ 0` across every interior edge, but for diagonals the
//! hysteresis keeps, whose opposite angles sum to at most `π + tolerance`),
//! and agree with spade's triangulation from scratch: the same strictly
//! Delaunay edges between triangles of circumradius below `α h` (edges every
//! Delaunay triangulation has; the others are diagonals of cocircular quads,
//! free), the same kept region (Σ kept areas, boundary flags), the same kept
//! triangles where no quad is cocircular. Each cloud runs with the default
//! hysteresis and with `1e-13` rad, below the resolution of the angle test,
//! so that the repair decides by exact predicates only (a tolerance of 0
//! would skip the repair; `src/mesh/repair.rs` tests the repair with 0).
//! The Kinetic-level tests in `src/mesh/repair.rs` check the same clouds
//! with the frame (coverage of the frame's rectangle, exact).

use nspfem::mesh::{Mesh, DEFAULT_FLIP_HYSTERESIS};

#[path = "cgal/degenerate.rs"]
mod degenerate;
mod rng_common;
use degenerate::*;

const ALPHA: f64 = 1.5;
/// Exact: below the repair's resolution of the hysteresis.
const EXACT: f64 = 1e-13;

#[derive(Debug, Default)]
struct Totals {
    steps: usize,
    repaired: usize,
    flips: usize,
    /// Diagonals the hysteresis kept (non-Delaunay, within the tolerance).
    kept: usize,
    /// Exactly cocircular interior edges.
    cocircular: usize,
    /// Strictly Delaunay edges between small triangles compared with spade's.
    strict_compared: usize,
    /// Boundary flags that differ from spade's (at vertices of the quads
    /// the hysteresis kept).
    flags_differ: usize,
    /// Steps where the kept triangles were compared one by one.
    same_triangles: usize,
}

/// Moves `x` by `motion` for `steps` steps, rebuilding the mesh from the
/// previous one with hysteresis `tol` and checking it against spade's. The
/// first rebuild triangulates with the frame (spade), the next ones repair.
fn follow(
    name: &str,
    mut x: Vec<[f64; 2]>,
    h: f64,
    steps: usize,
    tol: f64,
    mut motion: impl FnMut(usize, &mut [[f64; 2]]),
) -> Totals {
    let mut prev = Mesh::build(&x, h, ALPHA).unwrap();
    let mut next = Mesh::default();
    let mut sum = Totals::default();
    for step in 0..steps {
        motion(step, &mut x);
        next.rebuild_from(&x, h, ALPHA, Some((&prev, tol))).unwrap();
        let what = format!("{name}, tolerance {tol:e}, step {step}");
        let r = check_triangulation(&what, &x, next.delaunay_triangles(), tol, ALPHA * h);
        let fresh = Mesh::build(&x, h, ALPHA).unwrap();
        let s = check_triangulation(
            &format!("{what} (spade)"),
            &x,
            fresh.delaunay_triangles(),
            0.0,
            ALPHA * h,
        );
        sum.steps += 1;
        if next.repaired() {
            sum.repaired += 1;
            sum.flips += next.kept_diagonals();
        }
        sum.kept += r.kept;
        sum.cocircular += r.cocircular;
        if r.kept == 0 {
            assert_eq!(
                r.strict_small, s.strict_small,
                "{what}: strictly Delaunay edges differ from spade's"
            );
            sum.strict_compared += r.strict_small.len();
        }
        let (a, b) = (kept_area(&next), kept_area(&fresh));
        assert!(
            (a - b).abs() <= 1e-12 * b,
            "{what}: Σ kept areas {a:e} vs spade's {b:e}"
        );
        let differ: Vec<usize> = (0..x.len())
            .filter(|&j| next.boundary()[j] != fresh.boundary()[j])
            .collect();
        // Where the hysteresis kept a diagonal, the area filter may drop
        // other (tiny) triangles than spade's.
        assert!(
            differ
                .iter()
                .all(|&j| r.kept_vertices.contains(&(j as u32))),
            "{what}: boundary flags of {differ:?} differ from spade's (kept quads' vertices: {:?})",
            r.kept_vertices
        );
        sum.flags_differ += differ.len();
        if r.kept == 0 && r.cocircular == 0 && s.cocircular == 0 {
            assert_eq!(
                sorted_set(next.triangles()),
                sorted_set(fresh.triangles()),
                "{what}: kept triangles differ from spade's"
            );
            sum.same_triangles += 1;
        }
        std::mem::swap(&mut prev, &mut next);
    }
    eprintln!("{name}, tolerance {tol:e}: {sum:?}");
    sum
}

#[test]
fn repaired_square_lattices_are_delaunay_and_spades() {
    for tol in [DEFAULT_FLIP_HYSTERESIS, EXACT] {
        // A binary spacing: every square exactly cocircular, also after the
        // exact translations of the even steps.
        let h = 0.125;
        let s = follow(
            "square h = 1/8",
            square(40, 24, h, 0.0, 1),
            h,
            6,
            tol,
            rigid(h, 2),
        );
        assert_eq!(s.repaired, 5, "{s:?}");
        assert!(s.cocircular > 0, "{s:?}");
        // A decimal spacing: the rounded coordinates still form a tensor
        // grid (exact rectangles).
        let h = 0.02;
        let s = follow(
            "square h = 0.02",
            square(50, 40, h, 0.0, 1),
            h,
            6,
            tol,
            rigid(h, 3),
        );
        assert_eq!(s.repaired, 5, "{s:?}");
        // Jittered by 1e-15 h (below the rounding of most coordinates).
        let x = square(50, 40, h, 1e-15 * h, 4);
        let s = follow("square jitter 1e-15 h", x, h, 6, tol, rigid(h, 5));
        assert_eq!(s.repaired, 5, "{s:?}");
        if tol == DEFAULT_FLIP_HYSTERESIS {
            assert!(s.kept > 0, "the hysteresis kept no diagonal: {s:?}");
        } else {
            assert_eq!(s.kept, 0, "{s:?}");
        }
    }
}

#[test]
fn repaired_triangular_lattices_are_spades() {
    // No quad near cocircular: one Delaunay triangulation, kept triangles
    // identical to spade's at every step, whatever the hysteresis.
    let h = 0.02;
    for tol in [DEFAULT_FLIP_HYSTERESIS, EXACT] {
        for jitter in [0.0, 1e-15 * h] {
            let x = triangular(50, 40, h, jitter, false, 6);
            let name = format!("triangular jitter {jitter:e}");
            let s = follow(&name, x, h, 6, tol, rigid(h, 7));
            assert_eq!(s.repaired, 5, "{s:?}");
            assert_eq!((s.kept, s.same_triangles), (0, 6), "{s:?}");
        }
    }
}

#[test]
fn repaired_collinear_runs_are_delaunay_and_spades() {
    for tol in [DEFAULT_FLIP_HYSTERESIS, EXACT] {
        let (x, h) = collinear_runs(11);
        let s = follow("collinear runs", x.clone(), h, 6, tol, rigid(h, 12));
        assert_eq!(s.repaired, 5, "{s:?}");
        // Runs that stay collinear to 1e-15 h.
        let mut r = rng_common::SplitMix64(13);
        let s = follow("collinear runs, jitter", x, h, 4, tol, |_, x| {
            for p in x.iter_mut() {
                p[0] += r.range(-1e-15, 1e-15) * h;
                p[1] += r.range(-1e-15, 1e-15) * h;
            }
        });
        assert_eq!(s.repaired, 3, "{s:?}");
    }
}

#[test]
fn repaired_nearly_coincident_pairs_are_delaunay_and_spades() {
    for tol in [DEFAULT_FLIP_HYSTERESIS, EXACT] {
        let (x, h, partner) = close_pairs(21);
        let s = follow("close pairs", x.clone(), h, 6, tol, rigid(h, 23));
        assert_eq!(s.repaired, 5, "{s:?}");
        // The partners spin about their anchors by 0.4 rad per step (the
        // rest jitters by 1e-15 h): they change neighbours every step; a
        // step where a triangle inverts is rebuilt by spade.
        let base = x.len() - partner.len();
        let mut r = rng_common::SplitMix64(24);
        let mut turn = 0.0;
        let s = follow("spinning pairs", x, h, 8, tol, |_, x| {
            turn += 0.4;
            for p in x[..base].iter_mut() {
                p[0] += r.range(-1e-15, 1e-15) * h;
                p[1] += r.range(-1e-15, 1e-15) * h;
            }
            for (m, &(i, d, a)) in partner.iter().enumerate() {
                let a = a + turn;
                x[base + m] = [x[i][0] + d * a.cos(), x[i][1] + d * a.sin()];
            }
        });
        assert!(s.repaired >= 5 && s.flips > 0, "{s:?}");
    }
}

/// On an exactly cocircular lattice moved by exact translations, no
/// diagonal changes: the exact in-circle test is 0 for every square, so
/// neither the exact repair nor the hysteresis flips one (the repair may
/// flip next to the frame, which does not move with the nodes).
#[test]
fn exactly_cocircular_lattice_keeps_its_diagonals_under_exact_translation() {
    let h = 0.125;
    for tol in [DEFAULT_FLIP_HYSTERESIS, EXACT] {
        let mut x = square(40, 24, h, 0.0, 1);
        let mut prev = Mesh::build(&x, h, ALPHA).unwrap();
        let mut first = None;
        let mut next = Mesh::default();
        for step in 0..6 {
            for p in x.iter_mut() {
                p[0] += 0.0078125;
                p[1] -= 0.00390625;
            }
            next.rebuild_from(&x, h, ALPHA, Some((&prev, tol))).unwrap();
            assert_eq!(next.repaired(), step > 0, "step {step}");
            let f = check_triangulation("exact lattice", &x, next.delaunay_triangles(), tol, 1.0);
            assert_eq!(f.kept, 0);
            assert_eq!(f.cocircular, 39 * 23, "one cocircular diagonal per square");
            // The first rebuild triangulates with the frame (spade's
            // diagonals, or the previous ones with the hysteresis); the
            // repairs then keep them.
            let now = sorted_set(next.triangles());
            assert_eq!(
                first.get_or_insert_with(|| now.clone()),
                &now,
                "step {step}"
            );
            std::mem::swap(&mut prev, &mut next);
        }
    }
}
