//! The gmsh reader (`nspfem::io::nodes::gmsh_bytes`) on arbitrary bytes
//! (seeds: small MSH 4.1 files, ASCII and binary, in `fuzz/seeds/gmsh`):
//! nodes or an error, no panic, no unbounded allocation.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(nodes) = nspfem::io::nodes::gmsh_bytes(data, Path::new("fuzz.msh")) {
        assert!(!nodes.is_empty());
    }
});
