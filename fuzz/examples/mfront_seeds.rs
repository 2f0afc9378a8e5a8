//! Writes the seed inputs of the `mfront_metadata` target: the symbols the
//! metadata reader reads from a few behaviours of the ogs library, encoded
//! as `nspfem_fuzz::encode` does, one file per behaviour and hypothesis.
//!
//! `cargo +nightly run --manifest-path fuzz/Cargo.toml --example mfront_seeds -- fuzz/seeds/mfront_metadata`

use std::path::PathBuf;

use nspfem::material::mfront::metadata;
use nspfem::material::mfront::symbols::snapshot;
use nspfem_fuzz::{decode, encode, ogs_lib, HYPOTHESES};

const BEHAVIOURS: [&str; 5] = [
    "DruckerPrager",
    "MohrCoulombAbboSloan",
    "StandardElasticityBrick",
    "ModCamClay_semiExpl",
    "Lubby2",
];

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .expect("usage: mfront_seeds OUT_DIR"),
    );
    let lib = ogs_lib().expect("no ogs library: set NSPFEM_OGS_LIB");
    std::fs::create_dir_all(&out).expect("create the output folder");
    for b in BEHAVIOURS {
        for (k, h) in HYPOTHESES.iter().enumerate() {
            let map = match snapshot(&lib, b, h.mfront_name()) {
                Ok(m) => m,
                Err(e) => {
                    eprintln!("{b} {h}: skipped ({e})");
                    continue;
                }
            };
            let bytes = encode(k as u8, b, &map);
            // The encoded copy reads as the library does.
            let d = decode(&bytes).expect("decodes");
            let from_map = metadata::read_from(&d.map, b, *h).expect("the copy reads");
            let from_lib = metadata::read_from(&map, b, *h).expect("the snapshot reads");
            assert_eq!(
                from_map.summary().replace("fuzz/libBehaviour.so", ""),
                from_lib.summary().replace(&lib.display().to_string(), ""),
            );
            let file = out.join(format!("{b}_{}.bin", h.mfront_name()));
            std::fs::write(&file, &bytes).expect("write the seed");
            println!(
                "{}: {} symbols, {} bytes",
                file.display(),
                map.symbols.len(),
                bytes.len()
            );
        }
    }
}
