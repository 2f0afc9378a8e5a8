//! CPT mesh optimisation: better triangles, transfer of linear fields exact
//! (up to the one uniform velocity change that conserves the momentum),
//! constant stress kept, mass conserved exactly, momentum to round-off.

use nspfem::material::builtin::builtin;
use nspfem::material::PropertyValue;
use nspfem::Model;

/// A square with a jittered interior lattice: valid but poor triangles.
fn distorted_block() -> Vec<[f64; 2]> {
    let h = 0.1;
    let mut s: u64 = 0x1234_5678_9abc_def1;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut x = Vec::new();
    for j in 0..=10 {
        for i in 0..=10 {
            let mut p = [i as f64 * h, j as f64 * h];
            if i > 0 && i < 10 && j > 0 && j < 10 {
                p[0] += 0.6 * h * rnd();
                p[1] += 0.6 * h * rnd();
            }
            x.push(p);
        }
    }
    x
}

fn model() -> Model {
    let x = distorted_block();
    let n = x.len();
    let mut m = Model::new(x, 0.1, Some(2.0)).unwrap();
    m.add_material(
        "block",
        builtin("mises_voce").unwrap(),
        2000.0,
        &(0..n).collect::<Vec<_>>(),
        &[
            ("YoungModulus".into(), PropertyValue::Uniform(1e6)),
            ("PoissonRatio".into(), PropertyValue::Uniform(0.33)),
            ("InitYieldStress".into(), PropertyValue::Uniform(20e3)),
            ("ResidualYieldStress".into(), PropertyValue::Uniform(4e3)),
            ("SoftenExponent".into(), PropertyValue::Uniform(5.0)),
        ],
    )
    .unwrap();
    m
}

#[test]
fn cpt_smoothing_improves_the_mesh_transfers_linear_fields_and_keeps_the_momentum() {
    let mut m = model();
    let n = m.n_nodes();
    let lin = |p: [f64; 2]| {
        [
            0.3 + 1.5 * p[0] - 0.7 * p[1],
            -0.2 + 0.4 * p[0] + 2.0 * p[1],
        ]
    };
    for j in 0..n {
        let v = lin(m.positions()[j]);
        m.set_velocity(j, v).unwrap();
        m.set_stress(j, -5e3, -8e3, -6e3, 1e3).unwrap();
    }
    m.prepare().unwrap();
    let q0 = m.mesh().quality(m.positions());
    let mass0: f64 = m.masses().iter().sum();
    let masses0 = m.masses().to_vec();
    let x0 = m.positions().to_vec();
    let momentum = |m: &Model| {
        m.masses()
            .iter()
            .zip(m.velocities())
            .fold([0.0; 2], |p, (mj, v)| [p[0] + mj * v[0], p[1] + mj * v[1]])
    };
    let p0 = momentum(&m);
    let r = m.optimise_mesh().unwrap();
    let q1 = m.mesh().quality(m.positions());
    println!("{r:?}\nbefore {q0:?}\nafter  {q1:?}");
    assert!(r.max_move > 0.0);
    assert!(q1.min_angle_deg > q0.min_angle_deg, "min angle improves");
    assert!(q1.fraction_below_15deg <= q0.fraction_below_15deg);
    assert_eq!(m.masses(), &masses0[..], "masses stay with their nodes");
    assert_eq!(m.masses().iter().sum::<f64>(), mass0);
    // Momentum: conserved to round-off.
    let p1 = momentum(&m);
    let scale = m
        .masses()
        .iter()
        .zip(m.velocities())
        .map(|(mj, v)| mj * v[0].abs().max(v[1].abs()))
        .sum::<f64>();
    let dp = (p1[0] - p0[0]).abs().max((p1[1] - p0[1]).abs());
    println!(
        "momentum before {p0:?}, after {p1:?}: change {:.2e} of Σ m|v|",
        dp / scale
    );
    assert!(
        dp <= 1e-12 * scale,
        "momentum changed by {dp} ({p0:?} -> {p1:?})"
    );
    // The linear field: exact at the nodes that did not move; at the moved
    // ones, exact but for one uniform velocity change, the one that gives
    // back the momentum the interpolation of the field at the moved mass
    // centre changed: Σ_moved m (v(x') − v(x)) / Σ_moved m.
    let moved: Vec<usize> = (0..n).filter(|&j| m.positions()[j] != x0[j]).collect();
    assert!(!moved.is_empty());
    let m_moved: f64 = moved.iter().map(|&j| m.masses()[j]).sum();
    let mut shift = [0.0; 2];
    for &j in &moved {
        let (a, b) = (lin(m.positions()[j]), lin(x0[j]));
        for d in 0..2 {
            shift[d] += m.masses()[j] * (a[d] - b[d]) / m_moved;
        }
    }
    let mut err: f64 = 0.0;
    for j in 0..n {
        let mut e = lin(m.positions()[j]);
        if moved.contains(&j) {
            e = [e[0] - shift[0], e[1] - shift[1]];
        }
        let v = m.velocities()[j];
        err = err.max((v[0] - e[0]).abs()).max((v[1] - e[1]).abs());
        let s = m.stress(j);
        let want = [-5e3, -8e3, -6e3, 1e3 * std::f64::consts::SQRT_2];
        for k in 0..4 {
            assert!((s[k] - want[k]).abs() < 1e-6, "stress at node {j}: {s:?}");
        }
    }
    println!(
        "uniform velocity change of the {} moved nodes: {shift:?} m/s; max error of the \
         transferred linear velocity field beside it: {err:e} m/s",
        moved.len()
    );
    assert!(
        shift[0] != 0.0 || shift[1] != 0.0,
        "the moved mass centre moved"
    );
    assert!(err < 1e-12, "linear field transferred exactly ({err})");
    assert_eq!(m.optimisations(), 1);
}
