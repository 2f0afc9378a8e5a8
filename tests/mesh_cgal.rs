//! The Rust mesh (spade Delaunay, alpha filter, `Ã_j`, `B̃_j`, boundary,
//! `h_min`) against an independent C++ reference built on CGAL's
//! `Delaunay_triangulation_2` with exact predicates (`tests/cgal/mesh_reference.cpp`).
//!
//! The reference is compiled with `g++` by the test run (cached under
//! `CARGO_TARGET_TMPDIR`). Without `g++` or CGAL the tests print `skipped: ...`
//! and pass, unless `CI` or `NSPFEM_REQUIRE_CGAL` is set, in which case they fail.
//!
//! Tolerance: every floating value (triangle areas, `Ã_j`, the `[gx, gy]`
//! entries of `B̃_j`, `h_min`) must agree to `REL_TOL = 1e-12` relative. For
//! the `B̃` entries the denominator is `max(|ref|, s)`, where `s` is the sum of
//! the absolute values of the terms of that entry divided by `Ã_j` (computed by
//! the reference): an interior node's own entry is a sum that cancels to ~0,
//! and `s` (of the order of `1/h`) is the absolute floor that bounds its
//! rounding error. The triangle sets (before and after the alpha filter) and
//! the boundary flags must be identical.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::time::Instant;

use nspfem::mesh::Mesh;

/// Relative tolerance of every floating comparison against the reference.
const REL_TOL: f64 = 1e-12;

// ---------------------------------------------------------------------------
// Deterministic random numbers (splitmix64).

mod rng_common;
use rng_common::SplitMix64;

#[path = "cgal/degenerate.rs"]
mod degenerate;

#[path = "cgal/build.rs"]
mod cgal_build;
use cgal_build::reference_exe;

// ---------------------------------------------------------------------------
// Node clouds.

/// Random points with a minimum distance `d` inside `inside` within the box
/// `[x0, x1] × [y0, y1]`, by dart throwing on a background grid, until `n`
/// points are placed (panics if the density is unreachable).
fn poisson_cloud(
    seed: u64,
    n: usize,
    d: f64,
    bbox: [f64; 4],
    inside: impl Fn([f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let mut rng = SplitMix64(seed);
    let [x0, x1, y0, y1] = bbox;
    let cell = d / std::f64::consts::SQRT_2;
    let nx = ((x1 - x0) / cell).ceil() as usize + 1;
    let ny = ((y1 - y0) / cell).ceil() as usize + 1;
    let mut grid = vec![u32::MAX; nx * ny];
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(n);
    let mut tries = 0usize;
    while pts.len() < n {
        tries += 1;
        assert!(
            tries < 200 * n + 10_000,
            "cannot place {n} points at distance {d}"
        );
        let p = [rng.range(x0, x1), rng.range(y0, y1)];
        if !inside(p) {
            continue;
        }
        let ci = ((p[0] - x0) / cell) as usize;
        let cj = ((p[1] - y0) / cell) as usize;
        let mut ok = true;
        'scan: for j in cj.saturating_sub(2)..(cj + 3).min(ny) {
            for i in ci.saturating_sub(2)..(ci + 3).min(nx) {
                let q = grid[j * nx + i];
                if q != u32::MAX {
                    let q = pts[q as usize];
                    if (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) < d * d {
                        ok = false;
                        break 'scan;
                    }
                }
            }
        }
        if ok {
            grid[cj * nx + ci] = pts.len() as u32;
            pts.push(p);
        }
    }
    pts
}

/// Square lattice of spacing `h` (`nx × ny` nodes), each node moved by a
/// uniform random offset in `[-jitter, jitter]²`; nodes where `keep` is false
/// are left out.
fn square_lattice(
    seed: u64,
    nx: usize,
    ny: usize,
    h: f64,
    jitter: f64,
    keep: impl Fn([f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let mut rng = SplitMix64(seed);
    let mut pts = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let p = [i as f64 * h, j as f64 * h];
            if !keep(p) {
                continue;
            }
            let dx = if jitter > 0.0 {
                rng.range(-jitter, jitter)
            } else {
                0.0
            };
            let dy = if jitter > 0.0 {
                rng.range(-jitter, jitter)
            } else {
                0.0
            };
            pts.push([p[0] + dx, p[1] + dy]);
        }
    }
    pts
}

/// Hexagonal (equilateral-triangle) lattice of spacing `h`, jittered.
fn hex_lattice(
    seed: u64,
    nx: usize,
    ny: usize,
    h: f64,
    jitter: f64,
    keep: impl Fn([f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let mut rng = SplitMix64(seed);
    let dy = h * 3f64.sqrt() / 2.0;
    let mut pts = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let p = [(i as f64 + 0.5 * (j % 2) as f64) * h, j as f64 * dy];
            if !keep(p) {
                continue;
            }
            pts.push([
                p[0] + rng.range(-jitter, jitter),
                p[1] + rng.range(-jitter, jitter),
            ]);
        }
    }
    pts
}

// ---------------------------------------------------------------------------
// The reference program.

/// One triangle of the reference.
#[derive(Clone, Copy, Debug)]
struct RefTri {
    area: f64,
    r2: f64,
    keep: bool,
}

/// One `B̃` entry of the reference: `[gx, gy]` and its scales `[sx, sy]`.
#[derive(Clone, Copy, Debug)]
struct RefEntry {
    g: [f64; 2],
    s: [f64; 2],
}

struct RefMesh {
    tris: BTreeMap<[u32; 3], RefTri>,
    area: Vec<f64>,
    boundary: Vec<bool>,
    patch: Vec<Vec<(u32, RefEntry)>>,
    h_min: f64,
}

fn run_reference(exe: &Path, name: &str, x: &[[f64; 2]], h: f64, alpha: f64) -> RefMesh {
    parse_reference(&cgal_build::run(exe, name, x, h, alpha, None))
}

fn parse_reference(text: &str) -> RefMesh {
    let mut tok = text.split_ascii_whitespace();
    let mut next = || tok.next().expect("truncated reference output");
    let f = |s: &str| s.parse::<f64>().expect("a number");
    let u = |s: &str| s.parse::<usize>().expect("an index");
    assert_eq!(next(), "delaunay");
    let m = u(next());
    let mut tris = BTreeMap::new();
    for _ in 0..m {
        let t = [u(next()) as u32, u(next()) as u32, u(next()) as u32];
        let area = f(next());
        let r2 = f(next());
        let keep = next() == "1";
        tris.insert(t, RefTri { area, r2, keep });
    }
    assert_eq!(tris.len(), m, "duplicate triangles in the reference");
    assert_eq!(next(), "nodes");
    let n = u(next());
    let mut area = Vec::with_capacity(n);
    let mut boundary = Vec::with_capacity(n);
    let mut patch = Vec::with_capacity(n);
    for _ in 0..n {
        area.push(f(next()));
        boundary.push(next() == "1");
        let np = u(next());
        let mut p = Vec::with_capacity(np);
        for _ in 0..np {
            let i = u(next()) as u32;
            let g = [f(next()), f(next())];
            let s = [f(next()), f(next())];
            p.push((i, RefEntry { g, s }));
        }
        patch.push(p);
    }
    assert_eq!(next(), "hmin");
    let h_min = f(next());
    RefMesh {
        tris,
        area,
        boundary,
        patch,
        h_min,
    }
}

// ---------------------------------------------------------------------------
// Comparison.

fn sorted(t: &[u32; 3]) -> [u32; 3] {
    let mut s = *t;
    s.sort_unstable();
    s
}

fn signed_area(x: &[[f64; 2]], t: &[u32; 3]) -> f64 {
    let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

fn rel(a: f64, b: f64, floor: f64) -> f64 {
    let d = (a - b).abs();
    if d == 0.0 {
        0.0
    } else {
        d / b.abs().max(floor)
    }
}

/// What a comparison measured.
#[derive(Debug, Default)]
struct Report {
    n: usize,
    delaunay: usize,
    kept: usize,
    removed: usize,
    isolated: usize,
    boundary: usize,
    entries: usize,
    max_rel_tri_area: f64,
    max_rel_area: f64,
    /// `|Δg| / max(|g|, s)`.
    max_rel_grad: f64,
    /// `|Δg| / |g|` over entries with `|g| ≥ 1e-3 s` (not cancellation-dominated).
    max_rel_grad_plain: f64,
    rel_h_min: f64,
    ms_rust: f64,
    ms_cgal: f64,
}

/// Builds both meshes of `x` and asserts that they agree.
fn compare(exe: &Path, name: &str, x: &[[f64; 2]], h: f64, alpha: f64) -> Report {
    let t0 = Instant::now();
    let mesh = Mesh::build(x, h, alpha).expect("the Rust mesh builds");
    let ms_rust = t0.elapsed().as_secs_f64() * 1e3;
    let t0 = Instant::now();
    let r = run_reference(exe, name, x, h, alpha);
    let ms_cgal = t0.elapsed().as_secs_f64() * 1e3;
    let n = x.len();
    let mut rep = Report {
        n,
        ms_rust,
        ms_cgal,
        ..Report::default()
    };

    // Delaunay triangles before the filter: same set, counter-clockwise.
    let mut dl: Vec<[u32; 3]> = mesh.delaunay_triangles().iter().map(sorted).collect();
    dl.sort_unstable();
    let ref_dl: Vec<[u32; 3]> = r.tris.keys().copied().collect();
    if dl != ref_dl {
        let a: std::collections::BTreeSet<_> = dl.iter().copied().collect();
        let b: std::collections::BTreeSet<_> = ref_dl.iter().copied().collect();
        let only_rust: Vec<_> = a.difference(&b).take(10).collect();
        let only_cgal: Vec<_> = b.difference(&a).take(10).collect();
        panic!(
            "{name}: Delaunay triangles differ ({} Rust, {} CGAL); only in Rust: {only_rust:?}; only in CGAL: {only_cgal:?}",
            dl.len(),
            ref_dl.len()
        );
    }
    for t in mesh.delaunay_triangles() {
        assert!(
            signed_area(x, t) > 0.0,
            "{name}: Delaunay triangle {t:?} is not CCW"
        );
    }
    rep.delaunay = dl.len();

    // Kept triangles: same set, CCW, same areas.
    let r_max = alpha * h;
    let mut kept: Vec<[u32; 3]> = mesh.triangles().iter().map(sorted).collect();
    kept.sort_unstable();
    let ref_kept: Vec<[u32; 3]> = r
        .tris
        .iter()
        .filter(|(_, t)| t.keep)
        .map(|(k, _)| *k)
        .collect();
    if kept != ref_kept {
        let a: std::collections::BTreeSet<_> = kept.iter().copied().collect();
        let b: std::collections::BTreeSet<_> = ref_kept.iter().copied().collect();
        let info = |t: &[u32; 3]| {
            let rt = r.tris[t];
            format!(
                "{t:?} (R/(αh) − 1 = {:e}, area {:e})",
                rt.r2.sqrt() / r_max - 1.0,
                rt.area
            )
        };
        let only_rust: Vec<_> = a.difference(&b).take(10).map(info).collect();
        let only_cgal: Vec<_> = b.difference(&a).take(10).map(info).collect();
        panic!(
            "{name}: kept triangles differ ({} Rust, {} CGAL); only in Rust: {only_rust:?}; only in CGAL: {only_cgal:?}",
            kept.len(),
            ref_kept.len()
        );
    }
    rep.kept = kept.len();
    rep.removed = rep.delaunay - rep.kept;
    for (t, &a) in mesh.triangles().iter().zip(mesh.triangle_areas()) {
        assert!(a > 0.0, "{name}: kept triangle {t:?} has area {a}");
        assert!(
            signed_area(x, t) > 0.0,
            "{name}: kept triangle {t:?} not CCW"
        );
        let e = rel(a, r.tris[&sorted(t)].area, 0.0);
        rep.max_rel_tri_area = rep.max_rel_tri_area.max(e);
    }

    // Nodal quantities.
    let at = mesh.smoothing_areas();
    let bd = mesh.boundary();
    for j in 0..n {
        let e = rel(at[j], r.area[j], 0.0);
        rep.max_rel_area = rep.max_rel_area.max(e);
        assert!(
            e <= REL_TOL,
            "{name}: Ã_{j} = {:e} (Rust) vs {:e} (CGAL)",
            at[j],
            r.area[j]
        );
        assert_eq!(bd[j], r.boundary[j], "{name}: boundary flag of node {j}");
        rep.boundary += bd[j] as usize;
        rep.isolated += mesh.is_isolated(j) as usize;

        let (nb, g) = (mesh.patch(j), mesh.patch_gradients(j));
        assert_eq!(nb.len(), r.patch[j].len(), "{name}: patch size of node {j}");
        if !nb.is_empty() {
            assert_eq!(
                nb[0] as usize, j,
                "{name}: patch of {j} does not start with {j}"
            );
        }
        let mine: HashMap<u32, [f64; 2]> = nb.iter().copied().zip(g.iter().copied()).collect();
        assert_eq!(
            mine.len(),
            nb.len(),
            "{name}: repeated neighbour in patch {j}"
        );
        for (i, e) in &r.patch[j] {
            let gr = mine
                .get(i)
                .unwrap_or_else(|| panic!("{name}: node {i} missing from the patch of {j}"));
            for (c, &g) in gr.iter().enumerate() {
                let (want, scale) = (e.g[c], e.s[c]);
                assert!(g.is_finite(), "{name}: non-finite B̃ entry ({j}, {i})");
                let err = rel(g, want, scale);
                rep.max_rel_grad = rep.max_rel_grad.max(err);
                if want.abs() >= 1e-3 * scale {
                    rep.max_rel_grad_plain = rep.max_rel_grad_plain.max(rel(g, want, 0.0));
                }
                assert!(
                    err <= REL_TOL,
                    "{name}: B̃ entry ({j}, {i})[{c}] = {g:e} (Rust) vs {want:e} (CGAL), scale {scale:e}"
                );
            }
            rep.entries += 1;
        }
    }
    assert!(
        rep.max_rel_tri_area <= REL_TOL,
        "{name}: triangle areas differ by {:e} relative",
        rep.max_rel_tri_area
    );
    rep.rel_h_min = rel(mesh.h_min(), r.h_min, 0.0);
    assert!(
        rep.rel_h_min <= REL_TOL,
        "{name}: h_min = {:e} (Rust) vs {:e} (CGAL)",
        mesh.h_min(),
        r.h_min
    );
    eprintln!(
        "{name}: {} nodes, {} Delaunay / {} kept ({} removed) triangles, {} boundary, \
         {} isolated, {} B̃ entries; max rel. diff: triangle area {:.1e}, Ã {:.1e}, \
         B̃ {:.1e} (plain {:.1e}), h_min {:.1e}; Rust {:.1} ms, CGAL {:.1} ms",
        rep.n,
        rep.delaunay,
        rep.kept,
        rep.removed,
        rep.boundary,
        rep.isolated,
        rep.entries,
        rep.max_rel_tri_area,
        rep.max_rel_area,
        rep.max_rel_grad,
        rep.max_rel_grad_plain,
        rep.rel_h_min,
        rep.ms_rust,
        rep.ms_cgal
    );
    rep
}

// ---------------------------------------------------------------------------
// Non-degenerate inputs: the meshes must be identical.

#[test]
fn mesh_matches_cgal_on_random_clouds_of_100_10k_100k_points() {
    let Some(exe) = reference_exe() else {
        return;
    };
    // 10^2: an L-shaped plate (the filter removes the triangles of the
    // notch), spacing 1 mm.
    {
        let h = 1e-3;
        let l = 10.0 * h;
        let inside = |p: [f64; 2]| !(p[0] > 0.5 * l && p[1] > 0.5 * l);
        let x = poisson_cloud(1, 100, 0.6 * h, [0.0, l, 0.0, l], inside);
        let rep = compare(exe, "random_100_L", &x, h, 1.5);
        assert!(rep.removed > 0, "the alpha filter removed nothing: {rep:?}");
    }
    // 10^4: a square plate with a circular hole of radius 15 h.
    {
        let h = 0.01;
        let side = 1.0;
        let (c, rad) = ([0.5, 0.5], 0.15);
        let inside = |p: [f64; 2]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) > rad * rad;
        let area = side * side - std::f64::consts::PI * rad * rad;
        let hs = (area / 10_000.0).sqrt();
        let x = poisson_cloud(2, 10_000, 0.6 * hs, [0.0, side, 0.0, side], inside);
        let rep = compare(exe, "random_10k_hole", &x, h, 1.5);
        assert!(rep.removed > 0, "the alpha filter removed nothing: {rep:?}");
        // A tighter alpha removes more (also interior triangles).
        let rep2 = compare(exe, "random_10k_hole_alpha1", &x, h, 1.0);
        assert!(rep2.removed > rep.removed, "{rep2:?}");
    }
    // 10^4 uniform random points (no minimum distance): slivers, large empty
    // circles inside (the filter also opens interior holes), isolated nodes.
    {
        let mut rng = SplitMix64(5);
        let x: Vec<[f64; 2]> = (0..10_000)
            .map(|_| [rng.range(0.0, 1.0), rng.range(0.0, 1.0)])
            .collect();
        let rep = compare(exe, "uniform_10k", &x, 0.01, 1.5);
        assert!(rep.removed > 0, "the alpha filter removed nothing: {rep:?}");
    }
    // 10^5: a rectangle 2 × 0.5 m with a rectangular notch on top.
    {
        let inside = |p: [f64; 2]| !(p[0] > 0.8 && p[0] < 1.2 && p[1] > 0.3);
        let area: f64 = 2.0 * 0.5 - 0.4 * 0.2;
        let hs = (area / 100_000.0).sqrt();
        let x = poisson_cloud(3, 100_000, 0.6 * hs, [0.0, 2.0, 0.0, 0.5], inside);
        let rep = compare(exe, "random_100k_notch", &x, hs, 1.5);
        assert!(rep.removed > 0, "the alpha filter removed nothing: {rep:?}");
    }
}

#[test]
fn mesh_matches_cgal_on_perturbed_lattices() {
    let Some(exe) = reference_exe() else {
        return;
    };
    let h = 0.05;
    // Square lattice, strongly perturbed (±0.3 h).
    let x = square_lattice(10, 100, 100, h, 0.3 * h, |_| true);
    compare(exe, "square_lattice_jitter_0.3h", &x, h, 1.5);
    // Square lattice perturbed by ±1e-9 h: every square is nearly cocircular,
    // so the Delaunay choice of diagonal rests on exact predicates.
    let x = square_lattice(11, 100, 100, h, 1e-9 * h, |_| true);
    compare(exe, "square_lattice_jitter_1e-9h", &x, h, 1.5);
    // The same far from the origin (offset 10^4 h): the predicates must resolve
    // differences at 1e-4 of the coordinates' magnitude.
    let x: Vec<[f64; 2]> = square_lattice(13, 60, 60, h, 1e-6 * h, |_| true)
        .into_iter()
        .map(|p| [p[0] + 500.0, p[1] - 700.0])
        .collect();
    compare(exe, "square_lattice_offset_jitter_1e-6h", &x, h, 1.5);
    // Hexagonal lattice with a circular hole, perturbed by ±0.1 h.
    let c = [50.0 * h, 43.0 * h];
    let x = hex_lattice(12, 100, 100, h, 0.1 * h, |p| {
        (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) > (12.0 * h).powi(2)
    });
    let rep = compare(exe, "hex_lattice_hole_jitter_0.1h", &x, h, 1.5);
    assert!(rep.removed > 0, "the alpha filter removed nothing: {rep:?}");
}

#[test]
fn mesh_matches_cgal_with_area_filter_and_isolated_nodes() {
    let Some(exe) = reference_exe() else {
        return;
    };
    let h = 1e-3;
    let l = 10.0 * h;
    let mut x = poisson_cloud(4, 100, 0.6 * h, [0.0, l, 0.0, l], |_| true);
    // Replace node 0 by three nodes 1e-5 m apart: their triangle has area
    // 4.3e-11 m² ≤ 1e-10 and circumradius 5.8e-6 m < α h, so only the area
    // test removes it.
    let p = x[0];
    let s = 1e-5;
    x[0] = [p[0] - 0.5 * s, p[1]];
    x.push([p[0] + 0.5 * s, p[1]]);
    x.push([p[0], p[1] + 0.5 * 3f64.sqrt() * s]);
    let tiny = [0u32, (x.len() - 2) as u32, (x.len() - 1) as u32];
    // Two isolated nodes far away from the plate.
    x.push([5.0 * l, 5.0 * l]);
    x.push([-3.0 * l, 4.0 * l]);
    let rep = compare(exe, "area_filter_isolated", &x, h, 1.5);
    let mesh = Mesh::build(&x, h, 1.5).unwrap();
    let mut tiny_sorted = tiny;
    tiny_sorted.sort_unstable();
    assert!(
        mesh.delaunay_triangles()
            .iter()
            .any(|t| sorted(t) == tiny_sorted),
        "the tiny triangle is not a Delaunay triangle"
    );
    assert!(
        !mesh.triangles().iter().any(|t| sorted(t) == tiny_sorted),
        "the tiny triangle (area ≤ 1e-10) was kept"
    );
    assert_eq!(rep.isolated, 2, "{rep:?}");
    for j in [x.len() - 2, x.len() - 1] {
        assert!(mesh.is_isolated(j) && mesh.boundary()[j]);
        assert_eq!(mesh.smoothing_areas()[j], 0.0);
        assert!(mesh.patch(j).is_empty());
    }
}

// ---------------------------------------------------------------------------
// Exactly cocircular inputs: Delaunay is not unique.

/// Exact orientation and in-circle tests on small integer coordinates (all
/// products stay below 2^53, so f64 arithmetic is exact).
fn orient_exact(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

/// Positive when `d` is strictly inside the circumcircle of the CCW triangle `abc`.
fn incircle_exact(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let (adx, ady) = (a[0] - d[0], a[1] - d[1]);
    let (bdx, bdy) = (b[0] - d[0], b[1] - d[1]);
    let (cdx, cdy) = (c[0] - d[0], c[1] - d[1]);
    let al = adx * adx + ady * ady;
    let bl = bdx * bdx + bdy * bdy;
    let cl = cdx * cdx + cdy * cdy;
    adx * (bdy * cl - bl * cdy) - ady * (bdx * cl - bl * cdx) + al * (bdx * cdy - bdy * cdx)
}

/// Checks the empty-circumcircle property of every Delaunay triangle of `mesh`
/// for nodes on the integer grid `[0, nx) × [0, ny)` (`occupied[j*nx+i]` is the
/// node at (i, j)), returns (Σ Delaunay areas, Σ kept areas).
fn check_grid_delaunay(
    name: &str,
    x: &[[f64; 2]],
    mesh: &Mesh,
    nx: usize,
    ny: usize,
    occupied: &[Option<u32>],
) -> (f64, f64) {
    let mut sum_all = 0.0;
    for t in mesh.delaunay_triangles() {
        let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
        let o = orient_exact(a, b, c);
        assert!(o > 0.0, "{name}: Delaunay triangle {t:?} not strictly CCW");
        sum_all += 0.5 * o;
        // Circumcircle bounding box (approximate centre, widened by 1).
        let d = 2.0 * o;
        let (bx, by) = (b[0] - a[0], b[1] - a[1]);
        let (cx, cy) = (c[0] - a[0], c[1] - a[1]);
        let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
        let ux = a[0] + (cy * b2 - by * c2) / d;
        let uy = a[1] + (bx * c2 - cx * b2) / d;
        let rad = ((ux - a[0]).powi(2) + (uy - a[1]).powi(2)).sqrt();
        let i0 = (ux - rad - 1.0).floor().max(0.0) as usize;
        let i1 = ((ux + rad + 1.0).ceil() as usize).min(nx - 1);
        let j0 = (uy - rad - 1.0).floor().max(0.0) as usize;
        let j1 = ((uy + rad + 1.0).ceil() as usize).min(ny - 1);
        for j in j0..=j1 {
            for i in i0..=i1 {
                if let Some(v) = occupied[j * nx + i] {
                    if t.contains(&v) {
                        continue;
                    }
                    let s = incircle_exact(a, b, c, x[v as usize]);
                    assert!(
                        s <= 0.0,
                        "{name}: node {v} lies strictly inside the circumcircle of {t:?}"
                    );
                }
            }
        }
    }
    let sum_kept: f64 = mesh
        .triangles()
        .iter()
        .map(|t| {
            let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
            0.5 * orient_exact(a, b, c)
        })
        .sum();
    (sum_all, sum_kept)
}

fn integer_grid(
    nx: usize,
    ny: usize,
    keep: impl Fn(usize, usize) -> bool,
) -> (Vec<[f64; 2]>, Vec<Option<u32>>) {
    let mut x = Vec::new();
    let mut occ = vec![None; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            if keep(i, j) {
                occ[j * nx + i] = Some(x.len() as u32);
                x.push([i as f64, j as f64]);
            }
        }
    }
    (x, occ)
}

#[test]
fn regular_grid_mesh_is_delaunay_and_partitions_the_domain_area() {
    // Pure Rust part: the rectangle 80 × 50 nodes at spacing 1.
    let (nx, ny) = (80, 50);
    let (x, occ) = integer_grid(nx, ny, |_, _| true);
    let mesh = Mesh::build(&x, 1.0, 1.5).unwrap();
    let (all, kept) = check_grid_delaunay("grid", &x, &mesh, nx, ny, &occ);
    let domain = ((nx - 1) * (ny - 1)) as f64;
    assert!(
        (all - domain).abs() <= REL_TOL * domain,
        "Σ Delaunay areas {all} vs {domain}"
    );
    assert!(
        (kept - domain).abs() <= REL_TOL * domain,
        "Σ kept areas {kept} vs {domain}"
    );
    let sum_at: f64 = mesh.smoothing_areas().iter().sum();
    assert!(
        (sum_at - domain).abs() <= REL_TOL * domain,
        "Σ Ã {sum_at} vs {domain}"
    );
    for j in 0..ny {
        for i in 0..nx {
            let on_edge = i == 0 || j == 0 || i == nx - 1 || j == ny - 1;
            let v = occ[j * nx + i].unwrap() as usize;
            assert_eq!(mesh.boundary()[v], on_edge, "boundary flag of ({i}, {j})");
        }
    }
    assert!((mesh.h_min() - 0.5f64.sqrt()).abs() <= REL_TOL);
}

#[test]
fn regular_grid_with_notch_and_hole_keeps_the_same_region_as_cgal() {
    // Where Delaunay is not unique, every triangulation of a cocircular cell
    // has that cell's circumcircle, so the alpha filter keeps the same region:
    // Σ kept areas and the boundary nodes must match CGAL's.
    let Some(exe) = reference_exe() else {
        return;
    };
    let (nx, ny) = (90, 60);
    type Keep = Box<dyn Fn(usize, usize) -> bool>;
    let cases: [(&str, Keep); 2] = [
        ("grid_notch", Box::new(|i, j| !(i > 30 && i < 50 && j > 20))),
        (
            "grid_hole",
            Box::new(|i, j| !((20..=32).contains(&i) && (25..=40).contains(&j))),
        ),
    ];
    for (name, keep) in cases {
        let (x, occ) = integer_grid(nx, ny, keep);
        let mesh = Mesh::build(&x, 1.0, 1.5).unwrap();
        let (all, kept) = check_grid_delaunay(name, &x, &mesh, nx, ny, &occ);
        let r = run_reference(exe, name, &x, 1.0, 1.5);
        let ref_all: f64 = r.tris.values().map(|t| t.area).sum();
        let ref_kept: f64 = r.tris.values().filter(|t| t.keep).map(|t| t.area).sum();
        assert!(
            (all - ref_all).abs() <= REL_TOL * ref_all,
            "{name}: {all} vs {ref_all}"
        );
        assert!(
            (kept - ref_kept).abs() <= REL_TOL * ref_kept,
            "{name}: {kept} vs {ref_kept}"
        );
        assert!(kept < all, "{name}: the alpha filter removed nothing");
        let sum_at: f64 = mesh.smoothing_areas().iter().sum();
        assert!(
            (sum_at - kept).abs() <= REL_TOL * kept,
            "{name}: Σ Ã {sum_at} vs {kept}"
        );
        assert_eq!(mesh.boundary(), &r.boundary[..], "{name}: boundary flags");
        eprintln!(
            "{name}: {} nodes, {} Delaunay, {} kept, Σ kept areas {kept} (CGAL {ref_kept})",
            x.len(),
            mesh.delaunay_triangles().len(),
            mesh.triangles().len()
        );
    }
}

// ---------------------------------------------------------------------------
// The repair (`src/mesh/repair.rs`) on near-degenerate clouds, moved.

/// Follows `x` moved by `motion` with `Mesh::rebuild_from` (repairs after
/// the first step) at hysteresis `tol`, and compares every step with CGAL:
/// both triangulations valid and Delaunay (exact predicates, the repair's
/// up to the diagonals its hysteresis keeps), the same strictly Delaunay
/// edges between triangles of circumradius below `α h` (when the hysteresis
/// kept nothing), the same kept region (Σ kept areas to `REL_TOL`, boundary
/// flags but at the vertices of kept quads) and, where no quad is
/// cocircular, the same kept triangles. Returns (repaired steps, steps with
/// identical kept triangles).
fn follow_against_cgal(
    exe: &Path,
    name: &str,
    mut x: Vec<[f64; 2]>,
    h: f64,
    tol: f64,
    steps: usize,
    mut motion: impl FnMut(usize, &mut [[f64; 2]]),
) -> (usize, usize) {
    use degenerate::{check_triangulation, orient, sorted_set};
    let alpha = 1.5;
    let mut prev = Mesh::build(&x, h, alpha).unwrap();
    let mut next = Mesh::default();
    let (mut repaired, mut same) = (0, 0);
    for step in 0..steps {
        motion(step, &mut x);
        next.rebuild_from(&x, h, alpha, Some((&prev, tol))).unwrap();
        repaired += next.repaired() as usize;
        let what = format!("{name}, tolerance {tol:e}, step {step}");
        let r = run_reference(exe, name, &x, h, alpha);
        let p = |i: u32| x[i as usize];
        let cgal: Vec<[u32; 3]> = r
            .tris
            .keys()
            .map(|&[a, b, c]| {
                if orient(p(a), p(b), p(c)) > 0.0 {
                    [a, b, c]
                } else {
                    [a, c, b]
                }
            })
            .collect();
        let fc = check_triangulation(&format!("{what} (CGAL)"), &x, &cgal, 0.0, alpha * h);
        let fr = check_triangulation(&what, &x, next.delaunay_triangles(), tol, alpha * h);
        if fr.kept == 0 {
            assert_eq!(
                fr.strict_small, fc.strict_small,
                "{what}: strictly Delaunay edges differ from CGAL's"
            );
        }
        let ref_kept: std::collections::BTreeSet<[u32; 3]> = r
            .tris
            .iter()
            .filter(|(_, t)| t.keep)
            .map(|(k, _)| *k)
            .collect();
        let (a, b) = (
            next.triangle_areas().iter().sum::<f64>(),
            r.tris
                .values()
                .filter(|t| t.keep)
                .map(|t| t.area)
                .sum::<f64>(),
        );
        assert!(
            (a - b).abs() <= REL_TOL * b,
            "{what}: Σ kept areas {a:e} vs CGAL's {b:e}"
        );
        let differ: Vec<usize> = (0..x.len())
            .filter(|&j| next.boundary()[j] != r.boundary[j])
            .collect();
        assert!(
            differ
                .iter()
                .all(|&j| fr.kept_vertices.contains(&(j as u32))),
            "{what}: boundary flags of {differ:?} differ from CGAL's"
        );
        if fr.kept == 0 && fr.cocircular == 0 && fc.cocircular == 0 {
            assert_eq!(
                sorted_set(next.triangles()),
                ref_kept,
                "{what}: kept triangles differ from CGAL's"
            );
            same += 1;
        }
        std::mem::swap(&mut prev, &mut next);
    }
    eprintln!("{name}, tolerance {tol:e}: {repaired} of {steps} steps repaired, {same} with CGAL's kept triangles");
    (repaired, same)
}

#[test]
fn repaired_degenerate_clouds_match_cgal() {
    use degenerate::{close_pairs, collinear_runs, rigid, square, triangular};
    let Some(exe) = reference_exe() else {
        return;
    };
    for tol in [nspfem::mesh::DEFAULT_FLIP_HYSTERESIS, 1e-13] {
        let h = 0.02;
        for jitter in [0.0, 1e-15 * h] {
            let x = triangular(50, 40, h, jitter, false, 6);
            let name = format!("repair_triangular_{jitter:e}");
            let (rep, same) = follow_against_cgal(exe, &name, x, h, tol, 5, rigid(h, 7));
            assert_eq!((rep, same), (4, 5));
        }
        let x = square(40, 24, 0.125, 0.0, 1);
        let (rep, _) = follow_against_cgal(
            exe,
            "repair_square_exact",
            x,
            0.125,
            tol,
            5,
            rigid(0.125, 2),
        );
        assert_eq!(rep, 4);
        let x = square(50, 40, h, 1e-15 * h, 4);
        let (rep, _) = follow_against_cgal(exe, "repair_square_jitter", x, h, tol, 5, rigid(h, 5));
        assert_eq!(rep, 4);
        let (x, h) = collinear_runs(11);
        let (rep, _) = follow_against_cgal(exe, "repair_collinear", x, h, tol, 5, rigid(h, 12));
        assert_eq!(rep, 4);
        let (x, h, _) = close_pairs(21);
        let (rep, _) = follow_against_cgal(exe, "repair_close_pairs", x, h, tol, 5, rigid(h, 23));
        assert_eq!(rep, 4);
    }
}
