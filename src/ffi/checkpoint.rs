//! Checkpoints of a model: save its complete state to a file, and create a
//! model from such a file (see the Rust `solver::checkpoint` module for the
//! format).

use std::os::raw::c_char;
use std::path::Path;

use super::error::nspfem_status;
use super::model::nspfem_model;
use crate::solver::Model;

/// Writes the complete state of `model` to the file `path` (a NUL-terminated
/// path): nodes, mesh, every material's state, rigid bodies and their contact
/// state, time, step count and counters, and where each behaviour comes from
/// (built-in name, or MFront library path, behaviour name, hypothesis and
/// backend, with the library file's size and SHA-256 and the parameters set
/// through `nspfem_behaviour_set_parameter`). One versioned file with a
/// checksum; it is written to a temporary file beside `path` and renamed
/// over it, so that a crash while writing leaves the previous file intact.
///
/// `nspfem_model_load` of that file gives a model whose next steps are
/// identical, bit for bit, to those of `model`. Fails with
/// `NSPFEM_STATUS_INVALID_INPUT` for a behaviour that is neither built-in nor
/// from an MFront library, `NSPFEM_STATUS_IO` when a file cannot be read or
/// written. The model is not changed.
#[no_mangle]
pub extern "C" fn nspfem_model_save(
    model: *const nspfem_model,
    path: *const c_char,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let m = try_ref!(model, "model");
        let path = try_str!(path, "path");
        m.model().save(Path::new(path))?;
        Ok(())
    }}
}

/// Creates a model from a checkpoint written by `nspfem_model_save` (or by
/// `nspfem run --checkpoint-every`) and writes a new handle to `*out`.
///
/// Reads the whole file and checks that it is an nspfem checkpoint of the
/// format version this library reads, complete, with a matching checksum and
/// consistent contents (`NSPFEM_STATUS_CHECKPOINT` otherwise, the message
/// saying which); then loads every behaviour again from where it came from
/// and checks that an MFront library is the same file as when the
/// checkpoint was written (size and SHA-256) and has the same variables
/// (`NSPFEM_STATUS_CHECKPOINT` naming the material and the library
/// otherwise). On success `*out` owns a handle to be freed with
/// `nspfem_model_free`; on failure it is not written.
#[no_mangle]
pub extern "C" fn nspfem_model_load(
    path: *const c_char,
    out: *mut *mut nspfem_model,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let path = try_str!(path, "path");
        let out = check_out!(out, "out");
        let m = Model::load(Path::new(path))?;
        write_out!(out, nspfem_model::into_raw(m));
        Ok(())
    }}
}
