//! A node that leaves every kept triangle during a run keeps its mass, moves
//! freely under gravity (no division by zero, no NaN) and the rest of the
//! model carries on.

use nspfem::io::nodes::{rectangle, Lattice};
use nspfem::material::builtin::builtin;
use nspfem::material::PropertyValue;
use nspfem::Model;

#[test]
fn detached_node_falls_freely_and_keeps_its_mass() {
    let h = 0.1;
    let x = rectangle([0.0, 0.0], [1.0, 1.0], h, Lattice::Square).unwrap();
    let n = x.len();
    let corner = x
        .iter()
        .position(|p| p[0] > 1.0 - 1e-9 && p[1] > 1.0 - 1e-9)
        .unwrap();
    let mut m = Model::new(x, h, None).unwrap();
    m.add_material(
        "soft",
        builtin("elastic").unwrap(),
        1000.0,
        &(0..n).collect::<Vec<_>>(),
        &[
            ("YoungModulus".into(), PropertyValue::Uniform(1e5)),
            ("PoissonRatio".into(), PropertyValue::Uniform(0.3)),
        ],
    )
    .unwrap();
    m.set_gravity([0.0, -10.0]).unwrap();
    // Fling the corner away, faster than the wave speed (10 m/s).
    m.set_velocity(corner, [50.0, 50.0]).unwrap();
    let mass0 = m.masses()[corner];
    let mut detached_at = None;
    while m.time() < 0.05 {
        m.step().unwrap();
        if detached_at.is_none() && m.mesh().is_isolated(corner) {
            detached_at = Some(m.time());
        }
    }
    let t_det = detached_at.expect("the corner node detaches");
    assert!(m.mesh().is_isolated(corner));
    assert_eq!(m.mesh().smoothing_areas()[corner], 0.0);
    assert_eq!(m.masses()[corner], mass0, "mass is kept");
    let a = m.accelerations_now()[corner];
    assert_eq!(a, [0.0, -10.0], "a free node only feels gravity");
    assert!(m
        .positions()
        .iter()
        .all(|p| p[0].is_finite() && p[1].is_finite()));
    assert!((0..n).all(|j| m.stress(j).iter().all(|s| s.is_finite())));
    println!("corner detached at t = {t_det:.4} s; a = {a:?}");
}
