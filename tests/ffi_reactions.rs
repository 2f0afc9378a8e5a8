//! The contact reaction's parts are consistent (the reproducer
//! `reaction_negative_el.c` of the hardening issue, and a block dropped on
//! a floor): over every step the normal part is ≥ 0, the tangential part at
//! most μ times it, and `(fx, fy)` is the sum of the parts over the same
//! nodes (a force with no normal part means no force at all).

// The reproducers' coordinates and properties, as the C hosts print them
// (17 significant digits: the exact doubles).
#![allow(clippy::excessive_precision)]

use std::ffi::CString;
use std::ptr::null_mut;

use nspfem::ffi::*;

#[path = "ffi_common/mod.rs"]
mod ffi_common;

fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn check(r: &nspfem_reaction, mu: f64, what: &str) {
    let scale = r.normal.abs() + r.tangential.abs() + r.fx.abs() + r.fy.abs() + 1e-300;
    assert!(
        r.normal >= -1e-12 * scale,
        "{what}: normal {} < 0 ({r:?})",
        r.normal
    );
    assert!(
        r.tangential.abs() <= mu * r.normal + 1e-9 * scale,
        "{what}: |tangential| > mu normal ({r:?})"
    );
    // The parts add up to the force: |f|² = N² + T² when all nodes share a
    // frame; in general |f| ≤ |N| + |T|, and no normal part means no force.
    assert!(
        (r.fx.hypot(r.fy)) <= (r.normal.abs() + r.tangential.abs()) * (1.0 + 1e-9) + 1e-12 * scale,
        "{what}: {r:?}"
    );
    assert!(
        [r.fx, r.fy, r.normal, r.tangential]
            .iter()
            .all(|v| v.is_finite()),
        "{what}: {r:?}"
    );
}

#[test]
fn reproducer_of_a_negative_normal_reaction() {
    let xy = [
        0.0,
        0.0,
        0.5,
        0.0,
        1.0,
        -0.039763328894335093,
        1.4993049428333987,
        0.012471606925837842,
        -0.011508656787830251,
        0.5,
        0.5,
        0.5078806490325356,
        1.0,
        0.5489744003360445,
        1.5,
        0.5,
        0.035556890737229542,
        1.0,
        0.5,
        1.0,
        1.0,
        1.0,
        1.5,
        1.0,
    ];
    let all: Vec<usize> = (0..12).collect();
    let (m, st) = ffi_common::c_elastic_model(&xy, 0.5, 1e6, 2000.0, &[("m0", &all)]);
    assert_eq!(st, nspfem_status::Ok);
    assert_eq!(
        nspfem_model_prescribe_velocity(m, [0usize, 1, 2, 3].as_ptr(), 4, 1, 0.0),
        nspfem_status::Ok
    );
    assert_eq!(nspfem_model_set_gravity(m, 0.0, -9.81), nspfem_status::Ok);
    let line = [-2.0, 0.51099331465009135, 2.0, -0.43646220554566445];
    let ts = [0.0, 0.01];
    let vs = [0.0, 0.098661064720670433, 0.0, 0.025260304227126964];
    let mu = 0.845756;
    let mut ib = 0;
    assert_eq!(
        nspfem_model_add_rigid_body_table(
            m,
            c("a").as_ptr(),
            line.as_ptr(),
            2,
            0,
            mu,
            ts.as_ptr(),
            vs.as_ptr(),
            2,
            &mut ib
        ),
        nspfem_status::Ok
    );
    assert_eq!(
        nspfem_model_prescribe_velocity(m, [8usize, 7, 5, 7, 5, 8, 0, 11].as_ptr(), 8, 1, 0.002722),
        nspfem_status::Ok
    );
    let mut pressed = 0;
    for k in 0..40 {
        let st = if k == 0 {
            nspfem_model_advance_to(m, 0.0069715652090667976, null_mut())
        } else {
            nspfem_model_step(m, null_mut())
        };
        assert_eq!(st, nspfem_status::Ok);
        let mut r = nspfem_reaction {
            fx: 0.0,
            fy: 0.0,
            normal: 0.0,
            tangential: 0.0,
            contacts: 0,
            pushed: 0,
        };
        assert_eq!(
            nspfem_model_get_rigid_body_reaction(m, ib, &mut r),
            nspfem_status::Ok
        );
        check(&r, mu, &format!("step {k}"));
        if r.normal > 0.0 {
            pressed += 1;
        }
    }
    assert!(
        pressed > 5,
        "the line should press the block ({pressed} steps)"
    );
    nspfem_model_free(m);
}

#[test]
fn a_dropped_block_reports_force_and_normal_over_the_same_nodes() {
    // A 6 × 4 elastic block dropped on a rough floor: 4,000 steps of bounces,
    // contacts made and released.
    let h = 0.05;
    let xy: Vec<f64> = (0..24)
        .flat_map(|k| [(k % 6) as f64 * h, 0.02 + (k / 6) as f64 * h])
        .collect();
    let all: Vec<usize> = (0..24).collect();
    let (m, st) = ffi_common::c_elastic_model(&xy, h, 1e4, 1000.0, &[("block", &all)]);
    assert_eq!(st, nspfem_status::Ok);
    assert_eq!(nspfem_model_set_gravity(m, 0.0, -9.81), nspfem_status::Ok);
    assert_eq!(
        nspfem_model_set_step_limits(m, 0.0, 10_000_000),
        nspfem_status::Ok
    );
    let mut k = 0;
    let floor = [-1.0, 0.0, 2.0, 0.0];
    assert_eq!(
        nspfem_model_add_rigid_body(
            m,
            c("floor").as_ptr(),
            floor.as_ptr(),
            2,
            0,
            0.5,
            0.0,
            0.0,
            &mut k
        ),
        nspfem_status::Ok
    );
    let (mut with_force, mut released_only) = (0, 0);
    for s in 0..2000 {
        assert_eq!(nspfem_model_step(m, null_mut()), nspfem_status::Ok);
        let mut r = nspfem_reaction {
            fx: 0.0,
            fy: 0.0,
            normal: 0.0,
            tangential: 0.0,
            contacts: 0,
            pushed: 0,
        };
        assert_eq!(
            nspfem_model_get_rigid_body_reaction(m, k, &mut r),
            nspfem_status::Ok
        );
        check(&r, 0.5, &format!("step {s}"));
        // On a flat floor every frame is the same: fy is the normal part
        // and fx the tangential one, exactly.
        assert!(
            (r.fy - r.normal).abs() <= 1e-9 * r.normal.abs().max(1.0),
            "step {s}: {r:?}"
        );
        assert!(
            (r.fx - r.tangential).abs() <= 1e-9 * r.normal.abs().max(1.0),
            "step {s}: {r:?}"
        );
        if r.fy != 0.0 {
            with_force += 1;
            if r.contacts == 0 {
                released_only += 1;
            }
        }
    }
    println!(
        "{with_force} steps with a floor force, {released_only} of them with only released nodes"
    );
    assert!(with_force > 100);
    nspfem_model_free(m);
}
