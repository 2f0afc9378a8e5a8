//! A rigid strip punch pressed into weightless Tresca clay, its edges at
//! every quarter of a node spacing between two lattice columns (issue
//! "Contact that does not depend on where a body's corner falls", item 1).
//! When the punch is added, the surface node nearest each of its bottom
//! corners is moved onto it (`src/solver/corners.rs`), and a node on a
//! corner moves with it (`src/solver/contact/mod.rs`).
//!
//! Soil `−W ≤ x ≤ W`, `−D ≤ y ≤ 0` on a square lattice of spacing h
//! (W = 2.5 m, D = 2 m, h = B/10 = 0.1 m), plane-strain von Mises with a
//! yield stress √3·su (the built-in `mises_voce` without softening), su =
//! 10 kPa, E = 500 su, ν = 0.49, ρ = 1600 kg/m³, no gravity; the base is
//! fixed and the sides are rollers. The punch, B = 1 m wide and 0.2 m
//! thick, touches the surface at t = 0 with its centre at `x = s·h` and is
//! pressed down at 0.1 m/s (a 0.05 s ramp) to 0.05 B of settlement; the
//! load is its mean normal reaction over the last 0.005 B, per unit width of
//! the punch (kPa). Prandtl's limit pressure is (2 + π) su = 51.4 kPa for a
//! rough or a smooth punch.

use nspfem::solver::contact::{Motion, RigidBody};
use nspfem::Model;

#[path = "tresca_common/mod.rs"]
mod tresca_common;
use tresca_common::add_clay;

const H: f64 = 0.1;
const SPEED: f64 = 0.1;
const RAMP: f64 = 0.05;

/// Mean pressure under a punch of width `b` (kPa) over each 0.0025 B of
/// settlement up to 0.05 B, with its centre at `x = shift · h` and friction
/// `mu` (B = 1 m: the same settlements for every width); the nodes moved
/// onto its corners.
fn punch_of(b: f64, shift: f64, mu: f64) -> (Vec<(f64, f64)>, Vec<nspfem::solver::CornerSnap>) {
    const B: f64 = 1.0;
    let (w, d) = (2.5, 2.0);
    let (nx, ny) = ((w / H).round() as i64, (d / H).round() as i64);
    let mut x = Vec::new();
    for j in -ny..=0 {
        for i in -nx..=nx {
            x.push([i as f64 * H, j as f64 * H]);
        }
    }
    let mut m = Model::new(x.clone(), H, Some(1.0)).unwrap();
    add_clay(&mut m, "clay");
    for (j, p) in x.iter().enumerate() {
        if p[0].abs() > w - 1e-9 {
            m.prescribe_velocity(j, 0, 0.0).unwrap();
        }
        if p[1] < -d + 1e-9 {
            m.prescribe_velocity(j, 0, 0.0).unwrap();
            m.prescribe_velocity(j, 1, 0.0).unwrap();
        }
    }
    let c = shift * H;
    let motion = Motion::Table(vec![(0.0, [0.0, 0.0]), (RAMP, [0.0, -SPEED])]);
    let body = RigidBody::new(
        "punch",
        vec![
            [c - b / 2.0, 0.0],
            [c + b / 2.0, 0.0],
            [c + b / 2.0, 0.2],
            [c - b / 2.0, 0.2],
        ],
        true,
        mu,
        motion,
    )
    .unwrap();
    let p = m.add_rigid_body(body).unwrap();
    let every = 0.0025 * B / SPEED;
    let t_end = RAMP / 2.0 + 0.05 * B / SPEED;
    let mut curve = Vec::new();
    let mut k = 1;
    while m.time() < t_end - 1e-9 {
        let target = (RAMP / 2.0 + k as f64 * every).min(t_end);
        let (mut impulse, t0) = (0.0, m.time());
        while m.time() < target * (1.0 - 1e-12) {
            let s = m.step_capped(target - m.time()).unwrap();
            impulse += m.rigid_body_reaction(p).unwrap().force[1] * s.dt;
        }
        // The force of the punch on the soil points down.
        let q = -impulse / (m.time() - t0) / b / 1e3;
        let settlement = -m.rigid_bodies().bodies()[p].displacement(m.time())[1];
        curve.push((settlement, q));
        k += 1;
    }
    (curve, m.corner_snaps().to_vec())
}

fn punch(shift: f64, mu: f64) -> Vec<(f64, f64)> {
    punch_of(1.0, shift, mu).0
}

fn variation(mu: f64) -> (Vec<f64>, Vec<Vec<(f64, f64)>>) {
    let shifts = [0.0, 0.25, 0.5, 0.75, 1.0];
    let curves: Vec<_> = shifts.iter().map(|&s| punch(s, mu)).collect();
    let loads = curves.iter().map(|c| c.last().unwrap().1).collect();
    (loads, curves)
}

fn spread(v: &[f64]) -> f64 {
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| {
        (a.0.min(x), a.1.max(x))
    });
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (hi - lo) / mean
}

/// The largest drop between successive points of a curve once the load
/// is above `from` of its final value, relative to the load before it.
fn largest_drop(c: &[(f64, f64)], from: f64) -> f64 {
    let end = c.last().unwrap().1;
    c.windows(2)
        .filter(|w| w[0].1 >= from * end)
        .map(|w| (w[0].1 - w[1].1) / w[0].1)
        .fold(0.0, f64::max)
}

/// The first criterion for a rough punch (μ = 1): the load at
/// 0.05 B varies by less than 2 % over the edge positions 0, h/4, h/2, 3h/4
/// and h, for B = 10 h and B = 10.5 h. Measured: 55.18, 54.91, 55.01, 54.73
/// and 55.23 kPa (0.9 %) for B = 10 h; 54.36, 54.37, 54.93, 54.68, 54.43 kPa
/// (1.0 %) for B = 10.5 h. Without the nodes on the corners (node-to-segment
/// alone): 55.2, 48.5, 48.5, 48.5, 55.1 kPa (13 %: with its edges on nodes
/// the punch held 11 nodes instead of 10) and 51.3, 52.0, 46.1, 51.8,
/// 51.2 kPa (12 %). Prandtl: (2 + π) su = 51.4 kPa. About 12 s.
#[test]
fn rough_punch_load_does_not_depend_on_where_its_edges_fall() {
    let mut failed = Vec::new();
    for b in [1.0, 1.05] {
        let mut loads = Vec::new();
        for s in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let (curve, snaps) = punch_of(b, s, 1.0);
            // Each bottom corner has a node on it: moved there unless one
            // was, by at most h/2, and only along the surface.
            let (lo, hi) = (s * H - b / 2.0, s * H + b / 2.0);
            let on_lattice = |x: f64| ((x / H).round() * H - x).abs() < 1e-9;
            let expected = [lo, hi].iter().filter(|&&x| !on_lattice(x)).count();
            assert_eq!(snaps.len(), expected, "b = {b}, shift {s}: {snaps:?}");
            for m in &snaps {
                let d = ((m.to[0] - m.from[0]).powi(2) + (m.to[1] - m.from[1]).powi(2)).sqrt();
                assert!(d <= 0.5 * H * (1.0 + 1e-9) && m.to[1] == 0.0, "{m:?}");
                assert!(
                    (m.to[0] - lo).abs() < 1e-12 || (m.to[0] - hi).abs() < 1e-12,
                    "{m:?}"
                );
            }
            loads.push(curve.last().unwrap().1);
        }
        println!(
            "B = {b} m, rough: q at 0.05 B for edge shifts 0, h/4, h/2, 3h/4, h: {loads:.2?} kPa \
             (spread {:.1} %)",
            100.0 * spread(&loads)
        );
        if spread(&loads) >= 0.02 {
            failed.push(format!("B = {b}: spread {:.1} %", 100.0 * spread(&loads)));
        }
    }
    assert!(failed.is_empty(), "{failed:?}");
}

/// The criteria for a smooth punch (μ = 0): the load at 0.05 B
/// varies by less than 2 % over the edge positions and the curve has no
/// drop of more than 2 % once the load is above 80 % of its final value.
/// Measured (h = B/10): 54.53, 54.89, 54.01, 54.96, 54.46 kPa (1.7 %),
/// largest drops 0.9, 0.6, 1.9, 0.3, 0.7 %. With the corner nodes sliding
/// off the corners (no grip): 47.65, 47.67, 53.26, 49.99, 48.35 kPa (11 %),
/// drops of 7–16 %; node-to-segment alone: 47.7, 48.8, 37.7, 48.1, 47.9 kPa
/// (24 %), drops of 11–22 %. About 6 s.
#[test]
fn smooth_punch_load_does_not_depend_on_where_its_edges_fall() {
    let (loads, curves) = variation(0.0);
    let drops: Vec<f64> = curves.iter().map(|c| largest_drop(c, 0.8)).collect();
    println!(
        "smooth: q at 0.05 B for edge shifts 0, h/4, h/2, 3h/4, h: {loads:.2?} kPa (spread {:.1} %); \
         largest drop after 80 % of the load: {:.1?} %",
        100.0 * spread(&loads),
        drops.iter().map(|d| 100.0 * d).collect::<Vec<_>>()
    );
    assert!(
        spread(&loads) < 0.02,
        "spread {:.1} %",
        100.0 * spread(&loads)
    );
    assert!(drops.iter().all(|&d| d <= 0.02), "drops {drops:?}");
}

/// Which nodes go onto a body's corners: the nearest surface node within
/// h/2 of a corner lying on the surface, not a prescribed one, and none for
/// a corner off the surface or further than h/2 from every node.
#[test]
fn nodes_go_onto_the_corners_that_lie_on_the_surface() {
    let mut x = Vec::new();
    for j in -5..=0 {
        for i in -10..=10 {
            x.push([i as f64 * H, j as f64 * H]);
        }
    }
    let at = |p: [f64; 2]| {
        x.iter()
            .position(|q| (q[0] - p[0]).abs() + (q[1] - p[1]).abs() < 1e-9)
    };
    let block = |a: f64, b: f64, y: f64| {
        RigidBody::new(
            "block",
            vec![[a, y], [b, y], [b, y + 0.2], [a, y + 0.2]],
            true,
            0.0,
            Motion::Fixed,
        )
        .unwrap()
    };
    // On the surface, corners 0.03 m and 0.06 m past a lattice column: the
    // nodes at x = -0.3 and 0.4 (0.03 and 0.04 m away) move.
    let mut m = Model::new(x.clone(), H, Some(1.0)).unwrap();
    add_clay(&mut m, "clay");
    let mass_before: f64 = m.masses().iter().sum();
    m.add_rigid_body(block(-0.27, 0.36, 0.0)).unwrap();
    let mut moved: Vec<_> = m.corner_snaps().iter().map(|s| (s.node, s.to)).collect();
    moved.sort_by(|a, b| a.1[0].total_cmp(&b.1[0]));
    assert_eq!(
        moved,
        vec![
            (at([-0.3, 0.0]).unwrap(), [-0.27, 0.0]),
            (at([0.4, 0.0]).unwrap(), [0.36, 0.0])
        ]
    );
    assert_eq!(m.positions()[moved[0].0], [-0.27, 0.0]);
    assert_eq!(m.initial_positions()[moved[1].0], [0.36, 0.0]);
    // The areas, so the masses, follow: the total is that of the same domain.
    let mass_after: f64 = m.masses().iter().sum();
    assert!(
        (mass_after - mass_before).abs() < 1e-9 * mass_before,
        "{mass_before} {mass_after}"
    );
    // A body 0.01 m above the surface: its corners are not on it.
    let mut m = Model::new(x.clone(), H, Some(1.0)).unwrap();
    add_clay(&mut m, "clay");
    m.add_rigid_body(block(-0.27, 0.36, 0.01)).unwrap();
    assert!(m.corner_snaps().is_empty());
    // A prescribed node stays where it is.
    let mut m = Model::new(x.clone(), H, Some(1.0)).unwrap();
    add_clay(&mut m, "clay");
    m.prescribe_velocity(at([0.4, 0.0]).unwrap(), 0, 0.0)
        .unwrap();
    m.add_rigid_body(block(-0.27, 0.36, 0.0)).unwrap();
    assert_eq!(m.corner_snaps().len(), 1);
    assert_eq!(m.corner_snaps()[0].node, at([-0.3, 0.0]).unwrap());
    // After the first step, a body's corners get no node.
    let mut m = Model::new(x, H, Some(1.0)).unwrap();
    add_clay(&mut m, "clay");
    m.step().unwrap();
    m.add_rigid_body(block(-0.27, 0.36, 0.0)).unwrap();
    assert!(m.corner_snaps().is_empty());
}
