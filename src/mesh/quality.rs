//! Mesh-quality figures, reported per output.

/// Quality of the kept triangles.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeshQuality {
    /// Smallest altitude, m.
    pub min_altitude: f64,
    /// Smallest interior angle, degrees.
    pub min_angle_deg: f64,
    /// Fraction of triangles with an angle below 15°.
    pub fraction_below_15deg: f64,
}

impl MeshQuality {
    pub(crate) fn of(x: &[[f64; 2]], tris: &[[u32; 3]], h_min: f64) -> MeshQuality {
        let mut min_angle = f64::INFINITY;
        let mut below = 0usize;
        let limit = 15f64.to_radians();
        for t in tris {
            let p = [x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]];
            let mut tmin = f64::INFINITY;
            for a in 0..3 {
                let (o, b, c) = (p[a], p[(a + 1) % 3], p[(a + 2) % 3]);
                let u = [b[0] - o[0], b[1] - o[1]];
                let v = [c[0] - o[0], c[1] - o[1]];
                let cross = u[0] * v[1] - u[1] * v[0];
                let dot = u[0] * v[0] + u[1] * v[1];
                tmin = tmin.min(cross.abs().atan2(dot));
            }
            if tmin < limit {
                below += 1;
            }
            min_angle = min_angle.min(tmin);
        }
        MeshQuality {
            min_altitude: h_min,
            min_angle_deg: min_angle.to_degrees(),
            fraction_below_15deg: if tris.is_empty() {
                0.0
            } else {
                below as f64 / tris.len() as f64
            },
        }
    }
}
