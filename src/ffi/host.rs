//! Behaviours integrated by the host (C, C++, Fortran, Python through
//! ctypes): a table of callbacks and a `user` pointer behind a behaviour
//! handle (see `crate::material::host` for when each callback is called).

use std::ffi::CStr;
use std::os::raw::{c_char, c_void};

use super::behaviour::{new_handle, nspfem_behaviour};
use super::error::{nspfem_status, Failure};
use crate::material::host::{
    HostBehaviour, HostDeclaration, HostFailure, HostIntegrator, HostStep,
};

/// The arrays of one material group for one step, handed to the host's
/// `integrate` callback. Symmetric tensors have 4 components per point in
/// MFront's plane-strain convention `(xx, yy, zz, √2·xy)`; strains are
/// total (small) strains, stresses Cauchy stresses in Pa. All pointers are
/// valid only during the callback; the `const` arrays must not be written.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct nspfem_host_points {
    /// Points (= nodes) of the material group.
    pub n: usize,
    /// Time step, s.
    pub dt: f64,
    /// The model's node index of each point (`n`).
    pub nodes: *const usize,
    /// Total strain at the start of the step (`4 n`).
    pub strain0: *const f64,
    /// Strain increment over the step (`4 n`).
    pub dstrain: *const f64,
    /// Stress at the start of the step, Pa (`4 n`).
    pub stress0: *const f64,
    /// Output: stress at the end of the step, Pa (`4 n`); holds `stress0`
    /// on entry.
    pub stress1: *mut f64,
    /// Internal state at the start of the step (`n · n_isv`).
    pub isv0: *const f64,
    /// Output: internal state at the end of the step (`n · n_isv`); holds
    /// `isv0` on entry.
    pub isv1: *mut f64,
    /// Internal state values per point (the names given at creation).
    pub n_isv: usize,
    /// Material properties (`n · n_mp`), in the order of the names given
    /// at creation, as set by `nspfem_model_add_material`.
    pub material_properties: *const f64,
    /// Material properties per point.
    pub n_mp: usize,
}

/// The callbacks of a host behaviour (see `nspfem_behaviour_new_host`).
///
/// `integrate` (required) integrates a whole material group over one step:
/// it writes `stress1` (and `isv1`) and returns 0, or returns non-zero for
/// a failure and may then set `*failed_point` (index within the group, 0 by
/// default), `*rdt` (a proposed time-step ratio in (0, 1); 0, the default,
/// lets the solver choose) and a NUL-terminated message of at most
/// `message_len` bytes into `message`. The solver then retries the step with
/// a smaller time step (up to its retry limit); the model stays exactly as
/// before the step. A non-finite stress written on success counts as a
/// failure of that point.
///
/// `step_outcome` (optional, may be NULL) is called once after every
/// `integrate` call, before the next one, when the fate of that trial is
/// known: `accepted` = 1 when its results became the model's state (the
/// step was committed, or a mesh optimisation's re-integration kept), 0
/// when they were discarded (this or another group failed, the step failed
/// later, or it is retried). A host keeping state of its own per point
/// keeps its trial state aside until then. A failed `nspfem_model_settle`
/// restores the model as before the call but cannot undo the settling
/// steps a host accepted.
///
/// `destroy` (optional, may be NULL) is called once, when the last
/// reference to the behaviour goes (the handle freed and every model using
/// it freed), so that the host can release `user`.
///
/// Every callback is called on the thread that calls the stepping function
/// (`nspfem_model_step`, `advance_to`, `settle`, `optimise_mesh`), for one
/// group at a time, never concurrently for one behaviour; it must not call
/// nspfem functions on the model being stepped, must return (no `longjmp`,
/// no C++ exception across it) and must write nothing outside `stress1` and
/// `isv1`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct nspfem_host_callbacks {
    /// Integrates one group over one step; 0 on success.
    pub integrate: Option<
        extern "C" fn(
            user: *mut c_void,
            points: *const nspfem_host_points,
            failed_point: *mut usize,
            rdt: *mut f64,
            message: *mut c_char,
            message_len: usize,
        ) -> i32,
    >,
    /// The fate of the last `integrate` call (1 accepted, 0 discarded).
    pub step_outcome: Option<extern "C" fn(user: *mut c_void, accepted: i32)>,
    /// Releases `user` when the behaviour goes.
    pub destroy: Option<extern "C" fn(user: *mut c_void)>,
}

/// Bytes of the message buffer handed to `integrate`.
const MESSAGE: usize = 1024;

struct CHost {
    callbacks: nspfem_host_callbacks,
    user: *mut c_void,
}

// SAFETY: the host gives `user` for use by its own callbacks, which nspfem
// calls on the stepping thread, one at a time (documented on
// `nspfem_host_callbacks`); nspfem only hands the pointer back.
unsafe impl Send for CHost {}
// SAFETY: as for `Send`: the pointer is only handed back, never read, and
// the solver never calls a behaviour's callbacks concurrently.
unsafe impl Sync for CHost {}

impl Drop for CHost {
    fn drop(&mut self) {
        if let Some(d) = self.callbacks.destroy {
            d(self.user);
        }
    }
}

impl HostIntegrator for CHost {
    fn integrate(&self, s: HostStep<'_>) -> Result<(), HostFailure> {
        let f = self
            .callbacks
            .integrate
            .expect("checked non-NULL at creation");
        let n = s.nodes.len();
        let points = nspfem_host_points {
            n,
            dt: s.dt,
            nodes: s.nodes.as_ptr(),
            strain0: s.strain0.as_ptr(),
            dstrain: s.dstrain.as_ptr(),
            stress0: s.stress0.as_ptr(),
            stress1: s.stress1.as_mut_ptr(),
            isv0: s.isv0.as_ptr(),
            isv1: s.isv1.as_mut_ptr(),
            n_isv: s.n_isv,
            material_properties: s.material_properties.as_ptr(),
            n_mp: s.n_mp,
        };
        let mut point = 0usize;
        let mut rdt = 0.0f64;
        let mut message = [0 as c_char; MESSAGE];
        let r = f(
            self.user,
            &points,
            &mut point,
            &mut rdt,
            message.as_mut_ptr(),
            MESSAGE,
        );
        if r != 0 {
            // The host may have filled the whole buffer: the last byte is
            // NUL whatever it wrote.
            message[MESSAGE - 1] = 0;
            // SAFETY: NUL-terminated within the buffer (its last byte).
            let text = unsafe { CStr::from_ptr(message.as_ptr()) }
                .to_string_lossy()
                .into_owned();
            return Err(HostFailure {
                point,
                message: if text.is_empty() {
                    format!("the host's integrate returned {r}")
                } else {
                    text
                },
                rdt,
            });
        }
        Ok(())
    }

    fn step_outcome(&self, accepted: bool) {
        if let Some(f) = self.callbacks.step_outcome {
            f(self.user, i32::from(accepted));
        }
    }
}

/// Reads `n` names from a C array of NUL-terminated strings.
fn c_names<'a>(p: *const *const c_char, n: usize, what: &str) -> Result<Vec<&'a str>, Failure> {
    let ptrs: &[*const c_char] = try_slice!(p, n, what);
    ptrs.iter()
        .enumerate()
        .map(|(i, &s)| -> Result<&'a str, Failure> {
            let name = format!("{what}[{i}]");
            Ok(try_str!(s, name.as_str()))
        })
        .collect()
}

/// Creates a behaviour integrated by the host and writes a new handle to
/// `*out` (free it with `nspfem_behaviour_free`; a model using it keeps its
/// own reference).
///
/// `name` names it in messages. `isv_names` (`n_isv` NUL-terminated names)
/// are its scalar internal state variables (read and set by name as for
/// any behaviour; `n · n_isv` values per group in `isv0`/`isv1`), and
/// `mp_names` (`n_mp` names) its material properties (given to
/// `nspfem_model_add_material` by these names). `wave_speed` is the P-wave
/// speed (m/s) for the CFL time step, or 0: then it follows per node from
/// the material properties `YoungModulus` (Pa) and `PoissonRatio` (which
/// `mp_names` must hold) and the density, as for the built-in laws;
/// `nspfem_model_set_wave_speed` can override it per material. Plane
/// strain; its external state variable is `Temperature` (K).
///
/// `callbacks` is copied; `integrate` must not be NULL (see
/// `nspfem_host_callbacks` for when each is called). `user` is handed back
/// to every callback and not read by nspfem; unlike other arguments it is
/// kept, until `destroy`. Fails with `NSPFEM_STATUS_INVALID_INPUT` for an
/// empty or repeated name or a bad wave speed; `*out` is then not written
/// and `destroy` is not called.
#[no_mangle]
pub extern "C" fn nspfem_behaviour_new_host(
    name: *const c_char,
    isv_names: *const *const c_char,
    n_isv: usize,
    mp_names: *const *const c_char,
    n_mp: usize,
    wave_speed: f64,
    callbacks: *const nspfem_host_callbacks,
    user: *mut c_void,
    out: *mut *mut nspfem_behaviour,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let name = try_str!(name, "name");
        let isv = c_names(isv_names, n_isv, "isv_names")?;
        let mp = c_names(mp_names, n_mp, "mp_names")?;
        let callbacks = *try_ref!(callbacks, "callbacks");
        let out = check_out!(out, "out");
        if callbacks.integrate.is_none() {
            return Err(Failure::null("callbacks->integrate"));
        }
        // Checked before `user` is owned: no `destroy` on failure.
        let declaration = HostDeclaration::new(name, &isv, &mp, wave_speed)?;
        let host = Box::new(CHost { callbacks, user });
        let b = HostBehaviour::from_declaration(declaration, host);
        write_out!(out, new_handle(std::sync::Arc::new(b)));
        Ok(())
    }}
}
