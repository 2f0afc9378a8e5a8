//! Non-affine stabilisation of the nodal integration.
//!
//! Node-based smoothing averages the constant strains of the triangles
//! around a node, so a displacement pattern whose triangle strains alternate
//! around the node has almost no smoothed strain and almost no energy: the
//! spurious low-energy modes behind the temporal instability and the
//! softness of NS-FEM (Zhang & Liu 2010; Puso & Solberg 2006). This module
//! adds the energy that plain nodal integration misses, in the spirit of
//! Puso & Solberg's stabilised nodal integration, written so that it needs
//! no state outside the nodes and nothing is interpolated at remeshing.
//!
//! # Formulation
//! Every node keeps a reference position `X_j` (the stabilisation's
//! memory of where it was). For a kept triangle `k` of the current mesh,
//! with vertices `a`, its deformation gradient from the reference to the
//! current positions is exact for a linear triangle,
//!
//! ```text
//!   F_k = Σ_a x_a ⊗ G_ka,   G_ka = ∇_X N_a (from the reference triangle, area a_k)
//! ```
//!
//! and the node's smoothed gradient is the reference-area average over its
//! patch, `F̄_j = Σ_k a_k F_k / Σ_k a_k`. The stabilisation energy penalises
//! the part of the motion that is not affine over each patch:
//!
//! ```text
//!   E_s = Σ_j Σ_{k ∋ j} ½ α M_j (a_k / 3) |F_k − F̄_j|²      (Frobenius norm)
//! ```
//!
//! with `M_j` the shear modulus `μ = E/(2(1+ν))` of node `j`'s material
//! (from its `YoungModulus` and `PoissonRatio`; a behaviour without them:
//! `ρc²/3`, the shear modulus of a solid with ν = 1/4 and the same P-wave
//! speed) and `α` the stabilisation parameter. The shear modulus, not the
//! P-wave modulus: a nearly incompressible soil (ν = 0.49) has ρc² = 51 μ,
//! and a term scaled by it would lock. `Σ_k a_k (F_k − F̄_j) = 0` makes the
//! derivative of `F̄_j` drop out, so the nodal forces are
//!
//! ```text
//!   f_a = − Σ_{k ∋ a} Q_k G_ka,   Q_k = α (a_k / 3) Σ_{j ∈ k} M_j (F_k − F̄_j)
//! ```
//!
//! (linear in the positions for a fixed topology and reference: the
//! velocity-Verlet step conserves this energy as it does the elastic one).
//! Properties:
//! - an affine motion (any uniform stretch, shear, rotation, translation)
//!   gives `F_k = F̄_j` everywhere: no force, so the patch test is untouched;
//! - `|Q F|` = `|F|` for a rotation `Q`: a rigid rotation of a deformed body
//!   does not change `E_s` (objective), unlike a small-strain measure;
//! - the material's stresses and internal variables are not touched: the
//!   term acts beside any behaviour and keeps them at the nodes.
//!
//! # Plastic flow and memory (large deformation)
//! A plastic flow is non-affine too, and a stabilisation that remembered the
//! initial configuration for ever would resist it as an elastic spring
//! (the anchor's Nc rose from 4.8 to 10.9 so). So the stabilisation's
//! stiffness follows the material's own, with `κ_j`, the ratio of the work
//! node `j`'s deviatoric stress increment did over its deviatoric strain
//! increment to the work of an elastic increment (`Δs:Δe / 2μ Δe:Δe`,
//! clamped to [0, 1]): 1 while the node deforms elastically, 0 in
//! perfectly plastic flow or softening. Any behaviour gives this ratio,
//! MFront's included, without knowing its internals (deviatoric, because
//! the volumetric part of a nearly incompressible soil stays elastic in
//! plastic flow and would hide it). Two uses:
//! - the node's reference follows the part `1 − κ_j` of its motion,
//!   `X_j ← X_j + (1 − κ_j) Δx_j`: a flow builds no stabilisation energy;
//! - the node's weight `w_j` (its modulus is `w_j μ_j`) is the least `κ_j`
//!   it has seen: a node that has flowed plastically is no longer
//!   stabilised. The weight only falls: a rise would create energy out of
//!   the reference mismatch a flow leaves behind (without the weight, the
//!   mismatch around the slope's flowing mass ejected nodes: runout 72 m
//!   against 25 m).
//!
//! Then the reference relaxes towards the current positions,
//! `X ← X + (1 − e^(−Δt/τ)) (x − X)`, with the memory time `τ`: motion faster
//! than `τ` (oscillations of the spurious modes, waves) meets the full
//! stabilisation, a flow slower than `τ` is forgotten (the energy relaxed is
//! dissipated). `τ = ∞` (the default) keeps the reference: a purely elastic
//! stabilisation. Relaxing towards an affine image of an affine reference
//! keeps it affine, so the patch test holds at any `τ`. A triangle whose
//! reference area is below [`MIN_REFERENCE_AREA_RATIO`] of its current area,
//! or inverted, or with an edge the alpha filter would not keep (its nodes
//! were not neighbours in the reference: they met in a flow) takes no part,
//! and a node that belongs to no kept triangle (flying free) takes its
//! reference with it. The mesh optimisation resets the reference to the
//! optimised positions.
//!
//! # Remeshing
//! The energy `E_s` depends on the triangulation: when an edge flips, the
//! two new triangles split the same quad differently and `E_s` jumps. In an
//! elastic body that keeps its topology (the bar, the cantilever) or
//! changes it a little (the dropped block, the rolling cylinder) this does
//! not matter, and where the mesh changes at every step the material
//! flows and its weight is 0. Measured on the paper's benchmarks, the
//! stabilised figures are the plain ones (README), at a higher cost.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::mesh::{Mesh, PAR_MIN};

/// Default stabilisation parameter α of [`StabilisationOptions::alpha`]
/// when stabilisation is asked for without a value: the value that brings
/// the cantilever of `tests/stabilisation.rs` (11 nodes through the depth)
/// within 1 % of its converged deflection and period (0.3: +0.5 %, 0.9:
/// −2.0 %), and with which the dropped soft block makes no energy.
pub const DEFAULT_ALPHA: f64 = 0.6;

/// A triangle whose reference area is below this fraction of its current
/// area (or not positive) is left out of the stabilisation.
pub const MIN_REFERENCE_AREA_RATIO: f64 = 0.01;

/// Settings of the stabilisation (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StabilisationOptions {
    /// Stabilisation parameter α (dimensionless, a fraction of the shear
    /// modulus); 0: plain NSPFEM, as in the paper.
    pub alpha: f64,
    /// Memory time τ of the reference configuration, s (`f64::INFINITY`:
    /// the reference is kept).
    pub memory: f64,
}

impl Default for StabilisationOptions {
    fn default() -> Self {
        StabilisationOptions {
            alpha: 0.0,
            memory: f64::INFINITY,
        }
    }
}

impl StabilisationOptions {
    /// Plain NSPFEM (no stabilisation).
    pub fn plain() -> Self {
        Self::default()
    }

    /// Stabilised with parameter `alpha` and memory time `memory` (s).
    pub fn stabilised(alpha: f64, memory: f64) -> Self {
        StabilisationOptions { alpha, memory }
    }

    /// `true` when the stabilisation acts.
    pub fn enabled(&self) -> bool {
        self.alpha > 0.0
    }

    pub(crate) fn check(&self) -> Result<()> {
        if !(self.alpha.is_finite() && (0.0..=10.0).contains(&self.alpha)) {
            return Err(Error::invalid(format!(
                "stabilisation alpha must be in [0, 10] (0: plain NSPFEM), got {}",
                self.alpha
            )));
        }
        if self.memory.is_nan() || self.memory <= 0.0 {
            return Err(Error::invalid(format!(
                "stabilisation memory time must be positive (s; infinity: keep the reference), got {}",
                self.memory
            )));
        }
        Ok(())
    }

    /// Factor of the time step: the stabilisation adds at most `α μ` to a
    /// P-wave modulus of at least `2μ` (ν ≥ 0), so the stiffest modes'
    /// frequency grows by at most `√(1 + α/2)`.
    pub(crate) fn dt_factor(&self) -> f64 {
        1.0 / (1.0 + 0.5 * self.alpha).sqrt()
    }

    /// Fraction of the way the reference moves towards the current
    /// positions after a step of `dt`.
    pub(crate) fn relaxation(&self, dt: f64) -> f64 {
        if self.memory.is_infinite() {
            0.0
        } else {
            -(-dt / self.memory).exp_m1()
        }
    }
}

/// Per-triangle data of one evaluation: `F_k` (row-major 2×2) and the
/// reference area `a_k` (0: left out).
#[derive(Debug, Clone, Copy, Default)]
struct TriangleTerm {
    f: [f64; 4],
    a: f64,
}

/// The reference gradients `G_ka` of a triangle's vertices and its
/// reference area (0: left out), which depend on the reference positions
/// and the triangle only.
#[derive(Debug, Clone, Copy, Default)]
struct ReferenceTerm {
    g: [[f64; 2]; 3],
    a: f64,
}

/// Scratch of the stabilisation (sized once, refilled every step).
#[derive(Debug, Clone, Default)]
pub(crate) struct Buffers {
    /// Reference terms of the triangles `cached`, valid while `clean`.
    reference: Vec<ReferenceTerm>,
    cached: Vec<[u32; 3]>,
    clean: bool,
    tri: Vec<TriangleTerm>,
    /// `F̄_j` per node.
    node_f: Vec<[f64; 4]>,
    /// `Q_k G_ka` of the three vertices of each triangle, and the
    /// triangle's part of the energy.
    tri_force: Vec<([[f64; 2]; 3], f64)>,
}

impl Buffers {
    /// The reference positions changed: the reference terms are computed
    /// again at the next evaluation.
    pub(crate) fn reference_moved(&mut self) {
        self.clean = false;
    }

    /// Reserves room for `n` nodes (and the at most `2n` triangles of
    /// their triangulation), so that the steps do not allocate.
    pub(crate) fn reserve(&mut self, n: usize) {
        self.node_f.resize(n, [0.0; 4]);
        let t = 2 * n + 8;
        self.tri.reserve(t.saturating_sub(self.tri.len()));
        self.reference
            .reserve(t.saturating_sub(self.reference.len()));
        self.cached.reserve(t.saturating_sub(self.cached.len()));
        self.tri_force
            .reserve(t.saturating_sub(self.tri_force.len()));
    }
}

/// Reference gradients `G_ka` of the vertices of `t` (from `x_ref`) and the
/// reference area, or `None` when the triangle takes no part.
#[inline]
fn reference_gradients(
    t: &[u32; 3],
    x_ref: &[[f64; 2]],
    max_edge2: f64,
) -> Option<([[f64; 2]; 3], f64)> {
    let p = |v: u32| x_ref[v as usize];
    let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
    let e1 = [b[0] - a[0], b[1] - a[1]];
    let e2 = [c[0] - a[0], c[1] - a[1]];
    let e3 = [c[0] - b[0], c[1] - b[1]];
    let det = e1[0] * e2[1] - e2[0] * e1[1];
    let ar = 0.5 * det;
    let longest = (e1[0] * e1[0] + e1[1] * e1[1])
        .max(e2[0] * e2[0] + e2[1] * e2[1])
        .max(e3[0] * e3[0] + e3[1] * e3[1]);
    if ar.is_nan() || ar <= 0.0 || longest > max_edge2 {
        return None;
    }
    // ∇N_b = (e2_y, −e2_x)/det, ∇N_c = (−e1_y, e1_x)/det.
    let inv = 1.0 / det;
    let gb = [e2[1] * inv, -e2[0] * inv];
    let gc = [-e1[1] * inv, e1[0] * inv];
    Some(([[-gb[0] - gc[0], -gb[1] - gc[1]], gb, gc], ar))
}

/// Runs `f(j, out_j)` for every element of `out`, in parallel for large
/// models.
fn for_each<T: Send>(out: &mut [T], par: bool, f: impl Fn(usize, &mut T) + Sync + Send) {
    if par {
        out.par_iter_mut().enumerate().for_each(|(j, o)| f(j, o));
    } else {
        for (j, o) in out.iter_mut().enumerate() {
            f(j, o);
        }
    }
}

/// Adds the stabilisation forces of the mesh `mesh` at positions `x`, with
/// reference positions `x_ref` and nodal moduli `modulus` (Pa), to `f`
/// which holds the internal forces `f_int` (the gradient of the energy:
/// `f_int,a += Σ_k Q_k G_ka`). Returns the stabilisation energy, J per
/// metre.
pub(crate) fn add_forces(
    alpha: f64,
    mesh: &Mesh,
    x: &[[f64; 2]],
    x_ref: &[[f64; 2]],
    modulus: &[f64],
    buf: &mut Buffers,
    f: &mut [[f64; 2]],
) -> f64 {
    let tris = mesh.triangles();
    let areas = mesh.triangle_areas();
    // A reference triangle the alpha filter would not keep (an edge
    // longer than the diameter of its largest circumcircle).
    let max_edge2 = (2.0 * mesh.alpha() * mesh.spacing()).powi(2);
    let par = x.len() >= PAR_MIN;
    // 0: reference terms, again only when the triangles or the reference
    // positions changed since the last evaluation.
    if !(buf.clean && buf.cached[..] == tris[..]) {
        buf.reference.resize(tris.len(), ReferenceTerm::default());
        for_each(&mut buf.reference, par, |k, r| {
            *r = match reference_gradients(&tris[k], x_ref, max_edge2) {
                Some((g, a)) => ReferenceTerm { g, a },
                None => ReferenceTerm::default(),
            };
        });
        buf.cached.clear();
        buf.cached.extend_from_slice(tris);
        buf.clean = true;
    }
    let reference = &buf.reference;
    buf.tri.resize(tris.len(), TriangleTerm::default());
    // 1: F_k per triangle.
    for_each(&mut buf.tri, par, |k, term| {
        let (t, r) = (&tris[k], &reference[k]);
        *term = if r.a > MIN_REFERENCE_AREA_RATIO * areas[k] {
            let mut fk = [0.0; 4];
            for (v, gv) in t.iter().zip(&r.g) {
                let xv = x[*v as usize];
                fk[0] += xv[0] * gv[0];
                fk[1] += xv[0] * gv[1];
                fk[2] += xv[1] * gv[0];
                fk[3] += xv[1] * gv[1];
            }
            TriangleTerm { f: fk, a: r.a }
        } else {
            TriangleTerm::default()
        };
    });
    // 2: F̄_j per node.
    let terms = &buf.tri;
    for_each(&mut buf.node_f, par, |j, fj| {
        let (mut s, mut w) = ([0.0; 4], 0.0);
        for &k in mesh.triangles_of(j) {
            let t = &terms[k as usize];
            for (si, fi) in s.iter_mut().zip(&t.f) {
                *si += t.a * fi;
            }
            w += t.a;
        }
        *fj = if w > 0.0 { s.map(|v| v / w) } else { [0.0; 4] };
    });
    // 3: per triangle, Q_k = α (a_k/3) Σ_{v∈k} μ_v (F_k − F̄_v), its forces
    // Q_k G_kv on the three vertices and its part of the energy,
    // Σ_{v∈k} ½ α μ_v (a_k/3) |F_k − F̄_v|².
    let node_f = &buf.node_f;
    buf.tri_force.resize(tris.len(), ([[0.0; 2]; 3], 0.0));
    for_each(&mut buf.tri_force, par, |k, (out, energy)| {
        let t = &terms[k];
        if t.a == 0.0 {
            *out = [[0.0; 2]; 3];
            *energy = 0.0;
            return;
        }
        let tri = &tris[k];
        let g = &reference[k].g;
        let (mut q, mut e) = ([0.0; 4], 0.0);
        for &v in tri {
            let (fv, mv) = (&node_f[v as usize], modulus[v as usize]);
            let mut d2 = 0.0;
            for c in 0..4 {
                let d = t.f[c] - fv[c];
                q[c] += mv * d;
                d2 += d * d;
            }
            e += mv * d2;
        }
        let w = alpha * t.a / 3.0;
        *energy = 0.5 * w * e;
        for (o, gv) in out.iter_mut().zip(g) {
            // f_int gains Q_k G_kv (the stabilisation force is −Q_k G_kv).
            *o = [
                w * (q[0] * gv[0] + q[1] * gv[1]),
                w * (q[2] * gv[0] + q[3] * gv[1]),
            ];
        }
    });
    // 4: nodal forces, gathered per node (deterministic).
    let tri_force = &buf.tri_force;
    for_each(f, par, |j, fj| {
        for &k in mesh.triangles_of(j) {
            let tri = &tris[k as usize];
            let local = usize::from(tri[1] as usize == j) + 2 * usize::from(tri[2] as usize == j);
            let c = tri_force[k as usize].0[local];
            fj[0] += c[0];
            fj[1] += c[1];
        }
    });
    buf.tri_force.iter().map(|t| t.1).sum()
}

impl super::Model {
    /// After an accepted step (before the groups commit): every node's
    /// reference follows the plastic part of its motion, and then relaxes
    /// with the memory time (see the module documentation).
    pub(crate) fn update_stabilisation_reference(&mut self, dt: f64) {
        let s = &mut self.scratch;
        for g in &self.groups {
            for (i, &j) in g.nodes().iter().enumerate() {
                // A node that belongs to no kept triangle (flying free)
                // takes its reference with it (and keeps its weight).
                let isolated = self.mesh.is_isolated(j);
                let k = if isolated {
                    0.0
                } else {
                    secant_ratio(g.stress(i), g.stress1(i), s.deps[j], s.shear[j])
                };
                // (An elastic increment gives 1 to round-off.)
                if k < 1.0 - 1e-9 {
                    let (old, new) = (s.x[j], self.x[j]);
                    for d in 0..2 {
                        self.x_ref[j][d] += (1.0 - k) * (new[d] - old[d]);
                    }
                    s.stabilisation.reference_moved();
                }
                // The weight only falls (a rise would create energy).
                if k < self.stab_weight[j] && !isolated {
                    self.stab_weight[j] = k;
                    s.modulus[j] = s.shear[j] * k;
                }
            }
        }
        let beta = self.stabilisation.relaxation(dt);
        if beta > 0.0 {
            relax(&mut self.x_ref, &self.x, beta);
            self.scratch.stabilisation.reference_moved();
        }
    }
}

/// The ratio of the work the deviatoric part of the behaviour's stress
/// increment did over the deviatoric strain increment to the work of an
/// elastic one (shear modulus `mu`), clamped to [0, 1]: 1 while the node
/// deforms elastically, 0 in perfectly plastic flow or softening.
/// Deviatoric, because the stabilisation is a shear stiffness: the
/// volumetric part of a nearly incompressible soil stays elastic in
/// plastic flow and would hide it. `s0`, `s1` are the stresses before and
/// after (MFront convention, plane strain), `de` the strain increment
/// `[Δε_xx, Δε_yy, Δγ_xy]` (`Δε_zz = 0`).
pub(crate) fn secant_ratio(s0: &[f64], s1: &[f64], de: [f64; 3], mu: f64) -> f64 {
    let ds = [s1[0] - s0[0], s1[1] - s0[1], s1[2] - s0[2]];
    let dsxy = (s1[3] - s0[3]) / std::f64::consts::SQRT_2;
    let p = (ds[0] + ds[1] + ds[2]) / 3.0;
    let t = (de[0] + de[1]) / 3.0;
    let e = [de[0] - t, de[1] - t, -t];
    let exy = 0.5 * de[2];
    let actual = (ds[0] - p) * e[0] + (ds[1] - p) * e[1] + (ds[2] - p) * e[2] + 2.0 * dsxy * exy;
    let elastic = 2.0 * mu * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + 2.0 * exy * exy);
    if elastic.is_nan() || elastic <= 0.0 || !actual.is_finite() {
        return 1.0;
    }
    (actual / elastic).clamp(0.0, 1.0)
}

/// Moves the reference `x_ref` the fraction `beta` of the way towards `x`.
pub(crate) fn relax(x_ref: &mut [[f64; 2]], x: &[[f64; 2]], beta: f64) {
    if beta == 0.0 {
        return;
    }
    for (r, p) in x_ref.iter_mut().zip(x) {
        r[0] += beta * (p[0] - r[0]);
        r[1] += beta * (p[1] - r[1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A jittered grid of `n × n` nodes at spacing `h`.
    fn cloud(n: usize, h: f64) -> Vec<[f64; 2]> {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut x = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let inner = i > 0 && j > 0 && i + 1 < n && j + 1 < n;
                let d = if inner { 0.3 * h } else { 0.0 };
                x.push([i as f64 * h + d * r(), j as f64 * h + d * r()]);
            }
        }
        x
    }

    fn energy_and_forces(mesh: &Mesh, x: &[[f64; 2]], x_ref: &[[f64; 2]]) -> (f64, Vec<[f64; 2]>) {
        let mut f = vec![[0.0; 2]; x.len()];
        let mut buf = Buffers::default();
        buf.reserve(x.len());
        let mu = vec![1.0e6; x.len()];
        let e = add_forces(0.5, mesh, x, x_ref, &mu, &mut buf, &mut f);
        (e, f)
    }

    #[test]
    fn affine_motion_has_no_energy_and_no_force() {
        let h = 0.1;
        let x_ref = cloud(12, h);
        // Rotation by 1 rad, stretch 1.3 / 0.8, shear 0.2, translation.
        let (c, s) = (1.0f64.cos(), 1.0f64.sin());
        let a = [[1.3 * c, -0.8 * s + 0.2], [1.3 * s, 0.8 * c]];
        let x: Vec<[f64; 2]> = x_ref
            .iter()
            .map(|p| {
                [
                    a[0][0] * p[0] + a[0][1] * p[1] + 3.0,
                    a[1][0] * p[0] + a[1][1] * p[1] - 2.0,
                ]
            })
            .collect();
        let mesh = Mesh::build(&x, 1.3 * h, 1.5).unwrap();
        let (e, f) = energy_and_forces(&mesh, &x, &x_ref);
        // Scale of a force: α μ h (N/m).
        let scale = 0.5 * 1.0e6 * h;
        let fmax = f
            .iter()
            .map(|v| v[0].abs().max(v[1].abs()))
            .fold(0.0, f64::max);
        assert!(fmax <= 1e-12 * scale, "affine motion: force {fmax} N/m");
        assert!(e.abs() <= 1e-20 * 1.0e6, "affine motion: energy {e} J/m");
    }

    #[test]
    fn forces_are_the_gradient_of_the_energy() {
        let h = 0.1;
        let x_ref = cloud(8, h);
        let mut s: u64 = 99;
        let mut r = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let x: Vec<[f64; 2]> = x_ref
            .iter()
            .map(|p| [p[0] + 0.05 * h * r(), p[1] + 0.05 * h * r()])
            .collect();
        let mesh = Mesh::build(&x, 1.3 * h, 1.5).unwrap();
        let (e, f) = energy_and_forces(&mesh, &x, &x_ref);
        assert!(e > 0.0, "a non-affine motion stores energy");
        // Central differences on the same mesh (topology fixed).
        let d = 1e-7 * h;
        let mut worst: f64 = 0.0;
        let fscale = f
            .iter()
            .map(|v| v[0].abs().max(v[1].abs()))
            .fold(0.0, f64::max);
        for j in [0, 9, 18, 27, 36, 63] {
            for c in 0..2 {
                let mut xp = x.clone();
                xp[j][c] += d;
                let mut xm = x.clone();
                xm[j][c] -= d;
                let de = (energy_and_forces(&mesh, &xp, &x_ref).0
                    - energy_and_forces(&mesh, &xm, &x_ref).0)
                    / (2.0 * d);
                worst = worst.max((de - f[j][c]).abs());
            }
        }
        assert!(
            worst <= 1e-5 * fscale,
            "force vs dE/dx: {worst} of {fscale}"
        );
    }

    #[test]
    fn secant_ratio_is_one_for_elastic_and_zero_for_flow() {
        let (mu, lambda) = (1.0e6, 2.0e6);
        let de = [1e-4, -3e-5, 2e-5];
        // Elastic increment: Δσ = λ tr I + 2μ Δε (MFront: √2 σ_xy).
        let tr = de[0] + de[1];
        let ds = [
            lambda * tr + 2.0 * mu * de[0],
            lambda * tr + 2.0 * mu * de[1],
            lambda * tr,
            std::f64::consts::SQRT_2 * mu * de[2],
        ];
        let s0 = [10.0, 20.0, 30.0, 40.0];
        let s1: Vec<f64> = s0.iter().zip(&ds).map(|(a, b)| a + b).collect();
        let k = secant_ratio(&s0, &s1, de, mu);
        assert!((k - 1.0).abs() < 1e-12, "elastic: {k}");
        assert_eq!(secant_ratio(&s0, &s0, de, mu), 0.0);
        // A purely volumetric stress increment with a deviatoric strain
        // increment (plastic flow of a nearly incompressible soil): 0.
        let sv: Vec<f64> = s0
            .iter()
            .enumerate()
            .map(|(c, a)| if c < 3 { a + 5e3 } else { *a })
            .collect();
        assert!(secant_ratio(&s0, &sv, de, mu).abs() < 1e-12);
    }
}
