//! Behaviours integrated by the host: the solver hands a whole material
//! group to the host once per step (not one call per point) and the host
//! writes the end-of-step stress and internal state, as an MFront behaviour
//! would.
//!
//! Per step, for each group with a host behaviour, in group order, on the
//! thread that steps the model: one [`HostIntegrator::integrate`] call with
//! the time step, the group's model node indices, the total strain at the
//! start of the step and its increment (MFront's plane-strain convention:
//! `xx, yy, zz, √2·xy`), the stress (Pa, same convention) and the internal
//! state at the start of the step, and the material properties. The
//! end-of-step arrays come pre-filled with the start-of-step values. The
//! call may fail, naming the point and optionally proposing a time-step
//! ratio in (0, 1); the solver then retries the step with a smaller time
//! step (as for an MFront behaviour), and the model stays exactly as before
//! the step.
//!
//! After every call, once the solver knows the fate of the trial, it calls
//! [`HostIntegrator::step_outcome`]: `true` when the results became the
//! model's state (the step was committed, or the mesh optimisation's
//! re-integration was kept), `false` when they were discarded (this or
//! another group failed, the step failed later, or it is retried). A host
//! that keeps state of its own per point (e.g. a DEM packing per node)
//! keeps the trial aside until then. Exactly one outcome follows each
//! integrate call, before the next one.
//!
//! The CFL time step needs the P-wave speed: the host gives it (m/s), or
//! gives 0 and declares the material properties `YoungModulus` and
//! `PoissonRatio`, from which it follows per point as for the built-in laws.
//! A host behaviour cannot be saved in a checkpoint (it has no name to be
//! loaded again by).

use std::sync::Mutex;

use super::tensor::Isotropic;
use super::{
    Behaviour, BehaviourInfo, Hypothesis, PointFailure, Points, Tangent, Variable, WaveSpeedSource,
};
use crate::error::{Error, Result};

/// The arrays of one group handed to the host for one step. Arrays of 4
/// per point are symmetric tensors in MFront's plane-strain convention.
#[derive(Debug)]
pub struct HostStep<'a> {
    /// Time step, s.
    pub dt: f64,
    /// The model's index of each point's node (the group's nodes in order).
    pub nodes: &'a [usize],
    /// Total strain at the start of the step, 4 per point.
    pub strain0: &'a [f64],
    /// Strain increment over the step, 4 per point.
    pub dstrain: &'a [f64],
    /// Cauchy stress at the start of the step, 4 per point, Pa.
    pub stress0: &'a [f64],
    /// Output: stress at the end of the step (holds `stress0` on entry).
    pub stress1: &'a mut [f64],
    /// Internal state at the start of the step, `n_isv` per point.
    pub isv0: &'a [f64],
    /// Output: internal state at the end of the step (holds `isv0` on
    /// entry).
    pub isv1: &'a mut [f64],
    /// Internal state values per point.
    pub n_isv: usize,
    /// Material properties, `n_mp` per point, in the declared order.
    pub material_properties: &'a [f64],
    /// Material properties per point.
    pub n_mp: usize,
}

/// A failed host integration.
#[derive(Debug, Clone, PartialEq)]
pub struct HostFailure {
    /// Index of the failing point within the group.
    pub point: usize,
    /// What went wrong (shown in the step's error).
    pub message: String,
    /// Proposed time-step ratio in (0, 1); anything else lets the solver
    /// choose its own reduction.
    pub rdt: f64,
}

/// What the host implements.
pub trait HostIntegrator: Send + Sync {
    /// Integrates the whole group over `step.dt`: writes `stress1` (and
    /// `isv1`), or fails.
    fn integrate(&self, step: HostStep<'_>) -> std::result::Result<(), HostFailure>;

    /// The fate of the last `integrate` call: `true` committed, `false`
    /// discarded.
    fn step_outcome(&self, _accepted: bool) {}
}

/// How the P-wave speed is known.
#[derive(Debug, Clone, Copy)]
enum Wave {
    /// Given, m/s.
    Given(f64),
    /// From the material properties at these offsets (E, ν).
    Elastic(usize, usize),
}

/// A behaviour whose integration the host does ([`HostIntegrator`]).
pub struct HostBehaviour {
    info: BehaviourInfo,
    integrator: Box<dyn HostIntegrator>,
    wave: Wave,
    /// The strain increments of the current call (kept between steps).
    dstrain: Mutex<Vec<f64>>,
}

impl std::fmt::Debug for HostBehaviour {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HostBehaviour")
            .field("info", &self.info)
            .field("wave", &self.wave)
            .finish_non_exhaustive()
    }
}

/// What a host behaviour declares (names, sizes, wave speed), checked
/// before the host hands over its integrator.
#[derive(Debug, Clone)]
pub struct HostDeclaration {
    info: BehaviourInfo,
    wave: Wave,
}

impl HostDeclaration {
    /// A host behaviour named `name` with the scalar internal state
    /// variables `isv` and material properties `mp` (names, in the order of
    /// the per-point arrays), and the P-wave speed `wave_speed` (m/s; 0:
    /// from the properties `YoungModulus` (Pa) and `PoissonRatio`, which `mp`
    /// must then hold). Plane strain; `Temperature` (K) is its external
    /// state variable, as for the built-in laws.
    pub fn new(name: &str, isv: &[&str], mp: &[&str], wave_speed: f64) -> Result<HostDeclaration> {
        let what = |m: String| Error::invalid(format!("host behaviour `{name}`: {m}"));
        if name.is_empty() {
            return Err(Error::invalid("a host behaviour needs a name"));
        }
        let mut seen: Vec<&str> = Vec::new();
        for &v in isv.iter().chain(mp) {
            if v.is_empty() {
                return Err(what("a variable has an empty name".into()));
            }
            if seen.contains(&v) {
                return Err(what(format!("the variable name `{v}` is given twice")));
            }
            seen.push(v);
        }
        let wave = if wave_speed == 0.0 {
            let find = |n: &str| mp.iter().position(|&m| m == n);
            match (find("YoungModulus"), find("PoissonRatio")) {
                (Some(e), Some(nu)) => Wave::Elastic(e, nu),
                _ => {
                    return Err(what(format!(
                        "wave speed 0 means \"from YoungModulus and PoissonRatio\", but its \
                         material properties are [{}]; give the P-wave speed (m/s) instead",
                        mp.join(", ")
                    )))
                }
            }
        } else if wave_speed.is_finite() && wave_speed > 0.0 {
            if wave_speed > super::group::MAX_WAVE_SPEED {
                return Err(what(format!(
                    "wave speed {wave_speed} m/s is above {} m/s (not a solid's)",
                    super::group::MAX_WAVE_SPEED
                )));
            }
            Wave::Given(wave_speed)
        } else {
            return Err(what(format!(
                "wave speed {wave_speed} must be a positive P-wave speed in m/s, or 0"
            )));
        };
        let vars = |v: &[&str]| v.iter().map(|n| Variable::scalar(n)).collect();
        Ok(HostDeclaration {
            info: BehaviourInfo {
                name: name.to_string(),
                source: "host".into(),
                hypothesis: Hypothesis::PlaneStrain,
                material_properties: vars(mp),
                internal_state_variables: vars(isv),
                external_state_variables: vec![Variable::scalar("Temperature")],
                parameters: vec![],
            },
            wave,
        })
    }
}

impl HostBehaviour {
    /// The behaviour of `declaration` integrated by `integrator`.
    pub fn from_declaration(
        declaration: HostDeclaration,
        integrator: Box<dyn HostIntegrator>,
    ) -> HostBehaviour {
        HostBehaviour {
            info: declaration.info,
            integrator,
            wave: declaration.wave,
            dstrain: Mutex::new(Vec::new()),
        }
    }

    /// A host behaviour (wrap it in an `Arc` to give it to a model):
    /// [`HostDeclaration::new`] then [`HostBehaviour::from_declaration`].
    pub fn new(
        name: &str,
        isv: &[&str],
        mp: &[&str],
        wave_speed: f64,
        integrator: Box<dyn HostIntegrator>,
    ) -> Result<HostBehaviour> {
        let declaration = HostDeclaration::new(name, isv, mp, wave_speed)?;
        Ok(HostBehaviour::from_declaration(declaration, integrator))
    }
}

impl Behaviour for HostBehaviour {
    fn info(&self) -> &BehaviourInfo {
        &self.info
    }

    fn whole_group(&self) -> bool {
        true
    }

    fn integrate(&self, dt: f64, _tangent: Tangent, p: Points<'_>) -> Result<(), PointFailure> {
        // Only reached without node indices (a caller outside the solver).
        let nodes: Vec<usize> = (p.first..p.first + p.n).collect();
        self.integrate_nodes(dt, &nodes, p)
    }

    fn integrate_nodes(&self, dt: f64, nodes: &[usize], p: Points<'_>) -> Result<(), PointFailure> {
        let mut de = self
            .dstrain
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        de.clear();
        de.extend(
            p.gradients1
                .iter()
                .zip(p.gradients0)
                .map(|(g1, g0)| g1 - g0),
        );
        let n_isv = self.info.internal_state_variables.len();
        let n_mp = self.info.material_properties.len();
        let n = p.n;
        let step = HostStep {
            dt,
            nodes: &nodes[..n],
            strain0: p.gradients0,
            dstrain: &de,
            stress0: p.stress0,
            stress1: p.stress1,
            isv0: p.isv0,
            isv1: p.isv1,
            n_isv,
            material_properties: p.material_properties,
            n_mp,
        };
        let failure = |f: HostFailure| PointFailure {
            point: f.point.min(n.saturating_sub(1)),
            message: f.message,
            rdt: f.rdt,
        };
        self.integrator.integrate(step).map_err(failure)?;
        if let Some(k) = p.stress1[..4 * n].iter().position(|v| !v.is_finite()) {
            return Err(failure(HostFailure {
                point: k / 4,
                message: format!("the host wrote a non-finite stress ({})", p.stress1[k]),
                rdt: 0.0,
            }));
        }
        Ok(())
    }

    fn step_outcome(&self, accepted: bool) {
        self.integrator.step_outcome(accepted);
    }

    fn wave_speed(&self, mp: &[f64], density: f64) -> Option<(f64, WaveSpeedSource)> {
        match self.wave {
            Wave::Given(c) => Some((c, WaveSpeedSource::Host)),
            Wave::Elastic(e, nu) => {
                let c = (Isotropic::new(mp[e], mp[nu]).p_wave_modulus() / density).sqrt();
                c.is_finite()
                    .then_some((c, WaveSpeedSource::ElasticProperties))
            }
        }
    }
}
