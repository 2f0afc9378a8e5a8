//! Node insertion and removal of a model.

use super::error::nspfem_status;
use super::model::nspfem_model;
use crate::solver::AdaptationOptions;

/// Sets the node insertion and removal, checked after every `interval`
/// steps (≥ 1): a node is inserted on an edge of a kept triangle longer
/// than `insert_length` × the spacing (0: never; otherwise in (1, 2 alpha)
/// and above twice `remove_length`; 1.8 recommended), and two nodes closer
/// than `remove_length` × the spacing are merged (0: never; below 1; 0.5
/// recommended). Both 0 (the default): off. Mass and linear momentum are
/// conserved to round-off. Node indices change when nodes are inserted or
/// removed: query `nspfem_model_n_nodes` after every step and
/// `nspfem_model_node_origin` for where a node came from. Refused
/// (`NSPFEM_STATUS_INVALID_INPUT`) for a model with a behaviour integrated
/// by the host. See the README, "Node insertion and removal".
#[no_mangle]
pub extern "C" fn nspfem_model_set_adaptation(
    model: *mut nspfem_model,
    insert_length: f64,
    remove_length: f64,
    interval: u64,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let m = try_mut!(model, "model");
        super::check_finite("insert_length", insert_length)?;
        super::check_finite("remove_length", remove_length)?;
        m.inner_mut().set_adaptation_options(AdaptationOptions {
            insert_length,
            remove_length,
            interval,
        })?;
        Ok(())
    }}
}

/// Inserts and removes nodes now, whatever the interval, and writes how
/// many to `*inserted` and `*removed` (either may be NULL). On failure the
/// model is as before.
#[no_mangle]
pub extern "C" fn nspfem_model_adapt_nodes(
    model: *mut nspfem_model,
    inserted: *mut usize,
    removed: *mut usize,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let m = try_mut!(model, "model");
        let r = m.inner_mut().adapt_nodes()?;
        if !inserted.is_null() {
            write_out!(inserted, r.inserted);
        }
        if !removed.is_null() {
            write_out!(removed, r.removed);
        }
        Ok(())
    }}
}

/// Writes the numbers of nodes inserted and removed since the model was
/// created to `*insertions` and `*removals`.
#[no_mangle]
pub extern "C" fn nspfem_model_adaptation_counts(
    model: *const nspfem_model,
    insertions: *mut u64,
    removals: *mut u64,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let m = try_ref!(model, "model");
        let insertions = check_out!(insertions, "insertions");
        let removals = check_out!(removals, "removals");
        write_out!(insertions, m.model().insertions());
        write_out!(removals, m.model().removals());
        Ok(())
    }}
}

/// Where node `node` came from in the last adaptation that changed the
/// nodes: `*kind` 0 (kept: it was node `*a`; `*b` = `*a`), 1 (merged from
/// nodes `*a` and `*b`, `*a` the heavier) or 2 (inserted on the edge of
/// nodes `*a` and `*b`), numbered as before that adaptation. Before any
/// adaptation (and after a restart from a checkpoint) every node is kept
/// as itself.
#[no_mangle]
pub extern "C" fn nspfem_model_node_origin(
    model: *const nspfem_model,
    node: usize,
    kind: *mut i32,
    a: *mut usize,
    b: *mut usize,
) -> nspfem_status {
    ffi_panic_boundary! { status {
        let m = try_ref!(model, "model");
        super::model::check_node(m.model(), node)?;
        let kind = check_out!(kind, "kind");
        let a = check_out!(a, "a");
        let b = check_out!(b, "b");
        use crate::solver::NodeOrigin;
        let (k, i, j) = match m.model().node_origins().get(node) {
            Some(NodeOrigin::Kept(i)) => (0, *i, *i),
            Some(NodeOrigin::Merged(i, j)) => (1, *i, *j),
            Some(NodeOrigin::Inserted(i, j)) => (2, *i, *j),
            None => (0, node, node),
        };
        write_out!(kind, k);
        write_out!(a, i);
        write_out!(b, j);
        Ok(())
    }}
}
