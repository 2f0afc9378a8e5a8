//! The explicit NSPFEM solver: nodal state, the velocity-Verlet
//! update-stress-first step of method.md, boundary conditions, time step.
//!
//! A [`Model`] owns everything of one simulation. [`Model::step`] either
//! succeeds or leaves the model exactly as it was: it writes into scratch
//! buffers and a second mesh, and swaps them in only when the step is
//! complete. A behaviour failure is retried with a smaller time step.
//!
//! The model's methods by concept: building it (`setup.rs`), its settings
//! (`options.rs`), preparing it (`prepare.rs`), one step (`step.rs`), the
//! calls that take many steps (`advance.rs`), reading it (`state.rs`), the
//! time step's rules (`time_step.rs`); then contact, mesh optimisation,
//! node adaptation, the stabilisation and checkpoints in their modules.

mod adapt;
mod advance;
pub mod checkpoint;
pub mod contact;
mod corners;
mod optimise;
mod options;
mod prepare;
mod setup;
pub mod stabilisation;
mod state;
mod step;
mod time_step;
mod timing;

pub use adapt::{
    AdaptationOptions, AdaptationReport, NodeOrigin, RECOMMENDED_INSERT_LENGTH,
    RECOMMENDED_REMOVE_LENGTH,
};
pub use corners::CornerSnap;
pub use optimise::{OptimisationOptions, OptimisationReport};
pub use options::{
    SolverOptions, DEFAULT_CFL, DEFAULT_DT_MIN_RATIO, DEFAULT_MAX_STEPS_PER_CALL, RETRY_FLOOR,
};
pub use stabilisation::StabilisationOptions;
pub use time_step::TimeStepRule;
pub use timing::PhaseTimes;

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::material::MaterialGroup;
use crate::mesh::{close_pair, duplicate_nodes, Mesh, DEFAULT_ALPHA};

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Time step taken, s.
    pub dt: f64,
    /// Time at the end of the step, s.
    pub time: f64,
    /// Retries needed (0 when the first try succeeded).
    pub retries: u32,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    du: Vec<[f64; 2]>,
    deps: Vec<[f64; 3]>,
    stress: Vec<[f64; 3]>,
    f_int: Vec<[f64; 2]>,
    x: Vec<[f64; 2]>,
    u: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    a: Vec<[f64; 2]>,
    /// Shear modulus per node (Pa), for the stabilisation.
    shear: Vec<f64>,
    /// `[M, μ]` per node (Pa) for [`TimeStepRule::NodalStiffness`]: the
    /// P-wave modulus `ρc²` and the shear modulus (0: unknown).
    moduli: Vec<[f64; 2]>,
    /// The shear modulus times the node's stabilisation weight (Pa).
    modulus: Vec<f64>,
    stabilisation: stabilisation::Buffers,
    /// Whether the step's stabilisation terms were the previous step's.
    stab_unchanged: bool,
}

/// A host's function called after every step of [`Model::advance_to`] and
/// [`Model::settle`] with the step and the number of steps taken in the
/// call so far; it returns `false` to stop the call ([`Error::Cancelled`]).
/// Called on the thread that steps the model.
pub type StepHook = Arc<dyn Fn(&StepInfo, u64) -> bool + Send + Sync>;

#[derive(Clone, Default)]
struct Hook(Option<StepHook>);

impl std::fmt::Debug for Hook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Hook(set)"
        } else {
            "Hook(none)"
        })
    }
}

/// One NSPFEM simulation.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Model {
    spacing: f64,
    alpha: f64,
    x: Vec<[f64; 2]>,
    x0: Vec<[f64; 2]>,
    u: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    a: Vec<[f64; 2]>,
    mass: Vec<f64>,
    initial_area: Vec<f64>,
    prescribed: Vec<[bool; 2]>,
    prescribed_v: Vec<[f64; 2]>,
    f_ext: Vec<[f64; 2]>,
    gravity: [f64; 2],
    mesh: Mesh,
    /// Scratch for the next rebuild (a checkpoint restores it as a copy of
    /// `mesh`).
    #[serde(skip)]
    mesh_next: Mesh,
    groups: Vec<MaterialGroup>,
    /// Group and index within the group of every node (`u32::MAX`: none).
    node_group: Vec<(u32, u32)>,
    time: f64,
    dt: f64,
    dt0: f64,
    /// The altitude rule's first time step (`dt0` under that rule), s: the
    /// automatic mesh optimisation's reference.
    dt0_altitude: f64,
    options: SolverOptions,
    prepared: bool,
    steps: u64,
    /// Nodes moved onto rigid bodies' corners when the bodies were added.
    corner_snaps: Vec<CornerSnap>,
    internal_work: f64,
    times: PhaseTimes,
    #[serde(skip)]
    scratch: Scratch,
    optimisation: OptimisationOptions,
    optimisations: u64,
    optimisation_failures: u64,
    last_optimisation_step: u64,
    /// Node insertion and removal (off by default).
    adaptation: AdaptationOptions,
    insertions: u64,
    removals: u64,
    adaptation_failures: u64,
    rebalances: u64,
    /// The least CFL time step since the first step, s.
    dt_least: f64,
    /// Where every node came from in the last adaptation that changed the
    /// nodes (not saved in checkpoints).
    #[serde(skip)]
    node_origins: Vec<NodeOrigin>,
    rigid_bodies: contact::RigidBodies,
    /// Stabilisation of the nodal integration (plain NSPFEM by default).
    stabilisation: StabilisationOptions,
    /// Reference positions of the stabilisation (empty when it is off).
    x_ref: Vec<[f64; 2]>,
    /// Stabilisation weight per node, in [0, 1]: the least secant ratio
    /// the node has seen (empty when it is off).
    stab_weight: Vec<f64>,
    /// Whether the last step left the stabilisation's reference positions
    /// and weights as they were.
    stab_reference_kept: bool,
    /// Consecutive steps whose stabilisation terms (triangles, reference,
    /// moduli) were those of the step before.
    stab_steady_steps: u32,
    /// Not saved in checkpoints: the host sets it again.
    #[serde(skip)]
    hook: Hook,
}

const NONE: u32 = u32::MAX;

/// Nodes closer than this fraction of the spacing are refused.
pub const CLOSE_NODES: f64 = 1e-6;

/// The closed rigid bodies at time `t` as `mesh`'s regions without
/// material (for its next rebuild).
fn exclude_bodies(mesh: &mut Mesh, bodies: &contact::RigidBodies, t: f64) {
    mesh.set_excluded_regions(
        bodies
            .bodies()
            .iter()
            .filter(|b| b.closed())
            .map(|b| (b.reference_points(), b.displacement(t))),
    );
}

impl Model {
    /// Creates a model of the nodes `x` (m) with node spacing `spacing` (m)
    /// and alpha-shape parameter `alpha` (`None`: 1.5).
    ///
    /// Fails when a coordinate is not finite, two nodes coincide, fewer than
    /// three nodes are not collinear, or a node belongs to no kept triangle
    /// (it would have no mass).
    pub fn new(x: Vec<[f64; 2]>, spacing: f64, alpha: Option<f64>) -> Result<Model> {
        let alpha = alpha.unwrap_or(DEFAULT_ALPHA);
        if x.len() < 3 {
            return Err(Error::invalid(format!(
                "a model needs at least three non-collinear nodes, got {}",
                x.len()
            )));
        }
        if let Some(i) = x
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(Error::Node {
                node: i,
                what: format!("non-finite coordinates ({}, {})", x[i][0], x[i][1]),
            });
        }
        if let Some(&(d, f)) = duplicate_nodes(&x).first() {
            return Err(Error::Node {
                node: d,
                what: format!(
                    "coincides with node {f} at ({}, {}); remove duplicate nodes",
                    x[d][0], x[d][1]
                ),
            });
        }
        // Nodes closer than a millionth of the spacing make triangles that
        // collapse the time step: refuse them like duplicates.
        if let Some((d, f, dist)) = close_pair(&x, CLOSE_NODES * spacing) {
            return Err(Error::Node {
                node: d,
                what: format!(
                    "at ({}, {}) is {} m from node {f}, closer than {CLOSE_NODES:e} of the \
                     spacing ({} m); merge or move them",
                    x[d][0],
                    x[d][1],
                    crate::error::num(dist),
                    crate::error::num(spacing)
                ),
            });
        }
        let mesh = Mesh::build(&x, spacing, alpha)?;
        if let Some(j) = (0..x.len()).find(|&j| mesh.is_isolated(j)) {
            return Err(Error::Node {
                node: j,
                what: format!(
                    "at ({}, {}) belongs to no triangle kept by the alpha filter \
                     (spacing {spacing} m, alpha {alpha}), so it would have no mass; \
                     move it closer to the others or increase the spacing or alpha",
                    x[j][0], x[j][1]
                ),
            });
        }
        let n = x.len();
        let initial_area = mesh.smoothing_areas().to_vec();
        Ok(Model {
            spacing,
            alpha,
            x0: x.clone(),
            x,
            u: vec![[0.0; 2]; n],
            v: vec![[0.0; 2]; n],
            a: vec![[0.0; 2]; n],
            mass: vec![0.0; n],
            initial_area,
            prescribed: vec![[false; 2]; n],
            prescribed_v: vec![[0.0; 2]; n],
            f_ext: vec![[0.0; 2]; n],
            gravity: [0.0; 2],
            mesh_next: mesh.clone(),
            mesh,
            groups: Vec::new(),
            node_group: vec![(NONE, NONE); n],
            time: 0.0,
            dt: 0.0,
            dt0: 0.0,
            dt0_altitude: 0.0,
            options: SolverOptions::default(),
            prepared: false,
            steps: 0,
            corner_snaps: Vec::new(),
            internal_work: 0.0,
            times: PhaseTimes::default(),
            scratch: Scratch::default(),
            optimisation: OptimisationOptions::default(),
            optimisations: 0,
            optimisation_failures: 0,
            last_optimisation_step: 0,
            adaptation: AdaptationOptions::default(),
            insertions: 0,
            removals: 0,
            adaptation_failures: 0,
            rebalances: 0,
            dt_least: f64::INFINITY,
            node_origins: Vec::new(),
            rigid_bodies: contact::RigidBodies::default(),
            stabilisation: StabilisationOptions::default(),
            x_ref: Vec::new(),
            stab_weight: Vec::new(),
            stab_reference_kept: false,
            stab_steady_steps: 0,
            hook: Hook::default(),
        })
    }

    fn check_node(&self, node: usize) -> Result<()> {
        if node < self.x.len() {
            Ok(())
        } else {
            Err(Error::Node {
                node,
                what: format!("index out of range (the model has {} nodes)", self.x.len()),
            })
        }
    }
}
