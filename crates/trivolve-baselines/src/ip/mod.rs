//! The optimum of any weighted sum of criteria by an integer program over
//! triangles (Dantzig, Hoffman and Hu), solved by HiGHS (feature `exact`).
//!
//! # The model
//!
//! - One binary `x_t` per *empty triangle* (no point inside it or on its sides
//!   other than its corners) and one binary `x_e` per candidate edge (a pair
//!   whose open segment holds no point).
//! - For every candidate edge `e` and each of its two sides,
//!   `sum(x_t : t on that side of e) = x_e`: a chosen edge is covered exactly
//!   once on each side; a hull edge is fixed to 1 and covered once on its
//!   inner side only. The 0/1 solutions are exactly the triangulations (the
//!   number of chosen triangles over a point is locally constant, and 1 next
//!   to the hull).
//! - Sum criteria are linear: an edge term puts `coef * value(e)` on `x_e`, a
//!   triangle term `coef * value(t)` on `x_t` (regions and direction weights
//!   only change the values: an item outside the term's region gets 0).
//! - Each extreme criterion gets one continuous `z` with the term's
//!   coefficient, bounded by the chosen items:
//!   - a maximum over triangles to be minimized (`mimaa`, `mimar`,
//!     `maxaspect`, `maxecc`): one aggregated row per edge side,
//!     `z >= sum(value(t) x_t : t on that side)` (exactly one such triangle
//!     is chosen when the edge is, none otherwise; this dominates the
//!     per-triangle rows `z >= value(t) x_t` and has fewer rows);
//!   - a minimum over triangles to be maximized (`mamia`, `mamir`,
//!     `minheight`): per edge side, `z + sum((U - value(t)) x_t) <= U`, with
//!     `U` an upper bound on the optimum's value (the smallest, over the hull
//!     edges, of the largest value on the edge's inner side);
//!   - edges: `z >= value(e) x_e` (`maxe`) or `z + (U - value(e)) x_e <= U`
//!     (`mine`, `U` the shortest hull edge);
//!   - with a region, a minimum over no chosen item is 0, as the criteria
//!     crate defines it: `z <= U * sum(x_i : i in the region)`.
//!
//! # Pruning
//!
//! Only where a proof holds for the objective:
//!
//! | rule | removes | valid for |
//! |---|---|---|
//! | diamond test (module `mwt::candidates`) | pairs in no minimum weight triangulation | `c * mw`, `c > 0`, no region, no direction weights (normalized or not) |
//! | LMT-skeleton (module `mwt::lmt`) | edges in no locally minimal triangulation; fixes the certain edges to 1 | the same |
//! | reduced-cost fixing (module `ip::priced`) | triangles whose LP reduced cost proves every solution using them costlier than a triangulation found | every objective whose terms are all sums (any criteria, regions, direction weights), without the rows above |
//!
//! Every other objective starts from every empty triangle: `O(N^2)` of them
//! for uniform points, `O(N^3)` in convex position. A sum of criteria (the
//! paper's objectives) is then solved by pricing (module `ip::priced`): its
//! LP by column generation over those triangles, then the integer program
//! over the ones reduced-cost fixing keeps; the extreme criteria's
//! programs are solved whole.
//!
//! # Determinism and certification
//!
//! HiGHS runs on one thread with a fixed seed, on a model built in a fixed
//! order from the points, so the same input gives the same triangulation
//! (unless a time limit stops the search: where it stops depends on the
//! machine). The solver closes the gap to a relative `1e-9` (the crate's
//! [tolerance policy](crate#tolerance-policy)); its answer is then
//! `certified`. The reported cost is always the criteria crate's
//! [`Evaluator::cost`] of the triangulation returned, never the solver's
//! objective value.
//!
//! # The time limit
//!
//! The time limit bounds the whole path, not only HiGHS: every phase (the
//! start triangulation, the flip descent, the enumeration of the empty
//! triangles, the model's costs, each pricing round, the fixing, the
//! integer program; module `clock`) checks the deadline, and each HiGHS
//! solve gets what is left of it. Past it, the answer is the best
//! triangulation found so far (at worst the better of the Delaunay and
//! greedy triangulations, then their flip descent for a sum of criteria),
//! uncertified, with the best bound proven by then: the solver's, the
//! pricing's Lagrangian bound, or, before any model exists, a bound from the
//! criteria's ranges alone ([`trivial_bound`]). Without a time limit the
//! deadline never passes: clocks are read only for the per-phase seconds
//! reported in [`IpResult::phases`], and no clock decides anything.

use highs::{Col, HighsModelStatus, HighsSolutionStatus, RowProblem, Sense};
use trivolve_criteria::{Criterion, Evaluator, Extreme, Kind, Objective};
use trivolve_geom::{convex_hull, PointSet, Triangulation};

use crate::grid::Grid;
use crate::mwt::candidates::diamond_candidates;
use crate::mwt::empty::empty_triangles;
use crate::mwt::lmt::{Lmt, Status};
use crate::{BaselineError, Method};

mod clock;
mod priced;

use clock::{Clock, Phase};

/// Limits of the integer program.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IpOptions {
    /// Stop after this many seconds (wall clock, every phase; see the module
    /// doc) and return the best triangulation found, uncertified, with the
    /// best bound proven.
    pub time_limit_seconds: Option<f64>,
}

/// Which proven pruning was applied before solving.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pruning {
    /// Every empty triangle of the set is a variable.
    None,
    /// Diamond test and LMT-skeleton (the objective is a positive multiple of `mw`).
    MinWeight,
}

/// The size of the integer program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IpStats {
    /// Which proven pruning shrank the program.
    pub pruning: Pruning,
    /// Edge variables (binary: the edge is in the triangulation).
    pub edges: usize,
    /// Triangle variables (binary: the empty triangle is in the triangulation).
    pub triangles: usize,
    /// Edges fixed to 1 (hull, and the LMT-skeleton's certain edges).
    pub fixed_edges: usize,
    /// Continuous variables, one per extreme term (its `z`, bounded by the chosen items).
    pub extremes: usize,
    /// Constraint rows.
    pub rows: usize,
    /// Triangles the LP by pricing generated (module `ip::priced`); 0 when
    /// the whole program was solved.
    pub generated: usize,
    /// Pricing rounds of that LP (each one solve of the restricted LP).
    pub rounds: usize,
}

/// The optimum of the integer program, or the best found with a bound.
#[derive(Clone, Debug)]
pub struct IpResult {
    /// The triangulation found, validated: optimal when `certified`.
    pub triangulation: Triangulation,
    /// [`Evaluator::cost`] of `triangulation`.
    pub cost: f64,
    /// Whether the solver proved `triangulation` optimal.
    pub certified: bool,
    /// A proven lower bound on the optimum (`== cost` when certified; `None`
    /// when the solver stopped before it had one).
    pub lower_bound: Option<f64>,
    /// The size of the program solved.
    pub stats: IpStats,
    /// Wall seconds per phase, in the order they ran (`start`, `descent`,
    /// `enumeration`, `model`, `pricing`, `fixing`, `program`; those that
    /// ran): for the report only, nothing decides on them.
    pub phases: Vec<(&'static str, f64)>,
}

impl IpResult {
    /// The answer when the deadline passed before a solver did better: the
    /// best triangulation found with the best bound proven.
    fn stopped(found: (f64, Triangulation), bound: Option<f64>, stats: IpStats, clock: &mut Clock) -> IpResult {
        let (cost, triangulation) = found;
        IpResult {
            triangulation,
            cost,
            certified: false,
            lower_bound: bound.map(|b| b.min(cost)),
            stats,
            phases: clock.timings(),
        }
    }
}

impl IpStats {
    /// The size of a program never built.
    fn empty(pruning: Pruning) -> IpStats {
        IpStats { pruning, edges: 0, triangles: 0, fixed_edges: 0, extremes: 0, rows: 0, generated: 0, rounds: 0 }
    }
}

/// The solver's relative optimality gap for a certified answer.
const GAP: f64 = 1e-9;

fn internal(detail: impl Into<String>) -> BaselineError {
    BaselineError::Internal { what: "integer program", detail: detail.into() }
}

fn refuse(objective: &Objective, why: &'static str) -> BaselineError {
    BaselineError::NotDecomposable { method: Method::Exact, objective: objective.to_string(), why }
}

/// The triangulation of `points` minimizing `objective` (a weighted sum of
/// criteria; products are refused), by the integer program above.
///
/// ```
/// use trivolve_baselines::{exhaustive, ip_optimum, costs_agree, IpOptions};
/// use trivolve_criteria::Objective;
/// use trivolve_geom::{generate, PointSet};
/// let set = PointSet::new(generate::uniform(10, 3)).unwrap().points;
/// let o = Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap();
/// let ip = ip_optimum(&set, &o, &IpOptions::default()).unwrap();
/// assert!(ip.certified);
/// assert!(costs_agree(ip.cost, exhaustive(&set, &o).unwrap().cost));
/// ```
pub fn ip_optimum(points: &PointSet, objective: &Objective, options: &IpOptions) -> Result<IpResult, BaselineError> {
    optimum(points, objective, &mut Clock::new(options.time_limit_seconds), true)
}

/// The LP relaxation's optimum: a lower bound on the optimum of `objective`
/// (Yousefi and Young observed it tight in practice for `mw`). Nothing is
/// rounded; only the bound is returned (past the time limit: the best bound
/// proven by then).
pub fn ip_relaxation_bound(
    points: &PointSet,
    objective: &Objective,
    options: &IpOptions,
) -> Result<f64, BaselineError> {
    let r = optimum(points, objective, &mut Clock::new(options.time_limit_seconds), false)?;
    r.lower_bound.ok_or_else(|| internal("the LP relaxation stopped without a bound"))
}

/// [`ip_optimum`] (`integral`) or the LP relaxation's bound, on `clock`.
fn optimum(
    points: &PointSet,
    objective: &Objective,
    clock: &mut Clock,
    integral: bool,
) -> Result<IpResult, BaselineError> {
    let eval = Evaluator::new(objective, points);
    crate::check_exact(objective)?;
    check_terms(&eval)?;
    let pruning = if crate::plain_weight_scale(&eval).is_some() { Pruning::MinWeight } else { Pruning::None };
    if pruning == Pruning::None && priced::applies(&eval) {
        return priced::solve(points, &eval, clock, integral, true);
    }
    clock.enter(Phase::Start);
    let start = start(points, &eval);
    let stopped = |clock: &mut Clock, start: (f64, Triangulation), stats: IpStats| {
        Ok(IpResult::stopped(start, trivial_bound(points, &eval), stats, clock))
    };
    let empty_stats = IpStats::empty(pruning);
    if clock.passed() {
        return stopped(clock, start, empty_stats);
    }
    clock.enter(Phase::Enumeration);
    let grid = Grid::new(points, 2.0);
    let Some(lmt) = candidate_graph(points, &grid, pruning, clock)? else {
        return stopped(clock, start, empty_stats);
    };
    let model = Model::whole(&lmt, pruning)?;
    if clock.passed() {
        return stopped(clock, start, empty_stats);
    }
    model.solve(points, &eval, clock, integral, start)
}

/// Refuses the criteria the model has no variables for.
fn check_terms(eval: &Evaluator) -> Result<(), BaselineError> {
    if eval.objective().terms().iter().any(|t| t.criterion.needs_heights()) {
        // Their items depend on both triangles at an edge, which this model has no variable for.
        return Err(refuse(
            eval.objective(),
            "terrain criteria (abn, maxabn, jnd, area3d, ipe, maxipe) are not in the integer program",
        ));
    }
    Ok(())
}

/// The better of the Delaunay and greedy triangulations, with its cost:
/// the answer when the solver stops without a better one.
///
/// It is not handed to HiGHS as a start: with one (HiGHS 1.x,
/// `Highs_setSolution`) a small mixed extreme model was reported optimal
/// at the start's cost, above the true optimum (see the mixture test on
/// `maxecc + mamir`).
fn start(points: &PointSet, eval: &Evaluator) -> (f64, Triangulation) {
    let delaunay = trivolve_geom::delaunay(points);
    let d = (eval.cost(&delaunay), delaunay);
    match crate::greedy(points) {
        Ok(g) => {
            let g = (eval.cost(&g), g);
            if g.0 < d.0 {
                g
            } else {
                d
            }
        }
        Err(_) => d,
    }
}

/// A lower bound on the objective over every triangulation of `points`
/// that needs no model: every item value of a planar criterion is `>= 0`,
/// so a term with a coefficient `>= 0` adds at least 0; an angle (degrees)
/// is at most 180, so a term with a negative coefficient adds at least
/// `coefficient * 180` per item, over at most `2 N - h - 2` triangles (`h`
/// points on the hull; one item for an extreme term). `None` when a
/// negative coefficient meets a criterion with no such ceiling.
fn trivial_bound(points: &PointSet, eval: &Evaluator) -> Option<f64> {
    let triangles = (2 * points.len()).saturating_sub(convex_hull(points).len() + 2) as f64;
    let mut bound = 0.0;
    for (term, &c) in eval.objective().terms().iter().zip(eval.coefficients()) {
        if !c.is_finite() {
            return None;
        }
        if c >= 0.0 {
            continue;
        }
        let kind = term.criterion.kind();
        if term.criterion.unit() != trivolve_criteria::Unit::Degrees || kind.on_edges() {
            return None;
        }
        let items = if kind == Kind::TriangleSum { triangles } else { 1.0 };
        bound += c * 180.0 * items;
    }
    Some(bound)
}

/// What the integer program made of the faces of the MWT's skeleton that
/// the polygon DP and the region search left ([`mwt_faces`]).
pub(crate) struct FaceSolution {
    /// The chosen triangles (counter-clockwise) when the solver proved them
    /// optimal; `None` when it stopped at its node limit.
    pub triangles: Option<Vec<[u32; 3]>>,
    /// A proven lower bound on the length of the edges every triangulation
    /// of those faces adds inside them (the skeleton edges not counted);
    /// `None` when the solver stopped before it had one.
    pub inner_bound: Option<f64>,
}

/// Work bounds of the MWT's face program (counts, never a clock).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FaceLimits {
    /// Faces whose empty triangles number more than this are not modelled.
    pub max_triangles: usize,
    /// The most branch-and-bound nodes before the solver gives up.
    pub max_nodes: usize,
}

/// The minimum weight triangulation of the faces of `lmt`'s skeleton whose
/// boundaries are `boundary` (half-edges with the face on their left: outer
/// cycles and holes), by the integer program restricted to them.
///
/// The model's triangles are the alive empty triangles inside those faces:
/// those on the left of a boundary half-edge, and, transitively, those on
/// the far side of a non-skeleton side of one already taken (no surviving
/// edge crosses a skeleton edge, so this never leaves the faces, and it
/// reaches every alive triangle in them: each edge-connected set of alive
/// triangles has a skeleton edge on its border, see the module `mwt`). The
/// skeleton edges are fixed; a skeleton edge is covered on the sides where
/// the model has triangles, a non-skeleton edge on both. The LMT-skeleton is
/// a proof for `mw` alone, which is the only objective this serves.
pub(crate) fn mwt_faces(
    lmt: &Lmt,
    boundary: &[(u32, u32)],
    limits: &FaceLimits,
) -> Result<Option<FaceSolution>, BaselineError> {
    let model = Model::faces(lmt, boundary);
    let triangles = model.tri_on.iter().filter(|&&on| on).count();
    if triangles > limits.max_triangles {
        return Ok(None);
    }
    let eval = Evaluator::new(&Objective::single(Criterion::Mw), lmt.ps);
    let limits = Limits { time_limit_seconds: None, max_nodes: Some(limits.max_nodes) };
    let out = model.run(&eval, || limits, true)?;
    let inner_bound = out.bound.map(|b| (b - out.fixed_cost).max(0.0));
    let triangles = match (out.optimal, out.chosen) {
        (true, Some(ts)) => Some(ts.into_iter().map(|t| lmt.tris[t]).collect()),
        _ => None,
    };
    Ok(Some(FaceSolution { triangles, inner_bound }))
}

/// The candidate graph the objective allows: for a positive multiple of
/// `mw`, the diamond test's pairs thinned by the LMT-skeleton; for any other
/// objective, every pair whose open segment holds no point, with every
/// empty triangle. `None` when the deadline passed first.
fn candidate_graph<'a>(
    points: &'a PointSet,
    grid: &'a Grid,
    pruning: Pruning,
    clock: &Clock,
) -> Result<Option<Lmt<'a>>, BaselineError> {
    let stop = || clock.passed();
    match pruning {
        Pruning::MinWeight => {
            let edges = diamond_candidates(points, grid, &stop);
            if clock.passed() {
                return Ok(None);
            }
            let mut lmt = Lmt::new(points, grid, edges);
            lmt.run();
            Ok(Some(lmt))
        }
        Pruning::None => {
            let Some(found) = empty_triangles(points, &stop) else { return Ok(None) };
            if clock.passed() {
                return Ok(None);
            }
            let lmt = Lmt::with_empty_triangles(points, grid, found)
                .ok_or_else(|| internal("a side of an empty triangle is no empty pair"))?;
            Ok(Some(lmt))
        }
    }
}

/// Work bounds of one solve.
#[derive(Clone, Copy, Debug, Default)]
struct Limits {
    /// Wall clock, kept by HiGHS (`--time-limit`).
    time_limit_seconds: Option<f64>,
    /// Branch-and-bound nodes (a count: the same answer on every machine).
    max_nodes: Option<usize>,
}

impl Limits {
    /// The time left on `clock` (none without a time limit), no node limit.
    fn of(clock: &Clock) -> Limits {
        Limits { time_limit_seconds: clock.remaining(), max_nodes: None }
    }
}

/// What HiGHS returned for a model.
struct Outcome {
    /// The solver closed the gap: `chosen` is optimal.
    optimal: bool,
    /// The chosen triangles (ids into `lmt.tris`) of the best solution found.
    chosen: Option<Vec<usize>>,
    /// A proven lower bound on the model's objective (the LP optimum for a relaxation).
    bound: Option<f64>,
    /// The cost of the edges fixed to 1, included in the objective and `bound`.
    fixed_cost: f64,
    stats: IpStats,
}

/// The objective on a model's variables ([`Model::values`]).
struct Values {
    /// Per candidate edge: the sum terms' coefficient of its variable.
    edge_cost: Vec<f64>,
    /// Per empty triangle: the sum terms' coefficient of its variable (0 off the model).
    tri_cost: Vec<f64>,
    /// Per term: the item value of every candidate edge (extreme edge terms only, else empty).
    edge_vals: Vec<Vec<Option<f64>>>,
    /// Per term: the item value of every triangle of the model (extreme triangle terms only, else empty).
    tri_vals: Vec<Vec<Option<f64>>>,
    /// Per term: its kind.
    kinds: Vec<Kind>,
}

fn set_option(r: Result<(), highs::TrySetOptionError>, name: &str) -> Result<(), BaselineError> {
    r.map_err(|_| internal(format!("HiGHS refused option {name}")))
}

/// The solver's options: one thread, a fixed seed, the gap of a certified
/// answer, and the limits.
fn set_options(model: &mut highs::Model, limits: &Limits) -> Result<(), BaselineError> {
    set_option(model.try_set_option("threads", 1), "threads")?;
    set_option(model.try_set_option("random_seed", 0), "random_seed")?;
    set_option(model.try_set_option("mip_rel_gap", GAP), "mip_rel_gap")?;
    set_option(model.try_set_option("mip_abs_gap", 0.0), "mip_abs_gap")?;
    if let Some(s) = limits.time_limit_seconds {
        set_option(model.try_set_option("time_limit", s.max(0.0)), "time_limit")?;
    }
    if let Some(n) = limits.max_nodes {
        set_option(model.try_set_option("mip_max_nodes", i32::try_from(n).unwrap_or(i32::MAX)), "mip_max_nodes")?;
    }
    Ok(())
}

/// The candidate graph with its empty triangles, and which variables exist.
struct Model<'m, 'a> {
    lmt: &'m Lmt<'a>,
    pruning: Pruning,
    /// Per candidate edge: whether it is a variable, and whether it is fixed to 1.
    edge_on: Vec<bool>,
    edge_fixed: Vec<bool>,
    /// Per candidate edge: which sides get a covering row (a hull edge only its inner one).
    side_on: Vec<[bool; 2]>,
    /// Per candidate edge: its inner side when it is a hull edge.
    hull_inner: Vec<Option<usize>>,
    tri_on: Vec<bool>,
}

impl<'m, 'a> Model<'m, 'a> {
    /// The model of the whole set: every surviving edge and alive triangle,
    /// the hull (and the LMT-skeleton's certain edges) fixed.
    fn whole(lmt: &'m Lmt<'a>, pruning: Pruning) -> Result<Model<'m, 'a>, BaselineError> {
        let points = lmt.ps;
        let m = lmt.edges.len();
        let edge_on: Vec<bool> = lmt.status.iter().map(|&s| s != Status::Impossible).collect();
        let mut edge_fixed: Vec<bool> = lmt.status.iter().map(|&s| s == Status::Certain).collect();
        let mut side_on = vec![[true; 2]; m];
        let mut hull_inner = vec![None; m];
        let hull = convex_hull(points);
        for k in 0..hull.len() {
            let (u, w) = (hull[k], hull[(k + 1) % hull.len()]);
            let e = lmt.edge_id(u, w).ok_or_else(|| internal(format!("hull edge {u}-{w} is no candidate")))?;
            edge_fixed[e as usize] = true;
            // The inside is on the left of u -> w: side 0 when u < w.
            side_on[e as usize][usize::from(u < w)] = false;
            hull_inner[e as usize] = Some(usize::from(u > w));
        }
        let tri_on = lmt.tri_alive.clone();
        Ok(Model { lmt, pruning, edge_on, edge_fixed, side_on, hull_inner, tri_on })
    }

    /// The model restricted to the triangles `keep` (and those of them it
    /// has): the edges of those triangles and the fixed edges.
    fn restricted(&self, keep: &[bool]) -> Model<'m, 'a> {
        let lmt = self.lmt;
        let tri_on: Vec<bool> = self.tri_on.iter().zip(keep).map(|(&on, &k)| on && k).collect();
        let mut edge_on: Vec<bool> = self.edge_on.iter().zip(&self.edge_fixed).map(|(&on, &f)| on && f).collect();
        for (t, _) in tri_on.iter().enumerate().filter(|&(_, &on)| on) {
            for e in lmt.tri_edges[t] {
                edge_on[e as usize] = true;
            }
        }
        Model {
            lmt,
            pruning: self.pruning,
            edge_on,
            edge_fixed: self.edge_fixed.clone(),
            side_on: self.side_on.clone(),
            hull_inner: self.hull_inner.clone(),
            tri_on,
        }
    }

    /// The model restricted to the skeleton faces bounded by `boundary` (see [`mwt_faces`]).
    fn faces(lmt: &'m Lmt<'a>, boundary: &[(u32, u32)]) -> Model<'m, 'a> {
        let m = lmt.edges.len();
        let mut tri_on = vec![false; lmt.tris.len()];
        // Half-edges (edge id, side) whose side is to be explored.
        let mut queue: Vec<(u32, usize)> =
            boundary.iter().filter_map(|&(a, b)| lmt.edge_id(a, b).map(|e| (e, usize::from(a > b)))).collect();
        while let Some((e, s)) = queue.pop() {
            for &t in lmt.side_tris(e, s) {
                let t = t as usize;
                if tri_on[t] || !lmt.tri_alive[t] {
                    continue;
                }
                tri_on[t] = true;
                let tv = lmt.tris[t];
                for k in 0..3 {
                    let (u, w) = (tv[k], tv[(k + 1) % 3]);
                    let Some(f) = lmt.edge_id(u, w) else { continue };
                    if lmt.status[f as usize] != Status::Certain {
                        // The triangle is on the left of u -> w; explore the left of w -> u.
                        queue.push((f, usize::from(w > u)));
                    }
                }
            }
        }
        let mut edge_on = vec![false; m];
        let mut side_on = vec![[false; 2]; m];
        for (t, tv) in lmt.tris.iter().enumerate() {
            if !tri_on[t] {
                continue;
            }
            for k in 0..3 {
                let (u, w) = (tv[k], tv[(k + 1) % 3]);
                if let Some(f) = lmt.edge_id(u, w) {
                    let f = f as usize;
                    edge_on[f] = true;
                    side_on[f][usize::from(u > w)] = true;
                    if lmt.status[f] != Status::Certain {
                        side_on[f] = [true; 2];
                    }
                }
            }
        }
        let edge_fixed: Vec<bool> = lmt.status.iter().map(|&s| s == Status::Certain).collect();
        Model { lmt, pruning: Pruning::MinWeight, edge_on, edge_fixed, side_on, hull_inner: vec![None; m], tri_on }
    }

    /// The objective's coefficients of the model's edge and triangle
    /// variables (sum terms) and the items' values of its extreme terms.
    fn values(&self, eval: &Evaluator) -> Result<Values, BaselineError> {
        let lmt = self.lmt;
        let points = lmt.ps;
        let pts = points.points();
        let n_terms = eval.objective().terms().len();
        let coef = eval.coefficients();
        check_terms(eval)?;
        let mut edge_cost = vec![0.0; lmt.edges.len()];
        let mut tri_cost = vec![0.0; lmt.tris.len()];
        let mut edge_vals: Vec<Vec<Option<f64>>> = vec![Vec::new(); n_terms];
        let mut tri_vals: Vec<Vec<Option<f64>>> = vec![Vec::new(); n_terms];
        let kinds: Vec<Kind> = eval.objective().terms().iter().map(|t| t.criterion.kind()).collect();
        for (k, kind) in kinds.iter().enumerate() {
            if kind.on_edges() {
                let vals: Vec<Option<f64>> =
                    lmt.edges.iter().map(|&(a, b)| eval.edge_item(k, points.point(a), points.point(b))).collect();
                if *kind == Kind::EdgeSum {
                    for (c, v) in edge_cost.iter_mut().zip(&vals) {
                        *c += coef[k] * v.unwrap_or(0.0);
                    }
                } else {
                    edge_vals[k] = vals;
                }
            }
        }
        if kinds.iter().any(|k| !k.on_edges()) {
            let mut buf = vec![None; n_terms];
            for (vals, kind) in tri_vals.iter_mut().zip(&kinds) {
                if matches!(kind, Kind::TriangleExtreme(_)) {
                    *vals = vec![None; lmt.tris.len()];
                }
            }
            for (t, &tv) in lmt.tris.iter().enumerate() {
                if !self.tri_on[t] {
                    continue;
                }
                eval.triangle_items(pts, tv, &mut buf);
                for (k, v) in buf.iter().enumerate() {
                    match kinds[k] {
                        Kind::TriangleSum => tri_cost[t] += coef[k] * v.unwrap_or(0.0),
                        Kind::TriangleExtreme(_) => tri_vals[k][t] = *v,
                        _ => {}
                    }
                }
            }
        }
        Ok(Values { edge_cost, tri_cost, edge_vals, tri_vals, kinds })
    }

    /// Builds the HiGHS model (integral, or its LP relaxation) and solves it
    /// within `limits` (asked once the model is built, so that the build's
    /// time counts against a time limit).
    fn run(&self, eval: &Evaluator, limits: impl Fn() -> Limits, integral: bool) -> Result<Outcome, BaselineError> {
        let lmt = self.lmt;
        let n_terms = eval.objective().terms().len();
        let coef = eval.coefficients();
        let Values { edge_cost, tri_cost, edge_vals, tri_vals, kinds } = self.values(eval)?;

        let mut p = RowProblem::default();
        let var = |p: &mut RowProblem, cost: f64, lo: f64, hi: f64| {
            if integral {
                p.add_integer_column(cost, lo..=hi)
            } else {
                p.add_column(cost, lo..=hi)
            }
        };
        let mut ecol: Vec<Option<Col>> = vec![None; lmt.edges.len()];
        let mut fixed_edges = 0;
        let mut fixed_cost = 0.0;
        for e in 0..lmt.edges.len() {
            if self.edge_on[e] {
                let lo = if self.edge_fixed[e] { 1.0 } else { 0.0 };
                fixed_edges += usize::from(self.edge_fixed[e]);
                if self.edge_fixed[e] {
                    fixed_cost += edge_cost[e];
                }
                ecol[e] = Some(var(&mut p, edge_cost[e], lo, 1.0));
            }
        }
        let mut tcol: Vec<Option<Col>> = vec![None; lmt.tris.len()];
        for t in 0..lmt.tris.len() {
            if self.tri_on[t] {
                tcol[t] = Some(var(&mut p, tri_cost[t], 0.0, 1.0));
            }
        }
        let mut rows = 0usize;
        let side_tris = |e: usize, s: usize| {
            lmt.side_tris(e as u32, s).iter().filter_map(|&t| tcol[t as usize].map(|c| (t as usize, c)))
        };
        for (e, &col) in ecol.iter().enumerate() {
            let Some(xe) = col else { continue };
            for s in 0..2 {
                if !self.side_on[e][s] {
                    // The outer side of a hull edge; its inner side must be covered once.
                    continue;
                }
                let mut row: Vec<(Col, f64)> = side_tris(e, s).map(|(_, c)| (c, 1.0)).collect();
                row.push((xe, -1.0));
                p.add_row(0.0..=0.0, &row);
                rows += 1;
            }
        }

        // Extreme terms.
        let mut extremes = 0;
        for k in 0..n_terms {
            let (on_edges, ext) = match kinds[k] {
                Kind::EdgeExtreme(x) => (true, x),
                Kind::TriangleExtreme(x) => (false, x),
                _ => continue,
            };
            if coef[k] == 0.0 {
                continue;
            }
            // A max to be minimized, or a min to be maximized: anything else is
            // not convex (no criterion of the table is).
            let minimize_max = match (ext, coef[k] > 0.0) {
                (Extreme::Max, true) => true,
                (Extreme::Min, false) => false,
                _ => return Err(refuse(eval.objective(), "an extreme criterion enters with the wrong sign")),
            };
            let regional = !eval.objective().terms()[k].region.is_empty();
            let vals = if on_edges { &edge_vals[k] } else { &tri_vals[k] };
            let live = |i: usize| if on_edges { ecol[i].is_some() } else { tcol[i].is_some() };
            let in_region: Vec<f64> = (0..vals.len()).filter(|&i| live(i)).filter_map(|i| vals[i]).collect();
            let upper = if minimize_max {
                f64::INFINITY
            } else if regional {
                in_region.iter().copied().fold(0.0, f64::max)
            } else {
                self.min_upper(on_edges, vals, &tcol)
            };
            extremes += 1;
            let z = if minimize_max { p.add_column(coef[k], 0.0..) } else { p.add_column(coef[k], 0.0..=upper) };
            if on_edges {
                for e in 0..lmt.edges.len() {
                    let (Some(xe), Some(v)) = (ecol[e], vals[e]) else { continue };
                    if minimize_max {
                        p.add_row(0.0.., [(z, 1.0), (xe, -v)]);
                        rows += 1;
                    } else if v < upper {
                        p.add_row(..=upper, [(z, 1.0), (xe, upper - v)]);
                        rows += 1;
                    }
                }
            } else {
                for (e, col) in ecol.iter().enumerate() {
                    if col.is_none() {
                        continue;
                    }
                    for s in 0..2 {
                        if !self.side_on[e][s] {
                            continue;
                        }
                        let mut row = vec![(z, 1.0)];
                        for (t, c) in side_tris(e, s) {
                            let Some(v) = vals[t] else { continue };
                            if minimize_max {
                                row.push((c, -v));
                            } else if v < upper {
                                row.push((c, upper - v));
                            }
                        }
                        if row.len() == 1 {
                            continue;
                        }
                        if minimize_max {
                            p.add_row(0.0.., &row);
                        } else {
                            p.add_row(..=upper, &row);
                        }
                        rows += 1;
                    }
                }
            }
            if regional && !minimize_max {
                // An empty minimum is 0.
                let mut row = vec![(z, 1.0)];
                for (i, v) in vals.iter().enumerate() {
                    let c = if on_edges { ecol[i] } else { tcol[i] };
                    if let (Some(c), Some(_)) = (c, v) {
                        row.push((c, -upper));
                    }
                }
                p.add_row(..=0.0, &row);
                rows += 1;
            }
        }
        let stats = IpStats {
            pruning: self.pruning,
            edges: ecol.iter().flatten().count(),
            triangles: tcol.iter().flatten().count(),
            fixed_edges,
            extremes,
            rows,
            generated: 0,
            rounds: 0,
        };

        let mut model =
            p.try_optimise(Sense::Minimise).map_err(|e| internal(format!("HiGHS refused the model: {e:?}")))?;
        let limits = limits();
        if limits.time_limit_seconds.is_some_and(|s| s <= 0.0) {
            // The deadline passed while the model was built: no solve.
            return Ok(Outcome { optimal: false, chosen: None, bound: None, fixed_cost, stats });
        }
        set_options(&mut model, &limits)?;
        let solved = model.try_solve().map_err(|e| internal(format!("HiGHS: {e:?}")))?;
        let status = solved.status();
        if !integral {
            return match status {
                HighsModelStatus::Optimal => Ok(Outcome {
                    optimal: true,
                    chosen: None,
                    bound: Some(solved.objective_value()),
                    fixed_cost,
                    stats,
                }),
                HighsModelStatus::ReachedTimeLimit => {
                    Ok(Outcome { optimal: false, chosen: None, bound: None, fixed_cost, stats })
                }
                s => Err(internal(format!("the LP relaxation ended with status {s:?}"))),
            };
        }
        let optimal = status == HighsModelStatus::Optimal;
        match status {
            HighsModelStatus::Optimal
            | HighsModelStatus::ReachedTimeLimit
            | HighsModelStatus::ReachedIterationLimit
            | HighsModelStatus::ReachedSolutionLimit
            | HighsModelStatus::ReachedInterrupt
            | HighsModelStatus::ReachedMemoryLimit => {}
            s => return Err(internal(format!("HiGHS ended with status {s:?}"))),
        }
        let dual = solved.double_info_value(c"mip_dual_bound").ok().filter(|b| b.is_finite());
        let chosen = (solved.primal_solution_status() == HighsSolutionStatus::Feasible).then(|| {
            let x = solved.get_solution();
            let cols = x.columns();
            (0..lmt.tris.len()).filter(|&t| tcol[t].is_some_and(|c| cols[c.index()] > 0.5)).collect()
        });
        Ok(Outcome { optimal, chosen, bound: dual, fixed_cost, stats })
    }

    /// Solves the model of the whole set: the optimum (or, stopped early,
    /// the better of the best found and `start`) with its bound (stopped
    /// before the solver had one: [`trivial_bound`]).
    fn solve(
        &self,
        points: &PointSet,
        eval: &Evaluator,
        clock: &mut Clock,
        integral: bool,
        start: (f64, Triangulation),
    ) -> Result<IpResult, BaselineError> {
        clock.enter(Phase::Program);
        let out = self.run(eval, || Limits::of(clock), integral)?;
        let stats = out.stats;
        let bound = out.bound.or_else(|| trivial_bound(points, eval));
        if !integral || !out.optimal && out.chosen.is_none() {
            return Ok(IpResult::stopped(start, bound, stats, clock));
        }
        let certified = out.optimal;
        let (cs, ts) = start;
        let (triangulation, cost) = match out.chosen {
            Some(ids) => {
                let tris: Vec<[u32; 3]> = ids.into_iter().map(|t| self.lmt.tris[t]).collect();
                let t = Triangulation::from_triangles(points.clone(), tris).map_err(|e| internal(e.to_string()))?;
                let c = eval.cost(&t);
                // Stopped early with a worse incumbent than the start.
                if !certified && cs < c {
                    (ts, cs)
                } else {
                    (t, c)
                }
            }
            None => (ts, cs),
        };
        let lower_bound = if certified { Some(cost) } else { bound.map(|b| b.min(cost)) };
        Ok(IpResult { triangulation, cost, certified, lower_bound, stats, phases: clock.timings() })
    }

    /// An upper bound on a maximized minimum over the items of a plain term:
    /// edges: the shortest hull edge (always present); triangles: the
    /// smallest, over the hull edges, of the largest value on the edge's
    /// inner side (one of them is chosen).
    fn min_upper(&self, on_edges: bool, vals: &[Option<f64>], tcol: &[Option<Col>]) -> f64 {
        let lmt = self.lmt;
        let mut u = f64::INFINITY;
        for (e, inner) in self.hull_inner.iter().enumerate() {
            let Some(s) = *inner else { continue };
            let m = if on_edges {
                vals[e].unwrap_or(f64::INFINITY)
            } else {
                lmt.side_tris(e as u32, s)
                    .iter()
                    .filter(|&&t| tcol[t as usize].is_some())
                    .filter_map(|&t| vals[t as usize])
                    .fold(0.0, f64::max)
            };
            u = u.min(m);
        }
        if u.is_finite() {
            u
        } else {
            0.0
        }
    }

    /// The ids (into `lmt.tris`) of the triangles of `t` when every triangle
    /// and edge of `t` is a variable of the model (so that `t` is one of its
    /// solutions), else `None`.
    fn triangle_ids(&self, t: &Triangulation) -> Option<Vec<usize>> {
        let lmt = self.lmt;
        t.canonical_triangles()
            .into_iter()
            .map(|tri| {
                let e0 = lmt.edge_id(tri[0], tri[1])?;
                let side = usize::from(tri[0] > tri[1]);
                let found =
                    lmt.side_tris(e0, side).iter().map(|&t| t as usize).find(|&t| lmt.tris[t].contains(&tri[2]))?;
                let edges_on =
                    (0..3).all(|k| lmt.edge_id(tri[k], tri[(k + 1) % 3]).is_some_and(|e| self.edge_on[e as usize]));
                (self.tri_on[found] && edges_on).then_some(found)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::costs_agree;
    use trivolve_geom::{generate, Point};

    fn set(points: Vec<Point>) -> PointSet {
        PointSet::new(points).unwrap().points
    }

    /// What a stopped solve must give: a valid triangulation, uncertified,
    /// with a bound not above its cost (nor above the optimum, when known).
    fn check_stopped(r: &IpResult, optimum: Option<f64>, what: &str) {
        r.triangulation.validate().unwrap();
        assert!(!r.certified, "{what}: certified");
        let b = r.lower_bound.unwrap_or_else(|| panic!("{what}: no bound"));
        assert!(b <= r.cost, "{what}: bound {b} above the cost {}", r.cost);
        if let Some(opt) = optimum {
            let tol = 1e-9 * opt.abs().max(1.0);
            assert!(b <= opt + tol && r.cost >= opt - tol, "{what}: bound {b}, cost {}, optimum {opt}", r.cost);
        }
    }

    const OBJECTIVES: [&str; 4] =
        ["0.33*mw + 0.33*mimas + 0.33*mamis", "0.6*mw + 0.4*mamis; normalize=reference", "mw", "mimaa + 0.5*mw"];

    #[test]
    fn an_expired_time_limit_returns_the_start_uncertified_with_a_bound_at_every_size() {
        let square = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.0, 1.0), Point::new(0.0, 1.0)];
        let grid: Vec<Point> = (0..6).flat_map(|i| (0..5).map(move |j| Point::new(i as f64, j as f64))).collect();
        let mut sets = vec![square, grid];
        sets.extend([12, 60, 200, 500].map(|n| generate::uniform(n, 3)));
        for pts in sets {
            let ps = set(pts);
            for text in OBJECTIVES {
                let o = Objective::parse(text).unwrap();
                let r = ip_optimum(&ps, &o, &IpOptions { time_limit_seconds: Some(0.0) }).unwrap();
                check_stopped(&r, None, &format!("{} points, {text}", ps.len()));
                assert_eq!(r.phases.last().map(|p| p.0), Some("start"), "{text}: {:?}", r.phases);
                // At worst the start: the better of Delaunay and greedy.
                let eval = Evaluator::new(&o, &ps);
                assert!(r.cost <= start(&ps, &eval).0, "{text}");
            }
        }
    }

    #[test]
    fn a_deadline_passing_in_each_phase_in_turn_keeps_the_guarantees() {
        let ps = set(generate::uniform(45, 7));
        for text in OBJECTIVES {
            let o = Objective::parse(text).unwrap();
            let eval = Evaluator::new(&o, &ps);
            let optimum = ip_optimum(&ps, &o, &IpOptions::default()).unwrap();
            assert!(optimum.certified, "{text}");
            let mut stopped_in = Vec::new();
            for phase in Phase::ALL {
                let clock = &mut Clock::expiring_in(phase);
                // A sum of criteria without the integral-LP shortcut, so that
                // it reaches the fixing and the integer program too.
                let r = if priced::applies(&eval) && crate::plain_weight_scale(&eval).is_none() {
                    priced::solve(&ps, &eval, clock, true, false).unwrap()
                } else {
                    optimum_on(&ps, &o, clock)
                };
                let what = format!("{text}, deadline in {phase:?}");
                let ran: Vec<&str> = r.phases.iter().map(|p| p.0).collect();
                if ran.contains(&phase.name()) {
                    // The phase ran: the deadline stopped the solve there.
                    assert_eq!(ran.last(), Some(&phase.name()), "{what}: {ran:?}");
                    check_stopped(&r, Some(optimum.cost), &what);
                    stopped_in.push(phase);
                } else {
                    assert!(r.certified && costs_agree(r.cost, optimum.cost), "{what}");
                }
            }
            let expected: &[Phase] = if priced::applies(&eval) && crate::plain_weight_scale(&eval).is_none() {
                &Phase::ALL
            } else {
                &[Phase::Start, Phase::Enumeration, Phase::Program]
            };
            assert_eq!(stopped_in, expected, "{text}");
        }
    }

    fn optimum_on(ps: &PointSet, o: &Objective, clock: &mut Clock) -> IpResult {
        optimum(ps, o, clock, true).unwrap()
    }

    #[test]
    fn the_lp_relaxation_past_its_deadline_keeps_a_bound() {
        let ps = set(generate::uniform(60, 4));
        for text in OBJECTIVES {
            let o = Objective::parse(text).unwrap();
            let lp = ip_relaxation_bound(&ps, &o, &IpOptions::default()).unwrap();
            for phase in Phase::ALL {
                let r = optimum(&ps, &o, &mut Clock::expiring_in(phase), false).unwrap();
                let b = r.lower_bound.unwrap();
                assert!(b <= lp + 1e-9 * lp.abs().max(1.0), "{text}, {phase:?}: {b} above the LP's {lp}");
                r.triangulation.validate().unwrap();
            }
        }
    }
}
