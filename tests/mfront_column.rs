//! A large-deformation run with an MFront plastic behaviour through the
//! full model: a 0.5 m × 1 m granular column (ogs MohrCoulombAbboSloan) on
//! a rough base (bottom row fixed) slumping under gravity. It must finish,
//! keep its mass, yield, and spread.

mod ogs_common;
use ogs_common::ogs_lib;

use nspfem::material::mfront::load_behaviour;
use nspfem::material::{PropertyValue, WaveSpeedSource};
use nspfem::Model;

#[test]
fn granular_column_slumps_with_mohr_coulomb() {
    let Some(lib) = ogs_lib() else { return };
    let b = load_behaviour(&lib, "MohrCoulombAbboSloan", "PlaneStrain").unwrap();
    let h = 0.05;
    let (nx, ny) = (11, 21);
    let mut x = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            x.push([i as f64 * h, j as f64 * h]);
        }
    }
    let n = x.len();
    let mut m = Model::new(x.clone(), h, None).unwrap();
    let p = |name: &str, v: f64| (name.to_string(), PropertyValue::Uniform(v));
    // A dilatancy angle > 0: with ψ = 0 the flow has no volumetric part and
    // the behaviour cannot return a tensile state at the free corner (it
    // fails at any time step).
    let props = [
        p("YoungModulus", 1e6),
        p("PoissonRatio", 0.3),
        p("Cohesion", 50.0),
        p("FrictionAngle", 30.0),
        p("DilatancyAngle", 20.0),
        p("TransitionAngle", 25.0),
        p("TensionCutOffParameter", 10.0),
    ];
    let nodes: Vec<usize> = (0..n).collect();
    m.add_material("sand", b, 2000.0, &nodes, &props).unwrap();
    m.set_gravity([0.0, -9.81]).unwrap();
    for (j, q) in x.iter().enumerate() {
        if q[1] == 0.0 {
            m.prescribe_velocity(j, 0, 0.0).unwrap();
            m.prescribe_velocity(j, 1, 0.0).unwrap();
        }
    }
    let mass0: f64 = m.masses().iter().sum();
    let t_end = 0.3;
    let steps = m.advance_to(t_end).expect("the run finishes");
    let mass1: f64 = m.masses().iter().sum();
    let p_max = (0..n)
        .map(|j| m.internal_state(j, "EquivalentPlasticStrain").unwrap()[0])
        .fold(0.0f64, f64::max);
    let width = m.positions().iter().map(|q| q[0]).fold(f64::MIN, f64::max);
    let height = m.positions().iter().map(|q| q[1]).fold(f64::MIN, f64::max);
    println!(
        "column: {steps} steps to {t_end} s, width 0.5 → {width:.3} m, height 1.0 → {height:.3} m, \
         max plastic strain {p_max:.3e}, mass {mass0} → {mass1}, wave speed from {:?}",
        m.wave_speed().1
    );
    assert_eq!(m.wave_speed().1, WaveSpeedSource::ElasticProperties);
    assert_eq!(mass0, mass1, "mass is conserved exactly");
    assert!(p_max > 1e-3, "the column yields");
    assert!(
        width > 0.55 && height < 0.98,
        "the column spreads and slumps"
    );
}
