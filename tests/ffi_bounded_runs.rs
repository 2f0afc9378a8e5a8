//! Runs that used to be unbounded or to return non-finite values with a
//! success status (the reproducers `tiny_dt.c`, `dp_tiny_steps.c` and
//! `reaction_inf.c` of the hardening issue, through the C API as their C
//! hosts call it): an absurd stiffness is refused, a collapsing time step
//! fails with `NSPFEM_STATUS_TIME_STEP` naming where, a step limit and a
//! cancelling callback stop a long call, and a vanishing last interval takes
//! no step instead of dividing impulses by 4.9e-324 s.

// The reproducers' coordinates and properties, as the C hosts print them
// (17 significant digits: the exact doubles).
#![allow(clippy::excessive_precision)]

#[path = "ffi_common/mod.rs"]
mod ffi_common;

use std::ffi::{CStr, CString};
use std::os::raw::c_void;
use std::ptr::{null, null_mut};
use std::time::Instant;

use nspfem::ffi::*;

fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn last_error() -> String {
    // SAFETY: nspfem_last_error never returns NULL; the string lives until the next failure.
    unsafe { CStr::from_ptr(nspfem_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn lattice(nx: usize, ny: usize, h: f64) -> Vec<f64> {
    (0..nx * ny)
        .flat_map(|k| [(k % nx) as f64 * h, (k / nx) as f64 * h])
        .collect()
}

fn elastic_model(xy: &[f64], h: f64, e: f64) -> (*mut nspfem_model, nspfem_status) {
    let all: Vec<usize> = (0..xy.len() / 2).collect();
    ffi_common::c_elastic_model(xy, h, e, 2000.0, &[("m", &all)])
}

#[test]
fn an_absurd_stiffness_is_refused() {
    // tiny_dt.c: YoungModulus 1e300 gave dt = 1.2e-149 s.
    let (m, st) = elastic_model(&lattice(5, 7, 0.5), 0.5, 1e300);
    assert_eq!(st, nspfem_status::InvalidInput);
    let e = last_error();
    assert!(
        e.contains("P-wave speed") && e.contains("above 100000 m/s") && e.contains("units"),
        "{e}"
    );
    nspfem_model_free(m);
}

#[test]
fn a_step_limit_and_a_callback_bound_advance_to() {
    let (m, st) = elastic_model(&lattice(5, 7, 0.5), 0.5, 1e6);
    assert_eq!(st, nspfem_status::Ok);
    assert_eq!(nspfem_model_set_step_limits(m, 1e-4, 25), nspfem_status::Ok);
    let mut steps = 0u64;
    assert_eq!(
        nspfem_model_advance_to(m, 1e3, &mut steps),
        nspfem_status::StepLimit
    );
    assert!(
        last_error().contains("stopped after 25 steps"),
        "{}",
        last_error()
    );
    let mut done = 0u64;
    assert_eq!(nspfem_model_steps(m, &mut done), nspfem_status::Ok);
    assert_eq!(done, 25, "the steps before the limit are kept");
    assert_eq!(
        nspfem_model_set_step_limits(m, 1e-4, 0),
        nspfem_status::InvalidInput
    );
    assert_eq!(
        nspfem_model_set_step_limits(m, 1.0, 10),
        nspfem_status::InvalidInput
    );
    assert_eq!(
        nspfem_model_set_step_limits(m, 1e-4, 10_000_000),
        nspfem_status::Ok
    );
    extern "C" fn stop_at_seven(_t: f64, _dt: f64, steps: u64, user: *mut c_void) -> i32 {
        // SAFETY: `user` is the u64 counter the test passes, alive for the call.
        unsafe { *(user as *mut u64) = steps };
        i32::from(steps >= 7)
    }
    let mut seen = 0u64;
    assert_eq!(
        nspfem_model_set_step_callback(
            m,
            Some(stop_at_seven),
            &mut seen as *mut u64 as *mut c_void
        ),
        nspfem_status::Ok
    );
    assert_eq!(
        nspfem_model_advance_to(m, 1e3, null_mut()),
        nspfem_status::Cancelled
    );
    assert_eq!(seen, 7);
    assert_eq!(
        nspfem_model_set_step_callback(m, None, null_mut()),
        nspfem_status::Ok
    );
    let mut t = 0.0;
    nspfem_model_time(m, &mut t);
    assert_eq!(
        nspfem_model_advance_to(m, t + 0.05, null_mut()),
        nspfem_status::Ok
    );
    nspfem_model_free(m);
}

const DP_XY: [f64; 60] = [
    0.0,
    0.0,
    0.10000000000000001,
    -0.0010140890162103557,
    0.20000000000000001,
    0.0,
    0.30000000000000004,
    -0.0096110936795076353,
    0.39859775666766711,
    0.0,
    0.5,
    0.0,
    -0.0043335849845267203,
    0.10000000000000001,
    0.10608605931964719,
    0.10830722183221868,
    0.20000000000000001,
    0.10000000000000001,
    0.30000000000000004,
    0.10000000000000001,
    0.40000000000000002,
    0.10466600420245535,
    0.5,
    0.10000000000000001,
    0.0,
    0.20000000000000001,
    0.10000000000000001,
    0.1998296385052957,
    0.20000000000000001,
    0.20000000000000001,
    0.30000000000000004,
    0.20000000000000001,
    0.40000000000000002,
    0.20000000000000001,
    0.50567026111880986,
    0.20000000000000001,
    0.0,
    0.29100530146572501,
    0.097870797019550579,
    0.30000000000000004,
    0.20881223967252205,
    0.30650451886679658,
    0.30685645445759285,
    0.30000000000000004,
    0.40000000000000002,
    0.30000000000000004,
    0.5,
    0.30000000000000004,
    0.0,
    0.40000000000000002,
    0.10000000000000001,
    0.40000000000000002,
    0.20000000000000001,
    0.40000000000000002,
    0.30000000000000004,
    0.40000000000000002,
    0.39583119827918689,
    0.39525977160895143,
    0.5,
    0.40000000000000002,
];
const DP_PV: [f64; 150] = [
    1048903.8878379895,
    1070472.0174308554,
    1059622.8521479175,
    1082150.2693093575,
    1095693.6704971599,
    1054034.5766484742,
    1014968.7626147444,
    1075723.9040647736,
    1021165.0656744631,
    1009812.3361525835,
    1040275.8300193526,
    1069239.8779410319,
    1027114.1167642792,
    1025594.5204416128,
    1094212.7790576264,
    1076376.3550116664,
    1073351.6128661872,
    1069758.7413342895,
    1031224.5842472911,
    1013040.713252951,
    1040917.1377598736,
    1072251.4717685895,
    1018774.3694871252,
    1009911.9865050332,
    1028924.1020042221,
    1098602.2437013229,
    1030483.4980457604,
    1026312.6310976134,
    1055943.1024705486,
    1087974.6046602232,
    0.30342342816170648,
    0.32056675542325835,
    0.30082071582168207,
    0.31828038668943659,
    0.32192789215187151,
    0.30362719246780606,
    0.32892367041628584,
    0.32620824885735406,
    0.32254211577324859,
    0.31457305929085438,
    0.30389557695471353,
    0.32445617692749418,
    0.32281657403315484,
    0.31399020870323596,
    0.32869772522806662,
    0.30692336899830713,
    0.32566569731194256,
    0.32847087871565861,
    0.32462126217346909,
    0.32709334604550172,
    0.32142700607475044,
    0.3051337229181833,
    0.31890139757496727,
    0.31263709551624436,
    0.32048830215428931,
    0.30492989895893813,
    0.30594644124920423,
    0.3085757902615513,
    0.30009731228729303,
    0.32454017748156261,
    5052.1239795226466,
    5250.5994111358586,
    5212.0740301974847,
    5150.2640102324031,
    5185.9859537441844,
    5215.9844849051269,
    5065.5421682795768,
    5226.2153535741609,
    5217.7250922017538,
    5024.625227392331,
    5019.24479061067,
    5136.1978815158827,
    5413.983342025168,
    5257.1152606678925,
    5231.8399388237476,
    5276.131017236934,
    5295.3420537734119,
    5435.2103386327026,
    5472.9075756461289,
    5120.4630201412192,
    5100.3976651567355,
    5468.581261440173,
    5082.6858407637264,
    5387.5663862766869,
    5472.7665148722735,
    5390.9532133366674,
    5034.546150281597,
    4.9406564584124654e-324,
    5495.4995884884001,
    5311.8409601990743,
    0.32347076774336142,
    0.30246950358212826,
    0.32991481435736292,
    0.32421059500609467,
    0.31658769483248411,
    0.32095918710751636,
    0.3111855048726011,
    0.32002768420804389,
    0.32997693197861422,
    0.32301008167550183,
    0.31424635917525784,
    0.32154302238849392,
    0.32870170927156839,
    0.3029987731278978,
    0.30228452986797899,
    0.32152189705652634,
    0.30519137660812062,
    0.32834748235320349,
    0.30411372455469582,
    0.32841824863790609,
    0.30994663298377079,
    0.31259903504794062,
    0.32120098619068566,
    0.30738717562342116,
    0.32901816880515017,
    0.32431499190235841,
    0.32376359633507951,
    0.30306410494693065,
    0.31477746665991985,
    0.30724896556445475,
    0.10622258172318765,
    0.10839805230704713,
    0.10467000966293505,
    0.10457330057090655,
    0.10275927282409932,
    0.10259995561358813,
    0.10509039974880108,
    0.10111429284306217,
    0.10902210355592504,
    0.10874940526027231,
    0.10065131722853425,
    0.10787685451064111,
    0.10504571700967169,
    0.10433827711651429,
    0.10037593811694799,
    0.10720568854166557,
    0.10024812671034254,
    0.10245598770044927,
    0.10206049869501051,
    0.10861434035507733,
    0.10371286966499589,
    0.10260637903837705,
    0.1095652597409334,
    0.10183026567379663,
    0.10338319986972017,
    0.10769387497522287,
    0.10203676061880065,
    0.10605734914599468,
    0.10726307325334382,
    0.1013279961737244,
];

#[test]
fn a_collapsing_time_step_fails_fast_naming_where() {
    // dp_tiny_steps.c: retries shrank dt to 5.8e-9 s before failing.
    let Some(lib) = ffi_common::ogs_lib() else {
        return;
    };
    for settle in [false, true] {
        let mut m = null_mut();
        assert_eq!(
            nspfem_model_new(DP_XY.as_ptr(), 30, 0.1, 1.5, &mut m),
            nspfem_status::Ok
        );
        let mut b = null_mut();
        let st = nspfem_behaviour_load_mfront(
            c(&lib.display().to_string()).as_ptr(),
            c("DruckerPrager").as_ptr(),
            c("PlaneStrain").as_ptr(),
            &mut b,
        );
        assert_eq!(st, nspfem_status::Ok, "{}", last_error());
        let names: Vec<CString> = [
            "YoungModulus",
            "PoissonRatio",
            "Cohesion",
            "FrictionParameter",
            "DilatancyParameter",
        ]
        .iter()
        .map(|s| c(s))
        .collect();
        let ptrs: Vec<_> = names.iter().map(|s| s.as_ptr()).collect();
        let all: Vec<usize> = (0..30).collect();
        let mut g = 0;
        let st = nspfem_model_add_material_per_node(
            m,
            c("m0").as_ptr(),
            b,
            2000.0,
            all.as_ptr(),
            30,
            ptrs.as_ptr(),
            DP_PV.as_ptr(),
            5,
            &mut g,
        );
        assert_eq!(st, nspfem_status::Ok, "{}", last_error());
        nspfem_behaviour_free(b);
        assert_eq!(
            nspfem_model_set_external_force(m, 14, 2000.0, 6.81757),
            nspfem_status::Ok
        );
        assert_eq!(
            nspfem_model_set_external_force(m, 6, 20.9857, -8.31233),
            nspfem_status::Ok
        );
        assert_eq!(
            nspfem_model_set_stress(m, 14, -124.502, -502.917, -9.93199, -571.229),
            nspfem_status::Ok
        );
        assert_eq!(
            nspfem_model_prepare(m),
            nspfem_status::Ok,
            "{}",
            last_error()
        );
        let mut dt0 = 0.0;
        nspfem_model_dt(m, &mut dt0);
        let t0 = Instant::now();
        let mut statuses = Vec::new();
        if settle {
            statuses.push(nspfem_model_settle(m, 2e-4, 0, 0.0, 0.0, 0.09, null_mut()));
        } else {
            for _ in 0..6 {
                let mut info = nspfem_step_info {
                    dt: 0.0,
                    time: 0.0,
                    retries: 0,
                };
                let st = nspfem_model_step(m, &mut info);
                if st == nspfem_status::Ok {
                    assert!(
                        info.dt >= 1e-4 * dt0 * (1.0 - 1e-12),
                        "a step of {:e} s, below the floor",
                        info.dt
                    );
                }
                statuses.push(st);
            }
        }
        let wall = t0.elapsed().as_secs_f64();
        let e = last_error();
        println!("settle {settle}: dt0 {dt0:e} s, statuses {statuses:?}, {wall:.3} s wall; {e}");
        assert!(wall < 20.0, "took {wall} s");
        for st in &statuses {
            assert!(
                matches!(
                    st,
                    nspfem_status::Ok | nspfem_status::TimeStep | nspfem_status::Integration
                ),
                "{st:?}: {e}"
            );
        }
        if statuses.contains(&nspfem_status::TimeStep) {
            assert!(
                e.contains("collapsed")
                    && (e.contains("DruckerPrager") || e.contains("triangle of nodes")),
                "{e}"
            );
        }
        nspfem_model_free(m);
    }
}

const RI_XY: [f64; 140] = [
    0.0,
    0.0,
    0.5,
    0.0,
    1.0,
    0.0,
    1.5,
    0.0,
    1.9595030152559434,
    0.0,
    2.5,
    0.0,
    3.0,
    -0.0050726904647625751,
    3.5,
    0.0,
    4.0,
    -0.041914146784841039,
    4.46082117243669,
    -0.03264254402014035,
    0.0,
    0.5,
    0.5,
    0.49521086719428797,
    1.0413320008135487,
    0.5,
    1.5,
    0.5,
    1.9775166719912187,
    0.5,
    2.4646982636614454,
    0.47891072218922637,
    3.0,
    0.5,
    3.4897490645146934,
    0.5,
    4.0,
    0.5,
    4.5,
    0.5,
    0.0,
    1.0,
    0.5,
    1.0,
    1.0,
    1.0279278183108629,
    1.5,
    1.0,
    2.0,
    1.0,
    2.5061142582625191,
    0.95727499412947314,
    3.0,
    1.0,
    3.5,
    0.96656862278106193,
    4.0,
    1.0,
    4.4934815283986982,
    1.0,
    0.0,
    1.5,
    0.5309995666900692,
    1.5,
    1.0,
    1.5,
    1.450099846048831,
    1.5072974584920553,
    2.0,
    1.5,
    2.5,
    1.4981972072997094,
    3.0,
    1.4586240479242696,
    3.5,
    1.5,
    3.9522161247359211,
    1.4595612406178857,
    4.5,
    1.5,
    0.0,
    2.0,
    0.48539898946672433,
    2.0,
    1.0012775262698954,
    2.0,
    1.4639002000704704,
    2.0,
    2.0,
    2.0,
    2.5479045337934214,
    2.0104026965237787,
    3.0,
    2.0,
    3.5,
    2.0,
    4.0,
    2.0,
    4.5,
    2.0312890722382977,
    0.0,
    2.4973262581208187,
    0.5,
    2.5,
    0.96561427281868983,
    2.5,
    1.5,
    2.5350198433519848,
    2.0,
    2.5,
    2.5,
    2.5,
    3.044023080674183,
    2.5,
    3.4584524492918671,
    2.5,
    4.0,
    2.5,
    4.5,
    2.5,
    -0.016309528964777786,
    2.9778334814696152,
    0.54195015393066071,
    3.0370145323452378,
    1.0,
    3.0,
    1.525644256842754,
    3.0,
    2.0,
    3.0468269250709223,
    2.5,
    2.9991440160566247,
    3.0,
    3.0345166783017152,
    3.5,
    2.9672782453491653,
    4.0,
    3.0,
    4.5137597073312534,
    3.0,
];

#[test]
fn a_vanishing_interval_takes_no_step_and_reactions_stay_finite() {
    // reaction_inf.c: advance_to(4.9e-324) made a step of that length and
    // the reaction, impulse / dt, was inf/NaN with status OK.
    for use_settle in [false, true] {
        let (m, st) = elastic_model(&RI_XY, 0.5, 1e6);
        assert_eq!(st, nspfem_status::Ok);
        let bottom: Vec<usize> = (0..10).collect();
        assert_eq!(
            nspfem_model_prescribe_velocity(m, bottom.as_ptr(), 10, 1, 0.0),
            nspfem_status::Ok
        );
        assert_eq!(nspfem_model_set_gravity(m, 0.0, -9.81), nspfem_status::Ok);
        let (mut i0, mut i1) = (0, 0);
        let p0 = [-2.0, -0.6906898909152186, 2.0, -0.6906898909152186];
        let v0 = [0.0, 0.062928760222290284];
        assert_eq!(
            nspfem_model_add_rigid_body_table(
                m,
                c("floor").as_ptr(),
                p0.as_ptr(),
                2,
                0,
                0.0394792,
                [0.0].as_ptr(),
                v0.as_ptr(),
                1,
                &mut i0
            ),
            nspfem_status::Ok
        );
        let p1 = [
            -2.0,
            -0.338783781919692,
            0.66666666666666652,
            -0.29750998901168452,
            3.333333333333333,
            2000.0,
        ];
        let v1 = [0.0, 0.09579424190099628];
        let st = nspfem_model_add_rigid_body_table(
            m,
            c("a").as_ptr(),
            p1.as_ptr(),
            3,
            0,
            0.6665,
            [0.0].as_ptr(),
            v1.as_ptr(),
            1,
            &mut i1,
        );
        assert_eq!(st, nspfem_status::Ok, "{}", last_error());
        if use_settle {
            assert_eq!(
                nspfem_model_settle(m, 0.000346514, 0, 0.0, -9.81, 0.295123, null_mut()),
                nspfem_status::Ok
            );
        }
        let mut steps = 99u64;
        let st = nspfem_model_advance_to(m, 4.9406564584124654e-324, &mut steps);
        assert_eq!(st, nspfem_status::Ok, "{}", last_error());
        assert_eq!(steps, 0, "a step of 4.9e-324 s was taken");
        for k in [i0, i1] {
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
            assert!(
                r.fx.is_finite()
                    && r.fy.is_finite()
                    && r.normal.is_finite()
                    && r.tangential.is_finite(),
                "{r:?}"
            );
        }
        // And a normal run from there stays finite.
        assert_eq!(
            nspfem_model_advance_to(m, 0.01, null_mut()),
            nspfem_status::Ok,
            "{}",
            last_error()
        );
        let _ = null::<u8>();
        nspfem_model_free(m);
    }
}
