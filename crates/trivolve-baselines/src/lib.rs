//! `trivolve-baselines`: reference triangulations that the genetic optimizer
//! is measured against.
//!
//! | method | what | exact? |
//! |---|---|---|
//! | [`greedy`] | shortest compatible edge first, fast for 10^5 points | a classical heuristic |
//! | [`exhaustive`] | every triangulation enumerated, any objective, `N <=` [`EXHAUSTIVE_MAX_POINTS`] | optimal (the test oracle) |
//! | [`convex_dp`] | the `O(n^3)` polygon dynamic program, points in convex position, decomposable objectives | optimal |
//! | [`mwt`] | minimum weight triangulation: diamond test, LMT-skeleton, polygon DP per face | optimal when `certified` |
//! | [`seed_members`] | the seeded initial members of a run (Delaunay, greedy, the MWT when certified) | — |
//! | [`hill_climb`] | first-improvement flip hill-climbing (`trivolve_local`'s flip descent), any objective, to a flip-local optimum | a peer heuristic |
//! | [`anneal`] | simulated annealing over random flips, any objective, a budget of flip attempts | a peer heuristic |
//! | [`min_max_angle`] | Edelsbrunner, Tan and Waupotitsch's edge insertion, the criterion `mimaa` | optimal |
//! | [`max_min_height`] | Bern et al.'s edge insertion, the criterion `minheight` | optimal |
//! | [`min_max_length`] | Edelsbrunner and Tan: relative neighbourhood graph + bottleneck DP per face, the criterion `maxe` | optimal |
//! | `ip_optimum` (feature `exact`) | integer program over the empty triangles, any weighted sum of criteria, solved by HiGHS | optimal when `certified`, else a proven bound |
//! | [`exact_supported_front`] | two criteria: the supported points of the exact Pareto front (the integer program on a dichotomic sweep of weights, [`supported_points`]) and each criterion's optimum | exact when `certified` |
//!
//! All of them return a validated [`Triangulation`]; [`solve`] runs any of
//! them for an [`Objective`] and reports the objective's cost, whether the
//! result is proven optimal, and a proven lower bound when it is not
//! ([`Solution`]).
//!
//! **Architecture invariant.** No I/O, no clocks, no hidden randomness: every
//! result is a function of the points (and the objective; for [`anneal`] and
//! [`hill_climb`], of the start and the seed, and the anneal's budget of flip attempts). Geometric decisions use
//! the exact predicates of `trivolve-geom`; the comparisons of lengths that
//! decide which edges may be dropped are exact as well (module `exact`).
//! Weights and costs are floating-point sums.
//!
//! Work is spread over rayon's global thread pool (the diamond test, the
//! empty triangles, the skeleton's removal rounds, the faces); results never
//! depend on the number of threads.
//!
//! # What "certified" means
//!
//! A certified result is optimal for the objective as the criteria crate
//! computes it: every decision about which edges or triangles may be part of
//! an optimum is exact or rounded in the safe direction (the MWT's candidate
//! and skeleton tests keep every edge of every minimum weight triangulation),
//! and the remaining choice is made by exact dynamic programs or enumeration
//! over floating-point sums (the polynomial methods: by their papers'
//! theorems, with every geometric decision exact and the criterion's float
//! values compared by the DPs). Two triangulations whose costs differ by less
//! than the rounding of those sums (about 1e-15 relative) are not told apart;
//! either may be returned.
//!
//! # Tolerance policy
//!
//! Costs are sums of floats, added in an order that depends on the
//! algorithm, so two methods that find the same optimum (or two different
//! optimal triangulations of equal true cost, as on grids) can report costs
//! that differ in the last bits. Compare optima with [`costs_agree`]: a
//! relative tolerance of 1e-9 of the larger magnitude (with an absolute floor
//! of 1e-12 for costs near zero). Equal triangulations are compared with
//! [`Triangulation::canonical_triangles`].

mod anneal;
mod convex;
mod edge_insertion;
mod error;
mod exact;
mod exhaustive;
mod greedy;
mod grid;
mod hill_climb;
#[cfg(feature = "exact")]
mod ip;
mod maxmin_height;
mod minmax_angle;
mod minmax_length;
mod mwt;
mod seeds;
mod spatial;
mod supported;

use std::fmt;
use std::str::FromStr;

use trivolve_criteria::{Criterion, Evaluator, Objective};
use trivolve_geom::{PointSet, Triangulation};

pub use anneal::{anneal, anneal_observed, AnnealOptions, AnnealResult, OBSERVE_EVERY};
pub use convex::{convex_dp, is_convex_position};
pub use edge_insertion::EdgeInsertionResult;
pub use error::BaselineError;
pub use exhaustive::{exhaustive, for_each_triangulation, ExhaustiveResult, EXHAUSTIVE_MAX_POINTS};
pub use greedy::{greedy, greedy_until};
pub use hill_climb::{hill_climb, HillClimbResult};
#[cfg(feature = "exact")]
pub use ip::{ip_optimum, ip_relaxation_bound, IpOptions, IpResult, IpStats, Pruning};
pub use maxmin_height::max_min_height;
pub use minmax_angle::min_max_angle;
pub use minmax_length::{min_max_length, MinMaxLengthResult};
pub use mwt::{mwt, mwt_until, mwt_with, MwtOptions, MwtResult, MwtStats};
pub use seeds::{
    island_members, island_members_until, seed_members, seed_members_until, Seed, SeedList, SeedListError,
};
pub use supported::{
    exact_supported_front, supported_points, CriterionOptimum, FrontPoint, ReferenceFront, SweepPoint, TIE_WEIGHT,
};

/// A reference method, as `trivolve baseline --method` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Shortest compatible edge first ([`greedy`]): fast, no guarantee.
    Greedy,
    /// The minimum weight triangulation ([`mwt`]): certifiable for a positive multiple of `mw`;
    /// under any other objective it is only measured (uncertified).
    Mwt,
    /// Every triangulation enumerated ([`exhaustive`]), any objective, at most
    /// [`EXHAUSTIVE_MAX_POINTS`] points.
    Exhaustive,
    /// The polygon dynamic program ([`convex_dp`]) for points in convex position and decomposable
    /// objectives.
    ConvexDp,
    /// The integer program (feature `exact`).
    Exact,
    /// Delaunay: the lexicographic max-min angle triangulation (`mamia`).
    Delaunay,
    /// Edge insertion for the min-max angle (`mimaa`).
    MinMaxAngle,
    /// Edge insertion for the max-min height (`minheight`).
    MaxMinHeight,
    /// The relative neighbourhood graph and face DPs for the min-max length (`maxe`).
    MinMaxLength,
}

impl Method {
    /// Every method, in the order `--method` lists them.
    pub const ALL: [Method; 9] = [
        Method::Greedy,
        Method::Mwt,
        Method::Exhaustive,
        Method::ConvexDp,
        Method::Exact,
        Method::Delaunay,
        Method::MinMaxAngle,
        Method::MaxMinHeight,
        Method::MinMaxLength,
    ];

    /// The name `--method` takes (`greedy`, `convex-dp`, `mimaa`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Method::Greedy => "greedy",
            Method::Mwt => "mwt",
            Method::Exhaustive => "exhaustive",
            Method::ConvexDp => "convex-dp",
            Method::Exact => "exact",
            Method::Delaunay => "delaunay",
            Method::MinMaxAngle => "mimaa",
            Method::MaxMinHeight => "minheight",
            Method::MinMaxLength => "maxe",
        }
    }

    /// The one criterion a polynomial exact method solves (`delaunay`:
    /// `mamia`), or `None` for the methods that take any objective.
    pub fn solves_only(self) -> Option<Criterion> {
        match self {
            Method::Delaunay => Some(Criterion::Mamia),
            Method::MinMaxAngle => Some(Criterion::Mimaa),
            Method::MaxMinHeight => Some(Criterion::MinHeight),
            Method::MinMaxLength => Some(Criterion::Maxe),
            _ => None,
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Method::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
            format!("unknown method '{s}' (expected one of {})", names.join(", "))
        })
    }
}

/// A reference triangulation with its cost under an objective.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The method that produced it.
    pub method: Method,
    /// The reference triangulation, validated.
    pub triangulation: Triangulation,
    /// The objective's cost of `triangulation` ([`Evaluator::cost`]).
    pub cost: f64,
    /// Whether `triangulation` is proven to minimize the objective.
    pub certified: bool,
    /// A proven lower bound on the minimum cost: equal to `cost` when
    /// certified, `None` when nothing is known (greedy; MWT under another
    /// objective than the weight).
    pub lower_bound: Option<f64>,
    /// Wall seconds per phase of the method, in the order they ran (only
    /// `Exact` reports them: `start`, `descent`, `enumeration`, `model`,
    /// `pricing`, `fixing`, `program`), for the report: nothing decides on them.
    pub phases: Vec<(&'static str, f64)>,
}

impl Solution {
    /// A proven optimum: certified, its cost its own lower bound.
    fn optimal(method: Method, triangulation: Triangulation, cost: f64) -> Solution {
        Solution { method, triangulation, cost, certified: true, lower_bound: Some(cost), phases: Vec::new() }
    }
}

/// Limits that apply to some methods.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveOptions {
    /// `Exact`: stop the solver after this many seconds with the best
    /// triangulation found and the proven bound (uncertified). The others
    /// ignore it.
    pub time_limit_seconds: Option<f64>,
}

/// Runs `method` on `points` for `objective`, without limits ([`solve_with`]).
pub fn solve(method: Method, points: &PointSet, objective: &Objective) -> Result<Solution, BaselineError> {
    solve_with(method, points, objective, &SolveOptions::default())
}

/// Runs `method` on `points` for `objective`.
///
/// - `Greedy` ignores the objective (it is the classical greedy
///   triangulation) and is never certified.
/// - `Mwt` computes the minimum weight triangulation; it is certified for the
///   objective only when the objective is the plain weight (`mw`, possibly
///   scaled by a positive weight or normalized), and then its lower bound is
///   the MWT's.
/// - `Exhaustive` and `ConvexDp` optimize the objective itself.
/// - `Exact` optimizes any weighted sum by the integer program (module `ip`);
///   without the cargo feature `exact` it is [`BaselineError::NotEnabled`].
/// - `Delaunay`, `MinMaxAngle`, `MaxMinHeight` and `MinMaxLength` are exact
///   polynomial algorithms for one criterion each ([`Method::solves_only`]),
///   always certified; any other objective is
///   [`BaselineError::OtherObjective`] ([`check_solves`]).
///
/// ```
/// use trivolve_baselines::{solve, Method};
/// use trivolve_criteria::Objective;
/// use trivolve_geom::{generate, PointSet};
/// let set = PointSet::new(generate::uniform(9, 4)).unwrap().points;
/// let mw = Objective::parse("mw").unwrap();
/// let best = solve(Method::Exhaustive, &set, &mw).unwrap();
/// let mwt = solve(Method::Mwt, &set, &mw).unwrap();
/// assert!(best.certified && mwt.certified);
/// assert!(trivolve_baselines::costs_agree(best.cost, mwt.cost));
/// ```
pub fn solve_with(
    method: Method,
    points: &PointSet,
    objective: &Objective,
    options: &SolveOptions,
) -> Result<Solution, BaselineError> {
    let eval = Evaluator::new(objective, points);
    match method {
        Method::Greedy => {
            let t = greedy(points)?;
            let cost = eval.cost(&t);
            Ok(Solution { method, triangulation: t, cost, certified: false, lower_bound: None, phases: Vec::new() })
        }
        Method::Mwt => {
            let r = mwt(points)?;
            let cost = eval.cost(&r.triangulation);
            let scale = plain_weight_scale(&eval);
            let (certified, lower_bound) = match scale {
                Some(s) => (r.certified, Some(if r.certified { cost } else { s * r.lower_bound })),
                None => (false, None),
            };
            Ok(Solution { method, triangulation: r.triangulation, cost, certified, lower_bound, phases: Vec::new() })
        }
        Method::Exhaustive => {
            let r = exhaustive(points, objective)?;
            Ok(Solution::optimal(method, r.triangulation, r.cost))
        }
        Method::ConvexDp => {
            let (t, cost) = convex_dp(points, objective)?;
            Ok(Solution::optimal(method, t, cost))
        }
        Method::Exact => exact(points, objective, options),
        Method::Delaunay | Method::MinMaxAngle | Method::MaxMinHeight | Method::MinMaxLength => {
            check_solves(method, objective)?;
            let t = match method {
                Method::MinMaxAngle => min_max_angle(points)?.triangulation,
                Method::MaxMinHeight => max_min_height(points)?.triangulation,
                Method::MinMaxLength => min_max_length(points)?.triangulation,
                _ => trivolve_geom::delaunay(points),
            };
            let cost = eval.cost(&t);
            Ok(Solution::optimal(method, t, cost))
        }
    }
}

/// Whether `method` can optimize `objective`: always for the methods that
/// take any objective; for a polynomial exact method only its criterion
/// alone ([`Method::solves_only`]) with a positive weight (normalized or
/// not), no direction weights and no region, else
/// [`BaselineError::OtherObjective`].
pub fn check_solves(method: Method, objective: &Objective) -> Result<(), BaselineError> {
    let Some(criterion) = method.solves_only() else { return Ok(()) };
    let alone = match objective.terms() {
        [t] => {
            objective.combine() == trivolve_criteria::Combine::Sum
                && t.criterion == criterion
                && t.weight > 0.0
                && t.weight.is_finite()
                && t.edge_weights.is_empty()
                && t.region.is_empty()
        }
        _ => false,
    };
    if alone {
        Ok(())
    } else {
        Err(BaselineError::OtherObjective { method, solves: criterion.code(), objective: objective.to_string() })
    }
}

/// Whether `Method::Exact` can optimize `objective` in this build: `Err`
/// without the cargo feature `exact` ([`BaselineError::NotEnabled`]) and for
/// a product of criteria ([`BaselineError::NotDecomposable`]).
pub fn check_exact(objective: &Objective) -> Result<(), BaselineError> {
    if !cfg!(feature = "exact") {
        return Err(BaselineError::NotEnabled { method: Method::Exact, feature: "exact" });
    }
    if objective.combine() == trivolve_criteria::Combine::Product {
        return Err(BaselineError::NotDecomposable {
            method: Method::Exact,
            objective: objective.to_string(),
            why: PRODUCT_NOT_LINEAR,
        });
    }
    Ok(())
}

/// Why `Method::Exact` refuses a product.
const PRODUCT_NOT_LINEAR: &str =
    "a product of criteria is not linear in the chosen triangles and edges (use a weighted sum)";

#[cfg(feature = "exact")]
fn exact(points: &PointSet, objective: &Objective, options: &SolveOptions) -> Result<Solution, BaselineError> {
    check_exact(objective)?;
    let r = ip_optimum(points, objective, &IpOptions { time_limit_seconds: options.time_limit_seconds })?;
    Ok(Solution {
        method: Method::Exact,
        triangulation: r.triangulation,
        cost: r.cost,
        certified: r.certified,
        lower_bound: r.lower_bound,
        phases: r.phases,
    })
}

#[cfg(not(feature = "exact"))]
fn exact(_: &PointSet, _: &Objective, _: &SolveOptions) -> Result<Solution, BaselineError> {
    Err(BaselineError::NotEnabled { method: Method::Exact, feature: "exact" })
}

/// When the objective is `c * weight` for a constant `c > 0` (a single plain
/// `mw` term, any positive weight, normalized or not), returns `c`.
pub(crate) fn plain_weight_scale(eval: &Evaluator) -> Option<f64> {
    let o = eval.objective();
    let [t] = o.terms() else { return None };
    let plain = t.criterion == trivolve_criteria::Criterion::Mw && t.edge_weights.is_empty() && t.region.is_empty();
    let c = t.weight / eval.scales()[0];
    (o.combine() == trivolve_criteria::Combine::Sum && plain && c > 0.0 && c.is_finite()).then_some(c)
}

/// Whether two costs agree within the crate's tolerance: relative 1e-9 of
/// the larger magnitude, absolute 1e-12 near zero (see the
/// [tolerance policy](crate#tolerance-policy)).
pub fn costs_agree(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12
}
