//! `nspfem bench`: one step split by phase on an elastic block.

use std::path::Path;

use nspfem::io::nodes::{rectangle, Lattice};
use nspfem::material::builtin::builtin;
use nspfem::material::PropertyValue;
use nspfem::solver::StabilisationOptions;
use nspfem::Model;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// An elastic block of about `n` nodes (a perturbed lattice in the unit
/// square, base fixed, under gravity), prepared and stepped once (buffers
/// reach their size), stabilised or plain.
fn block(n: usize, stabilised: bool) -> nspfem::Result<Model> {
    let side = (n as f64).sqrt().round().max(2.0) as usize;
    let h = 1.0 / (side - 1) as f64;
    // A slightly perturbed lattice (a random-looking but deterministic
    // shift) so that the Delaunay triangulation is unique.
    let mut x = rectangle([0.0, 0.0], [1.0, 1.0], h, Lattice::Square)?;
    let mut s: u64 = 0x9E3779B97F4A7C15;
    for p in x.iter_mut() {
        for c in p.iter_mut() {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            *c += 0.05 * h * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
    }
    let nn = x.len();
    let mut m = Model::new(x, h, None)?;
    let all: Vec<usize> = (0..nn).collect();
    m.add_material(
        "block",
        builtin("elastic")?,
        1000.0,
        &all,
        &[
            ("YoungModulus".into(), PropertyValue::Uniform(1e7)),
            ("PoissonRatio".into(), PropertyValue::Uniform(0.3)),
        ],
    )?;
    if stabilised {
        m.set_stabilisation(StabilisationOptions::stabilised(
            nspfem::solver::stabilisation::DEFAULT_ALPHA,
            f64::INFINITY,
        ))?;
    }
    m.set_gravity([0.0, -10.0])?;
    for j in 0..nn {
        if m.positions()[j][1] < 0.5 * h {
            m.prescribe_velocity(j, 0, 0.0)?;
            m.prescribe_velocity(j, 1, 0.0)?;
        }
    }
    m.prepare()?;
    m.step()?; // warm-up: buffers reach their size
    Ok(m)
}

/// Times steps of elastic blocks of the sizes `sizes`, with each of the
/// integrations `integrations` (`true`: stabilised), alternating them.
pub fn bench(
    sizes: &[usize],
    steps: usize,
    integrations: &[bool],
    json: Option<&Path>,
) -> nspfem::Result<()> {
    let steps = steps.max(1);
    let threads = rayon::current_num_threads();
    println!("nspfem bench: elastic block, one step split by phase, median of {steps} steps, {threads} rayon threads");
    println!(
        "{:>9} {:>11} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13}",
        "nodes",
        "integration",
        "triang. ms",
        "alpha+B~ ms",
        "strain ms",
        "behaviour ms",
        "f_int ms",
        "update ms",
        "step ms",
        "peak RSS MB",
        "B per node"
    );
    let mut rows = Vec::new();
    for &n in sizes {
        let mut models = Vec::new();
        for &stab in integrations {
            models.push((stab, block(n, stab)?));
        }
        let mut per: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); 7]; models.len()];
        // Alternate the integrations step by step, so that both see the
        // same machine load.
        for _ in 0..steps {
            for (k, (_, m)) in models.iter_mut().enumerate() {
                let before = *m.phase_times();
                let t0 = std::time::Instant::now();
                m.step()?;
                let total = t0.elapsed().as_secs_f64();
                let after = *m.phase_times();
                for (p, ((_, a), (_, b))) in after
                    .as_list()
                    .iter()
                    .zip(before.as_list().iter())
                    .enumerate()
                {
                    per[k][p].push((a - b) * 1e3);
                }
                per[k][6].push(total * 1e3);
            }
        }
        // The process's peak so far: the sizes run in the order given, so
        // for increasing sizes it is this size's (with the process's own
        // few MB, which dominate at small sizes), for all the models of
        // the size together.
        let peak = nspfem::io::resources::peak_resident_bytes();
        let mut step_times = Vec::new();
        for (k, (stab, m)) in models.iter().enumerate() {
            let nn = m.n_nodes();
            let range = |v: &[f64]| {
                (
                    v.iter().copied().fold(f64::INFINITY, f64::min),
                    v.iter().copied().fold(0.0, f64::max),
                )
            };
            let (lo, hi) = range(&per[k][6]);
            step_times.push(per[k][6].clone());
            let med: Vec<f64> = per[k].iter_mut().map(|v| median(v)).collect();
            let per_node = peak.map(|p| p as f64 / (nn * models.len()) as f64);
            let show = |v: Option<f64>, scale: f64| {
                v.map_or("-".to_string(), |v| format!("{:.1}", v * scale))
            };
            let name = if *stab { "stabilised" } else { "plain" };
            println!(
                "{:>9} {:>11} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13} {:>13}",
                nn,
                name,
                med[0],
                med[1],
                med[2],
                med[3],
                med[4],
                med[5],
                med[6],
                show(peak.map(|p| p as f64), 1e-6),
                show(per_node, 1.0)
            );
            rows.push(serde_json::json!({
                "nodes": nn, "threads": threads, "steps": steps, "integration": name,
                "peak_resident_bytes": peak, "peak_resident_bytes_per_node": per_node,
                "step_ms_range": [lo, hi],
                "median_ms": {"triangulation": med[0], "alpha_filter_b_tilde": med[1], "strain": med[2],
                    "integration": med[3], "internal_force": med[4], "update": med[5], "step": med[6]}
            }));
        }
        if step_times.len() == 2 {
            // Ratio of each stabilised step to the plain step just before it.
            let mut r: Vec<f64> = step_times[1]
                .iter()
                .zip(&step_times[0])
                .map(|(s, p)| s / p)
                .collect();
            let (lo, hi) = (
                r.iter().copied().fold(f64::INFINITY, f64::min),
                r.iter().copied().fold(0.0, f64::max),
            );
            println!(
                "{:>9} stabilised / plain step time: median {:.3} (range {lo:.3}–{hi:.3})",
                "",
                median(&mut r)
            );
        }
    }
    let out = serde_json::to_string_pretty(&rows).expect("json");
    if let Some(p) = json {
        std::fs::write(p, &out).map_err(|e| nspfem::Error::io(p, e))?;
    }
    println!("{out}");
    Ok(())
}
