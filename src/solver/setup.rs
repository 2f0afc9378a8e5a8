//! Building a model: materials, gravity, boundary conditions and loads,
//! initial velocities and stresses, rigid bodies.

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::material::tensor::stress_from_components;
use crate::material::{Behaviour, MaterialGroup, PropertyValue};

use super::*;

impl Model {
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

    /// Adds a rigid body (its points are its position now). Returns its
    /// index. A closed body must not hold nodes: a node deeper inside it
    /// than `h/1000` is an error naming the node (nodes on its faces are
    /// in contact, which is what a body resting on or embedded in the
    /// material has).
    ///
    /// Before the first step, each sharp corner of a closed body (turning by
    /// [`contact::SHARP_CORNER_DEG`] or more) that lies on the material's
    /// surface gets a node: the nearest boundary node within h/2 of it, if
    /// that node has no prescribed degree of freedom, is moved onto the
    /// corner, and the mesh, the initial areas and the masses are computed
    /// again ([`Model::corner_snaps`] lists the moves). A face then holds its
    /// own width wherever its corners fell between the nodes.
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
        // A node on each of its sharp corners that lies on the material's
        // surface, before the first step (`corners.rs`), and no material
        // inside a closed body from the first mesh on.
        let snaps = if self.steps == 0 {
            corners::corner_snaps(&body, &self.mesh, &self.x, &self.prescribed, self.spacing)
        } else {
            Vec::new()
        };
        let rebuild = body.closed() && !self.prepared;
        // What those change, put back if either fails: a failed call leaves
        // the model as it was.
        let saved = (!snaps.is_empty() || rebuild).then(|| Placement::take(self));
        let k = self.rigid_bodies.add(body, self.time)?;
        match self.place_rigid_body(k, &snaps, rebuild) {
            Ok(()) => Ok(k),
            Err(e) => {
                self.rigid_bodies.remove_last();
                if let Some(saved) = saved {
                    saved.restore(self);
                }
                Err(e)
            }
        }
    }

    /// Moves the nodes of `snaps` onto the corners of the rigid body `k` just
    /// added and, with `rebuild`, removes the material inside it from the
    /// mesh (see [`Model::add_rigid_body`]); on an error the caller restores
    /// the model.
    fn place_rigid_body(&mut self, k: usize, snaps: &[CornerSnap], rebuild: bool) -> Result<()> {
        self.apply_corner_snaps(snaps)?;
        // No material inside a closed body from the first mesh on: an
        // unprepared model's mesh is rebuilt without the triangles in it (a
        // prepared one's from its next step on).
        if rebuild {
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
                return Err(e);
            }
            std::mem::swap(&mut self.mesh, &mut self.mesh_next);
        }
        Ok(())
    }
}

/// What placing a rigid body may change ([`Model::place_rigid_body`]),
/// kept to put back when it fails.
struct Placement {
    x: Vec<[f64; 2]>,
    x0: Vec<[f64; 2]>,
    mass: Vec<f64>,
    initial_area: Vec<f64>,
    mesh: Mesh,
    mesh_next: Mesh,
    corner_snaps: usize,
    prepared: bool,
}

impl Placement {
    fn take(m: &Model) -> Placement {
        Placement {
            x: m.x.clone(),
            x0: m.x0.clone(),
            mass: m.mass.clone(),
            initial_area: m.initial_area.clone(),
            mesh: m.mesh.clone(),
            mesh_next: m.mesh_next.clone(),
            corner_snaps: m.corner_snaps.len(),
            prepared: m.prepared,
        }
    }

    fn restore(self, m: &mut Model) {
        m.x = self.x;
        m.x0 = self.x0;
        m.mass = self.mass;
        m.initial_area = self.initial_area;
        m.mesh = self.mesh;
        m.mesh_next = self.mesh_next;
        m.corner_snaps.truncate(self.corner_snaps);
        m.prepared = self.prepared;
    }
}
