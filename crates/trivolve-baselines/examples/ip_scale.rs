//! How the integer program scales: `cargo run --release -p trivolve-baselines
//! --features exact --example ip_scale -- [--lp] [--time-limit S] [--seed S] OBJECTIVE N...`
//!
//! For each N, uniform points (seed 1, or `--seed`): the solve time of the
//! integer program (or, with `--lp`, of its LP relaxation only), the model's
//! size (for a sum of criteria: the triangles the pricing generated, its
//! rounds, and the triangles the integer program kept), and the exact MWT's
//! time on the same points beside it, and the seconds of each phase of the
//! solve (`ip_optimum` only). Wall times: run one N per process
//! under `/usr/bin/time` for CPU seconds.

use std::time::Instant;

use trivolve_baselines::{ip_optimum, ip_relaxation_bound, mwt, IpOptions};
use trivolve_criteria::Objective;
use trivolve_geom::{generate, PointSet};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let lp = args.iter().position(|a| a == "--lp").map(|i| args.remove(i)).is_some();
    let mut options = IpOptions::default();
    if let Some(i) = args.iter().position(|a| a == "--time-limit") {
        args.remove(i);
        options.time_limit_seconds = Some(args.remove(i).parse()?);
    }
    let mut seed = 1;
    if let Some(i) = args.iter().position(|a| a == "--seed") {
        args.remove(i);
        seed = args.remove(i).parse()?;
    }
    let Some(text) = args.first().cloned() else {
        return Err("usage: ip_scale [--lp] [--time-limit S] [--seed S] OBJECTIVE N...".into());
    };
    let objective = Objective::parse(&text)?;
    println!("objective: {objective}");
    for n in &args[1..] {
        let n: usize = n.parse()?;
        let ps = PointSet::new(generate::uniform(n, seed))?.points;
        let t = Instant::now();
        let m = mwt(&ps)?;
        let mwt_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        if lp {
            let bound = ip_relaxation_bound(&ps, &objective, &options)?;
            let s = t.elapsed().as_secs_f64();
            println!("N {n} seed {seed}: LP bound {bound:.9} in {s:.2} s; MWT {mwt_s:.4} s");
        } else {
            let r = ip_optimum(&ps, &objective, &options)?;
            let s = t.elapsed().as_secs_f64();
            println!(
                "N {n} seed {seed}: cost {:.9} certified {} bound {:?} in {s:.2} s ({} generated in {} rounds; \
                 {} triangles, {} edges, {} rows, {:?}); MWT {mwt_s:.4} s (certified {}), ratio {:.0}",
                r.cost,
                r.certified,
                r.lower_bound,
                r.stats.generated,
                r.stats.rounds,
                r.stats.triangles,
                r.stats.edges,
                r.stats.rows,
                r.stats.pruning,
                m.certified,
                s / mwt_s.max(1e-9)
            );
            let phases: Vec<String> = r.phases.iter().map(|(p, s)| format!("{p} {s:.2}")).collect();
            println!("  phases (s): {}", phases.join(", "));
        }
    }
    Ok(())
}
