//! MFront behaviours through the C API: loading (and failing to load) from
//! the ogs library, introspection of names and sizes, parameters, and a model
//! that reads the behaviour's internal state variables by name.

mod ffi_common;

use std::ffi::CString;
use std::ptr::null_mut;

use ffi_common::*;
use nspfem::ffi::*;

fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn last_error() -> String {
    let mut need = 0usize;
    let mut buf = vec![0 as std::os::raw::c_char; 4096];
    assert_eq!(
        nspfem_last_error_copy(buf.as_mut_ptr(), buf.len(), &mut need),
        nspfem_status::Ok
    );
    buf[..need - 1].iter().map(|&c| c as u8 as char).collect()
}

fn name(b: *const nspfem_behaviour, kind: nspfem_variable_kind, i: usize) -> String {
    let mut need = 0;
    assert_eq!(
        nspfem_behaviour_variable_name(b, kind as i32, i, null_mut(), 0, &mut need),
        nspfem_status::Ok
    );
    let mut buf = vec![0 as std::os::raw::c_char; need];
    assert_eq!(
        nspfem_behaviour_variable_name(b, kind as i32, i, buf.as_mut_ptr(), need, &mut need),
        nspfem_status::Ok
    );
    buf[..need - 1].iter().map(|&c| c as u8 as char).collect()
}

fn list(b: *const nspfem_behaviour, kind: nspfem_variable_kind) -> Vec<(String, usize)> {
    let mut n = 0;
    assert_eq!(
        nspfem_behaviour_count(b, kind as i32, &mut n),
        nspfem_status::Ok
    );
    (0..n)
        .map(|i| {
            let mut size = 0;
            assert_eq!(
                nspfem_behaviour_variable_size(b, kind as i32, i, &mut size),
                nspfem_status::Ok
            );
            (name(b, kind, i), size)
        })
        .collect()
}

fn load(lib: &std::path::Path, name: &str) -> (nspfem_status, *mut nspfem_behaviour) {
    let mut b = null_mut();
    let l = c(lib.to_str().unwrap());
    let n = c(name);
    let s = nspfem_behaviour_load_mfront(l.as_ptr(), n.as_ptr(), c"PlaneStrain".as_ptr(), &mut b);
    (s, b)
}

#[test]
fn mfront_behaviour_introspection_and_parameters() {
    let Some(lib) = ogs_lib() else { return };
    let (s, b) = load(&lib, "NoSuchBehaviour");
    assert_ne!(s, nspfem_status::Ok);
    assert!(b.is_null());
    assert!(last_error().contains("NoSuchBehaviour"), "{}", last_error());

    let (s, b) = load(&lib, "StandardElasticityBrick");
    assert_eq!(s, nspfem_status::Ok, "{}", last_error());
    use nspfem_variable_kind::*;
    assert_eq!(
        list(b, MaterialProperty),
        [
            ("YoungModulus".to_string(), 1),
            ("PoissonRatio".to_string(), 1)
        ]
    );
    assert_eq!(
        list(b, InternalStateVariable),
        [("ElasticStrain".to_string(), 4)]
    );
    assert_eq!(
        list(b, ExternalStateVariable),
        [("Temperature".to_string(), 1)]
    );
    let params = list(b, Parameter);
    println!("StandardElasticityBrick parameters: {params:?}");
    for (i, (p, _)) in params.iter().enumerate() {
        let mut v = f64::NAN;
        assert_eq!(
            nspfem_behaviour_parameter_default(b, i, &mut v),
            nspfem_status::Ok
        );
        if p == "epsilon" || p == "theta" {
            let pc = c(p);
            assert_eq!(
                nspfem_behaviour_set_parameter(b, pc.as_ptr(), v),
                nspfem_status::Ok,
                "{}",
                last_error()
            );
        }
    }
    assert_eq!(
        nspfem_behaviour_set_parameter(b, c"NoSuchParameter".as_ptr(), 1.0),
        nspfem_status::UnknownName
    );
    assert!(last_error().contains("NoSuchParameter"));
    assert_eq!(
        nspfem_behaviour_set_parameter(b, c"theta".as_ptr(), f64::NAN),
        nspfem_status::InvalidInput
    );
    assert!(last_error().contains("theta"));

    // A bar with it: the elastic strain is read by name, 4 per node.
    let mut xy = Vec::new();
    for j in 0..NY {
        for i in 0..NX {
            xy.extend([H * i as f64, H * j as f64]);
        }
    }
    let n = NX * NY;
    let mut m = null_mut();
    assert_eq!(
        nspfem_model_new(xy.as_ptr(), n, H, NSPFEM_DEFAULT_ALPHA, &mut m),
        nspfem_status::Ok
    );
    let nodes: Vec<usize> = (0..n).collect();
    let names = [c"YoungModulus".as_ptr(), c"PoissonRatio".as_ptr()];
    let mut g = 9;
    assert_eq!(
        nspfem_model_add_material(
            m,
            c"bar".as_ptr(),
            b,
            1.0,
            nodes.as_ptr(),
            n,
            names.as_ptr(),
            [100.0, 0.0].as_ptr(),
            2,
            &mut g
        ),
        nspfem_status::Ok,
        "{}",
        last_error()
    );
    nspfem_behaviour_free(b);
    assert_eq!(
        nspfem_model_set_external_state(m, g, c"Temperature".as_ptr(), [300.0].as_ptr(), 1),
        nspfem_status::Ok
    );
    for j in 0..n {
        assert_eq!(
            nspfem_model_set_velocity(m, j, 0.01 * xy[2 * j], 0.0),
            nspfem_status::Ok
        );
    }
    for _ in 0..5 {
        assert_eq!(
            nspfem_model_step(m, null_mut()),
            nspfem_status::Ok,
            "{}",
            last_error()
        );
    }
    let mut size = 0;
    assert_eq!(
        nspfem_model_internal_state_size(m, c"ElasticStrain".as_ptr(), &mut size),
        nspfem_status::Ok
    );
    assert_eq!(size, 4);
    let mut ee = vec![0.0; 4 * n];
    let mut eps = vec![0.0; 4 * n];
    assert_eq!(
        nspfem_model_get_internal_state(m, c"ElasticStrain".as_ptr(), ee.as_mut_ptr(), 4 * n),
        nspfem_status::Ok
    );
    assert_eq!(
        nspfem_model_get_strains(m, eps.as_mut_ptr(), 4 * n),
        nspfem_status::Ok
    );
    // Elastic: elastic strain = total strain (the getter gives exy, the ISV √2·exy).
    let mut max = 0.0f64;
    for j in 0..n {
        for k in 0..3 {
            max = max.max((ee[4 * j + k] - eps[4 * j + k]).abs());
        }
        max = max.max((ee[4 * j + 3] - std::f64::consts::SQRT_2 * eps[4 * j + 3]).abs());
    }
    assert!(max < 1e-12, "elastic strain differs from strain by {max}");
    assert!(
        eps.iter().any(|&e| e.abs() > 1e-5),
        "the bar did not deform"
    );
    nspfem_model_free(m);
}
