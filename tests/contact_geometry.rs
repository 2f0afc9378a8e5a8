//! Contact with rigid bodies: thin bodies, corners, moving bodies and the
//! reaction (momentum) balance, on small elastic blocks.

use nspfem::material::builtin::builtin;
use nspfem::material::PropertyValue;
use nspfem::solver::contact::{Motion, RigidBody};
use nspfem::solver::OptimisationOptions;
use nspfem::Model;

const H: f64 = 0.1;

/// An elastic block of `nx × ny` nodes at spacing H with its lower-left node
/// at `origin`; E = 1e4 Pa (wave speed ≈ 3.7 m/s, Δt ≈ 0.017 s).
fn block(origin: [f64; 2], nx: usize, ny: usize) -> Model {
    let mut x = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            x.push([origin[0] + i as f64 * H, origin[1] + j as f64 * H]);
        }
    }
    let n = x.len();
    let mut m = Model::new(x, H, None).unwrap();
    m.add_material(
        "block",
        builtin("elastic").unwrap(),
        1000.0,
        &(0..n).collect::<Vec<_>>(),
        &[
            ("YoungModulus".into(), PropertyValue::Uniform(1e4)),
            ("PoissonRatio".into(), PropertyValue::Uniform(0.3)),
        ],
    )
    .unwrap();
    // No mesh optimisation: its interpolation of velocities does not
    // conserve momentum, which the balances below check to round-off.
    let o = OptimisationOptions {
        trigger_ratio: 0.0,
        ..Default::default()
    };
    m.set_optimisation_options(o).unwrap();
    // No time-step floor: without the mesh optimisation, the nodes pressed
    // onto a body make slivers whose Δt falls below 1e-4 Δt₀ (the default
    // floor stops such runs, e.g. the thin plate's at 7e-7 Δt₀); these tests
    // check the contact's geometry and impulses, not the step.
    let mut so = *m.options();
    so.dt_min_ratio = 0.0;
    m.set_options(so).unwrap();
    m
}

fn set_all_velocities(m: &mut Model, v: [f64; 2]) {
    for j in 0..m.n_nodes() {
        m.set_velocity(j, v).unwrap();
    }
}

fn momentum(m: &Model) -> [f64; 2] {
    let mut p = [0.0; 2];
    for (v, ms) in m.velocities().iter().zip(m.masses()) {
        p[0] += ms * v[0];
        p[1] += ms * v[1];
    }
    p
}

/// A block hitting a 2 cm thick plate at 10 m/s moves 17 cm per step: the
/// swept test must stop every node on the top face.
#[test]
fn fast_block_does_not_tunnel_through_a_thin_plate() {
    let mut m = block([0.0, 0.05], 6, 6);
    set_all_velocities(&mut m, [0.0, -10.0]);
    m.add_rigid_body(
        RigidBody::new(
            "plate",
            vec![[-1.0, -0.02], [1.5, -0.02], [1.5, 0.0], [-1.0, 0.0]],
            true,
            0.0,
            Motion::Fixed,
        )
        .unwrap(),
    )
    .unwrap();
    m.prepare().unwrap();
    assert!(
        10.0 * m.dt() > 0.1,
        "the test needs a step longer than the plate"
    );
    let mut pushed = 0;
    for _ in 0..15 {
        m.step().unwrap();
        pushed += m.rigid_body_reaction(0).unwrap().pushed;
        let ymin = m
            .positions()
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        assert!(
            ymin > -1e-6,
            "a node went into or through the plate: y = {ymin}"
        );
    }
    assert!(pushed > 0, "the test did not exercise the swept test");
}

/// A block driven diagonally into the concave corner of a floor and a wall
/// (one open polyline) and another onto the convex corner of a square: no
/// node ends inside, and the energy (kinetic + internal work) does not grow
/// (no double correction at the corner).
#[test]
fn corners_are_neither_missed_nor_corrected_twice() {
    // Concave corner at (2, 0): floor to the left of it, wall above it.
    let mut m = block([1.45, 0.02], 5, 5);
    set_all_velocities(&mut m, [0.4, -0.2]);
    m.add_rigid_body(
        RigidBody::new(
            "corner",
            vec![[-2.0, 0.0], [2.0, 0.0], [2.0, 5.0]],
            false,
            0.2,
            Motion::Fixed,
        )
        .unwrap(),
    )
    .unwrap();
    let ke0 = m.kinetic_energy();
    let mut e_max: f64 = 0.0;
    while m.time() < 1.0 {
        m.step().unwrap();
        e_max = e_max.max(m.kinetic_energy() + m.internal_work());
    }
    eprintln!(
        "concave corner: KE0 {ke0:.3e} J/m, max KE + internal work {e_max:.3e} J/m, KE end {:.3e}",
        m.kinetic_energy()
    );
    for p in m.positions() {
        assert!(
            p[0] <= 2.0 + 0.01 * H + 1e-9 && p[1] >= -0.01 * H - 1e-9,
            "{p:?} inside"
        );
    }
    assert!(e_max <= ke0 * 1.01, "energy grew: {e_max} > {ke0}");
    // Convex corner (1, 1) of a fixed unit square.
    let mut m = block([0.8, 1.02], 5, 5);
    set_all_velocities(&mut m, [-0.2, -0.3]);
    m.add_rigid_body(
        RigidBody::new(
            "square",
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            true,
            0.0,
            Motion::Fixed,
        )
        .unwrap(),
    )
    .unwrap();
    let ke0 = m.kinetic_energy();
    let mut touched = 0;
    let mut e_max: f64 = 0.0;
    while m.time() < 1.0 {
        m.step().unwrap();
        touched += m.rigid_body_reaction(0).unwrap().contacts;
        e_max = e_max.max(m.kinetic_energy() + m.internal_work());
        for p in m.positions() {
            let inside = p[0] > 0.01 * H
                && p[0] < 1.0 - 0.01 * H
                && p[1] > 0.01 * H
                && p[1] < 1.0 - 0.01 * H;
            assert!(
                !inside,
                "node at {p:?} inside the square at t = {}",
                m.time()
            );
        }
    }
    assert!(touched > 0);
    eprintln!("convex corner: KE0 {ke0:.3e} J/m, max KE + internal work {e_max:.3e} J/m");
    assert!(e_max <= ke0 * 1.01, "energy grew: {e_max} > {ke0}");
}

/// A rigid box moving at 0.5 m/s (after a ramp) pushes a free block: no node
/// enters the box, and the impulse of the box's reaction equals the
/// momentum the block gained.
#[test]
fn moving_body_pushes_and_its_reaction_balances_momentum() {
    let mut m = block([0.0, 0.0], 5, 5);
    let box_ = m
        .add_rigid_body(
            RigidBody::new(
                "pusher",
                vec![[-0.6, -0.2], [-0.05, -0.2], [-0.05, 0.6], [-0.6, 0.6]],
                true,
                0.5,
                Motion::Table(vec![(0.0, [0.0, 0.0]), (0.1, [0.5, 0.0])]),
            )
            .unwrap(),
        )
        .unwrap();
    let mut impulse = [0.0; 2];
    while m.time() < 1.5 {
        let s = m.step().unwrap();
        let r = m.rigid_body_reaction(box_).unwrap();
        impulse[0] += r.force[0] * s.dt;
        impulse[1] += r.force[1] * s.dt;
        let face = -0.05 + m.rigid_bodies().bodies()[box_].displacement(m.time())[0];
        for p in m.positions() {
            assert!(
                p[0] >= face - 0.01 * H - 1e-9,
                "node at {p:?} inside the box (face at x = {face})"
            );
        }
    }
    let total = m.rigid_bodies().impulses()[box_];
    assert!((total[0] - impulse[0]).abs() <= 1e-9 * impulse[0].abs());
    let p = momentum(&m);
    let mass: f64 = m.masses().iter().sum();
    assert!(p[0] > 0.3 * mass, "the block was not pushed: p = {p:?}");
    assert!(
        (impulse[0] - p[0]).abs() <= 1e-6 * p[0].abs()
            && (impulse[1] - p[1]).abs() <= 1e-6 * p[0].abs(),
        "reaction impulse {impulse:?} != momentum {p:?}"
    );
}

/// A block dropped onto a floor under gravity: over 2 s the reaction's
/// impulse is its weight times the time plus its momentum change. (Dropped
/// stress-free, this soft block, squashed by a static strain of about 0.3,
/// bounces for good: its mean normal reaction over 2 s is its weight only
/// up to its final momentum, which depends on the phase (7 % of the
/// weight's impulse here). Settled first, it rests:
/// `settled_block_reaction_is_its_weight`.)
#[test]
fn dropped_block_reaction_impulse_balances_its_momentum() {
    let mut m = block([0.0, 0.0], 6, 4);
    m.set_gravity([0.0, -10.0]).unwrap();
    let floor = m
        .add_rigid_body(RigidBody::fixed("floor", vec![[-1.0, 0.0], [2.0, 0.0]], 0.5).unwrap())
        .unwrap();
    let mass: f64 = m.masses().iter().sum();
    let mut impulse = 0.0;
    while m.time() < 2.0 {
        let s = m.step().unwrap();
        let r = m.rigid_body_reaction(floor).unwrap();
        impulse += r.force[1] * s.dt;
    }
    let p = momentum(&m);
    let t = m.time();
    let expected = mass * 10.0 * t + p[1];
    assert!(
        (impulse - expected).abs() <= 1e-6 * mass * 10.0 * t,
        "impulse {impulse} != weight × t + momentum = {expected}"
    );
}

/// The same block settled on the floor first (`Model::settle`): over the
/// next second its mean normal reaction is its weight to 1 %.
#[test]
fn settled_block_reaction_is_its_weight() {
    let mut m = block([0.0, 0.0], 6, 4);
    m.set_gravity([0.0, -10.0]).unwrap();
    let floor = m
        .add_rigid_body(RigidBody::fixed("floor", vec![[-1.0, 0.0], [2.0, 0.0]], 0.5).unwrap())
        .unwrap();
    m.settle(3.0, None, 0.05).unwrap();
    let mass: f64 = m.masses().iter().sum();
    let mut normal = 0.0;
    while m.time() < 1.0 {
        let s = m.step().unwrap();
        normal += m.rigid_body_reaction(floor).unwrap().normal * s.dt;
    }
    let ratio = normal / (mass * 10.0 * m.time());
    eprintln!("settled block: mean normal reaction / weight = {ratio:.5}");
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "mean normal reaction / weight = {ratio}"
    );
}
