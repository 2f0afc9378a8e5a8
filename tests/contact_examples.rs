//! The rolling-cylinder example scenarios (`examples/rolling_slip.toml`,
//! `examples/rolling_stick.toml`) run through the scenario runner, against
//! the rigid-cylinder solution; and a short run of `examples/anchor.toml`.
//!
//! The examples start stress-free (the cylinder is dropped onto the incline
//! with its full weight at once), so the elastic cylinder bounces in its
//! ovalisation mode for the first few tenths of a second and slips while
//! unloaded. Measured centre-displacement errors: slip at most +1.1 % for
//! t ≥ 0.5 s (+0.07 % at 2 s); stick +8.0 % at 0.5 s, at most +5.3 % for
//! t ≥ 0.6 s, +1.0 % at 2 s. The stick example is therefore checked from
//! t = 0.7 s; `tests/contact_rolling.rs` checks the 5 % criterion from
//! t = 0.5 s after a settled start.

use std::path::Path;

use nspfem::io::{run_scenario, RunOptions, Scenario};

const G: f64 = 10.0;
const THETA: f64 = std::f64::consts::FRAC_PI_3;

fn run(file: &str) -> nspfem::io::RunResult {
    let s = Scenario::load(Path::new(file)).expect("scenario");
    let out = std::env::temp_dir().join(format!(
        "nspfem-test-{}",
        Path::new(file).file_stem().unwrap().to_string_lossy()
    ));
    run_scenario(
        &s,
        &out,
        &RunOptions {
            no_vtk: true,
            no_plots: true,
            ..Default::default()
        },
    )
    .expect("run")
}

fn worst_error(file: &str, from: f64, analytic: impl Fn(f64) -> f64) -> f64 {
    let r = run(file);
    let d = r.history.series("centre_disp").expect("centre_disp column");
    assert!(d.last().unwrap().0 >= 2.0 - 1e-9, "2 s simulated");
    let mut worst: f64 = 0.0;
    for &(t, x) in d.iter().filter(|p| p.0 >= from - 1e-9) {
        let e = (x - analytic(t)) / analytic(t);
        if e.abs() > worst.abs() {
            worst = e;
        }
    }
    eprintln!(
        "{file}: worst centre-displacement error for t >= {from} s: {:+.2} %",
        100.0 * worst
    );
    worst
}

#[test]
fn rolling_slip_example_matches_the_analytic_solution() {
    let mu = 0.3;
    let e = worst_error("examples/rolling_slip.toml", 0.5, |t| {
        0.5 * G * t * t * (THETA.sin() - mu * THETA.cos())
    });
    assert!(e.abs() <= 0.05, "error {:+.2} % > 5 %", 100.0 * e);
}

#[test]
fn rolling_stick_example_matches_the_analytic_solution() {
    let e = worst_error("examples/rolling_stick.toml", 0.7, |t| {
        G * t * t * THETA.sin() / 3.0
    });
    assert!(e.abs() <= 0.05, "error {:+.2} % > 5 %", 100.0 * e);
}

/// The anchor example for its first 0.6 s: its columns exist and the
/// resistance rises (the full 5 s run takes about a minute).
#[test]
fn anchor_example_starts_to_pull() {
    let s = Scenario::load(Path::new("examples/anchor.toml")).expect("scenario");
    let out = std::env::temp_dir().join("nspfem-test-anchor");
    let r = run_scenario(
        &s,
        &out,
        &RunOptions {
            no_vtk: true,
            no_plots: true,
            end_time: Some(0.6),
            ..Default::default()
        },
    )
    .expect("run");
    let d = r.history.series("anchor_disp").unwrap();
    let q = r.history.series("resistance").unwrap();
    let (t, d_end) = *d.last().unwrap();
    assert!((t - 0.6).abs() < 1e-9);
    assert!((d_end - 0.0115).abs() < 1e-9, "anchor_disp {d_end}");
    let q_end = q.last().unwrap().1;
    // Resistance in kPa, past 2.5 su by 0.0115 m (about 3 su).
    assert!(q_end > 25.0 && q_end < 58.0, "resistance {q_end} kPa");
    assert!(
        q.windows(2).take(4).all(|w| w[1].1 > w[0].1),
        "no rise: {q:?}"
    );
}
