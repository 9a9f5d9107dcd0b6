//! `trivolve baseline`: a reference triangulation of a point file — the
//! greedy triangulation, the exact minimum weight triangulation, the
//! exhaustive optimum (small sets), the convex-position optimum, or a peer
//! heuristic of the objective (flip hill-climbing or simulated annealing
//! from Delaunay) — written
//! as a mesh with its cost under an objective, every criterion, and whether
//! it is proven optimal (with a proven lower bound when it is not).
//!
//! The mesh contract's extra keys: `"method"`, `"objective"`, `"cost"`,
//! `"criteria"` (every criterion code -> value), `"certified"`,
//! `"solve_seconds"` (wall time of the method, not reproducible), and, when not
//! certified, `"lower_bound"` (a number, or `null` when no bound is known);
//! for `exact` also `"phases"` (wall seconds per phase of the solver, not
//! reproducible either: `start`, `descent`, `enumeration`, `model`,
//! `pricing`, `fixing`, `program`, those that ran);
//! for `anneal` also `"seed"`, `"flips"` (the attempts, which reproduce the
//! run with `--flips`) and `"accepted"`; for `hill-climb` `"seed"` and
//! `"flips"` (the improving flips made).

use std::path::PathBuf;
use std::time::Instant;

use serde_json::{json, Map, Value};
use trivolve_baselines::{
    anneal, check_exact, check_solves, hill_climb, solve_with, AnnealOptions, BaselineError, Method, SolveOptions,
};
use trivolve_criteria::{evaluate_all, Evaluator};
use trivolve_geom::svg::SvgOptions;
use trivolve_geom::{delaunay, formats, Triangulation};

use crate::args::NormalizeArg;
use crate::{input, output, peers, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Point file: text ("x y" or "x,y" per line), Triangle .node, or GeoJSON.
    #[arg(value_name = "POINTS")]
    points: PathBuf,
    /// The reference: greedy (shortest compatible edge first), mwt (exact
    /// minimum weight), exhaustive (every triangulation, at most 12 points),
    /// convex-dp (exact for points in convex position), hill-climb
    /// (improving flips from Delaunay until none improves, any objective),
    /// anneal (simulated annealing over random flips from Delaunay, any objective),
    /// exact (the integer program's optimum of any weighted sum; needs the build
    /// feature `exact`); and the exact polynomial algorithms, each for its
    /// criterion alone: delaunay (alias mamia: the max-min angle), mimaa
    /// (min-max angle, edge insertion), minheight (max-min height, edge
    /// insertion), maxe (min-max edge length, relative neighbourhood graph).
    #[arg(long, value_enum)]
    method: MethodArg,
    /// Check points of a terrain, "x y z" per line, for the interpolation-error
    /// criteria (ipe, maxipe) of the objective; each must lie in the convex hull.
    #[arg(long, value_name = "FILE")]
    check_points: Option<PathBuf>,
    /// The objective whose cost is reported, and which exhaustive, convex-dp
    /// hill-climb and anneal minimize (e.g. "mw", "0.6*mw + 0.4*mamis").
    #[arg(long, default_value = "mw")]
    objective: String,
    /// Divide each criterion by its value on the Delaunay triangulation
    /// (reference) or not (none). Given, it overrides the objective's own
    /// ";normalize="; not given, that decides.
    #[arg(long, value_enum, value_name = "MODE")]
    normalize: Option<NormalizeArg>,
    /// anneal: the budget in flip attempts (reproducible; default 1000 per point).
    #[arg(long, conflicts_with = "time_limit")]
    flips: Option<u64>,
    /// anneal: the budget in seconds, converted into flip attempts by a rate
    /// measured on this input (the attempts are printed, for --flips); exact:
    /// stop the solver then with the best triangulation found, uncertified,
    /// and the proven lower bound.
    #[arg(long)]
    time_limit: Option<f64>,
    /// hill-climb, anneal: the generator's seed (hill-climb: the order edges are tried in).
    #[arg(long, default_value_t = 1)]
    seed: u64,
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
    HillClimb,
    Anneal,
    Exact,
    #[value(alias = "mamia")]
    Delaunay,
    Mimaa,
    Minheight,
    Maxe,
}

impl MethodArg {
    /// The reference method of `trivolve_baselines::solve`, or `None` for a peer heuristic.
    fn reference(self) -> Option<Method> {
        match self {
            MethodArg::Greedy => Some(Method::Greedy),
            MethodArg::Mwt => Some(Method::Mwt),
            MethodArg::Exhaustive => Some(Method::Exhaustive),
            MethodArg::ConvexDp => Some(Method::ConvexDp),
            MethodArg::Exact => Some(Method::Exact),
            MethodArg::Delaunay => Some(Method::Delaunay),
            MethodArg::Mimaa => Some(Method::MinMaxAngle),
            MethodArg::Minheight => Some(Method::MaxMinHeight),
            MethodArg::Maxe => Some(Method::MinMaxLength),
            MethodArg::HillClimb | MethodArg::Anneal => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            MethodArg::HillClimb => "hill-climb",
            MethodArg::Anneal => "anneal",
            _ => self.reference().map_or("", Method::name),
        }
    }
}

/// What a method returned: a reference's [`trivolve_baselines::Solution`] or a peer's best.
struct Found {
    triangulation: Triangulation,
    cost: f64,
    certified: bool,
    lower_bound: Option<f64>,
    /// Seconds per phase of the method (the exact solver's; empty for the others).
    phases: Vec<(&'static str, f64)>,
}

/// Why an uncertified `--method mwt` stays so in a build without the solver.
const MWT_NEEDS_EXACT: &str =
    "faces with inner points left uncertified; a build with `--features exact` certifies them by the integer program";

/// Default anneal budget: flip attempts per point.
const DEFAULT_FLIPS_PER_POINT: u64 = 1000;

pub fn run(args: Args) -> Result<(), CliError> {
    // The outputs first, then the flags, then the input: a typo costs nothing.
    output::OutputPlan::new().file("-o", args.output.as_deref(), output::FileKind::Mesh).check()?;
    let objective = crate::args::objective(&args.objective, args.normalize)?;
    if args.method != MethodArg::Anneal && args.flips.is_some() {
        return Err(CliError::input("--flips: only for --method anneal"));
    }
    if !matches!(args.method, MethodArg::Anneal | MethodArg::Exact) && args.time_limit.is_some() {
        return Err(CliError::input("--time-limit: only for --method anneal or exact"));
    }
    if args.method == MethodArg::Exact {
        // A build without the solver, or a product, is refused before any input is read.
        check_exact(&objective).map_err(|e| CliError::input(e.to_string()))?;
    }
    if let Some(method) = args.method.reference() {
        // A polynomial method asked for another objective than its criterion.
        check_solves(method, &objective).map_err(|e| CliError::input(e.to_string()))?;
    }
    if let Some(s) = args.time_limit {
        if !(s > 0.0 && s.is_finite()) {
            return Err(CliError::input(format!("--time-limit: must be a positive number of seconds, got {s}")));
        }
    }
    let mut points = input::read_point_set(&args.points, args.strict, false)?;
    if let Some(path) = &args.check_points {
        let hull = input::read_check_points(path)?.attach(delaunay(&points), "the convex hull of the points")?;
        points = hull.points().clone();
    }
    objective.check_points(&points).map_err(|e| CliError::input(format!("{}: {e}", args.points.display())))?;
    let failed = |e: BaselineError| match e {
        BaselineError::Internal { .. } => CliError::check(e.to_string()),
        BaselineError::NotEnabled { .. } => CliError::input(e.to_string()),
        _ => CliError::input(format!("{}: {e}", args.points.display())),
    };
    let started = Instant::now();
    let mut extra = Map::new();
    let solution = match args.method.reference() {
        Some(method) => {
            let options = SolveOptions { time_limit_seconds: args.time_limit };
            let s = solve_with(method, &points, &objective, &options).map_err(failed)?;
            Found {
                triangulation: s.triangulation,
                cost: s.cost,
                certified: s.certified,
                lower_bound: s.lower_bound,
                phases: s.phases,
            }
        }
        None if args.method == MethodArg::HillClimb => {
            let r = hill_climb(delaunay(&points), &Evaluator::new(&objective, &points), args.seed);
            extra.insert("seed".into(), json!(args.seed));
            extra.insert("flips".into(), json!(r.flips));
            Found {
                triangulation: r.triangulation,
                cost: r.cost,
                certified: false,
                lower_bound: None,
                phases: Vec::new(),
            }
        }
        None => {
            let eval = Evaluator::new(&objective, &points);
            let start = delaunay(&points);
            let (flips, result) = match args.time_limit {
                Some(seconds) => {
                    let run = peers::anneal_for(&start, &eval, seconds, args.seed).map_err(failed)?;
                    (run.flips, run.result)
                }
                None => {
                    let flips = args.flips.unwrap_or(DEFAULT_FLIPS_PER_POINT * points.len() as u64);
                    (flips, anneal(start, &eval, &AnnealOptions::new(flips, args.seed)).map_err(failed)?)
                }
            };
            extra.insert("seed".into(), json!(args.seed));
            extra.insert("flips".into(), json!(flips));
            extra.insert("accepted".into(), json!(result.accepted));
            Found {
                triangulation: result.triangulation,
                cost: result.cost,
                certified: false,
                lower_bound: None,
                phases: Vec::new(),
            }
        }
    };
    let elapsed = started.elapsed();

    let t = &solution.triangulation;
    let criteria: Map<String, Value> =
        evaluate_all(t).into_iter().map(|(c, v)| (c.code().to_string(), json!(v))).collect();
    extra.insert("method".into(), json!(args.method.name()));
    extra.insert("objective".into(), json!(objective.to_string()));
    extra.insert("cost".into(), json!(solution.cost));
    extra.insert("criteria".into(), Value::Object(criteria));
    extra.insert("certified".into(), json!(solution.certified));
    extra.insert("solve_seconds".into(), json!(elapsed.as_secs_f64()));
    if !solution.certified {
        extra.insert("lower_bound".into(), solution.lower_bound.map_or(Value::Null, |b| json!(b)));
    }
    if !solution.phases.is_empty() {
        let phases: Map<String, Value> = solution.phases.iter().map(|&(p, s)| (p.to_string(), json!(s))).collect();
        extra.insert("phases".into(), Value::Object(phases));
    }
    // The MWT's faces that its DP and search leave go to the integer program,
    // which only a build with the feature has.
    let mwt_note = (args.method == MethodArg::Mwt
        && !solution.certified
        && solution.lower_bound.is_some()
        && !cfg!(feature = "exact"))
    .then_some(MWT_NEEDS_EXACT);
    if let Some(note) = mwt_note {
        extra.insert("note".into(), json!(note));
    }
    let budget = match (args.method, extra.get("flips")) {
        (MethodArg::Anneal, Some(f)) => format!(" after {f} flip attempts (seed {})", args.seed),
        (MethodArg::HillClimb, Some(f)) => format!(" after {f} improving flips (seed {})", args.seed),
        _ => String::new(),
    };
    match &args.output {
        Some(path) => output::write_mesh(path, t, extra, &SvgOptions::default())?,
        None => output::write_or_stdout(None, &formats::mesh_json(t, extra))?,
    }
    let proof = match (solution.certified, solution.lower_bound) {
        (true, _) => "certified optimal".to_string(),
        (false, Some(b)) => format!("not certified, lower bound {b:.9}"),
        (false, None) => "not certified".to_string(),
    };
    let proof = match mwt_note {
        Some(note) => format!("{proof}; {note}"),
        None => proof,
    };
    eprintln!(
        "{}: {}, {}, {}: cost {:.9} ({proof}){budget} in {:.1} ms",
        args.points.display(),
        output::count(t.points().len() as u64, "point"),
        output::count(t.num_triangles() as u64, "triangle"),
        args.method.name(),
        solution.cost,
        elapsed.as_secs_f64() * 1e3
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_criteria::Objective;

    fn write_points(dir: &tempfile::TempDir, name: &str, pts: &[(f64, f64)]) -> PathBuf {
        let path = dir.path().join(name);
        let text: String = pts.iter().map(|(x, y)| format!("{x} {y}\n")).collect();
        std::fs::write(&path, text).unwrap();
        path
    }

    fn args(points: PathBuf, method: MethodArg, objective: &str, output: Option<PathBuf>) -> Args {
        Args {
            points,
            method,
            objective: objective.into(),
            check_points: None,
            normalize: None,
            flips: None,
            time_limit: None,
            seed: 1,
            strict: false,
            output,
        }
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

    #[test]
    fn anneal_is_reproduced_by_its_printed_flips_and_never_worse_than_delaunay() {
        let dir = tempfile::tempdir().unwrap();
        let many: Vec<(f64, f64)> = trivolve_geom::generate::uniform(60, 3).iter().map(|p| (p.x, p.y)).collect();
        let pts = write_points(&dir, "u60.txt", &many);
        let objective = "0.6*mw + 0.4*mamis";
        let timed = dir.path().join("timed.json");
        let a = Args {
            time_limit: Some(0.05),
            seed: 4,
            ..args(pts.clone(), MethodArg::Anneal, objective, Some(timed.clone()))
        };
        run(a).unwrap();
        let mesh: Value = serde_json::from_str(&std::fs::read_to_string(&timed).unwrap()).unwrap();
        assert_eq!(
            (mesh["method"].clone(), mesh["certified"].clone(), mesh["seed"].clone()),
            (json!("anneal"), json!(false), json!(4))
        );
        let flips = mesh["flips"].as_u64().unwrap();
        let again = dir.path().join("again.json");
        run(Args {
            flips: Some(flips),
            seed: 4,
            ..args(pts.clone(), MethodArg::Anneal, objective, Some(again.clone()))
        })
        .unwrap();
        let mesh2: Value = serde_json::from_str(&std::fs::read_to_string(&again).unwrap()).unwrap();
        assert_eq!(mesh["triangles"], mesh2["triangles"], "--flips N reproduces the timed run");
        assert_eq!(mesh["cost"], mesh2["cost"]);
        let set = input::read_point_set(&pts, false, true).unwrap();
        let del = Evaluator::new(&Objective::parse(objective).unwrap(), &set).cost(&delaunay(&set));
        assert!(mesh["cost"].as_f64().unwrap() <= del);
    }

    #[test]
    fn an_anneal_budget_for_another_method_is_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let pts = write_points(&dir, "fig2.txt", &FIG2);
        let e = run(Args { flips: Some(10), ..args(pts.clone(), MethodArg::Greedy, "mw", None) }).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert_eq!(e.to_string(), "--flips: only for --method anneal");
        let e = run(Args { time_limit: Some(-1.0), ..args(pts, MethodArg::Anneal, "mw", None) }).unwrap_err();
        assert!(e.to_string().starts_with("--time-limit"), "{e}");
    }

    #[test]
    fn hill_climb_ends_where_no_flip_improves_the_objective() {
        let dir = tempfile::tempdir().unwrap();
        let many: Vec<(f64, f64)> = trivolve_geom::generate::uniform(80, 2).iter().map(|p| (p.x, p.y)).collect();
        let pts = write_points(&dir, "u80.txt", &many);
        let objective = "0.33*mw + 0.33*mimas + 0.33*mamis";
        let out = dir.path().join("hc.json");
        run(args(pts.clone(), MethodArg::HillClimb, objective, Some(out.clone()))).unwrap();
        let mesh: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(mesh["method"], json!("hill-climb"));
        assert!(mesh["flips"].as_u64().unwrap() > 0);
        let t = formats::read_mesh_json(&std::fs::read_to_string(&out).unwrap()).unwrap().into_triangulation().unwrap();
        let eval = Evaluator::new(&Objective::parse(objective).unwrap(), t.points());
        let cost = eval.cost(&t);
        let state = trivolve_criteria::IncrementalCost::new(&eval, &t);
        for e in t.inner_edges() {
            if let Ok(d) = state.delta_for_flip(&t, e) {
                assert!(!trivolve_local::improves(d, cost), "flipping {e:?} improves by {d}");
            }
        }
        assert!(cost <= eval.cost(&delaunay(t.points())));
        let e = run(Args { flips: Some(3), ..args(pts, MethodArg::HillClimb, "mw", None) }).unwrap_err();
        assert_eq!(e.to_string(), "--flips: only for --method anneal");
    }

    #[test]
    fn polynomial_methods_certify_their_criterion_and_refuse_another_in_one_line() {
        let dir = tempfile::tempdir().unwrap();
        let many: Vec<(f64, f64)> = trivolve_geom::generate::uniform(40, 9).iter().map(|p| (p.x, p.y)).collect();
        let pts = write_points(&dir, "u40.txt", &many);
        for (method, name, objective) in [
            (MethodArg::Delaunay, "delaunay", "mamia"),
            (MethodArg::Mimaa, "mimaa", "mimaa"),
            (MethodArg::Minheight, "minheight", "2*minheight"),
            (MethodArg::Maxe, "maxe", "maxe; normalize=reference"),
        ] {
            let out = dir.path().join(format!("{name}.json"));
            run(args(pts.clone(), method, objective, Some(out.clone()))).unwrap();
            let mesh: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            assert_eq!((mesh["method"].clone(), mesh["certified"].clone()), (json!(name), json!(true)));
            assert!(mesh["solve_seconds"].as_f64().unwrap() >= 0.0);
            assert!(mesh.get("lower_bound").is_none());
            let t =
                formats::read_mesh_json(&std::fs::read_to_string(&out).unwrap()).unwrap().into_triangulation().unwrap();
            let o = crate::args::objective(objective, None).unwrap();
            // Normalized costs are recomputed on the points read back: equal within the tolerance.
            let cost = Evaluator::new(&o, t.points()).cost(&t);
            assert!(trivolve_baselines::costs_agree(mesh["cost"].as_f64().unwrap(), cost), "{name}: {cost}");
            let e = run(args(pts.clone(), method, "mw", None)).unwrap_err();
            assert_eq!(e.exit_code(), 2);
            let text = e.to_string();
            assert!(text.contains("solves only") && !text.contains('\n'), "{text}");
        }
    }

    /// The exact MWT's hard family: a regular 60-gon with 5 points inside.
    fn hard_family(dir: &tempfile::TempDir) -> PathBuf {
        let pts: Vec<(f64, f64)> =
            trivolve_geom::generate::polygon_inner(60, 5, 1).iter().map(|p| (p.x, p.y)).collect();
        write_points(dir, "polygon-inner.txt", &pts)
    }

    fn read_json(path: &std::path::Path) -> Value {
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    #[test]
    fn mwt_of_the_hard_family_is_certified_with_the_feature_and_says_so_without() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("mwt.json");
        run(args(hard_family(&dir), MethodArg::Mwt, "mw", Some(out.clone()))).unwrap();
        let mesh = read_json(&out);
        let cost = mesh["cost"].as_f64().unwrap();
        if cfg!(feature = "exact") {
            assert_eq!(mesh["certified"], json!(true));
            assert!(mesh.get("lower_bound").is_none() && mesh.get("note").is_none(), "{}", mesh["note"]);
        } else {
            assert_eq!(mesh["certified"], json!(false));
            assert!(mesh["lower_bound"].as_f64().unwrap() <= cost);
            assert!(mesh["note"].as_str().unwrap().contains("--features exact"), "{}", mesh["note"]);
        }
    }

    #[cfg(feature = "exact")]
    #[test]
    fn exact_with_the_feature_certifies_the_papers_objective_at_the_exhaustive_optimum() {
        let dir = tempfile::tempdir().unwrap();
        let ten: Vec<(f64, f64)> = trivolve_geom::generate::uniform(10, 4).iter().map(|p| (p.x, p.y)).collect();
        let pts = write_points(&dir, "ten.txt", &ten);
        let objective = "0.33*mw + 0.33*mimas + 0.33*mamis";
        let (exact, exhaustive) = (dir.path().join("exact.json"), dir.path().join("exhaustive.json"));
        run(args(pts.clone(), MethodArg::Exact, objective, Some(exact.clone()))).unwrap();
        run(args(pts, MethodArg::Exhaustive, objective, Some(exhaustive.clone()))).unwrap();
        let (a, b) = (read_json(&exact), read_json(&exhaustive));
        assert_eq!((a["method"].clone(), a["certified"].clone()), (json!("exact"), json!(true)));
        let (ca, cb) = (a["cost"].as_f64().unwrap(), b["cost"].as_f64().unwrap());
        assert!(trivolve_baselines::costs_agree(ca, cb), "exact {ca} vs exhaustive {cb}");
        // Where the time went: every phase the priced path ran, in seconds.
        let phases = a["phases"].as_object().unwrap();
        for phase in ["start", "descent", "enumeration", "model", "pricing"] {
            assert!(phases[phase].as_f64().is_some_and(|s| s >= 0.0), "{phase}: {phases:?}");
        }
        assert!(b.get("phases").is_none());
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
}
