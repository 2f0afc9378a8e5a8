//! Shared by the tests that use the real MFront behaviours of the ogs 6.5.9
//! wheel: where the library is, and what to do when it is missing.

use std::path::{Path, PathBuf};

/// The ogs MFront library: `NSPFEM_OGS_LIB`, else `.cache/ogs/` where
/// `.ci/run` unpacks it. `None` (the test says it skipped) when it is not
/// there, unless `NSPFEM_REQUIRE_OGS` is set: then the test fails.
pub fn ogs_lib() -> Option<PathBuf> {
    let required = std::env::var("NSPFEM_REQUIRE_OGS").is_ok_and(|v| !v.is_empty() && v != "0");
    let path = std::env::var_os("NSPFEM_OGS_LIB")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join(".cache/ogs/libOgsMFrontBehaviour.so")
        });
    if path.is_file() {
        return Some(path);
    }
    assert!(
        !required,
        "NSPFEM_REQUIRE_OGS is set but the ogs MFront library is missing at {}",
        path.display()
    );
    println!(
        "skipped: the ogs MFront library is not at {} (set NSPFEM_OGS_LIB or run .ci/run)",
        path.display()
    );
    None
}
