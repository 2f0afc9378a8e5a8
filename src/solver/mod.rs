//! The explicit NSPFEM solver: nodal state, the velocity-Verlet
//! update-stress-first step of method.md, boundary conditions, time step.
//!
//! A [`Model`] owns everything of one simulation. [`Model::step`] either
//! succeeds or leaves the model exactly as it was: it writes into scratch
//! buffers and a second mesh, and swaps them in only when the step is
//! complete. A behaviour failure is retried with a smaller time step.

mod adapt;
pub mod checkpoint;
pub mod contact;
mod optimise;
pub mod stabilisation;
mod time_step;
mod timing;

pub use adapt::{
    AdaptationOptions, AdaptationReport, NodeOrigin, RECOMMENDED_INSERT_LENGTH,
    RECOMMENDED_REMOVE_LENGTH,
};
pub use optimise::{OptimisationOptions, OptimisationReport};
pub use stabilisation::StabilisationOptions;
pub use time_step::TimeStepRule;
pub use timing::PhaseTimes;

use std::sync::Arc;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::material::tensor::{stress_from_components, stress_to_voigt};
use crate::material::{Behaviour, MaterialGroup, PropertyValue};
use crate::mesh::{close_pair, duplicate_nodes, Mesh, DEFAULT_ALPHA};

/// Default Courant factor of the time step `Δt = cfl · h_min / c`.
pub const DEFAULT_CFL: f64 = 0.9;

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolverOptions {
    /// Courant factor (method.md: 0.9).
    pub cfl: f64,
    /// Upper bound of the time step, s (`None`: only the CFL bound).
    pub dt_max: Option<f64>,
    /// How many times a failed step is retried with a smaller time step.
    pub max_retries: u32,
    /// Time-step factor for a retry when the behaviour proposes none below 1.
    pub retry_factor: f64,
    /// Diagonal hysteresis of the re-meshing, radians (0: plain Delaunay at
    /// every step); see [`Mesh::rebuild_from`].
    pub flip_hysteresis: f64,
    /// Floor of the time step as a fraction of the initial one, `Δt₀`: a step
    /// whose CFL time step, or whose retry after a behaviour failure, would
    /// be below `dt_min_ratio · Δt₀` fails with [`Error::TimeStep`] (naming
    /// the triangle or the failure) instead of crawling on. 0: no floor.
    /// Retries also stop below [`RETRY_FLOOR`] of the step's CFL time step.
    pub dt_min_ratio: f64,
    /// The most steps one [`Model::advance_to`] or [`Model::settle`] call
    /// takes; more fail with [`Error::StepLimit`], the model as after the
    /// last step.
    pub max_steps_per_call: u64,
    /// Incrementally objective strain increments (the mid-step gradient of
    /// Hughes & Winget, see [`Mesh::objective_strain_increments`]) instead of the
    /// paper's small-strain increments on the start-of-step mesh.
    #[serde(default)]
    pub objective_strain: bool,
    /// What bounds the time step: the paper's smallest altitude of the
    /// kept triangles (the default) or the nodal stiffness
    /// ([`TimeStepRule`]).
    #[serde(default)]
    pub time_step: TimeStepRule,
}

/// Default [`SolverOptions::dt_min_ratio`]: a run whose time step fell a
/// million times below its first one is stuck (the coarse slope's runout
/// reaches 8e-5 of Δt₀ on a sliver at the floor and goes on).
pub const DEFAULT_DT_MIN_RATIO: f64 = 1e-6;

/// A retry after a behaviour failure below this fraction of the step's CFL
/// time step fails with [`Error::TimeStep`] instead of going on shrinking.
pub const RETRY_FLOOR: f64 = 1e-3;
/// Default [`SolverOptions::max_steps_per_call`].
pub const DEFAULT_MAX_STEPS_PER_CALL: u64 = 10_000_000;

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            cfl: DEFAULT_CFL,
            dt_max: None,
            max_retries: 5,
            retry_factor: 0.5,
            flip_hysteresis: crate::mesh::DEFAULT_FLIP_HYSTERESIS,
            dt_min_ratio: DEFAULT_DT_MIN_RATIO,
            max_steps_per_call: DEFAULT_MAX_STEPS_PER_CALL,
            objective_strain: false,
            time_step: TimeStepRule::Altitude,
        }
    }
}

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

    /// Assigns a behaviour with density `density` (kg/m³) and material
    /// properties to `nodes`. Returns the group index. A node may belong to
    /// one material only.
    pub fn add_material(
        &mut self,
        name: &str,
        behaviour: Arc<dyn Behaviour>,
        density: f64,
        nodes: &[usize],
        properties: &[(String, PropertyValue)],
    ) -> Result<usize> {
        if nodes.is_empty() {
            return Err(Error::invalid(format!("material `{name}` has no nodes")));
        }
        let mut seen = vec![false; self.x.len()];
        for (k, &j) in nodes.iter().enumerate() {
            self.check_node(j)?;
            if std::mem::replace(&mut seen[j], true) {
                return Err(Error::Node {
                    node: j,
                    what: format!(
                        "is listed twice in the nodes of material `{name}` (entry {k}); \
                         give each node once"
                    ),
                });
            }
        }
        if self.groups.iter().any(|g| g.name() == name) {
            return Err(Error::invalid(format!(
                "material `{name}` is defined twice"
            )));
        }
        for &j in nodes {
            self.check_node(j)?;
            let (g, _) = self.node_group[j];
            if g != NONE {
                return Err(Error::Node {
                    node: j,
                    what: format!(
                        "already belongs to material `{}`, cannot also be in `{name}`",
                        self.groups[g as usize].name()
                    ),
                });
            }
        }
        let group = MaterialGroup::new(name, behaviour, density, nodes.to_vec(), properties)?;
        let gi = self.groups.len();
        for (i, &j) in nodes.iter().enumerate() {
            self.node_group[j] = (gi as u32, i as u32);
            self.mass[j] = density * self.initial_area[j];
        }
        self.groups.push(group);
        self.prepared = false;
        Ok(gi)
    }

    /// The material groups.
    pub fn materials(&self) -> &[MaterialGroup] {
        &self.groups
    }

    /// Index of the material named `name`.
    pub fn material_index(&self, name: &str) -> Result<usize> {
        self.groups
            .iter()
            .position(|g| g.name() == name)
            .ok_or_else(|| Error::UnknownMaterial {
                name: name.to_string(),
                valid: self
                    .groups
                    .iter()
                    .map(|g| g.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Mutable access to a material group (to set state variables). The
    /// model prepares again before its next step (a change may alter its
    /// stresses or wave speed); [`Model::change_material`] does so only when
    /// the change succeeds.
    pub fn material_mut(&mut self, index: usize) -> Result<&mut MaterialGroup> {
        let n = self.groups.len();
        self.prepared = false;
        self.groups.get_mut(index).ok_or_else(|| {
            Error::invalid(format!(
                "material index {index} out of range ({n} materials)"
            ))
        })
    }

    /// Applies `change` to material group `index`; on success the model
    /// prepares again before its next step, on failure it is as before (the
    /// change must leave the group unchanged when it fails, as the group's
    /// setters do).
    pub fn change_material<T>(
        &mut self,
        index: usize,
        change: impl FnOnce(&mut MaterialGroup) -> Result<T>,
    ) -> Result<T> {
        let n = self.groups.len();
        let g = self.groups.get_mut(index).ok_or_else(|| {
            Error::invalid(format!(
                "material index {index} out of range ({n} materials)"
            ))
        })?;
        let r = change(g)?;
        self.prepared = false;
        Ok(r)
    }

    /// Material (group index) and index within it of node `j`, if assigned.
    pub fn material_of(&self, j: usize) -> Option<(usize, usize)> {
        let (g, i) = self.node_group[j];
        (g != NONE).then_some((g as usize, i as usize))
    }

    /// Sets gravity, m/s².
    pub fn set_gravity(&mut self, g: [f64; 2]) -> Result<()> {
        if !(g[0].is_finite() && g[1].is_finite()) {
            return Err(Error::invalid(format!("gravity {g:?} is not finite")));
        }
        self.gravity = g;
        self.prepared = false;
        Ok(())
    }

    /// Prescribes the velocity (m/s) of degree of freedom `dof` (0: x, 1: y)
    /// of `node`. The velocity is set now and kept.
    pub fn prescribe_velocity(&mut self, node: usize, dof: usize, value: f64) -> Result<()> {
        self.check_node(node)?;
        if dof > 1 {
            return Err(Error::invalid(format!(
                "degree of freedom {dof} is not 0 (x) or 1 (y)"
            )));
        }
        if !value.is_finite() {
            return Err(Error::Node {
                node,
                what: format!("prescribed velocity {value} is not finite"),
            });
        }
        self.prescribed[node][dof] = true;
        self.prescribed_v[node][dof] = value;
        self.v[node][dof] = value;
        self.a[node][dof] = 0.0;
        Ok(())
    }

    /// Frees a prescribed degree of freedom.
    pub fn release_velocity(&mut self, node: usize, dof: usize) -> Result<()> {
        self.check_node(node)?;
        if dof > 1 {
            return Err(Error::invalid(format!(
                "degree of freedom {dof} is not 0 (x) or 1 (y)"
            )));
        }
        self.prescribed[node][dof] = false;
        Ok(())
    }

    /// Sets the external nodal force of `node`, N per metre of thickness.
    pub fn set_external_force(&mut self, node: usize, f: [f64; 2]) -> Result<()> {
        self.check_node(node)?;
        if !(f[0].is_finite() && f[1].is_finite()) {
            return Err(Error::Node {
                node,
                what: format!("external force {f:?} is not finite"),
            });
        }
        self.f_ext[node] = f;
        self.prepared = false;
        Ok(())
    }

    /// Sets the velocity of `node`, m/s (prescribed components keep their
    /// prescribed value).
    pub fn set_velocity(&mut self, node: usize, v: [f64; 2]) -> Result<()> {
        self.check_node(node)?;
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(Error::Node {
                node,
                what: format!("velocity {v:?} is not finite"),
            });
        }
        for (d, &vd) in v.iter().enumerate() {
            self.v[node][d] = if self.prescribed[node][d] {
                self.prescribed_v[node][d]
            } else {
                vd
            };
        }
        Ok(())
    }

    /// Sets the stress of `node` (Pa, components xx, yy, zz, xy; tension
    /// positive). For a behaviour with an `ElasticStrain` it is set to match.
    pub fn set_stress(
        &mut self,
        node: usize,
        sxx: f64,
        syy: f64,
        szz: f64,
        sxy: f64,
    ) -> Result<()> {
        self.check_node(node)?;
        let Some((g, i)) = self.material_of(node) else {
            return Err(Error::Node {
                node,
                what: "has no material; assign one before its stress".into(),
            });
        };
        self.groups[g].set_stress(i, stress_from_components(sxx, syy, szz, sxy))?;
        self.prepared = false;
        Ok(())
    }

    /// Geostatic initial stress `σ_v = −ρ g D`, `σ_h = σ_zz = K0 σ_v`
    /// (compression negative), with `D = surface(x) − y` the depth below the
    /// free surface (m) and `g` the magnitude of the gravity set. On failure
    /// (a node's stress not finite) no node's stress is changed.
    pub fn set_geostatic_stress(&mut self, k0: f64, surface: impl Fn(f64) -> f64) -> Result<()> {
        if !(k0.is_finite() && k0 >= 0.0) {
            return Err(Error::invalid(format!(
                "K0 must be a non-negative number, got {k0}"
            )));
        }
        let g = (self.gravity[0].powi(2) + self.gravity[1].powi(2)).sqrt();
        // All nodes or none (a fuzzing finding: a non-finite stress at one
        // node left the nodes before it changed).
        let before = (self.groups.clone(), self.prepared);
        for j in 0..self.x.len() {
            let Some((gi, i)) = self.material_of(j) else {
                continue;
            };
            let rho = self.groups[gi].density(i);
            let depth = (surface(self.x[j][0]) - self.x[j][1]).max(0.0);
            let sv = -rho * g * depth;
            if let Err(e) = self.set_stress(j, k0 * sv, sv, k0 * sv, 0.0) {
                (self.groups, self.prepared) = before;
                return Err(e);
            }
        }
        Ok(())
    }

    /// Solver settings.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Changes the solver settings.
    pub fn set_options(&mut self, o: SolverOptions) -> Result<()> {
        if !(o.cfl > 0.0 && o.cfl <= 1.0) {
            return Err(Error::invalid(format!(
                "cfl must be in (0, 1], got {}",
                o.cfl
            )));
        }
        if let Some(d) = o.dt_max {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::invalid(format!("dt_max must be positive, got {d}")));
            }
        }
        if !(o.retry_factor > 0.0 && o.retry_factor < 1.0) {
            return Err(Error::invalid(format!(
                "retry_factor must be in (0, 1), got {}",
                o.retry_factor
            )));
        }
        if !(o.dt_min_ratio >= 0.0 && o.dt_min_ratio < 1.0) {
            return Err(Error::invalid(format!(
                "dt_min_ratio must be in [0, 1) (0: no floor), got {}",
                o.dt_min_ratio
            )));
        }
        if o.max_steps_per_call == 0 {
            return Err(Error::invalid("max_steps_per_call must be at least 1"));
        }
        if !(o.flip_hysteresis.is_finite() && o.flip_hysteresis >= 0.0) {
            return Err(Error::invalid(format!(
                "flip_hysteresis must be a non-negative angle in radians, got {}",
                o.flip_hysteresis
            )));
        }
        self.options = o;
        self.prepared = false;
        Ok(())
    }

    /// Stabilisation of the nodal integration ([`stabilisation`]).
    pub fn stabilisation(&self) -> &StabilisationOptions {
        &self.stabilisation
    }

    /// Sets the stabilisation of the nodal integration (see
    /// [`stabilisation`]; [`StabilisationOptions::plain`] for the paper's
    /// NSPFEM). Switching it on takes the current positions as its
    /// reference (no stabilisation force until the body deforms further);
    /// changing `alpha` or the memory of a stabilised model keeps the
    /// reference. The model prepares again before its next step.
    pub fn set_stabilisation(&mut self, o: StabilisationOptions) -> Result<()> {
        o.check()?;
        if o.enabled() {
            if self.x_ref.len() != self.x.len() {
                self.x_ref.clone_from(&self.x);
                self.stab_weight = vec![1.0; self.x.len()];
            }
        } else {
            self.x_ref = Vec::new();
            self.stab_weight = Vec::new();
        }
        self.stabilisation = o;
        self.scratch.stabilisation.reference_moved();
        self.stab_reference_kept = false;
        self.stab_steady_steps = 0;
        self.prepared = false;
        Ok(())
    }

    /// Energy stored in the stabilisation, J per metre of thickness (0 for
    /// plain NSPFEM): the energy of the current positions against the
    /// current reference (after the last step's plastic part was
    /// forgotten). Computed when asked (the step does not need it), at
    /// about the cost of a step's stabilisation forces.
    pub fn stabilisation_energy(&self) -> f64 {
        let n = self.x.len();
        if !self.stabilisation.enabled()
            || self.x_ref.len() != n
            || self.mesh.n_nodes() != n
            || self.mesh.triangles().is_empty()
        {
            return 0.0;
        }
        let s = &self.scratch;
        let modulus: std::borrow::Cow<'_, [f64]> = if self.prepared && s.modulus.len() == n {
            (&s.modulus[..]).into()
        } else {
            (0..n)
                .map(|j| self.shear_modulus_of(j) * self.stab_weight[j])
                .collect::<Vec<f64>>()
                .into()
        };
        stabilisation::energy(&stabilisation::Evaluation {
            alpha: self.stabilisation.alpha,
            mesh: &self.mesh,
            x: &self.x,
            x_ref: &self.x_ref,
            modulus: &modulus,
        })
    }

    /// Reference positions of the stabilisation (empty when it is off), m.
    pub fn stabilisation_reference(&self) -> &[[f64; 2]] {
        &self.x_ref
    }

    /// Checks that every node has a material and computes the initial
    /// accelerations and time step. Called by the first step; call it to see
    /// `dt` before stepping.
    pub fn prepare(&mut self) -> Result<()> {
        if self.prepared {
            return Ok(());
        }
        if let Some(j) = (0..self.x.len()).find(|&j| self.node_group[j].0 == NONE) {
            return Err(Error::Node {
                node: j,
                what: format!("at ({}, {}) has no material", self.x[j][0], self.x[j][1]),
            });
        }
        for g in &self.groups {
            g.check_wave_speed()?;
        }
        self.size_scratch();
        // Initial acceleration from the initial stress.
        self.gather_stress(false);
        let mut a = std::mem::take(&mut self.scratch.a);
        let mut f = std::mem::take(&mut self.scratch.f_int);
        self.mesh.internal_forces(&self.scratch.stress, &mut f);
        if self.stabilisation.enabled() {
            let e = stabilisation::Evaluation {
                alpha: self.stabilisation.alpha,
                mesh: &self.mesh,
                x: &self.x,
                x_ref: &self.x_ref,
                modulus: &self.scratch.modulus,
            };
            stabilisation::add_forces(&e, &mut self.scratch.stabilisation, &mut f, None, false);
        }
        self.accelerations(&f, &mut a);
        if let Some(j) = a
            .iter()
            .position(|a| !(a[0].is_finite() && a[1].is_finite()))
        {
            return Err(Error::NonFinite {
                field: "initial acceleration".into(),
                node: j,
                time: self.time,
            });
        }
        self.a.copy_from_slice(&a);
        // Keep the contact acceleration of the last step (resting contacts).
        self.rigid_bodies
            .restore_accelerations(&mut self.a, &self.prescribed);
        self.scratch.a = a;
        self.scratch.f_int = f;
        self.dt = self.cfl_dt(&self.mesh);
        if self.steps == 0 {
            self.dt0 = self.dt;
            self.dt0_altitude = self.altitude_dt(&self.mesh);
            self.dt_least = self.dt;
        }
        self.prepared = true;
        Ok(())
    }

    /// Runs `call` on the prepared model; when the model was not prepared
    /// before and `call` (or the preparation) fails without completing a
    /// step, the preparation is
    /// undone too (accelerations, time steps, the flag), so that a failed
    /// call leaves the model exactly as before it, as a checkpoint shows it.
    pub(crate) fn prepared_or_undone<T>(
        &mut self,
        call: impl FnOnce(&mut Self) -> Result<T>,
    ) -> Result<T> {
        if self.prepared {
            return call(self);
        }
        let before = (
            self.a.clone(),
            self.dt,
            self.dt0,
            self.dt0_altitude,
            self.dt_least,
        );
        let steps = self.steps;
        let result = self.prepare().and_then(|()| call(self));
        // A call that completed steps before failing (`advance_to`) leaves
        // the model at its last completed step, prepared.
        if result.is_err() && self.steps == steps {
            (self.a, self.dt, self.dt0, self.dt0_altitude, self.dt_least) = before;
            self.prepared = false;
        }
        result
    }

    /// The shear modulus of node `j` for the stabilisation, Pa: its
    /// material's, or for a behaviour without elastic properties the
    /// shear modulus of a solid with ν = 1/4 and the same P-wave modulus.
    fn shear_modulus_of(&self, j: usize) -> f64 {
        let (g, i) = self.node_group[j];
        let g = &self.groups[g as usize];
        g.shear_modulus(i as usize).unwrap_or_else(|| {
            let c = g.wave_speed().0;
            g.density(i as usize) * c * c / 3.0
        })
    }

    /// Sizes the scratch buffers of a step for the model's nodes.
    fn size_scratch(&mut self) {
        let n = self.x.len();
        let s = &mut self.scratch;
        for buf in [
            &mut s.du,
            &mut s.f_int,
            &mut s.x,
            &mut s.u,
            &mut s.v,
            &mut s.a,
        ] {
            buf.resize(n, [0.0; 2]);
        }
        s.deps.resize(n, [0.0; 3]);
        s.stress.resize(n, [0.0; 3]);
        self.fill_time_step_moduli();
        let s = &mut self.scratch;
        if self.stabilisation.enabled() {
            let mut shear = std::mem::take(&mut s.shear);
            shear.clear();
            shear.extend((0..n).map(|j| self.shear_modulus_of(j)));
            let s = &mut self.scratch;
            s.shear = shear;
            s.modulus.clear();
            s.modulus
                .extend(s.shear.iter().zip(&self.stab_weight).map(|(m, w)| m * w));
            s.stabilisation.reference_moved();
            s.stabilisation.reserve(n);
        }
    }

    /// Nodal stresses `[σ_xx, σ_yy, σ_xy]` into the scratch buffer, from `s0`
    /// (`end = false`) or from the end of the step being computed.
    fn gather_stress(&mut self, end: bool) {
        let groups = &self.groups;
        for (j, s) in self.scratch.stress.iter_mut().enumerate() {
            let (g, i) = self.node_group[j];
            let g = &groups[g as usize];
            let v = if end {
                g.stress1(i as usize)
            } else {
                g.stress(i as usize)
            };
            *s = stress_to_voigt(v);
        }
    }

    /// `a = (f_ext + f_body − f_int)/m`, zero at prescribed dofs.
    fn accelerations(&self, f_int: &[[f64; 2]], a: &mut [[f64; 2]]) {
        for j in 0..a.len() {
            let m = self.mass[j];
            for d in 0..2 {
                a[j][d] = if self.prescribed[j][d] {
                    0.0
                } else {
                    (self.f_ext[j][d] + m * self.gravity[d] - f_int[j][d]) / m
                };
            }
        }
    }

    /// One explicit step (method.md, "One explicit step"). On failure the
    /// model is exactly as before the call.
    pub fn step(&mut self) -> Result<StepInfo> {
        self.step_capped(f64::INFINITY)
    }

    /// One step whose time step is at most `dt_cap` (s).
    pub fn step_capped(&mut self, dt_cap: f64) -> Result<StepInfo> {
        self.prepared_or_undone(|m| m.step_prepared(dt_cap))
    }

    /// One step towards the time `t_end` (s): the interval left is divided
    /// into equal steps no longer than the CFL time step, and this is the
    /// first of them (the last one lands on `t_end`). Landing on a time
    /// with [`Model::step_capped`] ends the interval with a short step; a
    /// sequence of full and short steps repeated at every output breaks
    /// the velocity-Verlet step's conservation of energy and pumps energy
    /// into the stiffest modes (the bar of `examples/vibration.toml`,
    /// output every 0.1 s, gains 18 % of its energy over 50 periods with
    /// capped steps).
    pub fn step_towards(&mut self, t_end: f64) -> Result<StepInfo> {
        self.prepared_or_undone(|m| m.step_towards_prepared(t_end))
    }

    fn step_towards_prepared(&mut self, t_end: f64) -> Result<StepInfo> {
        let rest = t_end - self.time;
        let cap = if rest > 0.0 && self.dt > 0.0 {
            rest / (rest / self.dt * (1.0 - 1e-9)).ceil().max(1.0)
        } else {
            rest
        };
        self.step_prepared(cap)
    }

    /// [`Model::step_capped`] on a prepared model.
    fn step_prepared(&mut self, dt_cap: f64) -> Result<StepInfo> {
        let floor = self.options.dt_min_ratio * self.dt0;
        if self.dt < floor {
            let where_ = self.time_step_origin();
            return Err(self.time_step_error(self.dt, where_));
        }
        let mut dt = self.dt.min(dt_cap);
        let mut retries = 0;
        loop {
            match self.try_step(dt) {
                Ok(()) => break,
                Err(StepFailure::Behaviour {
                    group,
                    point,
                    message,
                    rdt,
                }) => {
                    // The groups up to the failing one were integrated.
                    self.trial_outcome(group + 1, false);
                    if retries >= self.options.max_retries {
                        let g = &self.groups[group];
                        return Err(Error::Integration {
                            behaviour: g.behaviour().info().name.clone(),
                            node: g.nodes()[point],
                            time: self.time,
                            dt,
                            message: format!(
                                "{message} (after {retries} retries with smaller time steps)"
                            ),
                        });
                    }
                    let f = if rdt > 0.0 && rdt < 1.0 {
                        rdt.max(0.01)
                    } else {
                        self.options.retry_factor
                    };
                    // A retry below the floor (or below RETRY_FLOOR of the
                    // step's own CFL time step), unless the step was capped
                    // below it to land on a given time.
                    let retry_floor = floor.max(RETRY_FLOOR * self.dt);
                    if dt * f < retry_floor && dt * f < dt_cap {
                        let g = &self.groups[group];
                        let where_ = format!(
                            "retries after the failure of behaviour `{}` at node {} ({message}) \
                             would shrink it so",
                            g.behaviour().info().name,
                            g.nodes()[point]
                        );
                        let mut e = self.time_step_error(dt * f, where_);
                        if let Error::TimeStep { floor, ratio, .. } = &mut e {
                            *floor = retry_floor;
                            *ratio = retry_floor / self.dt0;
                        }
                        return Err(e);
                    }
                    dt *= f;
                    retries += 1;
                }
                Err(StepFailure::Error(e)) => {
                    // Every group was integrated before the step failed.
                    self.trial_outcome(self.groups.len(), false);
                    return Err(e);
                }
            }
        }
        self.commit(dt);
        self.maybe_adapt();
        self.maybe_optimise();
        self.dt_least = self.dt_least.min(self.dt);
        Ok(StepInfo {
            dt,
            time: self.time,
            retries,
        })
    }

    /// Tells the behaviours of the first `groups` groups the fate of their
    /// last integration (host behaviours keep their own state by it).
    pub(crate) fn trial_outcome(&self, groups: usize, accepted: bool) {
        for g in &self.groups[..groups] {
            g.step_outcome(accepted);
        }
    }

    fn time_step_error(&self, dt: f64, where_: String) -> Error {
        Error::TimeStep {
            time: self.time,
            dt,
            floor: self.options.dt_min_ratio * self.dt0,
            ratio: self.options.dt_min_ratio,
            dt0: self.dt0,
            where_,
        }
    }

    /// Sets (or with `None` removes) the function called after every step
    /// of [`Model::advance_to`] and [`Model::settle`]; when it returns
    /// `false` the call stops with [`Error::Cancelled`]. A function that
    /// reads a flag set by another thread cancels a long call from there.
    pub fn set_step_hook(&mut self, hook: Option<StepHook>) {
        self.hook = Hook(hook);
    }

    /// Calls the step hook after step `n` of call `call`.
    fn after_call_step(&self, call: &str, n: u64, info: &StepInfo) -> Result<()> {
        match &self.hook.0 {
            Some(h) if !h(info, n) => Err(Error::Cancelled {
                call: call.into(),
                steps: n,
                time: self.time,
            }),
            _ => Ok(()),
        }
    }

    /// Fails when call `call` has taken `n` steps, the most it may.
    fn check_step_limit(&self, call: &str, n: u64) -> Result<()> {
        if n >= self.options.max_steps_per_call {
            return Err(Error::StepLimit {
                call: call.into(),
                limit: format!(
                    "max_steps_per_call = {} of SolverOptions; from C nspfem_model_set_step_limits, in a scenario [time] max_steps",
                    self.options.max_steps_per_call
                ),
                steps: n,
                time: self.time,
                dt: self.dt,
            });
        }
        Ok(())
    }

    /// Computes a step of `dt` into the scratch buffers, the groups' `s1` and
    /// `mesh_next`; commits nothing.
    fn try_step(&mut self, dt: f64) -> std::result::Result<(), StepFailure> {
        let n = self.x.len();
        let t0 = Instant::now();
        // 1–2: half-step velocity, displacement increment, new positions.
        {
            let s = &mut self.scratch;
            for j in 0..n {
                for d in 0..2 {
                    let vh = self.v[j][d] + 0.5 * dt * self.a[j][d];
                    s.v[j][d] = vh;
                    s.du[j][d] = vh * dt;
                    s.u[j][d] = self.u[j][d] + s.du[j][d];
                    s.x[j][d] = self.x[j][d] + s.du[j][d];
                }
            }
        }
        let t1 = Instant::now();
        self.times.update += t1 - t0;
        // 3: strain increments on the current mesh, behaviour integration.
        if self.options.objective_strain {
            self.mesh
                .objective_strain_increments(&self.scratch.du, &mut self.scratch.deps);
        } else {
            self.mesh
                .strain_increments(&self.scratch.du, &mut self.scratch.deps);
        }
        let t2 = Instant::now();
        self.times.strain += t2 - t1;
        for (gi, g) in self.groups.iter_mut().enumerate() {
            g.integrate(dt, &self.scratch.deps)
                .map_err(|f| StepFailure::Behaviour {
                    group: gi,
                    point: f.point,
                    message: f.message,
                    rdt: f.rdt,
                })?;
        }
        let t3 = Instant::now();
        self.times.integration += t3 - t2;
        // 4: new mesh (with the closed rigid bodies where they are at the
        // end of the step), internal forces from the new stresses.
        exclude_bodies(&mut self.mesh_next, &self.rigid_bodies, self.time + dt);
        let mt = self
            .mesh_next
            .rebuild_timed(
                &self.scratch.x,
                self.spacing,
                self.alpha,
                Some((&self.mesh, self.options.flip_hysteresis)),
            )
            .map_err(StepFailure::Error)?;
        self.times.triangulation += mt.0;
        self.times.filter_b_tilde += mt.1;
        let t4 = Instant::now();
        self.gather_stress(true);
        let mut f = std::mem::take(&mut self.scratch.f_int);
        self.mesh_next.internal_forces(&self.scratch.stress, &mut f);
        if self.stabilisation.enabled() {
            // The terms can be the previous step's only on the same
            // triangles with the same reference and moduli; the assembled
            // operator after enough such steps (a count of the model's
            // state, so that a restart repeats the choice).
            let s = &mut self.scratch;
            let previous = (self.mesh_next.topology_reused() && self.stab_reference_kept)
                .then(|| self.mesh.triangle_areas());
            let assembled =
                previous.is_some() && self.stab_steady_steps >= stabilisation::STEADY_STEPS;
            let e = stabilisation::Evaluation {
                alpha: self.stabilisation.alpha,
                mesh: &self.mesh_next,
                x: &s.x,
                x_ref: &self.x_ref,
                modulus: &s.modulus,
            };
            s.stab_unchanged =
                stabilisation::add_forces(&e, &mut s.stabilisation, &mut f, previous, assembled);
        }
        let t5 = Instant::now();
        self.times.internal_force += t5 - t4;
        // 5–6: accelerations, second half-step.
        let mut a = std::mem::take(&mut self.scratch.a);
        self.accelerations(&f, &mut a);
        self.scratch.f_int = f;
        let s = &mut self.scratch;
        for (j, aj) in a.iter().enumerate() {
            for (d, &ad) in aj.iter().enumerate() {
                if self.prescribed[j][d] {
                    s.v[j][d] = self.prescribed_v[j][d];
                } else {
                    s.v[j][d] += 0.5 * dt * ad;
                }
            }
        }
        s.a = a;
        // 7: contact with the rigid bodies (on the scratch buffers).
        self.rigid_bodies.correct(
            self.time,
            dt,
            self.spacing,
            contact::StepNodes {
                x_start: &self.x,
                x: &mut s.x,
                u: &mut s.u,
                v: &mut s.v,
                a: &mut s.a,
                mass: &self.mass,
                prescribed: &self.prescribed,
            },
        );
        if let Some(j) = (0..n).find(|&j| {
            !(s.a[j][0].is_finite()
                && s.a[j][1].is_finite()
                && s.v[j][0].is_finite()
                && s.v[j][1].is_finite())
        }) {
            return Err(StepFailure::Error(Error::NonFinite {
                field: "acceleration or velocity".into(),
                node: j,
                time: self.time,
            }));
        }
        if let Some(b) = self.rigid_bodies.non_finite_reaction() {
            return Err(StepFailure::Error(Error::invalid(format!(
                "the contact reaction of rigid body `{}` over a step of {:e} s is not finite \
                 (the step is too short for its impulse); the step was rolled back",
                self.rigid_bodies.bodies()[b].name(),
                dt
            ))));
        }
        self.times.update += t5.elapsed();
        Ok(())
    }

    fn commit(&mut self, dt: f64) {
        let s = &mut self.scratch;
        std::mem::swap(&mut self.x, &mut s.x);
        std::mem::swap(&mut self.u, &mut s.u);
        std::mem::swap(&mut self.v, &mut s.v);
        std::mem::swap(&mut self.a, &mut s.a);
        std::mem::swap(&mut self.mesh, &mut self.mesh_next);
        self.internal_work += self
            .groups
            .iter()
            .map(|g| g.increment_work(self.mesh_next.smoothing_areas()))
            .sum::<f64>();
        if self.stabilisation.enabled() {
            self.stab_steady_steps = if self.scratch.stab_unchanged {
                self.stab_steady_steps.saturating_add(1)
            } else {
                0
            };
            self.update_stabilisation_reference(dt);
        }
        for g in &mut self.groups {
            g.commit();
        }
        self.trial_outcome(self.groups.len(), true);
        self.rigid_bodies.commit();
        self.time += dt;
        self.steps += 1;
        self.dt = self.cfl_dt(&self.mesh);
    }

    /// Settles the model before its run: `duration` s of dynamics under
    /// `gravity` (m/s²; `None`: the model's gravity) with every free nodal
    /// velocity scaled by `1 − damping` after each step (dynamic
    /// relaxation), rigid bodies held where they are and prescribed
    /// velocities held at zero. Then the settled state becomes the initial
    /// state: the clock goes back to the time the settling started, the step
    /// count to 0, displacements to zero (the settled positions become the
    /// initial positions), velocities to zero (prescribed ones to their
    /// values), gravity back to the model's, and the rigid bodies' impulses
    /// to zero; stresses, internal variables, the internal work (it counts
    /// from the unsettled state) and resting contacts are kept.
    ///
    /// For starting a contact or gravity problem from equilibrium instead of
    /// dropping a stress-free body (the rolling cylinder's settled start,
    /// the trapdoor's settled soil of the paper). Returns the number of
    /// settling steps. Only before the first step; `damping` in (0, 1).
    /// On failure the model is as before the call.
    pub fn settle(
        &mut self,
        duration: f64,
        gravity: Option<[f64; 2]>,
        damping: f64,
    ) -> Result<u64> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(Error::invalid(format!(
                "settle: duration {duration} must be a positive time in s"
            )));
        }
        if !(damping.is_finite() && damping > 0.0 && damping < 1.0) {
            return Err(Error::invalid(format!(
                "settle: damping {damping} must lie in (0, 1) (fraction of the velocity removed per step)"
            )));
        }
        if self.steps != 0 {
            return Err(Error::invalid(format!(
                "settle: only before the first step ({} steps taken)",
                self.steps
            )));
        }
        let saved = self.clone();
        let result = self
            .settle_steps(duration, gravity, damping)
            .and_then(|n| self.start_from_settled(&saved).map(|()| n));
        if result.is_err() {
            *self = saved;
        }
        result
    }

    /// The settled state as the initial state (see [`Model::settle`]);
    /// `before` is the model before settling.
    fn start_from_settled(&mut self, before: &Model) -> Result<()> {
        self.rigid_bodies.freeze(None);
        self.rigid_bodies.reset_impulses();
        self.gravity = before.gravity;
        self.prescribed_v.clone_from(&before.prescribed_v);
        for j in 0..self.x.len() {
            // Prescribed components take their prescribed values.
            self.set_velocity(j, [0.0; 2])?;
        }
        self.u.iter_mut().for_each(|u| *u = [0.0; 2]);
        self.x0.copy_from_slice(&self.x);
        self.time = before.time;
        self.steps = 0;
        self.last_optimisation_step = 0;
        self.prepared = false;
        self.prepare()
    }

    fn settle_steps(
        &mut self,
        duration: f64,
        gravity: Option<[f64; 2]>,
        damping: f64,
    ) -> Result<u64> {
        if let Some(g) = gravity {
            self.set_gravity(g)?;
        }
        let t_start = self.time;
        self.rigid_bodies.freeze(Some(t_start));
        self.prescribed_v.iter_mut().for_each(|v| *v = [0.0; 2]);
        for j in 0..self.x.len() {
            // Prescribed components take their (now zero) prescribed values.
            let v = self.v[j];
            self.set_velocity(j, v)?;
        }
        let t_end = t_start + duration;
        let mut n = 0;
        while self.time < t_end - 1e-12 * duration.max(1.0) {
            self.check_step_limit("settle", n)?;
            let info = self.step_capped(t_end - self.time)?;
            n += 1;
            self.after_call_step("settle", n, &info)?;
            let keep = 1.0 - damping;
            for (v, p) in self.v.iter_mut().zip(&self.prescribed) {
                for d in 0..2 {
                    if !p[d] {
                        v[d] *= keep;
                    }
                }
            }
        }
        Ok(n)
    }

    /// Steps until `t_end` (s), shortening the last step to end on it.
    /// Returns the number of steps taken. A `t_end` before the model's time
    /// is an error (the model does not go back); `t_end` equal to it takes
    /// no step.
    pub fn advance_to(&mut self, t_end: f64) -> Result<u64> {
        if !t_end.is_finite() || t_end < self.time {
            return Err(Error::invalid(format!(
                "advance_to: t_end = {} s is before the model's time {} s (or not finite)",
                crate::error::num(t_end),
                crate::error::num(self.time)
            )));
        }
        if self.time < t_end {
            self.prepared_or_undone(|m| m.advance_prepared(t_end))
        } else {
            Ok(0)
        }
    }

    /// [`Model::advance_to`] on a prepared model.
    fn advance_prepared(&mut self, t_end: f64) -> Result<u64> {
        let start = self.steps;
        // Within 1e-12 of a time step of `t_end` counts as reached: a step
        // that short would only divide impulses by a vanishing interval.
        while self.time < t_end * (1.0 - 1e-12) && t_end - self.time > 1e-12 * self.dt.max(0.0) {
            self.check_step_limit("advance_to", self.steps - start)?;
            let info = self.step_towards_prepared(t_end)?;
            self.after_call_step("advance_to", self.steps - start, &info)?;
        }
        Ok(self.steps - start)
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.x.len()
    }
    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Time step of the next step, s (0 before [`Model::prepare`]).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The least CFL time step the model has had since its first step
    /// (after every step, adaptation and mesh optimisation), s.
    pub fn dt_least(&self) -> f64 {
        self.dt_least
    }
    /// Time step of the initial mesh, s.
    pub fn dt0(&self) -> f64 {
        self.dt0
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Node spacing, m.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }
    /// Alpha-shape parameter.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Current positions, m.
    pub fn positions(&self) -> &[[f64; 2]] {
        &self.x
    }
    /// Initial positions, m.
    pub fn initial_positions(&self) -> &[[f64; 2]] {
        &self.x0
    }
    /// Displacements, m.
    pub fn displacements(&self) -> &[[f64; 2]] {
        &self.u
    }
    /// Velocities, m/s.
    pub fn velocities(&self) -> &[[f64; 2]] {
        &self.v
    }
    /// Accelerations, m/s².
    pub fn accelerations_now(&self) -> &[[f64; 2]] {
        &self.a
    }
    /// Nodal masses, kg per metre of thickness (constant: `ρ Ã_j` of the
    /// initial mesh).
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// The current mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    /// Gravity, m/s².
    pub fn gravity(&self) -> [f64; 2] {
        self.gravity
    }
    /// Prescribed-velocity mask.
    pub fn prescribed(&self) -> &[[bool; 2]] {
        &self.prescribed
    }
    /// Stress of node `j` (MFront 4-vector `(xx, yy, zz, √2·xy)`, Pa).
    pub fn stress(&self, j: usize) -> [f64; 4] {
        let (g, i) = self.node_group[j];
        if g == NONE {
            return [0.0; 4];
        }
        let s = self.groups[g as usize].stress(i as usize);
        [s[0], s[1], s[2], s[3]]
    }
    /// Total strain of node `j` (MFront 4-vector `(xx, yy, zz, √2·xy)`).
    pub fn strain(&self, j: usize) -> [f64; 4] {
        let (g, i) = self.node_group[j];
        if g == NONE {
            return [0.0; 4];
        }
        let s = self.groups[g as usize].strain(i as usize);
        [s[0], s[1], s[2], s[3]]
    }
    /// Value of internal state variable `name` at node `j` (empty when the
    /// node's behaviour has no such variable).
    pub fn internal_state(&self, j: usize, name: &str) -> Option<&[f64]> {
        let (g, i) = self.material_of(j)?;
        let grp = &self.groups[g];
        let (o, size) = grp.behaviour().info().internal_state_variable(name).ok()?;
        Some(&grp.internal_state(i)[o..o + size])
    }
    /// Equivalent plastic strain of node `j`: the scalar internal state
    /// variable its material names for it (see
    /// [`MaterialGroup::set_plastic_strain_variable`]); `None` when the
    /// node's material has none.
    pub fn plastic_strain(&self, j: usize) -> Option<f64> {
        let (g, i) = self.material_of(j)?;
        self.groups[g].plastic_strain(i)
    }
    /// The equivalent plastic strain of every node (NaN at nodes whose
    /// material has none), or `None` when no material has one.
    pub fn equivalent_plastic_strain(&self) -> Option<Vec<f64>> {
        self.groups
            .iter()
            .any(|g| g.plastic_strain_variable().is_some())
            .then(|| {
                (0..self.n_nodes())
                    .map(|j| self.plastic_strain(j).unwrap_or(f64::NAN))
                    .collect()
            })
    }
    /// Kinetic energy, J per metre of thickness.
    pub fn kinetic_energy(&self) -> f64 {
        self.v
            .iter()
            .zip(&self.mass)
            .map(|(v, m)| 0.5 * m * (v[0] * v[0] + v[1] * v[1]))
            .sum()
    }
    /// Work done by the stresses since the start, `Σ_steps Σ_j Ã_j ½(σ0+σ1):Δε`,
    /// J per metre (elastic stored energy plus dissipation).
    pub fn internal_work(&self) -> f64 {
        self.internal_work
    }
    /// Potential energy of gravity relative to the initial positions,
    /// `−Σ_j m_j g·u_j`, J per metre (with the model's gravity now).
    pub fn gravity_potential(&self) -> f64 {
        let g = self.gravity;
        -self
            .u
            .iter()
            .zip(&self.mass)
            .map(|(u, m)| m * (g[0] * u[0] + g[1] * u[1]))
            .sum::<f64>()
    }

    /// Total energy, J per metre: kinetic energy + work done by the
    /// stresses ([`Model::internal_work`]: stored elastic energy plus
    /// dissipation) + stabilisation energy + gravity potential. Constant
    /// for a body under gravity alone but for the energy the contacts
    /// dissipate and the work of external forces and prescribed velocities
    /// (not counted); a rise means the step created energy.
    pub fn total_energy(&self) -> f64 {
        self.kinetic_energy()
            + self.internal_work
            + self.stabilisation_energy()
            + self.gravity_potential()
    }

    /// Adds a rigid body (its points are its position now). Returns its
    /// index. A closed body must not hold nodes: a node deeper inside it
    /// than `h/1000` is an error naming the node (nodes on its faces are
    /// in contact, which is what a body resting on or embedded in the
    /// material has).
    pub fn add_rigid_body(&mut self, body: contact::RigidBody) -> Result<usize> {
        let tol = 1e-3 * self.spacing;
        // The body's points are its position now, the nodes' too.
        for (j, p) in self.x.iter().enumerate() {
            if let Some(d) = body.depth_inside(*p).filter(|&d| d > tol) {
                return Err(Error::Node {
                    node: j,
                    what: format!(
                        "at ({}, {}) lies {} m inside the closed rigid body `{}`; a body \
                         must not overlap the material at the start (remove the nodes inside it)",
                        p[0],
                        p[1],
                        crate::error::num(d),
                        body.name()
                    ),
                });
            }
        }
        let closed = body.closed();
        let k = self.rigid_bodies.add(body, self.time)?;
        // No material inside a closed body from the first mesh on: an
        // unprepared model's mesh is rebuilt without the triangles in it (a
        // prepared one's from its next step on).
        if closed && !self.prepared {
            exclude_bodies(&mut self.mesh_next, &self.rigid_bodies, self.time);
            let rebuilt = self.mesh_next.rebuild(&self.x, self.spacing, self.alpha);
            let isolated = (0..self.x.len()).find(|&j| self.mesh_next.is_isolated(j));
            let failure = match (rebuilt, isolated) {
                (Err(e), _) => Some(e),
                (Ok(()), Some(j)) => Some(Error::Node {
                    node: j,
                    what: format!(
                        "at ({}, {}) is left in no triangle once the material inside the \
                         closed rigid body `{}` is removed",
                        self.x[j][0],
                        self.x[j][1],
                        self.rigid_bodies.bodies()[k].name()
                    ),
                }),
                (Ok(()), None) => None,
            };
            if let Some(e) = failure {
                self.rigid_bodies.remove_last();
                return Err(e);
            }
            std::mem::swap(&mut self.mesh, &mut self.mesh_next);
        }
        Ok(k)
    }
    /// The rigid bodies, their contact state and reactions.
    pub fn rigid_bodies(&self) -> &contact::RigidBodies {
        &self.rigid_bodies
    }
    /// Contact reaction of rigid body `index` over the last step.
    pub fn rigid_body_reaction(&self, index: usize) -> Result<contact::Reaction> {
        self.rigid_bodies
            .reactions()
            .get(index)
            .copied()
            .ok_or_else(|| Error::invalid(format!("rigid body index {index} out of range")))
    }
    /// The force that holds every prescribed degree of freedom at its
    /// prescribed velocity, N/m, `[fx, fy]` per node (0 at free degrees of
    /// freedom): the support's force on the node at the end of the last
    /// step, `f_int − f_ext − m g` (the prescribed velocities are constant,
    /// so the nodes do not accelerate). Summed over a set of nodes it is the
    /// reaction of that support (e.g. the base of a column, the force of a
    /// pushed plate). Fails before [`Model::prepare`] or the first step.
    pub fn prescribed_reactions(&self) -> Result<Vec<[f64; 2]>> {
        if !self.prepared || self.scratch.f_int.len() != self.x.len() {
            return Err(Error::invalid(
                "reactions at prescribed degrees of freedom: call prepare or step first",
            ));
        }
        Ok((0..self.x.len())
            .map(|j| {
                let m = self.mass[j];
                let mut r = [0.0; 2];
                for (d, rd) in r.iter_mut().enumerate() {
                    if self.prescribed[j][d] {
                        *rd = self.scratch.f_int[j][d] - self.f_ext[j][d] - m * self.gravity[d];
                    }
                }
                r
            })
            .collect())
    }
    /// Accumulated wall time per phase of the step.
    pub fn phase_times(&self) -> &PhaseTimes {
        &self.times
    }
    /// Sets the phase times to zero (e.g. to time a part of a run).
    pub fn reset_phase_times(&mut self) {
        self.times = PhaseTimes::default();
    }
}

enum StepFailure {
    Behaviour {
        group: usize,
        point: usize,
        message: String,
        rdt: f64,
    },
    Error(Error),
}
