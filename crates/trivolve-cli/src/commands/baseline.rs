//! `trivolve baseline`: a reference triangulation of a point file — the
//! greedy triangulation, the exact minimum weight triangulation, the
//! exhaustive optimum (small sets) or the convex-position optimum — written
//! as a mesh with its cost under an objective, every criterion, and whether
//! it is proven optimal (with a proven lower bound when it is not).
//!
//! The mesh contract's extra keys: `"method"`, `"objective"`, `"cost"`,
//! `"criteria"` (every criterion code -> value), `"certified"`, and, when not
//! certified, `"lower_bound"` (a number, or `null` when no bound is known).

use std::path::PathBuf;
use std::time::Instant;

use serde_json::{json, Map, Value};
use trivolve_baselines::{solve, BaselineError, Method};
use trivolve_criteria::evaluate_all;
use trivolve_geom::formats;
use trivolve_geom::svg::SvgOptions;

use crate::args::NormalizeArg;
use crate::{input, output, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Point file: text ("x y" or "x,y" per line), Triangle .node, or GeoJSON.
    #[arg(value_name = "POINTS")]
    points: PathBuf,
    /// The reference: greedy (shortest compatible edge first), mwt (exact
    /// minimum weight), exhaustive (every triangulation, at most 12 points),
    /// convex-dp (exact for points in convex position).
    #[arg(long, value_enum)]
    method: MethodArg,
    /// The objective whose cost is reported, and which exhaustive and
    /// convex-dp minimize (e.g. "mw", "0.6*mw + 0.4*mamis").
    #[arg(long, default_value = "mw")]
    objective: String,
    /// Divide each criterion by its value on the Delaunay triangulation
    /// (reference) or not (none). Given, it overrides the objective's own
    /// ";normalize="; not given, that decides.
    #[arg(long, value_enum, value_name = "MODE")]
    normalize: Option<NormalizeArg>,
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
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Greedy => Method::Greedy,
            MethodArg::Mwt => Method::Mwt,
            MethodArg::Exhaustive => Method::Exhaustive,
            MethodArg::ConvexDp => Method::ConvexDp,
        }
    }
}

pub fn run(args: Args) -> Result<(), CliError> {
    // The outputs first, then the flags, then the input: a typo costs nothing.
    output::OutputPlan::new().file("-o", args.output.as_deref(), output::FileKind::Mesh).check()?;
    let objective = crate::args::objective(&args.objective, args.normalize)?;
    let points = input::read_point_set(&args.points, args.strict, false)?;
    let method: Method = args.method.into();
    let started = Instant::now();
    let solution = solve(method, &points, &objective).map_err(|e| match e {
        BaselineError::Internal { .. } => CliError::check(e.to_string()),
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
    if !solution.certified {
        extra.insert("lower_bound".into(), solution.lower_bound.map_or(Value::Null, |b| json!(b)));
    }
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
        "{}: {}, {}, {}: cost {:.9} ({proof}) in {:.1} ms",
        args.points.display(),
        output::count(t.points().len() as u64, "point"),
        output::count(t.num_triangles() as u64, "triangle"),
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
        Args { points, method, objective: objective.into(), normalize: None, strict: false, output }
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
            assert_eq!(mesh.get("lower_bound").is_some(), !certified, "{method:?}");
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
}
