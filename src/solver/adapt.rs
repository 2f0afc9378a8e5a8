//! Adaptive node insertion and removal: a flow that spreads thin or folds
//! onto itself keeps its nodes about one spacing `h` apart, so that the
//! time step, which follows the smallest altitude of the kept triangles,
//! does not collapse.
//!
//! After a step, and before the automatic mesh optimisation:
//! - **Removal.** Two nodes closer than `remove_length · h` (an edge of the
//!   Delaunay triangulation, which holds every node's nearest neighbour) are
//!   merged into one at their centre of mass, carrying their summed mass,
//!   momentum, external force and initial area. The shortest such pairs go
//!   first; a node takes part in one change per pass.
//! - **Insertion.** An edge of a kept triangle longer than
//!   `insert_length · h` gets a node at its middle (the longest edges
//!   first). After the new triangulation the new node, with its donors (the
//!   old nodes of its patch of one material and the same prescribed
//!   velocities as the edge's ends), gets the group's mean density
//!   `ρ̄ = Σ m_d / (Σ A_d + A_k)` over its smoothing area `A_k`: the donors
//!   above `ρ̄` give it in proportion to their excess `m_d − ρ̄ A_d`, so that
//!   no donor falls below `ρ̄` and no node is left light for its domain (a
//!   light node is a stiff one: its stable time step shrinks as
//!   `√(m/ρA)`). Each donor gives with its own velocity.
//!
//! Both keep the total mass and linear momentum to round-off, and a merge
//! keeps the centre of mass. The state of a new or merged node (strain,
//! stress, internal and external state variables, density, displacement,
//! velocity, acceleration) is the mass-weighted mean of the nodes whose mass
//! it carries: no interpolation at its position, only a mixture of the
//! material it is made of (material properties are the heaviest source's).
//! A mean of admissible stresses is admissible for a convex yield surface
//! without hardening; otherwise the next step's return mapping brings it
//! back. Changes only join nodes of one material with the same prescribed
//! velocities, so a boundary condition never spreads or vanishes;
//! behaviours integrated by a host, which keep their own state per node,
//! refuse adaptation. While adaptation is on, the CFL time step also
//! carries the factor `√(min(1, m_j/(ρ_j A_j)))` over the nodes.
//!
//! Node indices change: a removed node's index is taken by the next kept
//! node (kept nodes stay in order) and new nodes come last
//! ([`Model::node_origins`] tells where every node came from).

use super::{exclude_bodies, Model, NONE};
use crate::error::{Error, Result};

/// Settings of the node insertion and removal (both off by default).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AdaptationOptions {
    /// Insert a node on an edge of a kept triangle longer than
    /// `insert_length · h` (0: never insert).
    pub insert_length: f64,
    /// Merge two nodes closer than `remove_length · h` (0: never remove).
    pub remove_length: f64,
    /// Look for changes every `interval` steps (at least 1).
    pub interval: u64,
}

impl Default for AdaptationOptions {
    fn default() -> Self {
        AdaptationOptions {
            insert_length: 0.0,
            remove_length: 0.0,
            interval: 1,
        }
    }
}

/// The `insert_length` of [`AdaptationOptions::recommended`].
pub const RECOMMENDED_INSERT_LENGTH: f64 = 1.8;
/// The `remove_length` of [`AdaptationOptions::recommended`].
pub const RECOMMENDED_REMOVE_LENGTH: f64 = 0.5;

impl AdaptationOptions {
    /// Insertion above 1.8 h, removal below 0.5 h, checked every step.
    pub fn recommended() -> Self {
        AdaptationOptions {
            insert_length: RECOMMENDED_INSERT_LENGTH,
            remove_length: RECOMMENDED_REMOVE_LENGTH,
            interval: 1,
        }
    }

    /// Whether it inserts or removes anything.
    pub fn enabled(&self) -> bool {
        self.insert_length > 0.0 || self.remove_length > 0.0
    }

    /// Checks the bounds against each other and against the alpha shape's
    /// `alpha` (a kept triangle's edges are at most `2 α h` long).
    pub(crate) fn check(&self, alpha: f64) -> Result<()> {
        let bad = |what: String| Err(Error::invalid(format!("adaptation: {what}")));
        if !(self.insert_length.is_finite() && self.insert_length >= 0.0) {
            return bad(format!(
                "insert_length must be >= 0 (0: never insert), got {}",
                self.insert_length
            ));
        }
        if !(self.remove_length.is_finite() && self.remove_length >= 0.0) {
            return bad(format!(
                "remove_length must be >= 0 (0: never remove), got {}",
                self.remove_length
            ));
        }
        if self.remove_length >= 1.0 {
            return bad(format!(
                "remove_length {} would merge nodes a spacing apart: use a value below 1",
                self.remove_length
            ));
        }
        if self.insert_length > 0.0 {
            if self.insert_length <= 1.0 {
                return bad(format!(
                    "insert_length {} would split the edges of an undeformed lattice: use a \
                     value above 1 (the diagonals of a square lattice are 1.41 h)",
                    self.insert_length
                ));
            }
            if self.insert_length >= 2.0 * alpha {
                return bad(format!(
                    "insert_length {} can never be reached: the alpha filter (alpha {alpha}) keeps \
                     no edge longer than {} h",
                    self.insert_length,
                    2.0 * alpha
                ));
            }
            if self.insert_length <= 2.0 * self.remove_length {
                return bad(format!(
                    "insert_length {} must exceed twice remove_length {}: the halves of a split \
                     edge would be merged again",
                    self.insert_length, self.remove_length
                ));
            }
        }
        if self.interval == 0 {
            return bad("interval must be at least 1 step".into());
        }
        Ok(())
    }
}

/// What one adaptation pass did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdaptationReport {
    /// Nodes inserted.
    pub inserted: usize,
    /// Nodes removed (merged into another).
    pub removed: usize,
    /// Light nodes that took mass from their neighbours.
    pub rebalanced: usize,
}

/// A node lighter than this fraction of its material's density times its
/// smoothing area takes mass from its neighbours in an adaptation pass.
pub const LIGHT: f64 = 0.4;

/// Where a node of the model came from in its last adaptation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum NodeOrigin {
    /// Old node `j`, unchanged.
    Kept(usize),
    /// Old nodes `i` and `j` merged.
    Merged(usize, usize),
    /// Inserted on the edge of old nodes `i` and `j`.
    Inserted(usize, usize),
}

impl NodeOrigin {
    /// The old nodes whose mass the node carries.
    pub fn sources(&self) -> (usize, Option<usize>) {
        match *self {
            NodeOrigin::Kept(j) => (j, None),
            NodeOrigin::Merged(i, j) | NodeOrigin::Inserted(i, j) => (i, Some(j)),
        }
    }
}

impl Model {
    /// Settings of the node insertion and removal.
    pub fn adaptation_options(&self) -> &AdaptationOptions {
        &self.adaptation
    }

    /// Changes the settings of the node insertion and removal. Refused when
    /// a material's behaviour is integrated by the host (it keeps its own
    /// state per node index).
    pub fn set_adaptation_options(&mut self, o: AdaptationOptions) -> Result<()> {
        o.check(self.alpha)?;
        if o.enabled() {
            self.check_adaptable()?;
        }
        self.adaptation = o;
        Ok(())
    }

    fn check_adaptable(&self) -> Result<()> {
        if let Some(g) = self.groups.iter().find(|g| g.behaviour().whole_group()) {
            return Err(Error::invalid(format!(
                "adaptation: material `{}` is integrated by the host, which keeps its state per \
                 node index; node insertion and removal would change the indices under it",
                g.name()
            )));
        }
        Ok(())
    }

    /// Nodes inserted since the model was created.
    pub fn insertions(&self) -> u64 {
        self.insertions
    }

    /// Nodes removed (merged into others) since the model was created.
    pub fn removals(&self) -> u64 {
        self.removals
    }

    /// Times a light node took mass from its neighbours since the model was
    /// created.
    pub fn rebalances(&self) -> u64 {
        self.rebalances
    }

    /// Where every node came from in the last adaptation that changed the
    /// nodes (empty before any).
    pub fn node_origins(&self) -> &[NodeOrigin] {
        &self.node_origins
    }

    /// Runs an adaptation pass when one is due.
    pub(crate) fn maybe_adapt(&mut self) {
        let o = self.adaptation;
        if o.enabled() && self.steps % o.interval == 0 {
            // A pass that fails leaves the model as it was; the run goes on.
            if self.adapt_nodes().is_err() {
                self.adaptation_failures += 1;
            }
        }
    }

    /// Adaptation passes that failed (and changed nothing).
    pub fn adaptation_failures(&self) -> u64 {
        self.adaptation_failures
    }

    /// Inserts and removes nodes now (see the module's documentation), then
    /// triangulates from scratch. On failure the model is as before.
    pub fn adapt_nodes(&mut self) -> Result<AdaptationReport> {
        self.prepared_or_undone(Model::adapt_prepared)
    }

    fn adapt_prepared(&mut self) -> Result<AdaptationReport> {
        let o = self.adaptation;
        if !o.enabled() {
            return Ok(AdaptationReport::default());
        }
        self.check_adaptable()?;
        let (merges, splits) = self.plan(&o);
        if !(merges.is_empty() && splits.is_empty()) {
            self.apply(&merges, &splits)?;
        }
        let rebalanced = self.rebalance_light_nodes();
        self.rebalances += rebalanced as u64;
        if rebalanced > 0 {
            self.dt = self.cfl_dt(&self.mesh);
        }
        Ok(AdaptationReport {
            inserted: splits.len(),
            removed: merges.len(),
            rebalanced,
        })
    }

    /// Nodes lighter than [`LIGHT`] of their material's density over their
    /// smoothing area (their domain grew while their mass stayed: a
    /// stretched surface) take mass from the nodes of their patch that may
    /// be joined to them, by the insertion's rule: up to the group's mean
    /// density, from those above it in proportion to their excess. The
    /// light node's velocity and state become the mass-weighted mean of
    /// what it carries, so mass and momentum are kept to round-off. Returns
    /// how many nodes took mass.
    fn rebalance_light_nodes(&mut self) -> usize {
        let area = self.mesh.smoothing_areas();
        let density = |m: &Model, j: usize| {
            let (g, i) = m.node_group[j];
            m.groups[g as usize].density(i as usize)
        };
        let light: Vec<usize> = (0..self.x.len())
            .filter(|&j| {
                self.node_group[j].0 != NONE
                    && area[j] > 0.0
                    && self.mass[j] < LIGHT * density(self, j) * area[j]
            })
            .collect();
        let mut count = 0;
        for j in light {
            let area = self.mesh.smoothing_areas();
            let donors: Vec<usize> = self
                .mesh
                .patch(j)
                .iter()
                .map(|&d| d as usize)
                .filter(|&d| d != j && self.joinable(d, j))
                .collect();
            let (dm, da) = donors.iter().fold((self.mass[j], area[j]), |(a, b), &d| {
                (a + self.mass[d], b + area[d])
            });
            let rho = dm / da;
            let want = rho * area[j] - self.mass[j];
            let excess: Vec<(usize, f64)> = donors
                .iter()
                .map(|&d| (d, (self.mass[d] - rho * area[d]).max(0.0)))
                .filter(|e| e.1 > 0.0)
                .collect();
            let total: f64 = excess.iter().map(|e| e.1).sum();
            if !(want > 0.0 && total > 0.0) {
                continue;
            }
            let f = (want / total).min(1.0);
            let mut sources = vec![(j, self.mass[j])];
            for &(d, e) in &excess {
                let give = f * e;
                let frac = give / self.mass[d];
                self.mass[d] -= give;
                self.initial_area[j] += frac * self.initial_area[d];
                self.initial_area[d] -= frac * self.initial_area[d];
                sources.push((d, give));
            }
            let mj: f64 = sources.iter().map(|s| s.1).sum();
            let mix = |f: &[[f64; 2]]| {
                sources.iter().fold([0.0; 2], |a, &(k, w)| {
                    [a[0] + w / mj * f[k][0], a[1] + w / mj * f[k][1]]
                })
            };
            let (v, a, u) = (mix(&self.v), mix(&self.a), mix(&self.u));
            // The light node keeps its position; its displacement is the
            // mean, and its initial position follows.
            self.v[j] = v;
            self.a[j] = a;
            self.u[j] = u;
            self.x0[j] = [self.x[j][0] - u[0], self.x[j][1] - u[1]];
            self.mass[j] = mj;
            let (g, i) = self.node_group[j];
            let points: Vec<(usize, f64)> = sources
                .iter()
                .map(|&(k, w)| (self.node_group[k].1 as usize, w / mj))
                .collect();
            self.groups[g as usize].mix_point(i as usize, &points);
            count += 1;
        }
        count
    }

    /// Whether nodes `i` and `j` may be joined: one material, the same
    /// prescribed velocities.
    fn joinable(&self, i: usize, j: usize) -> bool {
        self.node_group[i].0 == self.node_group[j].0
            && self.node_group[i].0 != NONE
            && self.prescribed[i] == self.prescribed[j]
            && (0..2).all(|d| {
                !self.prescribed[i][d] || self.prescribed_v[i][d] == self.prescribed_v[j][d]
            })
    }

    /// The merges `(kept, removed)` and the split edges `(i, j)` of this
    /// pass.
    #[allow(clippy::type_complexity)]
    fn plan(&self, o: &AdaptationOptions) -> (Vec<(usize, usize)>, Vec<(usize, usize)>) {
        let n = self.x.len();
        let h = self.spacing;
        let x = &self.x;
        let len =
            |i: usize, j: usize| ((x[i][0] - x[j][0]).powi(2) + (x[i][1] - x[j][1]).powi(2)).sqrt();
        let mut used = vec![false; n];
        let mut cand: Vec<(f64, usize, usize)> = Vec::new();
        let mut edges_of = |tris: &[[u32; 3]], keep: &dyn Fn(f64) -> bool| {
            cand.clear();
            for t in tris {
                for e in 0..3 {
                    let (i, j) = (t[e] as usize, t[(e + 1) % 3] as usize);
                    if i < n && j < n && keep(len(i, j)) {
                        cand.push((len(i, j), i.min(j), i.max(j)));
                    }
                }
            }
            cand.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            cand.dedup();
            cand.clone()
        };
        let mut merges = Vec::new();
        if o.remove_length > 0.0 {
            let bound = o.remove_length * h;
            for (_, i, j) in edges_of(self.mesh.delaunay_triangles(), &|l| l < bound) {
                if !used[i] && !used[j] && self.joinable(i, j) {
                    // The heavier node keeps its index.
                    let (k, r) = if self.mass[j] > self.mass[i] {
                        (j, i)
                    } else {
                        (i, j)
                    };
                    used[k] = true;
                    used[r] = true;
                    merges.push((k, r));
                }
            }
        }
        let mut splits = Vec::new();
        if o.insert_length > 0.0 {
            let bound = o.insert_length * h;
            // Longest first.
            for (_, i, j) in edges_of(self.mesh.triangles(), &|l| l > bound)
                .into_iter()
                .rev()
            {
                if !used[i] && !used[j] && self.joinable(i, j) {
                    used[i] = true;
                    used[j] = true;
                    splits.push((i, j));
                }
            }
        }
        (merges, splits)
    }

    /// Applies the merges and splits; on failure nothing has changed.
    fn apply(&mut self, merges: &[(usize, usize)], splits: &[(usize, usize)]) -> Result<()> {
        let n = self.x.len();
        let mut gone = vec![false; n];
        let mut partner = vec![usize::MAX; n];
        for &(k, r) in merges {
            gone[r] = true;
            partner[k] = r;
        }
        let mut origins: Vec<NodeOrigin> = (0..n)
            .filter(|&j| !gone[j])
            .map(|j| match partner[j] {
                usize::MAX => NodeOrigin::Kept(j),
                r => NodeOrigin::Merged(j, r),
            })
            .collect();
        let kept = origins.len();
        // Old node → its new index (a removed node: the one it joined).
        let mut new_index = vec![0; n];
        for (k, o) in origins.iter().enumerate() {
            let (i, j) = o.sources();
            new_index[i] = k;
            if let Some(j) = j {
                new_index[j] = k;
            }
        }
        origins.extend(splits.iter().map(|&(i, j)| NodeOrigin::Inserted(i, j)));
        let m = origins.len();
        // Sources (old node, weight) of every node: itself, the merged pair
        // by mass; the new nodes' are set with their masses below.
        let mut src: Vec<Vec<(usize, f64)>> = origins
            .iter()
            .map(|o| match *o {
                NodeOrigin::Kept(j) => vec![(j, 1.0)],
                NodeOrigin::Merged(i, j) => {
                    let t = self.mass[i] + self.mass[j];
                    vec![(i, self.mass[i] / t), (j, self.mass[j] / t)]
                }
                NodeOrigin::Inserted(..) => Vec::new(),
            })
            .collect();
        let sum_of = |f: &[f64], s: &[(usize, f64)]| s.iter().map(|&(j, _)| f[j]).sum::<f64>();
        let mut mass: Vec<f64> = src.iter().map(|s| sum_of(&self.mass, s)).collect();
        let mut initial_area: Vec<f64> =
            src.iter().map(|s| sum_of(&self.initial_area, s)).collect();
        mass.resize(m, 0.0);
        initial_area.resize(m, 0.0);
        // Positions: merged nodes at their centre of mass, new nodes at the
        // middle of their edge.
        let mean = |f: &[[f64; 2]], s: &[(usize, f64)]| -> [f64; 2] {
            s.iter().fold([0.0; 2], |a, &(j, w)| {
                [a[0] + w * f[j][0], a[1] + w * f[j][1]]
            })
        };
        let mut x: Vec<[f64; 2]> = src[..kept].iter().map(|s| mean(&self.x, s)).collect();
        for &(i, j) in splits {
            x.push([
                0.5 * (self.x[i][0] + self.x[j][0]),
                0.5 * (self.x[i][1] + self.x[j][1]),
            ]);
        }
        // The new mesh, from scratch; a failure changes nothing.
        let mut mesh = std::mem::take(&mut self.mesh_next);
        exclude_bodies(&mut mesh, &self.rigid_bodies, self.time);
        if let Err(e) = mesh.rebuild(&x, self.spacing, self.alpha) {
            self.mesh_next = mesh;
            return Err(e);
        }
        // The new nodes' masses, one new node after the other: with its
        // donors (the old nodes of its patch that may be joined to its
        // edge's ends: one material, the same prescribed velocities) it gets
        // the mean density ρ̄ = Σ m_d / (Σ A_d + A_k) of that group over the
        // new smoothing areas, taken from the donors above ρ̄ in proportion
        // to their excess `m_d − ρ̄ A_d`, so that none falls below ρ̄.
        let new_area = mesh.smoothing_areas();
        let mut donors = Vec::new();
        for k in kept..m {
            let NodeOrigin::Inserted(i, j) = origins[k] else {
                unreachable!("new nodes come last")
            };
            donors.clear();
            donors.extend(
                mesh.patch(k)
                    .iter()
                    .map(|&d| d as usize)
                    .filter(|&d| d < kept && mass[d] > 0.0 && self.joinable(src[d][0].0, i)),
            );
            if donors.is_empty() {
                donors.extend([new_index[i], new_index[j]]);
            }
            let (dm, da) = donors
                .iter()
                .fold((0.0, 0.0), |(a, b), &d| (a + mass[d], b + new_area[d]));
            let mut gives: Vec<(usize, f64)> = if new_area[k] > 0.0 {
                let rho = dm / (da + new_area[k]);
                let want = rho * new_area[k];
                let excess: Vec<(usize, f64)> = donors
                    .iter()
                    .map(|&d| (d, (mass[d] - rho * new_area[d]).max(0.0)))
                    .collect();
                let total: f64 = excess.iter().map(|e| e.1).sum();
                let f = if total > want { want / total } else { 1.0 };
                excess.into_iter().map(|(d, e)| (d, f * e)).collect()
            } else {
                Vec::new()
            };
            if gives.iter().map(|g| g.1).sum::<f64>() <= 0.0 {
                // Outside the kept triangles: a quarter of each end's mass.
                gives = [new_index[i], new_index[j]]
                    .iter()
                    .map(|&d| (d, 0.25 * mass[d]))
                    .collect();
            }
            let total: f64 = gives.iter().map(|g| g.1).sum();
            if !(total > 0.0 && total.is_finite()) {
                self.mesh_next = mesh;
                return Err(Error::invalid(format!(
                    "adaptation: the node inserted between nodes {i} and {j} would get no mass"
                )));
            }
            let mut s = Vec::new();
            for &(d, g) in &gives {
                let frac = g / mass[d];
                mass[d] -= g;
                initial_area[k] += frac * initial_area[d];
                initial_area[d] -= frac * initial_area[d];
                s.extend(src[d].iter().map(|&(o, w)| (o, w * g / total)));
            }
            mass[k] = total;
            src[k] = s;
        }
        // Every other field: the mass-weighted mean of the sources (for a
        // kept node: its own value). A new node's donors keep their
        // velocities and share its prescribed ones, so Σ m v is the old one
        // but for round-off.
        let u: Vec<[f64; 2]> = src.iter().map(|s| mean(&self.u, s)).collect();
        let v: Vec<[f64; 2]> = src.iter().map(|s| mean(&self.v, s)).collect();
        let a: Vec<[f64; 2]> = src.iter().map(|s| mean(&self.a, s)).collect();
        let mut x0: Vec<[f64; 2]> = src.iter().map(|s| mean(&self.x0, s)).collect();
        for k in kept..m {
            // A new node's displacement is its sources' mean; its initial
            // position follows from it.
            x0[k] = [x[k][0] - u[k][0], x[k][1] - u[k][1]];
        }
        let first = |k: usize| src[k][0].0;
        let prescribed: Vec<[bool; 2]> = (0..m).map(|k| self.prescribed[first(k)]).collect();
        let prescribed_v: Vec<[f64; 2]> = (0..m).map(|k| self.prescribed_v[first(k)]).collect();
        let f_ext: Vec<[f64; 2]> = (0..m)
            .map(|k| match origins[k] {
                NodeOrigin::Kept(j) => self.f_ext[j],
                NodeOrigin::Merged(i, j) => [
                    self.f_ext[i][0] + self.f_ext[j][0],
                    self.f_ext[i][1] + self.f_ext[j][1],
                ],
                NodeOrigin::Inserted(..) => [0.0; 2],
            })
            .collect();
        // Material points: per group, the new nodes in order.
        let mut groups = self.groups.clone();
        let mut node_group = vec![(NONE, NONE); m];
        for (gi, g) in groups.iter_mut().enumerate() {
            let mut nodes = Vec::new();
            let mut sources = Vec::new();
            for (k, s) in src.iter().enumerate() {
                if self.node_group[s[0].0].0 as usize != gi {
                    continue;
                }
                node_group[k] = (gi as u32, nodes.len() as u32);
                nodes.push(k);
                sources.push(
                    s.iter()
                        .map(|&(j, w)| (self.node_group[j].1 as usize, w))
                        .collect::<Vec<_>>(),
                );
            }
            g.remap_points(nodes, &sources);
        }
        let stab_weight: Vec<f64> = if self.stab_weight.is_empty() {
            Vec::new()
        } else {
            src.iter()
                .map(|s| {
                    s.iter()
                        .map(|&(j, _)| self.stab_weight[j])
                        .fold(1.0, f64::min)
                })
                .collect()
        };
        // Commit.
        self.insertions += splits.len() as u64;
        self.removals += merges.len() as u64;
        let contact_from: Vec<Option<usize>> = origins
            .iter()
            .map(|o| match *o {
                // A merged node: the heavier of the two, which kept its index.
                NodeOrigin::Kept(j) | NodeOrigin::Merged(j, _) => Some(j),
                NodeOrigin::Inserted(..) => None,
            })
            .collect();
        self.rigid_bodies.remap_nodes(&contact_from);
        self.x = x;
        self.x0 = x0;
        self.u = u;
        self.v = v;
        self.a = a;
        self.mass = mass;
        self.initial_area = initial_area;
        self.prescribed = prescribed;
        self.prescribed_v = prescribed_v;
        self.f_ext = f_ext;
        self.groups = groups;
        self.node_group = node_group;
        self.mesh = mesh;
        self.mesh_next = self.mesh.clone();
        self.node_origins = origins;
        if self.stabilisation.enabled() {
            // The stabilisation forgets, as after a mesh optimisation: its
            // reference is the new mesh.
            self.stab_weight = stab_weight;
            self.x_ref.clone_from(&self.x);
            self.stab_reference_kept = false;
            self.stab_steady_steps = 0;
        }
        self.scratch = Default::default();
        self.size_scratch();
        self.dt = self.cfl_dt(&self.mesh);
        Ok(())
    }
}
