//! The panic boundary: every entry point body runs inside
//! [`ffi_panic_boundary!`], which catches a panic and turns it into the
//! entry point's "panicked" value (`NSPFEM_STATUS_PANIC` for a status, nothing
//! for `void`, an empty string for a string), so that no panic unwinds into C.

use std::any::Any;
use std::os::raw::c_char;

use super::error::{nspfem_status, set_last_error, Failure};

/// Runs the body of an entry point, catching panics.
///
/// `ffi_panic_boundary! { status { ... } }` for a body of type
/// `Result<(), Failure>` (where `?` works) that becomes an `nspfem_status`;
/// `ffi_panic_boundary! { ... }` for a body whose value is returned as is.
macro_rules! ffi_panic_boundary {
    (status { $($body:tt)* }) => {
        $crate::ffi::panic::finish(::std::panic::catch_unwind(
            ::std::panic::AssertUnwindSafe(|| -> ::std::result::Result<(), $crate::ffi::error::Failure> {
                $($body)*
            }),
        ))
    };
    ($($body:tt)*) => {
        $crate::ffi::panic::finish(::std::panic::catch_unwind(
            ::std::panic::AssertUnwindSafe(|| { $($body)* }),
        ))
    };
}

/// What an entry point returns for a body's value, and when the body panicked.
pub trait BoundaryOutput {
    /// The C return type.
    type Out;
    /// The value returned when the body completed.
    fn finish(self) -> Self::Out;
    /// The value returned when the body panicked with `message`.
    fn panicked(message: String) -> Self::Out;
}

impl BoundaryOutput for Result<(), Failure> {
    type Out = nspfem_status;
    fn finish(self) -> nspfem_status {
        match self {
            Ok(()) => nspfem_status::Ok,
            Err(f) => {
                let s = f.status;
                set_last_error(f.message);
                s
            }
        }
    }
    fn panicked(message: String) -> nspfem_status {
        set_last_error(format!("internal error (panic): {message}"));
        nspfem_status::Panic
    }
}

impl BoundaryOutput for () {
    type Out = ();
    fn finish(self) {}
    fn panicked(message: String) {
        set_last_error(format!("internal error (panic): {message}"));
    }
}

impl BoundaryOutput for *const c_char {
    type Out = *const c_char;
    fn finish(self) -> *const c_char {
        self
    }
    fn panicked(message: String) -> *const c_char {
        set_last_error(format!("internal error (panic): {message}"));
        c"".as_ptr()
    }
}

/// Turns the result of `catch_unwind` into the entry point's return value.
pub fn finish<R: BoundaryOutput>(r: std::thread::Result<R>) -> R::Out {
    match r {
        Ok(v) => v.finish(),
        Err(payload) => R::panicked(panic_message(payload.as_ref())),
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}
