//! `nspfem bench`: one step split by phase on an elastic block.

use std::path::Path;

use nspfem::io::nodes::{rectangle, Lattice};
use nspfem::material::builtin::builtin;
use nspfem::material::PropertyValue;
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

pub fn bench(sizes: &[usize], steps: usize, json: Option<&Path>) -> nspfem::Result<()> {
    let steps = steps.max(1);
    let threads = rayon::current_num_threads();
    println!("nspfem bench: elastic block, one step split by phase, median of {steps} steps, {threads} rayon threads");
    println!(
        "{:>9} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13}",
        "nodes",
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
        m.set_gravity([0.0, -10.0])?;
        for j in 0..nn {
            if m.positions()[j][1] < 0.5 * h {
                m.prescribe_velocity(j, 0, 0.0)?;
                m.prescribe_velocity(j, 1, 0.0)?;
            }
        }
        m.prepare()?;
        m.step()?; // warm-up: buffers reach their size
        let mut per: Vec<Vec<f64>> = vec![Vec::new(); 7];
        for _ in 0..steps {
            let before = *m.phase_times();
            let t0 = std::time::Instant::now();
            m.step()?;
            let total = t0.elapsed().as_secs_f64();
            let after = *m.phase_times();
            for (k, ((_, a), (_, b))) in after
                .as_list()
                .iter()
                .zip(before.as_list().iter())
                .enumerate()
            {
                per[k].push((a - b) * 1e3);
            }
            per[6].push(total * 1e3);
        }
        let med: Vec<f64> = per.iter_mut().map(|v| median(v)).collect();
        // The process's peak so far: the sizes run in the order given, so
        // for increasing sizes it is this size's (with the process's own
        // few MB, which dominate at small sizes).
        let peak = nspfem::io::resources::peak_resident_bytes();
        let per_node = peak.map(|p| p as f64 / nn as f64);
        let show =
            |v: Option<f64>, scale: f64| v.map_or("-".to_string(), |v| format!("{:.1}", v * scale));
        println!(
            "{:>9} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13.2} {:>13} {:>13}",
            nn,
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
            "nodes": nn, "threads": threads, "steps": steps,
            "peak_resident_bytes": peak, "peak_resident_bytes_per_node": per_node,
            "median_ms": {"triangulation": med[0], "alpha_filter_b_tilde": med[1], "strain": med[2],
                "integration": med[3], "internal_force": med[4], "update": med[5], "step": med[6]}
        }));
    }
    let out = serde_json::to_string_pretty(&rows).expect("json");
    if let Some(p) = json {
        std::fs::write(p, &out).map_err(|e| nspfem::Error::io(p, e))?;
    }
    println!("{out}");
    Ok(())
}
