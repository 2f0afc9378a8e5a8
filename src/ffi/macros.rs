//! Null-checking helpers that turn raw pointers into references, so that
//! entry point bodies read like ordinary Rust. Each returns
//! `NSPFEM_STATUS_NULL_ARGUMENT` naming the argument when a pointer is NULL.

/// Turns a `*const T` into `&T`, or returns `NSPFEM_STATUS_NULL_ARGUMENT`
/// naming the argument.
macro_rules! try_ref {
    ($ptr:expr, $name:expr) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::ffi::error::Failure::null($name));
        }
        // SAFETY: non-null; the C caller guarantees it points to a live object
        // of this type for the duration of the call (documented per function).
        unsafe { &*p }
    }};
}

/// Turns a `*mut T` into `&mut T`, or returns `NSPFEM_STATUS_NULL_ARGUMENT`.
macro_rules! try_mut {
    ($ptr:expr, $name:expr) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::ffi::error::Failure::null($name));
        }
        // SAFETY: non-null; the C caller guarantees exclusive access to a live
        // object for the duration of the call (one thread per model).
        unsafe { &mut *p }
    }};
}

/// Turns `(ptr, len)` into `&[T]`; NULL is accepted only when `len == 0`.
macro_rules! try_slice {
    ($ptr:expr, $len:expr, $name:expr) => {{
        let (p, n): (*const _, usize) = ($ptr, $len);
        if n == 0 {
            &[]
        } else if p.is_null() {
            return Err($crate::ffi::error::Failure::null($name));
        } else {
            // SAFETY: non-null, and the caller guarantees `n` readable
            // elements (the length passed with the array).
            unsafe { std::slice::from_raw_parts(p, n) }
        }
    }};
}

/// Turns `(ptr, len)` into `&mut [T]`; NULL is accepted only when `len == 0`.
macro_rules! try_slice_mut {
    ($ptr:expr, $len:expr, $name:expr) => {{
        let (p, n): (*mut _, usize) = ($ptr, $len);
        if n == 0 {
            &mut []
        } else if p.is_null() {
            return Err($crate::ffi::error::Failure::null($name));
        } else {
            // SAFETY: non-null, and the caller guarantees `n` writable
            // elements not aliased during the call.
            unsafe { std::slice::from_raw_parts_mut(p, n) }
        }
    }};
}

/// Turns a NUL-terminated `const char *` into `&str`.
macro_rules! try_str {
    ($ptr:expr, $name:expr) => {{
        let p: *const std::os::raw::c_char = $ptr;
        if p.is_null() {
            return Err($crate::ffi::error::Failure::null($name));
        }
        // SAFETY: non-null; the caller guarantees a NUL-terminated string
        // that stays alive during the call.
        let c = unsafe { std::ffi::CStr::from_ptr(p) };
        match c.to_str() {
            Ok(s) => s,
            Err(_) => {
                return Err($crate::ffi::error::Failure::new(
                    $crate::ffi::error::nspfem_status::InvalidInput,
                    format!("`{}` is not valid UTF-8", $name),
                ))
            }
        }
    }};
}

/// Checks that an out-parameter is non-NULL (it is written at the end, on
/// success, by [`write_out!`]).
macro_rules! check_out {
    ($ptr:expr, $name:expr) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::ffi::error::Failure::null($name));
        }
        p
    }};
}

/// Writes a value through an out-pointer checked by [`check_out!`].
macro_rules! write_out {
    ($ptr:expr, $value:expr) => {{
        let v = $value;
        // SAFETY: checked non-null by `check_out!`; the caller guarantees it
        // points to writable storage of this type.
        unsafe { $ptr.write(v) }
    }};
}
