//! The Delaunay maintenance of a step against a CGAL rebuild of the same
//! nodes (issue "Speed", item 2: the goal is ≥ 10× at 10⁵–10⁶ nodes; the
//! test prints the ratio and fails below half of it).
//!
//! A perturbed square lattice of 10⁵ nodes (the block of `nspfem bench`)
//! moves by a small random displacement per step, as an elastic body does;
//! nspfem's mesh follows it as the solver does (two meshes, each rebuilt
//! from the other, with the flip hysteresis: the previous triangulation
//! repaired by flips). Its triangulation time per step (median of the
//! repairs among 15 steps,
//! `Mesh::rebuild_timed`, on the rayon pool) is compared with the median of
//! 7 rebuilds by CGAL's `Delaunay_triangulation_2` (exact predicates, range
//! insertion with its spatial sort, one thread) of the final positions, in
//! `tests/cgal/mesh_reference.cpp`. Alone in its test binary, so that no
//! other test shares the cores while it measures.

use std::io::Write;
use std::path::Path;

use nspfem::mesh::{Mesh, DEFAULT_FLIP_HYSTERESIS};

mod rng_common;
use rng_common::SplitMix64;

#[path = "cgal/build.rs"]
mod cgal_build;

/// Median of `v` (sorted in place).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// CGAL's rebuild time of `x` (s): median, min, max of `repeat` rebuilds.
fn cgal_rebuild_seconds(exe: &Path, x: &[[f64; 2]], h: f64, repeat: usize) -> [f64; 3] {
    let text = cgal_build::run(exe, "speed", x, h, 1.5, Some(repeat));
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("seconds "))
        .expect("the reference's timing line");
    let v: Vec<f64> = line
        .split_whitespace()
        .map(|s| s.parse().expect("a number"))
        .collect();
    [v[0], v[1], v[2]]
}

#[test]
fn delaunay_maintenance_against_a_cgal_rebuild() {
    let Some(exe) = cgal_build::reference_exe() else {
        return;
    };
    let side = 316;
    let h = 1.0 / (side - 1) as f64;
    let mut rng = SplitMix64(7);
    let mut x: Vec<[f64; 2]> = (0..side * side)
        .map(|k| {
            let (i, j) = (k / side, k % side);
            [
                j as f64 * h + 0.05 * h * (rng.uniform() - 0.5),
                i as f64 * h + 0.05 * h * (rng.uniform() - 0.5),
            ]
        })
        .collect();
    let mut meshes = [
        Mesh::build(&x, h, 1.5).unwrap(),
        Mesh::build(&x, h, 1.5).unwrap(),
    ];
    let mut ours = Vec::new();
    let steps = 18;
    for step in 0..steps {
        // About 1e-3 h per step, as the bench's block under gravity.
        for p in x.iter_mut() {
            p[0] += 1e-3 * h * (rng.uniform() - 0.5);
            p[1] += 1e-3 * h * (rng.uniform() - 0.5);
        }
        let (a, b) = meshes.split_at_mut(1);
        let (prev, next) = if step % 2 == 0 {
            (&a[0], &mut b[0])
        } else {
            (&b[0], &mut a[0])
        };
        let (tri, _) = next
            .rebuild_timed(&x, h, 1.5, Some((prev, DEFAULT_FLIP_HYSTERESIS)))
            .unwrap();
        // The first steps set the spare mesh's frame up (a rebuild from
        // scratch, with spade); from then on a step is a repair unless a
        // sliver between the hull and the frame inverted (then spade
        // triangulates from scratch, as in the solver): the repairs are
        // timed.
        if step >= 3 && next.repaired() {
            ours.push(tri.as_secs_f64());
        }
    }
    assert!(
        ours.len() >= 9,
        "only {} of the steps were repairs",
        ours.len()
    );
    let ours_median = median(&mut ours);
    let [cgal, cgal_min, cgal_max] = cgal_rebuild_seconds(exe, &x, h, 7);
    let ratio = cgal / ours_median;
    let _ = writeln!(
        std::io::stderr(),
        "{} nodes, {} rayon threads: nspfem Delaunay maintenance {:.2} ms per step \
         (median of {}, range {:.2}-{:.2}); CGAL rebuild {:.1} ms (median of 7, range \
         {:.1}-{:.1}, one thread): {ratio:.1}x",
        x.len(),
        rayon::current_num_threads(),
        ours_median * 1e3,
        ours.len(),
        ours[0] * 1e3,
        ours[ours.len() - 1] * 1e3,
        cgal * 1e3,
        cgal_min * 1e3,
        cgal_max * 1e3,
    );
    // The goal is 10× (measured here on 2 threads: 8.8-18.7× over
    // five runs, the low ones with other jobs on the cores). The
    // test asks for half of it, so that a loaded machine does not fail it
    // while a regression of the repair (a serial pass over every edge
    // again: about 2× slower) still does; on one thread, a third.
    let bound = if rayon::current_num_threads() >= 2 {
        5.0
    } else {
        3.0
    };
    assert!(
        ratio >= bound,
        "the Delaunay maintenance is only {ratio:.1} times cheaper than a CGAL rebuild \
         (at least {bound} required)"
    );
}
