//! The MGIS C API, as bindgen generated it at build time from the installed
//! headers (`MGIS/Behaviour/*.h`, see `build.rs`).

#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    dead_code,
    unsafe_op_in_unsafe_fn,
    clippy::all,
    clippy::pedantic
)]

include!(concat!(env!("OUT_DIR"), "/mgis_bindings.rs"));
