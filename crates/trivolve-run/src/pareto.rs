//! `trivolve optimize --pareto`: a multi-objective run as a library. The
//! criteria list parsed, the options that make sense for a front resolved
//! (the others refused by name), the run on a thread pool of its own, and
//! what is computed from its front: the hypervolume and its history, the
//! knee point, FRONT.json and the report.
//!
//! **Hypervolume.** On the criteria normalized by their values on the
//! Delaunay triangulation and oriented for minimization (a max-criterion as
//! `-f / |f_Delaunay|`), against the reference point `w + 0.1 |w|` per
//! criterion, `w` the worst value over the final front and the references
//! (Delaunay, and greedy with `--preset default`): that is 1.1 x the worst
//! value of a min-criterion. The history (one value per generation) is
//! measured against the same point, so its last entry is the result's.
//!
//! **Knee.** With each criterion rescaled to [0, 1] over the front (its best
//! member 0, its worst 1), the member with the smallest sum of rescaled
//! values: in two dimensions, the member farthest below the line through the
//! two extremes; in three and four, farthest below the plane through the
//! unit points. Ties: the first in front order.
//!
//! Pure: nothing here prints, reads or writes files.

use std::sync::Arc;
use std::time::Duration;

use serde_json::{json, Value};
use trivolve_baselines::{greedy, solve, Method, Seed, SeedList};
use trivolve_criteria::{Combine, Criterion, Normalize, Objective, Term};
use trivolve_evolve::pareto::hypervolume::{hypervolume, reference_point};
use trivolve_evolve::pareto::{
    check_terms, optimize_pareto, Criteria, ParetoMember, ParetoProgress, ParetoResult, ParetoSpec, Selection,
};
use trivolve_evolve::{Region, StopFlag};
use trivolve_geom::{PointSet, Triangulation};

use crate::{Preset, RunError, RunOptions, PAPER_OBJECTIVE};

/// The flag the criteria list comes with, for errors.
const FLAG: &str = "--pareto";

/// `--pareto "mw,mamis[,...]"`: 2 to 4 terms of the objective grammar
/// (a criterion code with optional `[dir=...]` weights and `{...}` regions),
/// separated by commas outside brackets, braces and parentheses.
pub fn parse_criteria(text: &str) -> Result<Vec<Term>, RunError> {
    let mut pieces = Vec::new();
    let (mut depth, mut start) = (0i32, 0usize);
    for (i, ch) in text.char_indices() {
        match ch {
            '[' | '{' | '(' => depth += 1,
            ']' | '}' | ')' => depth -= 1,
            ',' if depth == 0 => {
                pieces.push(&text[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    pieces.push(&text[start..]);
    let mut terms = Vec::with_capacity(pieces.len());
    for piece in pieces {
        let piece = piece.trim();
        if piece.is_empty() {
            return Err(RunError::option(FLAG, format!("an empty criterion in '{text}' (expected e.g. mw,mamis)")));
        }
        let o = Objective::parse(piece).map_err(|e| RunError::option(FLAG, format!("'{piece}': {e}")))?;
        if o.combine() != Combine::Sum || o.terms().len() != 1 || o.normalize() != Normalize::None {
            return Err(RunError::option(
                FLAG,
                format!("'{piece}' is not one criterion (each is a code with optional [dir=...] and {{regions}})"),
            ));
        }
        terms.extend(o.terms().iter().cloned());
    }
    check_terms(&terms).map_err(|e| RunError::option(FLAG, e.to_string()))?;
    Ok(terms)
}

/// `--pareto-selection crowding|hypervolume`: how survival truncates a front.
pub fn parse_selection(text: &str) -> Result<Selection, RunError> {
    Selection::ALL.into_iter().find(|s| s.name() == text.trim()).ok_or_else(|| {
        let names: Vec<&str> = Selection::ALL.iter().map(|s| s.name()).collect();
        RunError::option("--pareto-selection", format!("'{text}' is not one of {}", names.join(", ")))
    })
}

/// A multi-objective run ready to start.
#[derive(Clone, Debug)]
pub struct ParetoPlan {
    /// The criteria, in the order given.
    pub terms: Vec<Term>,
    /// Operators, islands, generations and seed.
    pub spec: ParetoSpec,
    /// `--time-limit` (the caller arms [`crate::TimeLimit`] with it).
    pub time_limit: Option<Duration>,
    /// Whether the greedy triangulation is seeded into every island (and is
    /// a reference of the hypervolume): with `--preset default`.
    pub seed_greedy: bool,
}

impl ParetoPlan {
    /// `criteria` parsed and `options` resolved for `points` points; the
    /// options a front has no use for are refused by their flag.
    pub fn new(options: &RunOptions, criteria: &str, points: usize) -> Result<ParetoPlan, RunError> {
        let terms = parse_criteria(criteria)?;
        let refuse = |flag: &str, why: &str| Err(RunError::option(flag, format!("not with --pareto ({why})")));
        if options.objective != PAPER_OBJECTIVE {
            return refuse("--objective", "the criteria of --pareto are the axes of the front");
        }
        if options.normalize.is_some() {
            return refuse("--normalize", "the criteria are always normalized by their Delaunay values");
        }
        if options.tournament.is_some() {
            return refuse("--tournament", "parents are chosen by NSGA-II's crowded tournaments");
        }
        if options.elitism.is_some() {
            return refuse("--elitism", "NSGA-II keeps the best half of parents and children");
        }
        if options.stagnation {
            return refuse("--stagnation", "it watches one best cost");
        }
        if options.target.is_some() {
            return refuse("--target", "a target is one cost");
        }
        if options.initial.is_some() {
            return refuse("--initial", "Delaunay and greedy are seeded with --preset default, nothing with paper");
        }
        if options.no_partition_crossover {
            return refuse("--no-partition-crossover", "a front always uses the DeWall crossover");
        }
        if options.vertex_order.is_some() {
            return refuse("--vertex-order", "a front's islands work in the input's numbering");
        }
        let run = options.resolve_for(points)?;
        let spec = ParetoSpec {
            evolve: run.evolve,
            archipelago: run.archipelago,
            generations: run.termination.generations,
            seed: run.seed,
            selection: Selection::default(),
        };
        spec.validate().map_err(|e| RunError::option(format!("--{}", e.field.replace('_', "-")), e.reason))?;
        Ok(ParetoPlan {
            terms,
            spec,
            time_limit: run.termination.time_limit,
            seed_greedy: options.preset == Preset::Default,
        })
    }

    /// The plan with survival truncating by `selection` (`--pareto-selection`).
    pub fn with_selection(mut self, selection: Selection) -> ParetoPlan {
        self.spec.selection = selection;
        self
    }

    /// The seeded members of every island on `region`, as a job spec lists
    /// them: Delaunay when the spec seeds it, greedy with `--preset default`
    /// on a convex hull only (what [`ParetoPlan::execute`] seeds).
    pub fn seed_list(&self, region: Region<'_>) -> SeedList {
        let mut seeds = Vec::new();
        if self.spec.evolve.seed_delaunay {
            seeds.push(Seed::Delaunay);
        }
        if self.seed_greedy && matches!(region, Region::Hull(_)) {
            seeds.push(Seed::Greedy);
        }
        // Neither kind depends on the objective, and neither is repeated.
        SeedList::new(seeds, &Objective::single(Criterion::Mw)).unwrap_or_default()
    }

    /// Runs on `threads` threads (None: all cores; the result is the same
    /// for any number) until the generations are done or `stop` is raised;
    /// `progress` is called after every epoch. On a domain the criteria are
    /// normalized by its constrained Delaunay triangulation, which every
    /// island seeds, and no greedy member is seeded (it triangulates the
    /// convex hull), as for one objective on a domain.
    pub fn execute<'a>(
        &self,
        region: impl Into<Region<'a>>,
        threads: Option<usize>,
        stop: &StopFlag,
        progress: impl FnMut(&ParetoProgress) + Send,
    ) -> Result<ParetoOutcome, RunError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| RunError::option("--threads", e.to_string()))?;
        let region = region.into();
        pool.install(|| {
            let reference = region.delaunay();
            let criteria = Arc::new(
                Criteria::new(self.terms.clone(), &reference).map_err(|e| RunError::option(FLAG, e.to_string()))?,
            );
            let mut references = vec![("Delaunay".to_string(), ParetoMember::new(reference, &criteria))];
            let mut seeded = Vec::new();
            if let (true, Region::Hull(points)) = (self.seed_greedy, region) {
                let g = greedy(points).map_err(|e| RunError::Seeds(e.to_string()))?;
                seeded.push(g.clone());
                references.push(("greedy".to_string(), ParetoMember::new(g, &criteria)));
            }
            let result = optimize_pareto(region, criteria.clone(), &self.spec, &seeded, stop, progress);
            Ok(ParetoOutcome::new(result, criteria, references))
        })
    }
}

/// A finished (or stopped) multi-objective run and its measures.
#[derive(Clone, Debug)]
pub struct ParetoOutcome {
    /// The front and the history.
    pub result: ParetoResult,
    /// The criteria, prepared for the run's points.
    pub criteria: Arc<Criteria>,
    /// The reference triangulations, named: Delaunay, and greedy with `--preset default`.
    pub references: Vec<(String, ParetoMember)>,
    /// The hypervolume's reference point (see the module documentation).
    pub reference_point: Vec<f64>,
    /// The front's hypervolume.
    pub hypervolume: f64,
    /// The hypervolume of the front after each generation (entry 0: the
    /// initial populations), against the same reference point.
    pub hypervolume_history: Vec<f64>,
    /// The knee point's index in the front (see the module documentation).
    pub knee: Option<usize>,
}

impl ParetoOutcome {
    fn new(result: ParetoResult, criteria: Arc<Criteria>, references: Vec<(String, ParetoMember)>) -> Self {
        let front: Vec<Vec<f64>> = result.front.iter().map(|m| m.values.clone()).collect();
        let seen = front.iter().chain(references.iter().map(|r| &r.1.values)).map(Vec::as_slice);
        let point = reference_point(seen, criteria.len());
        let hypervolume = hypervolume(&front, &point);
        let hypervolume_history = result.history.iter().map(|f| self::hypervolume(f, &point)).collect();
        let knee = knee(&front);
        ParetoOutcome { result, criteria, references, reference_point: point, hypervolume, hypervolume_history, knee }
    }
}

/// The knee of a front of oriented values (see the module documentation).
pub fn knee(front: &[Vec<f64>]) -> Option<usize> {
    let first = front.first()?;
    let m = first.len();
    let lo: Vec<f64> = (0..m).map(|c| front.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> = (0..m).map(|c| front.iter().map(|v| v[c]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let score =
        |v: &[f64]| -> f64 { (0..m).map(|c| if hi[c] > lo[c] { (v[c] - lo[c]) / (hi[c] - lo[c]) } else { 0.0 }).sum() };
    let mut best = 0;
    for (i, v) in front.iter().enumerate().skip(1) {
        if score(v) < score(&front[best]) {
            best = i;
        }
    }
    Some(best)
}

/// FRONT.json: `{"points": [[x, y], ...], "criteria": [names], "members":
/// [{"criteria": {name: raw value, ...}, "triangles": [[a, b, c], ...]}, ...]}`,
/// members in front order (by the first criterion, best first), one per line.
/// As BEST.json does, a terrain's points are `[x, y, z]` and a domain's
/// front adds `"segments": [[a, b], ...]` and `"holes": [[x, y], ...]` after
/// the points (written by the same code, `formats::shared_geometry_json`).
pub fn front_json(region: Region<'_>, outcome: &ParetoOutcome) -> String {
    let members = outcome.result.front.iter().map(|m| (m.raw.as_slice(), &m.tri));
    front_json_of(region, &outcome.criteria.names(), members)
}

/// [`front_json`] of any front of `region`: the criteria's `names` and each
/// member's raw values and mesh, in front order (`trivolve result` writes a
/// cluster job's front with it).
pub fn front_json_of<'a>(
    region: Region<'_>,
    names: &[String],
    members: impl IntoIterator<Item = (&'a [f64], &'a Triangulation)>,
) -> String {
    let domain = match region {
        Region::Domain(cdt) => cdt.domain().map(|d| &**d),
        Region::Hull(_) => None,
    };
    let mut s = String::from("{\n");
    s.push_str(&trivolve_geom::formats::shared_geometry_json(region.points(), domain));
    s.push_str(&format!("  \"criteria\": {},\n", json!(names)));
    s.push_str("  \"members\": [");
    let mut empty = true;
    for (i, (raw, tri)) in members.into_iter().enumerate() {
        // By hand, so each member's criteria keep the order of the list.
        let criteria: Vec<String> = names.iter().zip(raw).map(|(n, v)| format!("{}: {}", json!(n), json!(v))).collect();
        s.push_str(if i == 0 { "\n    " } else { ",\n    " });
        s.push_str(&format!(
            "{{\"criteria\": {{{}}}, \"triangles\": {}}}",
            criteria.join(", "),
            json!(tri.triangles())
        ));
        empty = false;
    }
    s.push_str(if empty { "]\n}\n" } else { "\n  ]\n}\n" });
    s
}

/// The best triangulation known for each plain criterion that has an exact
/// method: `mamia` (Delaunay), `mimaa`, `minheight`, `maxe` (edge insertion,
/// the relative neighbourhood graph) and `mw` (the MWT, when it certifies).
/// Returns (criterion index, method name, member). The others have no
/// single-criterion optimum here.
pub fn single_criterion_optima(points: &PointSet, criteria: &Criteria) -> Vec<(usize, String, ParetoMember)> {
    let mut out = Vec::new();
    for (i, t) in criteria.terms().iter().enumerate() {
        if !t.region.is_empty() || !t.edge_weights.is_empty() {
            continue;
        }
        let method = match t.criterion {
            Criterion::Mw => Method::Mwt,
            c => match Method::ALL.into_iter().find(|m| m.solves_only() == Some(c)) {
                Some(m) => m,
                None => continue,
            },
        };
        if let Ok(s) = solve(method, points, &Objective::single(t.criterion)) {
            if s.certified {
                out.push((i, method.name().to_string(), ParetoMember::new(s.triangulation, criteria)));
            }
        }
    }
    out
}

/// The run's report: the spec, the front's measures and the hypervolume history.
pub fn pareto_report(plan: &ParetoPlan, outcome: &ParetoOutcome) -> Value {
    let r = &outcome.result;
    json!({
        "trivolve_version": env!("CARGO_PKG_VERSION"),
        "criteria": outcome.criteria.names(),
        "scales": outcome.criteria.scales(),
        "seed": plan.spec.seed,
        "evolve": plan.spec.evolve,
        "archipelago": plan.spec.archipelago,
        "generations": r.generations,
        "stop": r.stop,
        "front_size": r.front.len(),
        "hypervolume": outcome.hypervolume,
        "reference_point": outcome.reference_point,
        "knee": outcome.knee,
        "references": outcome.references.iter().map(|(n, m)| json!({"name": n, "values": m.values})).collect::<Vec<_>>(),
        "hypervolume_history": outcome.hypervolume_history,
        "front_size_history": r.history.iter().map(Vec::len).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(text: &str) -> String {
        parse_criteria(text).unwrap_err().to_string()
    }

    #[test]
    fn criteria_lists_parse_with_regions_and_refuse_bad_lists_clearly() {
        let t = parse_criteria("mw{box(0,0,1,1)}, mamis").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].to_string(), "mw{box(0,0,1,1)}");
        assert_eq!(message("mw"), "--pareto: a Pareto front needs 2 to 4 criteria, got 1");
        assert_eq!(message("mw,mamis,mimas,msr,mine"), "--pareto: a Pareto front needs 2 to 4 criteria, got 5");
        assert_eq!(message("mw,mamis,mw"), "--pareto: criterion 'mw' is given twice");
        assert!(
            message("mw,mamiss").starts_with("--pareto: 'mamiss': unknown criterion 'mamiss'"),
            "{}",
            message("mw,mamiss")
        );
        assert!(message("mw,0.5*mamis").contains("has a weight"), "{}", message("mw,0.5*mamis"));
        assert!(message("mw,mamis+msr").contains("is not one criterion"));
        assert!(message("mw,,mamis").contains("an empty criterion"));
    }

    #[test]
    fn options_without_meaning_for_a_front_are_refused_by_flag() {
        let with = |o: RunOptions| ParetoPlan::new(&o, "mw,mamis", 50).unwrap_err().to_string();
        let e = with(RunOptions { elitism: Some(2), ..RunOptions::default() });
        assert!(e.starts_with("--elitism: not with --pareto"), "{e}");
        let e = with(RunOptions { objective: "mw".into(), ..RunOptions::default() });
        assert!(e.starts_with("--objective: not with --pareto"), "{e}");
        let e = with(RunOptions { target: Some(1.0), ..RunOptions::default() });
        assert!(e.starts_with("--target: not with --pareto"), "{e}");
        ParetoPlan::new(&RunOptions::default(), "mw,mamis", 50).unwrap();
    }

    #[test]
    fn the_knee_is_the_member_farthest_below_the_line_between_the_extremes() {
        let front = vec![vec![0.0, 4.0], vec![1.0, 3.5], vec![1.5, 1.0], vec![4.0, 0.0]];
        assert_eq!(knee(&front), Some(2));
        assert_eq!(knee(&[]), None);
    }

    #[test]
    fn a_selection_is_named_and_a_plans_seeds_are_what_execute_seeds() {
        assert_eq!(parse_selection("hypervolume").unwrap(), Selection::Hypervolume);
        assert_eq!(parse_selection(" crowding ").unwrap(), Selection::Crowding);
        let e = parse_selection("best").unwrap_err().to_string();
        assert_eq!(e, "--pareto-selection: 'best' is not one of crowding, hypervolume");
        let plan = ParetoPlan::new(&RunOptions::default(), "mw,mamis", 50).unwrap();
        let points = PointSet::new(trivolve_geom::generate::uniform(50, 1)).unwrap().points;
        let hull = Region::Hull(&points);
        assert_eq!(plan.seed_list(hull).seeds(), [Seed::Delaunay, Seed::Greedy], "--preset default");
        // On a domain greedy is not seeded: it triangulates the convex hull.
        let spec =
            trivolve_geom::DomainSpec { segments: vec![[0, 1]], holes: vec![], fill: trivolve_geom::Fill::ConvexHull };
        let cdt = trivolve_geom::constrained_delaunay(&points, &spec).unwrap();
        assert_eq!(plan.seed_list(Region::Domain(&cdt)).seeds(), [Seed::Delaunay]);
        assert_eq!(plan.clone().with_selection(Selection::Hypervolume).spec.selection, Selection::Hypervolume);
        let paper = RunOptions { preset: Preset::Paper, ..RunOptions::default() };
        let plan = ParetoPlan::new(&paper, "mw,mamis", 50).unwrap();
        assert_eq!(plan.seed_list(hull).seeds(), [] as [Seed; 0], "the paper's preset seeds nothing");
    }
}
