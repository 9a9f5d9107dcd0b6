//! BEST.json: the best mesh of a run in the JSON mesh contract
//! (`trivolve_geom::formats::mesh_json`) with the keys a run adds.

use serde_json::{json, Map, Value};
use trivolve_criteria::Criterion;
use trivolve_evolve::{RunResult, RunSpec, StopReason};
use trivolve_geom::{formats, Triangulation};

/// The keys BEST.json adds to the mesh contract: version, cost, objective,
/// seed and every criterion. `trivolve result` writes a cluster job's best
/// with this same function, so both files are identical.
pub fn best_mesh_extra(t: &Triangulation, cost: f64, spec: &RunSpec) -> Map<String, Value> {
    let criteria: Map<String, Value> =
        Criterion::ALL.iter().map(|c| (c.code().to_string(), json!(c.evaluate(t)))).collect();
    let mut extra = Map::new();
    extra.insert("trivolve_version".into(), json!(env!("CARGO_PKG_VERSION")));
    extra.insert("cost".into(), json!(cost));
    extra.insert("objective".into(), json!(spec.objective.to_string()));
    extra.insert("seed".into(), json!(spec.seed));
    extra.insert("criteria".into(), Value::Object(criteria));
    extra
}

/// How the best mesh is drawn as SVG (`--svg`, `-o BEST.svg`, `trivolve
/// result`, the dashboard's download): the objective and cost as its title.
pub fn best_svg_options(cost: f64, spec: &RunSpec) -> trivolve_geom::svg::SvgOptions<'static> {
    trivolve_geom::svg::SvgOptions {
        title: Some(format!("{}  cost {:.6}", spec.objective, cost)),
        ..Default::default()
    }
}

/// [`best_mesh_extra`] of a local run's best, with `"stop": "interrupted"`
/// when it was interrupted.
pub fn run_best_extra(result: &RunResult, spec: &RunSpec) -> Map<String, Value> {
    let mut extra = best_mesh_extra(&result.best.tri, result.best.cost, spec);
    if result.stop == StopReason::Interrupted {
        extra.insert("stop".into(), json!(result.stop));
    }
    extra
}

/// BEST.json of a local run, as `trivolve optimize -o BEST.json` writes it.
pub fn best_json(result: &RunResult, spec: &RunSpec) -> String {
    formats::mesh_json(&result.best.tri, run_best_extra(result, spec))
}
