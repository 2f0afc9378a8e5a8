//! How a rigid body moves: fixed, at a constant velocity, or by a velocity
//! table (translation only).

use crate::error::{Error, Result};

/// How a rigid body moves (translation only).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Motion {
    /// Does not move.
    Fixed,
    /// Constant velocity, m/s.
    Velocity([f64; 2]),
    /// Velocity (m/s) interpolated linearly in a table of `(t, [vx, vy])`
    /// with increasing times; constant before the first and after the last.
    Table(Vec<(f64, [f64; 2])>),
}

impl Motion {
    /// Velocity at time `t`, m/s.
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        match self {
            Motion::Fixed => [0.0; 2],
            Motion::Velocity(v) => *v,
            Motion::Table(tab) => {
                let (t0, v0) = tab[0];
                if t <= t0 {
                    return v0;
                }
                for w in tab.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t <= tb {
                        let s = (t - ta) / (tb - ta);
                        return [va[0] + s * (vb[0] - va[0]), va[1] + s * (vb[1] - va[1])];
                    }
                }
                tab[tab.len() - 1].1
            }
        }
    }

    /// Acceleration at time `t` (the slope of the table on the interval
    /// ending at `t`), m/s².
    pub fn acceleration(&self, t: f64) -> [f64; 2] {
        match self {
            Motion::Table(tab) => {
                for w in tab.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t > ta && t <= tb {
                        let d = tb - ta;
                        return [(vb[0] - va[0]) / d, (vb[1] - va[1]) / d];
                    }
                }
                [0.0; 2]
            }
            _ => [0.0; 2],
        }
    }

    /// Displacement from time 0 to time `t`, `∫₀ᵗ v`, m.
    pub fn displacement(&self, t: f64) -> [f64; 2] {
        match self {
            Motion::Fixed => [0.0; 2],
            Motion::Velocity(v) => [v[0] * t, v[1] * t],
            Motion::Table(_) => {
                // Integral of a piecewise-linear function: exact with the
                // trapezoidal rule on the breakpoints inside [0, t].
                let mut knots: Vec<f64> = vec![0.0, t];
                if let Motion::Table(tab) = self {
                    knots.extend(tab.iter().map(|p| p.0));
                }
                let (lo, hi) = (t.min(0.0), t.max(0.0));
                knots.retain(|&k| k >= lo && k <= hi);
                knots.sort_by(f64::total_cmp);
                let mut d = [0.0; 2];
                for w in knots.windows(2) {
                    let (va, vb) = (self.velocity(w[0]), self.velocity(w[1]));
                    let h = w[1] - w[0];
                    d[0] += 0.5 * h * (va[0] + vb[0]);
                    d[1] += 0.5 * h * (va[1] + vb[1]);
                }
                if t < 0.0 {
                    [-d[0], -d[1]]
                } else {
                    d
                }
            }
        }
    }

    pub(super) fn check(&self) -> Result<()> {
        let finite = |v: &[f64; 2]| v[0].is_finite() && v[1].is_finite();
        match self {
            Motion::Fixed => Ok(()),
            Motion::Velocity(v) if finite(v) => Ok(()),
            Motion::Velocity(v) => Err(Error::invalid(format!(
                "rigid body velocity {v:?} is not finite"
            ))),
            Motion::Table(tab) => {
                if tab.is_empty() {
                    return Err(Error::invalid("rigid body velocity table is empty"));
                }
                for (i, (t, v)) in tab.iter().enumerate() {
                    if !(t.is_finite() && finite(v)) {
                        return Err(Error::invalid(format!(
                            "rigid body velocity table row {i} ({t}, {v:?}) is not finite"
                        )));
                    }
                    if i > 0 && *t <= tab[i - 1].0 {
                        return Err(Error::invalid(format!(
                            "rigid body velocity table: times must increase, row {i} has t = {t} after {}",
                            tab[i - 1].0
                        )));
                    }
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_motion_integrates_exactly() {
        let m = Motion::Table(vec![
            (0.0, [0.0, 0.0]),
            (1.0, [0.0, 2.0]),
            (3.0, [0.0, 2.0]),
        ]);
        assert_eq!(m.velocity(0.5), [0.0, 1.0]);
        let d = m.displacement(2.0);
        assert!((d[1] - 3.0).abs() < 1e-12, "{d:?}");
        let d = m.displacement(5.0);
        assert!((d[1] - 9.0).abs() < 1e-12, "{d:?}");
        assert_eq!(m.acceleration(0.5), [0.0, 2.0]);
    }
}
