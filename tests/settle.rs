//! `Model::settle` and the scenario's `[settle]`: damped dynamics before the
//! run, after which the model starts at rest, in equilibrium, with its clock,
//! step count and displacements at zero.
//!
//! An elastic column (1 m wide, 2 m high, E = 100 kPa, ν = 0.3,
//! ρ = 1000 kg/m³, g = 10 m/s²) on a frictional rigid floor: dropped
//! stress-free it oscillates about its static compression (the top moves
//! between 0 and about twice the static settlement); settled first, it stays
//! at the static settlement. The static settlement of the top of a laterally
//! free column under its own weight is `ρ g H² / (2 E')`, bounded by the
//! uniaxial (`E' = E`, 0.2 m) and the laterally confined (`E' = E (1 − ν) /
//! ((1 + ν)(1 − 2ν))`, 0.149 m) values; the floor's friction (μ = 0.5)
//! restrains the base, so the settled value lies between them.

use nspfem::material::builtin::builtin;
use nspfem::material::PropertyValue;
use nspfem::solver::contact::RigidBody;
use nspfem::Model;

const H: f64 = 0.1;
const E: f64 = 1e5;
const NU: f64 = 0.3;
const RHO: f64 = 1000.0;
const G: f64 = 10.0;
const HEIGHT: f64 = 2.0;

fn column() -> (Model, Vec<usize>) {
    let mut x = Vec::new();
    for j in 0..=20 {
        for i in 0..=10 {
            x.push([i as f64 * H, j as f64 * H]);
        }
    }
    let n = x.len();
    let top: Vec<usize> = (0..n).filter(|&j| x[j][1] > HEIGHT - 1e-9).collect();
    let mut m = Model::new(x, H, None).unwrap();
    m.add_material(
        "column",
        builtin("elastic").unwrap(),
        RHO,
        &(0..n).collect::<Vec<_>>(),
        &[
            ("YoungModulus".into(), PropertyValue::Uniform(E)),
            ("PoissonRatio".into(), PropertyValue::Uniform(NU)),
        ],
    )
    .unwrap();
    m.add_rigid_body(RigidBody::fixed("floor", vec![[-1.0, 0.0], [2.0, 0.0]], 0.5).unwrap())
        .unwrap();
    m.set_gravity([0.0, -G]).unwrap();
    (m, top)
}

fn top_drop(m: &Model, top: &[usize]) -> f64 {
    -top.iter()
        .map(|&j| m.positions()[j][1] - HEIGHT)
        .sum::<f64>()
        / top.len() as f64
}

#[test]
fn settled_column_starts_at_rest_in_equilibrium() {
    let uniaxial = RHO * G * HEIGHT * HEIGHT / (2.0 * E);
    let confined = uniaxial * (1.0 + NU) * (1.0 - 2.0 * NU) / (1.0 - NU);

    // Dropped stress-free: the top overshoots the static settlement.
    let (mut free, top) = column();
    let mut max_drop: f64 = 0.0;
    while free.time() < 0.5 {
        free.step().unwrap();
        max_drop = max_drop.max(top_drop(&free, &top));
    }

    let (mut m, top) = column();
    let steps = m.settle(2.0, None, 0.02).unwrap();
    assert!(steps > 100, "{steps} settling steps");
    // The settled state is the initial state.
    assert_eq!(m.time(), 0.0);
    assert_eq!(m.steps(), 0);
    assert!(m.displacements().iter().all(|u| *u == [0.0; 2]));
    assert!(m.velocities().iter().all(|v| *v == [0.0; 2]));
    assert_eq!(m.initial_positions(), m.positions());
    let settled = top_drop(&m, &top);
    eprintln!(
        "top settlement: settled {settled:.4} m (uniaxial {uniaxial:.4}, confined {confined:.4}); \
         stress-free drop peaks at {max_drop:.4} m; {steps} settling steps"
    );
    assert!(
        settled > 0.95 * confined && settled < 1.05 * uniaxial,
        "settled top {settled} m outside [{confined}, {uniaxial}] ± 5 %"
    );
    assert!(
        max_drop > 1.5 * settled,
        "dropped column peaks at {max_drop} m"
    );
    // At rest in equilibrium: the top moves less than 2 % of the settlement
    // in the next 0.5 s, and the floor carries the weight.
    let mass: f64 = m.masses().iter().sum();
    let mut worst: f64 = 0.0;
    let mut normal = 0.0;
    let mut t = 0.0;
    while m.time() < 0.5 {
        let s = m.step().unwrap();
        t += s.dt;
        normal += m.rigid_body_reaction(0).unwrap().normal * s.dt;
        let d = top.iter().map(|&j| m.displacements()[j][1]).sum::<f64>() / top.len() as f64;
        worst = worst.max(d.abs());
    }
    let ratio = normal / (mass * G * t);
    eprintln!(
        "after settling: top moves at most {worst:.2e} m in 0.5 s; mean floor reaction / weight {ratio:.4}"
    );
    assert!(worst < 0.02 * settled, "top moved {worst} m after settling");
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "floor reaction / weight {ratio}"
    );
}

#[test]
fn settle_rejects_bad_input_and_keeps_the_model() {
    let (mut m, _) = column();
    for (d, damping, needle) in [
        (0.0, 0.02, "duration"),
        (f64::NAN, 0.02, "duration"),
        (1.0, 0.0, "damping"),
        (1.0, 1.0, "damping"),
    ] {
        let e = m.settle(d, None, damping).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
    let e = m
        .settle(1.0, Some([f64::INFINITY, 0.0]), 0.02)
        .unwrap_err()
        .to_string();
    assert!(e.contains("gravity"), "{e}");
    assert_eq!(m.gravity(), [0.0, -G], "gravity restored after a failure");
    m.step().unwrap();
    let e = m.settle(1.0, None, 0.02).unwrap_err().to_string();
    assert!(e.contains("before the first step"), "{e}");
}
