//! `trivolve baseline`: a reference triangulation of a point file — the
//! greedy triangulation, the exact minimum weight triangulation, the
//! exhaustive optimum (small sets), the convex-position optimum, or the
//! integer program's optimum of any weighted sum (`exact`, cargo feature
//! `exact`) — written as a mesh with its cost under an objective, every
//! criterion, and whether it is proven optimal (with a proven lower bound
//! when it is not).
//!
//! The mesh contract's extra keys: `"method"`, `"objective"`, `"cost"`,
//! `"criteria"` (every criterion code -> value), `"certified"`,
//! `"lower_bound"` (equal to the cost when certified; a number, or `null`
//! when no bound is known) and `"solve_seconds"` (wall clock: the one key
//! that differs between two runs on the same input).

use std::path::PathBuf;
use std::time::Instant;

use serde_json::{json, Map, Value};
use trivolve_baselines::{check_exact, solve_with, BaselineError, Method, SolveOptions};
use trivolve_criteria::{evaluate_all, Normalize, Objective};
use trivolve_geom::formats;
use trivolve_geom::svg::SvgOptions;

use crate::{input, output, CliError};

/// How many merged duplicates are named one by one before a count.

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Point file: text ("x y" or "x,y" per line), Triangle .node, or GeoJSON.
    #[arg(value_name = "POINTS")]
    points: PathBuf,
    /// The reference: greedy (shortest compatible edge first), mwt (exact
    /// minimum weight), exhaustive (every triangulation, at most 12 points),
    /// convex-dp (exact for points in convex position), exact (integer
    /// program, any weighted sum; needs the build feature `exact`).
    #[arg(long, value_enum)]
    method: MethodArg,
    /// The objective whose cost is reported, and which exhaustive, convex-dp
    /// and exact minimize (e.g. "mw", "0.6*mw + 0.4*mamis").
    #[arg(long, default_value = "mw", allow_hyphen_values = true)]
    objective: String,
    /// Divide each term of the objective by its value on the Delaunay
    /// triangulation (overrides the expression's own `;normalize=`).
    #[arg(long, value_name = "MODE", value_parser = ["none", "reference"])]
    normalize: Option<String>,
    /// exact: stop after this many seconds with the best triangulation found,
    /// uncertified, and the proven lower bound.
    #[arg(long, value_name = "S")]
    time_limit: Option<f64>,
    /// Refuse duplicate points (exit 2) instead of merging them.
    #[arg(long)]
    strict: bool,
    /// Output file; the extension picks the format: .json, .off, .ele (and the
    /// .node beside it), .geojson, or .svg. Default: JSON mesh on stdout.
    #[arg(short = 'o', long, value_name = "MESH")]
    output: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum MethodArg {
    Greedy,
    Mwt,
    Exhaustive,
    ConvexDp,
    Exact,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Greedy => Method::Greedy,
            MethodArg::Mwt => Method::Mwt,
            MethodArg::Exhaustive => Method::Exhaustive,
            MethodArg::ConvexDp => Method::ConvexDp,
            MethodArg::Exact => Method::Exact,
        }
    }
}

pub fn run(args: Args) -> Result<(), CliError> {
    // Check the output name and the objective before the work.
    if let Some(path) = &args.output {
        output::MeshOutput::for_path(path)?;
    }
    let mut objective = Objective::parse(&args.objective).map_err(|e| CliError::input(format!("--objective: {e}")))?;
    if let Some(n) = &args.normalize {
        let n: Normalize = n.parse().map_err(|e: String| CliError::input(format!("--normalize: {e}")))?;
        objective = objective.with_normalize(n);
    }
    if let Some(s) = args.time_limit {
        if !(s.is_finite() && s > 0.0) {
            return Err(CliError::input(format!("--time-limit: {s} is not a positive number of seconds")));
        }
    }
    let method: Method = args.method.into();
    let options = SolveOptions { time_limit_seconds: args.time_limit };
    if method == Method::Exact {
        // A build without the solver, or a product, is refused before any input is read.
        check_exact(&objective).map_err(|e| CliError::input(e.to_string()))?;
    }
    let points = input::read_point_set(&args.points, args.strict, false)?;
    let started = Instant::now();
    let solution = solve_with(method, &points, &objective, &options).map_err(|e| match e {
        BaselineError::Internal { .. } => CliError::check(e.to_string()),
        BaselineError::NotEnabled { .. } => CliError::input(e.to_string()),
        _ => CliError::input(format!("{}: {e}", args.points.display())),
    })?;
    let elapsed = started.elapsed();

    let t = &solution.triangulation;
    let criteria: Map<String, Value> =
        evaluate_all(t).into_iter().map(|(c, v)| (c.code().to_string(), json!(v))).collect();
    let mut extra = Map::new();
    extra.insert("method".into(), json!(method.name()));
    extra.insert("objective".into(), json!(objective.to_string()));
    extra.insert("cost".into(), json!(solution.cost));
    extra.insert("criteria".into(), Value::Object(criteria));
    extra.insert("certified".into(), json!(solution.certified));
    extra.insert("lower_bound".into(), solution.lower_bound.map_or(Value::Null, |b| json!(b)));
    extra.insert("solve_seconds".into(), json!(elapsed.as_secs_f64()));
    match &args.output {
        Some(path) => output::write_mesh(path, t, extra, &SvgOptions::default())?,
        None => output::write_or_stdout(None, &formats::mesh_json(t, extra))?,
    }
    let proof = match (solution.certified, solution.lower_bound) {
        (true, _) => "certified optimal".to_string(),
        (false, Some(b)) => format!("not certified, lower bound {b:.9}"),
        (false, None) => "not certified".to_string(),
    };
    eprintln!(
        "{}: {} points, {} triangles, {}: cost {:.9} ({proof}) in {:.1} ms",
        args.points.display(),
        t.points().len(),
        t.num_triangles(),
        method.name(),
        solution.cost,
        elapsed.as_secs_f64() * 1e3
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_points(dir: &tempfile::TempDir, name: &str, pts: &[(f64, f64)]) -> PathBuf {
        let path = dir.path().join(name);
        let text: String = pts.iter().map(|(x, y)| format!("{x} {y}\n")).collect();
        std::fs::write(&path, text).unwrap();
        path
    }

    fn args(points: PathBuf, method: MethodArg, objective: &str, output: Option<PathBuf>) -> Args {
        Args { points, method, objective: objective.into(), normalize: None, time_limit: None, strict: false, output }
    }

    const FIG2: [(f64, f64); 5] = [(0.0, 0.0), (1.4, 4.5), (3.8, 4.9), (7.15, 3.1), (8.0, 0.0)];

    #[test]
    fn every_method_writes_the_mesh_contract_with_cost_criteria_and_certification() {
        let dir = tempfile::tempdir().unwrap();
        let pts = write_points(&dir, "fig2.txt", &FIG2);
        for (method, certified) in [
            (MethodArg::Greedy, false),
            (MethodArg::Mwt, true),
            (MethodArg::Exhaustive, true),
            (MethodArg::ConvexDp, true),
        ] {
            let out = dir.path().join(format!("{method:?}.json"));
            run(args(pts.clone(), method, "mw", Some(out.clone()))).unwrap();
            let mesh: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            assert_eq!(mesh["triangles"].as_array().unwrap().len(), 3);
            assert_eq!(mesh["certified"], json!(certified), "{method:?}");
            assert_eq!(mesh["criteria"].as_object().unwrap().len(), trivolve_criteria::Criterion::ALL.len());
            assert!(mesh["cost"].as_f64().unwrap() > 0.0);
            assert_eq!(mesh["lower_bound"].is_null(), !certified && method == MethodArg::Greedy, "{method:?}");
            assert!(mesh["solve_seconds"].as_f64().unwrap() >= 0.0);
            let data = formats::read_mesh_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
            data.into_triangulation().unwrap();
        }
    }

    #[test]
    fn exhaustive_above_its_limit_and_convex_dp_on_inner_points_are_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let many: Vec<(f64, f64)> = trivolve_geom::generate::uniform(13, 1).iter().map(|p| (p.x, p.y)).collect();
        let pts = write_points(&dir, "thirteen.txt", &many);
        let e = run(args(pts.clone(), MethodArg::Exhaustive, "mw", None)).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("at most 12 points") && !e.to_string().contains('\n'), "{e}");
        let e = run(args(pts, MethodArg::ConvexDp, "mw", None)).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("convex position") && !e.to_string().contains('\n'), "{e}");
        let convex = write_points(&dir, "fig2.txt", &FIG2);
        let e = run(args(convex.clone(), MethodArg::ConvexDp, "mw*mimas*mamis", None)).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
        let e = run(args(convex, MethodArg::Mwt, "mw +", None)).unwrap_err();
        assert!(e.to_string().starts_with("--objective"), "{e}");
    }

    #[cfg(not(feature = "exact"))]
    #[test]
    fn exact_without_the_feature_answers_one_line_saying_how_to_enable_it() {
        let dir = tempfile::tempdir().unwrap();
        let pts = write_points(&dir, "fig2.txt", &FIG2);
        let e = run(args(pts, MethodArg::Exact, "mw", None)).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let text = e.to_string();
        assert!(text.contains("--features exact") && !text.contains('\n'), "{text}");
    }

    #[cfg(feature = "exact")]
    #[test]
    fn exact_writes_the_certified_optimum_honours_normalize_and_refuses_products() {
        let dir = tempfile::tempdir().unwrap();
        let ten: Vec<(f64, f64)> = trivolve_geom::generate::uniform(10, 4).iter().map(|p| (p.x, p.y)).collect();
        let pts = write_points(&dir, "ten.txt", &ten);
        let paper = "0.33*mw + 0.33*mimas + 0.33*mamis";
        let mesh_of = |a: Args| {
            let out = a.output.clone().unwrap();
            run(a).unwrap();
            serde_json::from_str::<Value>(&std::fs::read_to_string(out).unwrap()).unwrap()
        };
        let exact = mesh_of(args(pts.clone(), MethodArg::Exact, paper, Some(dir.path().join("exact.json"))));
        let enumerated = mesh_of(args(pts.clone(), MethodArg::Exhaustive, paper, Some(dir.path().join("all.json"))));
        assert_eq!(exact["certified"], json!(true));
        assert_eq!(exact["lower_bound"], exact["cost"]);
        let (a, b) = (exact["cost"].as_f64().unwrap(), enumerated["cost"].as_f64().unwrap());
        assert!(trivolve_baselines::costs_agree(a, b), "{a} vs {b}");
        let mut normalized = args(pts.clone(), MethodArg::Exact, paper, Some(dir.path().join("norm.json")));
        normalized.normalize = Some("reference".into());
        let normalized = mesh_of(normalized);
        assert_eq!(normalized["certified"], json!(true));
        assert!(
            normalized["objective"].as_str().unwrap().ends_with("normalize=reference"),
            "{}",
            normalized["objective"]
        );
        assert!(
            normalized["cost"].as_f64().unwrap().abs() < 2.0,
            "normalized terms are near 1: {}",
            normalized["cost"]
        );
        let e = run(args(pts.clone(), MethodArg::Exact, "mw*mimas*mamis", None)).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("product") && !e.to_string().contains('\n'), "{e}");
        let mut zero = args(pts, MethodArg::Exact, paper, None);
        zero.time_limit = Some(0.0);
        assert_eq!(run(zero).unwrap_err().exit_code(), 2);
    }
}
