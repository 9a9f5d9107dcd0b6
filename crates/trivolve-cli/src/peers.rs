//! The peers the optimizer is scored against when given a wall-time budget:
//! simulated annealing (`trivolve_baselines::anneal`, whose budget is a
//! count of flip attempts) converted from seconds by a rate measured here,
//! on the same start and objective. `trivolve baseline --method anneal
//! --time-limit S` and `trivolve bench quality` both go through this, so the
//! bench's anneal gets exactly the GA's wall time the way a user's would.

use std::time::Instant;

use trivolve_baselines::{anneal_observed, AnnealOptions, AnnealResult, BaselineError};
use trivolve_criteria::Evaluator;
use trivolve_geom::Triangulation;

/// The calibration's largest run of flip attempts (about 5-20 ms at any
/// size, long against the O(N) setup of the incremental state for N <= 10^4).
const CALIBRATION_FLIPS: u64 = 1 << 15;

/// How many flip attempts fit into `seconds` on this machine, and the
/// seconds the measurement took (part of the budget). Measured by annealing
/// runs from `start` of 1,024 attempts, then 4 times more, until one lasts a
/// twentieth of the budget or [`CALIBRATION_FLIPS`] attempts, so a small
/// budget is not spent measuring.
pub fn calibrate(start: &Triangulation, eval: &Evaluator, seconds: f64) -> Result<(u64, f64), BaselineError> {
    let started = Instant::now();
    let mut flips = 1 << 10;
    let rate = loop {
        let run = Instant::now();
        anneal_observed(start.clone(), eval, &AnnealOptions::new(flips, 0), |_, _| {})?;
        let took = run.elapsed().as_secs_f64();
        if took >= seconds / 20.0 || flips >= CALIBRATION_FLIPS {
            break flips as f64 / took.max(1e-9);
        }
        flips *= 4;
    };
    let spent = started.elapsed().as_secs_f64();
    Ok((((seconds - spent).max(0.0) * rate) as u64, spent))
}

/// An annealing run within a wall-time budget: the flips it was given (so
/// `--flips` reproduces it), its result, and the best cost over time
/// (seconds since the call, calibration included).
pub struct TimedAnneal {
    pub flips: u64,
    pub result: AnnealResult,
    pub trace: Vec<(f64, f64)>,
    pub seconds: f64,
}

/// Anneals `start` for about `seconds` (the calibration included), seeded by `seed`.
pub fn anneal_for(
    start: &Triangulation,
    eval: &Evaluator,
    seconds: f64,
    seed: u64,
) -> Result<TimedAnneal, BaselineError> {
    let started = Instant::now();
    let (flips, _) = calibrate(start, eval, seconds)?;
    let mut trace = Vec::new();
    let result = anneal_observed(start.clone(), eval, &AnnealOptions::new(flips, seed), |_, best| {
        trace.push((started.elapsed().as_secs_f64(), best));
    })?;
    Ok(TimedAnneal { flips, result, trace, seconds: started.elapsed().as_secs_f64() })
}
