//! Our own MFront sources (`mfront/*.mfront`): compiled with
//! `mfront --obuild --interface=generic` where `mfront` is on PATH, loaded,
//! and run in a short simulation each; and the CMake function of
//! `cmake/nspfemMFront.cmake`, driven with a stand-in `mfront` script to check
//! the command it runs. Each part prints `skipped: …` when its tool is
//! missing.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use nspfem::material::builtin::builtin;
use nspfem::material::mfront::MFrontBehaviour;
use nspfem::material::{Behaviour, MaterialGroup, PropertyValue};
use nspfem::Model;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn sources() -> Vec<PathBuf> {
    [
        "MisesVocePlasticity.mfront",
        "TrescaPerfectPlasticity.mfront",
        "IsotropicElasticity.mfront",
    ]
    .iter()
    .map(|f| root().join("mfront").join(f))
    .collect()
}

/// Whether the environment variable `var` asks for a test to fail rather
/// than skip when its tool is missing.
fn required(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| !v.is_empty() && v != "0")
}

fn on_path(tool: &str) -> bool {
    Command::new(tool).arg("--version").output().is_ok()
}

fn props(list: &[(&str, f64)]) -> Vec<(String, PropertyValue)> {
    list.iter()
        .map(|(n, v)| (n.to_string(), PropertyValue::Uniform(*v)))
        .collect()
}

/// A 6 × 6 block (0.1 m spacing) under gravity, fixed at its base, 40 steps.
fn short_run(b: Arc<dyn Behaviour>, p: &[(String, PropertyValue)]) -> f64 {
    let mut x = Vec::new();
    for j in 0..6 {
        for i in 0..6 {
            x.push([i as f64 * 0.1, j as f64 * 0.1]);
        }
    }
    let n = x.len();
    let mut m = Model::new(x.clone(), 0.1, None).unwrap();
    let nodes: Vec<usize> = (0..n).collect();
    m.add_material("block", b, 2000.0, &nodes, p).unwrap();
    m.set_gravity([0.0, -10.0]).unwrap();
    for (j, q) in x.iter().enumerate() {
        if q[1] == 0.0 {
            m.prescribe_velocity(j, 0, 0.0).unwrap();
            m.prescribe_velocity(j, 1, 0.0).unwrap();
        }
    }
    for _ in 0..40 {
        m.step().unwrap();
    }
    let top = m.displacements()[n - 1][1];
    assert!(top.is_finite() && top < 0.0, "the block settles: {top}");
    top
}

#[test]
fn our_mfront_sources_compile_load_and_run() {
    for s in sources() {
        assert!(s.is_file(), "{} is missing", s.display());
    }
    if !on_path("mfront") {
        assert!(
            !required("NSPFEM_REQUIRE_MFRONT"),
            "NSPFEM_REQUIRE_MFRONT is set but mfront is not on PATH"
        );
        println!("skipped: mfront not on PATH (install TFEL/MFront to compile mfront/*.mfront)");
        return;
    }
    let dir = std::env::temp_dir().join(format!("nspfem-mfront-build-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new("mfront")
        .args(["--obuild", "--interface=generic"])
        .args(sources())
        .current_dir(&dir)
        .output()
        .expect("run mfront");
    assert!(
        out.status.success(),
        "mfront failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let lib = dir.join("src/libBehaviour.so");
    assert!(lib.is_file(), "mfront wrote no {}", lib.display());

    let mv = MFrontBehaviour::load(&lib, "MisesVocePlasticity", "PlaneStrain").unwrap();
    let names: Vec<&str> = mv
        .info()
        .material_properties
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "YoungModulus",
            "PoissonRatio",
            "InitYieldStress",
            "ResidualYieldStress",
            "SoftenExponent"
        ]
    );
    let mv_props = props(&[
        ("YoungModulus", 1e6),
        ("PoissonRatio", 0.33),
        ("InitYieldStress", 2e4),
        ("ResidualYieldStress", 4e3),
        ("SoftenExponent", 5.0),
    ]);
    // Same law as the built-in mises_voce: one node under growing shear.
    let mv: Arc<dyn Behaviour> = Arc::new(mv);
    let mut a = MaterialGroup::new("a", mv.clone(), 2000.0, vec![0], &mv_props).unwrap();
    let mut b = MaterialGroup::new(
        "b",
        builtin("mises_voce").unwrap(),
        2000.0,
        vec![0],
        &mv_props,
    )
    .unwrap();
    for _ in 0..200 {
        a.integrate(1e-3, &[[0.0, 0.0, 5e-4]]).unwrap();
        b.integrate(1e-3, &[[0.0, 0.0, 5e-4]]).unwrap();
        a.commit();
        b.commit();
    }
    for k in 0..4 {
        let (sa, sb) = (a.stress(0)[k], b.stress(0)[k]);
        assert!(
            (sa - sb).abs() <= 1e-6 * 2e4,
            "σ[{k}]: MFront {sa} vs built-in {sb}"
        );
    }
    println!(
        "MisesVocePlasticity: top settles {:.4e} m",
        short_run(mv, &mv_props)
    );

    let tr: Arc<dyn Behaviour> =
        Arc::new(MFrontBehaviour::load(&lib, "TrescaPerfectPlasticity", "PlaneStrain").unwrap());
    let tr_props = props(&[
        ("YoungModulus", 5e6),
        ("PoissonRatio", 0.49),
        ("UndrainedShearStrength", 1e4),
    ]);
    println!(
        "TrescaPerfectPlasticity: top settles {:.4e} m",
        short_run(tr, &tr_props)
    );

    let el: Arc<dyn Behaviour> =
        Arc::new(MFrontBehaviour::load(&lib, "IsotropicElasticity", "PlaneStrain").unwrap());
    let el_props = props(&[("YoungModulus", 1e6), ("PoissonRatio", 0.3)]);
    let u_mf = short_run(el, &el_props);
    let u_builtin = short_run(builtin("elastic").unwrap(), &el_props);
    println!("IsotropicElasticity: top settles {u_mf:.6e} m (built-in elastic {u_builtin:.6e} m)");
    assert!((u_mf - u_builtin).abs() <= 1e-10);
    slope_matches_the_builtin_law(&lib);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The slope (coarse CI node set, h = 0.25 m) to t = 1 s with the compiled
/// `MisesVocePlasticity` (`examples/slope_mfront.toml`) and with the
/// built-in `mises_voce` (`examples/slope.toml`): the same history to 1e-8
/// relative of each column's scale.
fn slope_matches_the_builtin_law(lib: &Path) {
    use nspfem::io::{run_scenario, RunOptions, Scenario};
    let run = |file: &str| {
        let mut s = Scenario::load(&root().join("examples").join(file)).unwrap();
        s.mesh.spacing = 0.25;
        s.output.snapshots.clear();
        if s.materials[0].library.is_some() {
            s.materials[0].library = Some(lib.display().to_string());
        }
        let out = std::env::temp_dir().join(format!("nspfem-mfront-slope-{file}"));
        let opts = RunOptions {
            end_time: Some(1.0),
            no_vtk: true,
            no_plots: true,
            ..Default::default()
        };
        run_scenario(&s, &out, &opts).unwrap()
    };
    let (a, b) = (run("slope.toml"), run("slope_mfront.toml"));
    assert_eq!(a.history.columns(), b.history.columns());
    assert_eq!(a.model.steps(), b.model.steps(), "step counts differ");
    let mut worst: f64 = 0.0;
    for (k, c) in a.history.columns().iter().enumerate() {
        let scale = a
            .history
            .rows()
            .iter()
            .map(|r| r[k + 1].abs())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        for (ra, rb) in a.history.rows().iter().zip(b.history.rows()) {
            let d = (ra[k + 1] - rb[k + 1]).abs() / scale;
            worst = worst.max(d);
            assert!(
                d <= 1e-8,
                "{c} at t = {}: {} vs {} ({d:e})",
                ra[0],
                ra[k + 1],
                rb[k + 1]
            );
        }
    }
    println!(
        "slope to 1 s, compiled MisesVocePlasticity vs built-in mises_voce: {} steps each, \
         largest difference {worst:.2e} of a column's scale",
        a.model.steps()
    );
}

#[test]
fn cmake_function_runs_the_generic_mfront_command() {
    if !on_path("cmake") {
        println!("skipped: cmake not on PATH");
        return;
    }
    let dir = std::env::temp_dir().join(format!("nspfem-mfront-cmake-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (src, build) = (dir.join("project"), dir.join("build"));
    std::fs::create_dir_all(&src).unwrap();
    std::fs::create_dir_all(&build).unwrap();
    // A stand-in for mfront: records its arguments and writes the library.
    let fake = dir.join("fake-mfront");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho \"$@\" > args.txt\nmkdir -p src\n: > src/libBehaviour.so\n",
    )
    .unwrap();
    Command::new("chmod").arg("+x").arg(&fake).status().unwrap();
    let srcs: Vec<String> = sources().iter().map(|p| p.display().to_string()).collect();
    std::fs::write(
        src.join("CMakeLists.txt"),
        format!(
            "cmake_minimum_required(VERSION 3.16)\nproject(host NONE)\n\
             list(APPEND CMAKE_MODULE_PATH \"{}\")\ninclude(nspfemMFront)\n\
             nspfem_add_mfront_library(soil SOURCES {})\n\
             get_target_property(lib soil NSPFEM_MFRONT_LIBRARY)\n\
             message(STATUS \"NSPFEM_LIB=${{lib}}\")\n",
            root().join("cmake").display(),
            srcs.join(" ")
        ),
    )
    .unwrap();
    let conf = Command::new("cmake")
        .arg("-S")
        .arg(&src)
        .arg("-B")
        .arg(&build)
        .arg(format!("-DNSPFEM_MFRONT_EXECUTABLE={}", fake.display()))
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&conf.stdout).to_string();
    assert!(
        conf.status.success(),
        "cmake configure failed:\n{log}\n{}",
        String::from_utf8_lossy(&conf.stderr)
    );
    let lib = build.join("soil-mfront/src/libBehaviour.so");
    assert!(
        log.contains(&format!("NSPFEM_LIB={}", lib.display())),
        "{log}"
    );
    let b = Command::new("cmake")
        .arg("--build")
        .arg(&build)
        .output()
        .unwrap();
    assert!(
        b.status.success(),
        "cmake --build failed:\n{}\n{}",
        String::from_utf8_lossy(&b.stdout),
        String::from_utf8_lossy(&b.stderr)
    );
    assert!(lib.is_file());
    let args = std::fs::read_to_string(build.join("soil-mfront/args.txt")).unwrap();
    assert_eq!(
        args.trim(),
        format!("--obuild --interface=generic {}", srcs.join(" "))
    );
    println!("cmake ran: mfront {}", args.trim());
    let _ = std::fs::remove_dir_all(&dir);
}
