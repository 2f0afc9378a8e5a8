//! The installed layout (`cmake/install.sh`: lib/, include/, lib/cmake/nspfem/,
//! lib/pkgconfig/nspfem.pc) serves the C++ host (CMake, `find_package(nspfem)`)
//! and the Fortran host (gfortran with pkg-config flags), and both reproduce
//! the Rust run of the bar vibration to 1e-12.

mod ffi_common;

use std::path::{Path, PathBuf};
use std::process::Command;

use ffi_common::*;

fn install(name: &str) -> PathBuf {
    let prefix = scratch(name).join("prefix");
    run(Command::new("bash")
        .arg(root().join("cmake/install.sh"))
        .arg(&prefix)
        .arg(lib_dir()));
    for f in [
        "lib/libnspfem.so",
        "include/nspfem.h",
        "include/nspfem.f90",
        "lib/cmake/nspfem/nspfemConfig.cmake",
        "lib/cmake/nspfem/nspfemConfigVersion.cmake",
        "lib/pkgconfig/nspfem.pc",
    ] {
        assert!(prefix.join(f).is_file(), "{f} not installed");
    }
    prefix
}

fn build_cpp(prefix: &Path) -> PathBuf {
    let build = prefix.parent().unwrap().join("build");
    run(Command::new("cmake")
        .arg("-S")
        .arg(root().join("examples/cpp"))
        .arg("-B")
        .arg(&build)
        .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix.display()))
        .arg("-DCMAKE_BUILD_TYPE=Release"));
    run(Command::new("cmake").arg("--build").arg(&build));
    build.join("bar")
}

#[test]
fn cpp_host_built_with_find_package_matches_rust_api() {
    let prefix = install("ffi_pkg_cpp");
    let bar = build_cpp(&prefix);
    let o = run(Command::new(&bar).arg("elastic"));
    let d = max_diff(&parse_history(&o.stdout), &rust_elastic_history(4.0));
    println!("C++ (find_package, built-in elastic) vs Rust: max |diff| = {d:e}");
    assert!(d <= 1e-12, "C++ and Rust differ by {d}");
    // A behaviour name that does not exist: a clear message, status 1.
    let o = Command::new(&bar).arg("no_such_law").output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no_such_law"));
    // A library that does not exist.
    let o = Command::new(&bar)
        .args(["/nonexistent/libB.so", "Elasticity"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/libB.so"));
    // find_package refuses an incompatible version.
    let probe = prefix.parent().unwrap().join("probe");
    std::fs::create_dir_all(&probe).unwrap();
    std::fs::write(
        probe.join("CMakeLists.txt"),
        "cmake_minimum_required(VERSION 3.16)\nproject(p NONE)\nfind_package(nspfem 9.0 REQUIRED)\n",
    )
    .unwrap();
    let o = Command::new("cmake")
        .arg("-S")
        .arg(&probe)
        .arg("-B")
        .arg(probe.join("b"))
        .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix.display()))
        .output()
        .unwrap();
    assert!(!o.status.success(), "find_package(nspfem 9.0) accepted 0.x");
}

#[test]
fn cpp_host_with_an_mfront_behaviour_matches_rust_api() {
    let Some(lib) = ogs_lib() else { return };
    let prefix = install("ffi_pkg_cpp_mfront");
    let bar = build_cpp(&prefix);
    let name = "StandardElasticityBrick";
    let o = run(Command::new(&bar).arg(&lib).arg(name));
    let b = nspfem::material::mfront::load_behaviour(&lib, name, "PlaneStrain").unwrap();
    let r = rust_history(b, &BAR_PROPS, 4.0);
    let c = parse_history(&o.stdout);
    let d = max_diff(&c, &r);
    println!(
        "C++ (find_package, MFront {name}) vs Rust: {} rows, max |diff| = {d:e}",
        c.len()
    );
    assert!(d <= 1e-12, "C++ and Rust differ by {d}");
    // It is the same bar as with the built-in law (to the MFront precision).
    let e = max_diff(&c, &rust_elastic_history(4.0));
    println!("MFront {name} vs built-in elastic: max |diff| = {e:e}");
    assert!(e < 1e-6, "MFront and built-in elastic bars differ by {e}");
}

fn pkg_config(prefix: &Path, args: &[&str]) -> Vec<String> {
    let o = run(Command::new("pkg-config")
        .env("PKG_CONFIG_PATH", prefix.join("lib/pkgconfig"))
        .args(args)
        .arg("nspfem"));
    String::from_utf8(o.stdout)
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect()
}

#[test]
fn fortran_host_built_with_pkg_config_matches_rust_api() {
    let prefix = install("ffi_pkg_fortran");
    assert_eq!(
        pkg_config(&prefix, &["--modversion"]),
        [env!("CARGO_PKG_VERSION")]
    );
    let module = pkg_config(&prefix, &["--variable=fortran_module"]);
    let work = prefix.parent().unwrap().join("fortran");
    std::fs::create_dir_all(&work).unwrap();
    let exe = work.join("vibration");
    run(Command::new("gfortran")
        .current_dir(&work)
        .args(["-std=f2008", "-Wall", "-Werror", "-O2"])
        .args(pkg_config(&prefix, &["--cflags"]))
        .args(&module)
        .arg(root().join("examples/fortran/vibration.f90"))
        .args(pkg_config(&prefix, &["--libs"]))
        .arg("-o")
        .arg(&exe));
    // Prepend, not replace: a library built with the `mgis` feature needs
    // MGIS's (and an MGIS built with TFEL support, TFEL's) libraries too.
    let mut ld = std::ffi::OsString::from(prefix.join("lib"));
    if let Some(old) = std::env::var_os("LD_LIBRARY_PATH") {
        ld.push(":");
        ld.push(old);
    }
    let o = run(Command::new(&exe).env("LD_LIBRARY_PATH", ld));
    let d = max_diff(&parse_history(&o.stdout), &rust_elastic_history(4.0));
    println!("Fortran (pkg-config) vs Rust: max |diff| = {d:e}");
    assert!(d <= 1e-12, "Fortran and Rust differ by {d}");
}

/// Every function of the header has a `bind(c)` interface in the Fortran
/// module.
#[test]
fn fortran_module_binds_every_function_of_the_header() {
    let h = std::fs::read_to_string(root().join("include/nspfem.h")).unwrap();
    let f = std::fs::read_to_string(root().join("include/nspfem.f90")).unwrap();
    let mut n = 0;
    for line in h.lines() {
        let Some(open) = line.find('(') else { continue };
        let head = &line[..open];
        if line.starts_with(' ')
            || line.starts_with('#')
            || line.starts_with('*')
            || head.contains("typedef")
        {
            continue;
        }
        let Some(name) = head.split([' ', '*']).next_back() else {
            continue;
        };
        if !name.starts_with("nspfem_") {
            continue;
        }
        n += 1;
        assert!(
            f.contains(&format!("bind(c, name=\"{name}\")")),
            "include/nspfem.f90 has no interface for {name}"
        );
    }
    assert!(n > 40, "only {n} functions found in the header");
}
