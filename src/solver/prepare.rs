//! Preparing a model for its steps: checks, the scratch buffers, the
//! initial accelerations and time step, and undoing a preparation that a
//! failed call made.

use crate::error::{Error, Result};

use super::*;

impl Model {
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
    pub(super) fn shear_modulus_of(&self, j: usize) -> f64 {
        let (g, i) = self.node_group[j];
        let g = &self.groups[g as usize];
        g.shear_modulus(i as usize).unwrap_or_else(|| {
            let c = g.wave_speed().0;
            g.density(i as usize) * c * c / 3.0
        })
    }

    /// Sizes the scratch buffers of a step for the model's nodes.
    pub(super) fn size_scratch(&mut self) {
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
}
