//! `examples/column_collapse.toml`: a large-deformation run with an MFront
//! plastic behaviour (MohrCoulombAbboSloan of the ogs wheel's library, path
//! in NSPFEM_OGS_LIB). Required in CI (NSPFEM_REQUIRE_OGS); skipped with a
//! message elsewhere when the library is missing.

mod ogs_common;
use ogs_common::ogs_lib;

use std::path::Path;

use nspfem::io::{run_scenario, RunOptions, Scenario};

#[test]
fn column_collapse_runs_with_an_mfront_behaviour() {
    if ogs_lib().is_none() {
        return;
    }
    let s = Scenario::load(Path::new("examples/column_collapse.toml")).expect("scenario");
    let out = std::env::temp_dir().join("nspfem-test-column");
    let r = run_scenario(
        &s,
        &out,
        &RunOptions {
            no_vtk: true,
            no_plots: true,
            ..Default::default()
        },
    )
    .expect("the run finishes");
    let f = &r.summary["figures"];
    let runout = f["runout"].as_f64().unwrap();
    let height = f["final_height"].as_f64().unwrap();
    let total: f64 = r.model.masses().iter().sum();
    println!(
        "column collapse: {} nodes, {} steps, {} optimisations, runout {runout:.3} m, final height {height:.3} m, mass {total} kg/m",
        r.model.n_nodes(),
        r.model.steps(),
        r.model.optimisations()
    );
    assert!(
        (r.model.time() - s.time.end).abs() < 1e-9,
        "the run reaches its end time"
    );
    assert_eq!(total, r.summary["total_mass"].as_f64().unwrap());
    assert!(
        (total - 2000.0 * 1.0).abs() < 1e-9,
        "ρ × (0.5 m × 2 m) = 2000 kg/m, got {total}"
    );
    assert!(runout > 0.5, "the column spreads: runout {runout} m");
    assert!(height < 1.8, "the column slumps: height {height} m");
    let p_max = (0..r.model.n_nodes())
        .map(|j| {
            r.model
                .internal_state(j, "EquivalentPlasticStrain")
                .map_or(0.0, |v| v[0])
        })
        .fold(0.0, f64::max);
    assert!(p_max > 0.1, "large plastic strains: {p_max}");
}
