//! `nspfem`: run NSPFEM scenarios and benchmarks from the command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod bench;

#[derive(Parser)]
#[command(
    name = "nspfem",
    version,
    about = "2D node-based smoothed particle FEM (NSPFEM) for large deformation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file and write result.pvd/.vtu, history.csv, plots and summary.json.
    Run {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Stop at this time (s) instead of the scenario's end time.
        #[arg(long)]
        end: Option<f64>,
        /// Do not write VTK files.
        #[arg(long)]
        no_vtk: bool,
        /// Do not write PNG plots.
        #[arg(long)]
        no_plots: bool,
        /// Hide the progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Time one step, split by phase, on an elastic block of each size.
    Bench {
        /// Node counts.
        #[arg(long, value_delimiter = ',', default_values_t = vec![10_000usize, 100_000, 1_000_000])]
        sizes: Vec<usize>,
        /// Timed steps per size (the median is reported).
        #[arg(long, default_value_t = 5)]
        steps: usize,
        /// Also write the table as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Run {
            scenario,
            out,
            end,
            no_vtk,
            no_plots,
            quiet,
        } => run(scenario, out, end, no_vtk, no_plots, quiet),
        Command::Bench { sizes, steps, json } => bench::bench(&sizes, steps, json.as_deref()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(
    scenario: PathBuf,
    out: PathBuf,
    end: Option<f64>,
    no_vtk: bool,
    no_plots: bool,
    quiet: bool,
) -> nspfem::Result<()> {
    let s = nspfem::io::Scenario::load(&scenario)?;
    let opts = nspfem::io::RunOptions {
        progress: !quiet,
        end_time: end,
        no_vtk,
        no_plots,
    };
    eprintln!(
        "nspfem: {} ({})",
        scenario.display(),
        if s.title.is_empty() {
            "untitled"
        } else {
            &s.title
        }
    );
    let r = nspfem::io::run_scenario(&s, &out, &opts)?;
    let sm = &r.summary;
    println!(
        "finished: {} nodes, {} steps to t = {:.4} s in {:.2} s wall",
        sm["nodes"],
        sm["steps"],
        sm["final_time"].as_f64().unwrap_or(0.0),
        sm["wall_seconds"].as_f64().unwrap_or(0.0)
    );
    println!(
        "wave speed {:.4e} m/s ({}), dt0 = {:.4e} s",
        sm["wave_speed"].as_f64().unwrap_or(0.0),
        sm["wave_speed_source"].as_str().unwrap_or(""),
        sm["dt_initial"].as_f64().unwrap_or(0.0)
    );
    if let Some(f) = sm["figures"].as_object() {
        for (k, v) in f {
            println!("  {k}: {v}");
        }
    }
    if let Some(n) = sm["plot_note"].as_str() {
        println!("note: {n}");
    }
    println!(
        "results in {}: result.pvd (open in ParaView), history.csv, summary.json, plot_*.png",
        r.out_dir.display()
    );
    Ok(())
}
