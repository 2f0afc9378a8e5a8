//! Time histories: `history.csv` (header row, first column `t`) and PNG plots
//! of each column against time.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
#[cfg(feature = "cli")]
use std::sync::OnceLock;

#[cfg(feature = "cli")]
use plotters::prelude::*;

use crate::error::{Error, Result};

/// A table of values over time.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct History {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl History {
    /// A history with these columns after `t`.
    pub fn new(columns: Vec<String>) -> History {
        History {
            columns,
            rows: Vec::new(),
        }
    }

    /// Column names (without `t`).
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Appends a row `t, values…`.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        debug_assert_eq!(values.len(), self.columns.len());
        let mut r = Vec::with_capacity(values.len() + 1);
        r.push(t);
        r.extend_from_slice(values);
        self.rows.push(r);
    }

    /// Rows, each `t` then the columns.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Values of column `name` as `(t, value)` pairs.
    pub fn series(&self, name: &str) -> Option<Vec<(f64, f64)>> {
        let c = self.columns.iter().position(|n| n == name)? + 1;
        Some(self.rows.iter().map(|r| (r[0], r[c])).collect())
    }

    /// Writes `path` as CSV.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let mut s = String::from("t");
        for c in &self.columns {
            s.push(',');
            s.push_str(c);
        }
        s.push('\n');
        for r in &self.rows {
            for (i, v) in r.iter().enumerate() {
                if i > 0 {
                    s.push(',');
                }
                let _ = write!(s, "{v:.12e}");
            }
            s.push('\n');
        }
        std::fs::write(path, s).map_err(|e| Error::io(path, e))
    }

    /// Reads a CSV written by [`History::write_csv`].
    pub fn read_csv(path: &Path) -> Result<History> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut lines = text.lines();
        let header = lines.next().ok_or_else(|| Error::Output {
            path: path.into(),
            what: "empty CSV".into(),
        })?;
        let columns: Vec<String> = header.split(',').skip(1).map(str::to_string).collect();
        let mut rows = Vec::new();
        for (k, l) in lines.enumerate() {
            let r: std::result::Result<Vec<f64>, _> = l.split(',').map(str::parse).collect();
            rows.push(r.map_err(|e| Error::Output {
                path: path.into(),
                what: format!("line {}: {e}", k + 2),
            })?);
        }
        Ok(History { columns, rows })
    }
}

/// Font files tried for plot text (Debian's fonts-dejavu-core first).
#[cfg(feature = "cli")]
const FONT_FILES: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

/// Registers a system font for plotters once; `false` when none is found.
#[cfg(feature = "cli")]
pub fn font_available() -> bool {
    static OK: OnceLock<bool> = OnceLock::new();
    *OK.get_or_init(|| {
        for f in FONT_FILES {
            if let Ok(bytes) = std::fs::read(f) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

/// A published value on a plot.
#[derive(Debug, Clone, PartialEq)]
pub enum Mark {
    /// Marked points `(x, y)`, with a legend label.
    Points(String, Vec<(f64, f64)>),
    /// A level `y` (dashed horizontal line), with a legend label.
    Level(String, f64),
}

/// Plots `y` against `x` into a PNG at `path`, with published values `marks`.
#[cfg(feature = "cli")]
pub fn plot_xy(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
    marks: &[Mark],
) -> Result<()> {
    if !font_available() {
        return Err(Error::Output {
            path: path.into(),
            what: format!(
                "no font for plot text; install fonts-dejavu-core (looked for {})",
                FONT_FILES.join(", ")
            ),
        });
    }
    let err = |e: String| Error::Output {
        path: path.into(),
        what: e,
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, s) in series {
        for &(x, y) in s.iter() {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    for m in marks {
        match m {
            Mark::Points(_, p) => {
                for &(x, y) in p {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
            Mark::Level(_, y) => {
                y0 = y0.min(*y);
                y1 = y1.max(*y);
            }
        }
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 == x0 {
        x1 = x0 + 1.0;
    }
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        0.5 * y0.abs().max(1e-12)
    };
    let root = BitMapBackend::new(path, (960, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    for (k, (name, s)) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(s.iter().copied(), color.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    for (k, m) in marks.iter().enumerate() {
        let color = Palette99::pick(series.len() + k).to_rgba();
        match m {
            Mark::Points(label, p) => {
                chart
                    .draw_series(
                        p.iter()
                            .map(|&(x, y)| Cross::new((x, y), 8, color.stroke_width(3))),
                    )
                    .map_err(|e| err(e.to_string()))?
                    .label(label.as_str())
                    .legend(move |(x, y)| Cross::new((x + 10, y), 6, color.stroke_width(3)));
            }
            Mark::Level(label, level) => {
                // Dashes of 1/60 of the x range.
                let d = (x1 - x0) / 60.0;
                let dashes = (0..30).map(|i| {
                    let a = x0 + 2.0 * i as f64 * d;
                    PathElement::new(
                        vec![(a, *level), ((a + d).min(x1), *level)],
                        color.stroke_width(2),
                    )
                });
                chart
                    .draw_series(dashes)
                    .map_err(|e| err(e.to_string()))?
                    .label(format!("{label}: {level}"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
        }
    }
    if series.len() + marks.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Writes one PNG per history column (against `t`) into `dir`, as
/// `plot_<column>.png`; reference columns named `<c>_ref` are drawn with
/// their column (as "analytic"), and `marks(column)` gives the published
/// values to draw. Returns the files written.
#[cfg(feature = "cli")]
pub fn plot_history(
    h: &History,
    dir: &Path,
    units: &dyn Fn(&str) -> String,
    marks: &dyn Fn(&str) -> Vec<Mark>,
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for c in h.columns() {
        if c.ends_with("_ref") {
            continue;
        }
        let s = h.series(c).unwrap_or_default();
        let r = h.series(&format!("{c}_ref"));
        let path = dir.join(format!("plot_{c}.png"));
        let mut series: Vec<(&str, &[(f64, f64)])> = vec![("nspfem", &s)];
        if let Some(r) = &r {
            series.push(("analytic", r));
        }
        plot_xy(
            &path,
            c,
            "t (s)",
            &format!("{c} {}", units(c)),
            &series,
            &marks(c),
        )?;
        out.push(path);
    }
    Ok(out)
}

/// What a build without the `cli` feature says instead of a plot.
#[cfg(not(feature = "cli"))]
pub(crate) fn no_plots(path: &Path) -> Error {
    Error::Output {
        path: path.into(),
        what: "this nspfem was built without its `cli` feature (cargo's default), which draws \
               the PNG plots"
            .into(),
    }
}

/// Without the `cli` feature: no plot (an error saying so).
#[cfg(not(feature = "cli"))]
pub fn plot_xy(
    path: &Path,
    _title: &str,
    _x_label: &str,
    _y_label: &str,
    _series: &[(&str, &[(f64, f64)])],
    _marks: &[Mark],
) -> Result<()> {
    Err(no_plots(path))
}

/// Without the `cli` feature: no plots (an error saying so).
#[cfg(not(feature = "cli"))]
pub fn plot_history(
    _h: &History,
    dir: &Path,
    _units: &dyn Fn(&str) -> String,
    _marks: &dyn Fn(&str) -> Vec<Mark>,
) -> Result<Vec<PathBuf>> {
    Err(no_plots(dir))
}
