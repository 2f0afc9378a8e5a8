//! Build script. It gives the shared library its SONAME (ELF targets) and,
//! with the `mgis` feature, finds an installed MGIS
//! (MFrontGenericInterfaceSupport) with its C bindings, generates the Rust
//! declarations of the C API with bindgen and links
//! `libMFrontGenericInterface-c`.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    soname();
    // Compiled with the package's features: without `mgis` this is all.
    #[cfg(feature = "mgis")]
    if std::env::var_os("CARGO_FEATURE_MGIS").is_some() {
        mgis::build();
    }
}

/// `libnspfem.so` records the SONAME `libnspfem.so.<major>`
/// (`libnspfem.so.0`): a host linked with it needs that name at run time,
/// which `cmake/install.sh` installs as a link to `libnspfem.so.<version>`
/// (the next major version, with another ABI, gets another name). Only the
/// cdylib gets it, and only where the linker writes ELF.
fn soname() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let elf = matches!(
        os.as_str(),
        "linux"
            | "android"
            | "freebsd"
            | "netbsd"
            | "openbsd"
            | "dragonfly"
            | "illumos"
            | "solaris"
    );
    if elf {
        let major = std::env::var("CARGO_PKG_VERSION_MAJOR").expect("set by cargo");
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libnspfem.so.{major}");
    }
}

#[cfg(feature = "mgis")]
mod mgis {
    use std::env;
    use std::path::{Path, PathBuf};
    use std::process::Command;

    /// The header whose presence marks an MGIS installation with C bindings.
    const HEADER: &str = "include/MGIS/Behaviour/Behaviour.h";
    /// The C-bindings library (`lib<name>.so`).
    const C_LIB: &str = "MFrontGenericInterface-c";
    /// The C++ core it depends on.
    const CXX_LIB: &str = "MFrontGenericInterface";
    /// Library folders tried under a prefix.
    const LIB_DIRS: [&str; 4] = [
        "lib",
        "lib64",
        "lib/x86_64-linux-gnu",
        "lib/aarch64-linux-gnu",
    ];

    struct Found {
        include: PathBuf,
        lib: PathBuf,
    }

    /// What was looked at, for the error message.
    struct Search {
        tried: Vec<String>,
    }

    impl Search {
        fn at(&mut self, origin: &str, prefix: &Path) -> Option<Found> {
            // Accept a prefix, or a CMake package folder below it
            // (`<prefix>/share/mgis/cmake`, `<prefix>/lib/cmake/mgis`).
            let mut candidates = vec![prefix.to_path_buf()];
            for up in 2..=3 {
                if let Some(p) = prefix.ancestors().nth(up) {
                    candidates.push(p.to_path_buf());
                }
            }
            for p in candidates {
                if !p.join(HEADER).is_file() {
                    continue;
                }
                for l in LIB_DIRS {
                    let d = p.join(l);
                    if d.join(format!("lib{C_LIB}.so")).is_file()
                        || d.join(format!("lib{C_LIB}.dylib")).is_file()
                    {
                        return Some(Found {
                            include: p.join("include"),
                            lib: d,
                        });
                    }
                }
            }
            self.tried.push(format!("{} ({origin})", prefix.display()));
            None
        }
    }

    fn pkg_config_prefixes() -> Vec<PathBuf> {
        let mut out = Vec::new();
        for name in ["MFrontGenericInterface", "mgis"] {
            let Ok(o) = Command::new("pkg-config")
                .args(["--variable=prefix", name])
                .output()
            else {
                return out;
            };
            if o.status.success() {
                let s = String::from_utf8_lossy(&o.stdout).trim().to_string();
                if !s.is_empty() {
                    out.push(PathBuf::from(s));
                }
            }
        }
        out
    }

    fn find() -> Found {
        let mut s = Search { tried: Vec::new() };
        if let Some(d) = env::var_os("MGIS_DIR") {
            let d = PathBuf::from(d);
            if let Some(f) = s.at("MGIS_DIR", &d) {
                return f;
            }
            fail(&s, Some(&d), &[]);
        }
        let mut unset = vec!["MGIS_DIR".to_string()];
        let mut prefixes: Vec<(String, PathBuf)> = Vec::new();
        for var in ["CMAKE_PREFIX_PATH", "CONDA_PREFIX"] {
            match env::var_os(var) {
                Some(v) => {
                    for p in env::split_paths(&v) {
                        if !p.as_os_str().is_empty() {
                            prefixes.push((var.to_string(), p));
                        }
                    }
                }
                None => unset.push(var.to_string()),
            }
        }
        let pc = pkg_config_prefixes();
        if pc.is_empty() {
            unset.push("pkg-config (no MFrontGenericInterface or mgis package)".into());
        }
        for p in pc {
            prefixes.push(("pkg-config".into(), p));
        }
        for p in ["/usr/local", "/usr", "/opt/mgis"] {
            prefixes.push(("standard location".into(), PathBuf::from(p)));
        }
        for (origin, p) in &prefixes {
            if let Some(f) = s.at(origin, p) {
                return f;
            }
        }
        fail(&s, None, &unset)
    }

    /// Stops the build with one message: what was searched, how to point to
    /// MGIS.
    fn fail(s: &Search, mgis_dir: Option<&Path>, unset: &[String]) -> ! {
        let what = match mgis_dir {
            Some(d) => format!(
                "MGIS_DIR={} holds no MGIS installation with C bindings",
                d.display()
            ),
            None => "no MGIS installation with C bindings was found".to_string(),
        };
        let tried = if s.tried.is_empty() {
            "(nothing)".to_string()
        } else {
            s.tried.join(", ")
        };
        let unset = if unset.is_empty() {
            String::new()
        } else {
            format!(" Not set or not found: {}.", unset.join(", "))
        };
        eprintln!(
            "error: nspfem feature `mgis`: {what}. Looked for {HEADER} and \
             lib/lib{C_LIB}.so (or lib64/) under: {tried}; the search order is MGIS_DIR, \
             CMAKE_PREFIX_PATH and CONDA_PREFIX, pkg-config (MFrontGenericInterface, mgis), \
             /usr/local, /usr, /opt/mgis.{unset} Point to MGIS with MGIS_DIR=<install prefix> \
             (the folder holding include/MGIS and lib/; its share/mgis/cmake folder works \
             too) of an MGIS built with -Denable-c-bindings=ON, or build without \
             `--features mgis`."
        );
        std::process::exit(1);
    }

    pub fn build() {
        for v in [
            "MGIS_DIR",
            "CMAKE_PREFIX_PATH",
            "CONDA_PREFIX",
            "PKG_CONFIG_PATH",
        ] {
            println!("cargo:rerun-if-env-changed={v}");
        }
        let found = find();
        let header = found.include.join("MGIS/Behaviour/Behaviour.h");
        println!("cargo:rerun-if-changed={}", header.display());
        let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR is set by cargo"));
        let wrapper = out.join("mgis_wrapper.h");
        std::fs::write(
            &wrapper,
            "#include \"MGIS/Status.h\"\n\
             #include \"MGIS/Behaviour/Variable.h\"\n\
             #include \"MGIS/Behaviour/Behaviour.h\"\n\
             #include \"MGIS/Behaviour/BehaviourDataView.h\"\n\
             #include \"MGIS/Behaviour/Integrate.h\"\n",
        )
        .expect("writing the bindgen wrapper header into OUT_DIR");
        let bindings = bindgen::Builder::default()
            .header(wrapper.display().to_string())
            .clang_arg(format!("-I{}", found.include.display()))
            .clang_arg("-xc")
            .allowlist_function("mgis_bv_load_behaviour")
            .allowlist_function("mgis_bv_free_behaviour")
            .allowlist_function("mgis_bv_integrate")
            .allowlist_function("mgis_bv_behaviour_.*")
            .allowlist_function("mgis_bv_get_variable_size")
            .allowlist_type("mgis_bv_BehaviourDataView")
            .allowlist_type("mgis_status")
            .allowlist_var("MGIS_.*")
            .prepend_enum_name(false)
            .layout_tests(true)
            .generate()
            .unwrap_or_else(|e| {
                panic!(
                    "nspfem feature `mgis`: bindgen could not read the MGIS headers in {}: {e} \
                     (bindgen needs libclang: apt-get install libclang-dev, or set LIBCLANG_PATH)",
                    found.include.display()
                )
            });
        bindings
            .write_to_file(out.join("mgis_bindings.rs"))
            .expect("writing the MGIS bindings into OUT_DIR");
        println!("cargo:rustc-link-search=native={}", found.lib.display());
        println!("cargo:rustc-link-lib=dylib={C_LIB}");
        // MGIS installs the C-bindings library without a path to the C++ core
        // it needs: make every linked artefact (libnspfem.so, executables,
        // tests) need the core itself, so that it is found through their own
        // run path, at run time and when a C host links libnspfem.so.
        println!("cargo:rustc-link-arg=-Wl,--no-as-needed");
        println!("cargo:rustc-link-arg=-L{}", found.lib.display());
        println!("cargo:rustc-link-arg=-l{CXX_LIB}");
        // Executables and tests find the libraries where they were found.
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", found.lib.display());
        println!(
            "cargo:rustc-env=NSPFEM_MGIS_LIB_DIR={}",
            found.lib.display()
        );
    }
}
