//! PNG snapshots of the deformed mesh coloured by a nodal field (e.g. the
//! equivalent plastic strain, as the paper's Fig. 7).

use std::path::Path;

#[cfg(feature = "cli")]
use plotters::prelude::*;

#[cfg(feature = "cli")]
use super::history::font_available;
#[cfg(feature = "cli")]
use crate::error::Error;
use crate::error::Result;
use crate::solver::Model;

/// Without the `cli` feature: no snapshot (an error saying so).
#[cfg(not(feature = "cli"))]
pub fn draw(
    _m: &Model,
    path: &Path,
    _name: &str,
    _field: fn(&Model, usize) -> f64,
    _range: Option<[f64; 2]>,
) -> Result<()> {
    Err(super::history::no_plots(path))
}

/// Draws the kept triangles of `m` at their current positions, each filled
/// with the colour of the mean of `field` over its three nodes (viridis, from
/// the field's minimum to its 98th percentile), into `path`.
#[cfg(feature = "cli")]
pub fn draw(
    m: &Model,
    path: &Path,
    name: &str,
    field: fn(&Model, usize) -> f64,
    range: Option<[f64; 2]>,
) -> Result<()> {
    if !font_available() {
        return Err(Error::Output {
            path: path.into(),
            what: "no font for the snapshot text; install fonts-dejavu-core".into(),
        });
    }
    let err = |e: String| Error::Output {
        path: path.into(),
        what: e,
    };
    let x = m.positions();
    let values: Vec<f64> = (0..m.n_nodes()).map(|j| field(m, j)).collect();
    // Colour range: the minimum to the 98th percentile, so that a few
    // extreme nodes (e.g. sheared against a fixed base) do not wash out the
    // shear bands; values above are drawn in the top colour.
    let mut sorted = values.clone();
    sorted.sort_by(f64::total_cmp);
    let (lo, mut hi, rule) = match range {
        Some([a, b]) => (a, b, "given range"),
        None => (
            sorted[0],
            sorted[((sorted.len() - 1) as f64 * 0.98) as usize],
            "98th percentile",
        ),
    };
    let vmax = sorted[sorted.len() - 1];
    if hi.is_nan() || hi <= lo {
        hi = lo + 1.0;
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in x {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let pad = 0.02 * (x1 - x0).max(y1 - y0);
    let (w, hgt) = (
        1400u32,
        ((1400.0 * (y1 - y0 + 2.0 * pad) / (x1 - x0 + 2.0 * pad)) as u32).clamp(200, 1400) + 80,
    );
    let root = BitMapBackend::new(path, (w, hgt)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let title = format!(
        "t = {:.3} s, {name}: {lo:.3} (dark) to {hi:.3} (yellow: {rule} and above; max {vmax:.3})",
        m.time()
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let map = ViridisRGB;
    chart
        .draw_series(m.mesh().triangles().iter().map(|t| {
            let v = t.iter().map(|&i| values[i as usize]).sum::<f64>() / 3.0;
            let c = map.get_color_normalized(v.clamp(lo, hi), lo, hi);
            let pts: Vec<(f64, f64)> = t
                .iter()
                .map(|&i| (x[i as usize][0], x[i as usize][1]))
                .collect();
            Polygon::new(pts, c.filled())
        }))
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
