//! The program of a sum of criteria by column generation and reduced-cost
//! fixing: the same optimum as the whole program, from a fraction of its
//! empty triangles.
//!
//! Every term a sum over edges or triangles, the program is
//! `min c x` subject to `A x = 0` (one covering row per edge side) and
//! `lo <= x <= 1` (`lo = 1` for the fixed hull edges). For *any* row prices
//! `y`, the reduced costs `r = c - A^T y` give `c x = r x` on every solution
//! (because `A x = 0`), hence the Lagrangian bound
//! `L(y) = sum(lo_j r_j : r_j > 0) + sum(r_j : r_j < 0)` (over *every*
//! variable of the whole program) is a proven lower bound on its LP
//! relaxation, so on the optimum. Two uses:
//!
//! 1. **The LP by pricing.** A restricted LP starts from the triangles of
//!    the start triangulations; each round solves it (HiGHS, warm from the
//!    previous basis), prices every empty triangle of the set with the
//!    rows' duals (a row outside the restricted LP has price 0) and adds the
//!    most negative ones. No negative reduced cost left: the restricted
//!    optimum is the whole LP's, and `L(y)` equals it. Stopped earlier (the
//!    round limit, a count; or the time limit), the best `L(y)` seen is
//!    still a proven bound.
//! 2. **Reduced-cost fixing.** With `U` the cost of a triangulation found (a
//!    flip descent from the start), a triangle `t` chosen in a solution of
//!    cost `<= U` forces `L(y) + r_t^+ + sum(r_e^+ : e a free side of t) <= U`
//!    (those are distinct variables at 1). A triangle failing it is in no
//!    optimum, whatever the objective's criteria: the integer program is
//!    solved over the survivors (and the found triangulation's triangles),
//!    and its optimum is the whole program's. The test keeps a margin of
//!    `1e-7` relative for the rounding of the sums.
//!
//! Before the fixing: when the last restricted LP's solution is integral it
//! is a triangulation; at the bound (relative `1e-9`, as the solver's gap)
//! it is optimal and no integer program runs. For the paper's objective the
//! LP was tight and integral at every N measured (docs/exact.md).
//!
//! Valid for every objective whose terms are all sums (any criteria,
//! regions, direction weights, normalized or not); the extreme terms' rows
//! have a right-hand side and per-model bounds, so they go to the whole
//! program (module doc of `ip`). Only used without the MWT's pruning, where
//! every triangulation of the set is a solution of the model.
//!
//! Deterministic: the rounds, the batches (by reduced cost, then triangle
//! id) and the solver (one thread, fixed seed) depend on the input alone;
//! a time limit only decides where the search stops.

use highs::{Col, HighsModelStatus, Row, RowProblem, Sense};
use trivolve_criteria::{Evaluator, Kind};
use trivolve_geom::{PointSet, Triangulation};

use super::clock::{Clock, Phase};
use super::{internal, IpResult, IpStats, Limits, Model};
use crate::grid::Grid;
use crate::BaselineError;

/// Pricing rounds before the LP phase stops with its best bound (a count,
/// the same on every machine).
const MAX_ROUNDS: usize = 500;

/// A reduced cost below `-PRICE_TOLERANCE * (1 + |objective|)` enters the
/// restricted LP (HiGHS's own dual feasibility tolerance is `1e-7`).
const PRICE_TOLERANCE: f64 = 1e-9;

/// The relative margin of the reduced-cost test.
const FIX_MARGIN: f64 = 1e-7;

/// Whether the objective is solved by pricing: every term is a sum (the
/// caller solves it over every empty triangle, without the MWT's pruning).
pub(super) fn applies(eval: &Evaluator) -> bool {
    eval.objective().terms().iter().all(|t| matches!(t.criterion.kind(), Kind::EdgeSum | Kind::TriangleSum))
}

/// What the LP phase found.
pub(super) struct LpPhase {
    /// The best Lagrangian bound seen: the LP optimum when no empty
    /// triangle had a negative reduced cost at the last round.
    pub bound: f64,
    /// Per empty triangle: its reduced cost at the prices of the best bound.
    tri_reduced: Vec<f64>,
    /// Per candidate edge: its reduced cost at those prices.
    edge_reduced: Vec<f64>,
    /// The last restricted LP's solution when it is integral (every
    /// triangle's value within `1e-9` of 0 or 1): the triangles at 1.
    pub integral: Option<Vec<usize>>,
    /// Triangles in the restricted LP at the end.
    pub generated: usize,
    /// Edges and rows of the restricted LP at the end.
    pub edges: usize,
    pub rows: usize,
    /// Rounds solved.
    pub rounds: usize,
}

/// The restricted LP: which edges, rows and triangles it has.
struct Restricted {
    ecol: Vec<Option<Col>>,
    /// Per candidate edge and side: its covering row, and the row's index.
    rows: Vec<[Option<(Row, usize)>; 2]>,
    n_rows: usize,
    tri_in: Vec<bool>,
    /// The triangles in the order of their columns, with the column's index.
    tri_cols: Vec<(usize, usize)>,
    generated: usize,
}

/// Flips per chunk of the flip descent, per point (the deadline is
/// checked between chunks).
const DESCENT_CHUNK_PER_POINT: usize = 4;

/// Solves the program of a sum of criteria over every empty triangle of
/// `points` (see the module doc), every phase on `clock`; `integral_lp`
/// says whether an integral LP optimum may end the search (a unit test
/// turns it off to reach the reduced-cost fixing).
///
/// Past the deadline, in whichever phase: the best triangulation found (at
/// worst the start, else its flip descent so far) with the best bound proven
/// (the best Lagrangian bound, or [`super::trivial_bound`] before the
/// model's costs exist).
pub(super) fn solve(
    points: &PointSet,
    eval: &Evaluator,
    clock: &mut Clock,
    integral: bool,
    integral_lp: bool,
) -> Result<IpResult, BaselineError> {
    clock.enter(Phase::Start);
    let start = super::start(points, eval);
    let mut bound = super::trivial_bound(points, eval);
    let mut stats = IpStats::empty(super::Pruning::None);
    if clock.passed() {
        return Ok(IpResult::stopped(start, bound, stats, clock));
    }
    // The found triangulation: a flip descent from the start.
    clock.enter(Phase::Descent);
    let chunk = DESCENT_CHUNK_PER_POINT * points.len();
    let descended = crate::hill_climb::hill_climb_until(start.1.clone(), eval, 0, chunk, &|| clock.passed());
    let mut found = if descended.cost < start.0 { (descended.cost, descended.triangulation) } else { start.clone() };
    if clock.passed() {
        return Ok(IpResult::stopped(found, bound, stats, clock));
    }
    clock.enter(Phase::Enumeration);
    let grid = Grid::new(points, 2.0);
    let Some(lmt) = super::candidate_graph(points, &grid, super::Pruning::None, clock)? else {
        return Ok(IpResult::stopped(found, bound, stats, clock));
    };
    let model = Model::whole(&lmt, super::Pruning::None)?;
    if clock.passed() {
        return Ok(IpResult::stopped(found, bound, stats, clock));
    }
    clock.enter(Phase::Model);
    let values = model.values(eval)?;
    let (edge_cost, tri_cost) = (&values.edge_cost, &values.tri_cost);
    let mut seeds: Vec<Vec<usize>> = Vec::new();
    for t in [&found.1, &start.1] {
        seeds.push(model.triangle_ids(t).ok_or_else(|| internal("a start triangulation is not in the model"))?);
    }
    // Prices 0 give a bound too (the costs themselves), should the deadline
    // stop the pricing before its first solve.
    let (n_tris, n_edges) = (lmt.tris.len(), lmt.edges.len());
    let (mut tri_reduced, mut edge_reduced) = (vec![0.0; n_tris], vec![0.0; n_edges]);
    let zero = reduced_costs(&model, edge_cost, tri_cost, |_, _| 0.0, &mut tri_reduced, &mut edge_reduced);
    bound = Some(bound.map_or(zero, |b| b.max(zero)));
    if clock.passed() {
        return Ok(IpResult::stopped(found, bound, stats, clock));
    }
    clock.enter(Phase::Pricing);
    let lp = lp_phase(&model, edge_cost, tri_cost, &seeds, (zero, tri_reduced, edge_reduced), clock)?;
    let lp_bound = bound.map_or(lp.bound, |b| b.max(lp.bound));
    // The size of the restricted LP, reported when no integer program is solved.
    stats = IpStats {
        pruning: model.pruning,
        edges: lp.edges,
        triangles: lp.generated,
        fixed_edges: model.edge_fixed.iter().zip(&model.edge_on).filter(|&(&f, &on)| f && on).count(),
        extremes: 0,
        rows: lp.rows,
        generated: lp.generated,
        rounds: lp.rounds,
    };
    if !integral {
        return Ok(IpResult::stopped(found, Some(lp_bound), stats, clock));
    }
    // The cost of a set of triangles in the model's own sums.
    let model_cost = |ids: &[usize]| -> f64 {
        let edges: std::collections::BTreeSet<u32> = ids.iter().flat_map(|&t| lmt.tri_edges[t]).collect();
        ids.iter().map(|&t| tri_cost[t]).sum::<f64>() + edges.into_iter().map(|e| edge_cost[e as usize]).sum::<f64>()
    };
    let mut upper = model_cost(&seeds[0]);
    let mut found_ids = seeds.swap_remove(0);
    // An integral LP optimum is a triangulation at the bound: optimal.
    if let Some(ids) = lp.integral.as_ref().filter(|_| integral_lp) {
        let cost = model_cost(ids);
        if cost < upper {
            let tris: Vec<[u32; 3]> = ids.iter().map(|&t| lmt.tris[t]).collect();
            let t = Triangulation::from_triangles(points.clone(), tris).map_err(|e| internal(e.to_string()))?;
            upper = cost;
            found = (eval.cost(&t), t);
            found_ids = ids.clone();
        }
    }
    if integral_lp && upper - lp.bound <= super::GAP * lp.bound.abs().max(1.0) {
        let (cost, triangulation) = found;
        let phases = clock.timings();
        return Ok(IpResult { triangulation, cost, certified: true, lower_bound: Some(cost), stats, phases });
    }
    if clock.passed() {
        // The deadline stopped the LP: no time is left for the integer program.
        return Ok(IpResult::stopped(found, Some(lp_bound), stats, clock));
    }
    clock.enter(Phase::Fixing);
    let slack = upper - lp.bound + FIX_MARGIN * (1.0 + upper.abs().max(lp.bound.abs()));
    let mut keep = vec![false; lmt.tris.len()];
    for (t, k) in keep.iter_mut().enumerate() {
        if !model.tri_on[t] {
            continue;
        }
        let free_sides: f64 = lmt.tri_edges[t]
            .iter()
            .filter(|&&e| !model.edge_fixed[e as usize])
            .map(|&e| lp.edge_reduced[e as usize].max(0.0))
            .sum();
        *k = lp.tri_reduced[t].max(0.0) + free_sides <= slack;
    }
    for &t in &found_ids {
        keep[t] = true;
    }
    let sub = model.restricted(&keep);
    if clock.passed() {
        return Ok(IpResult::stopped(found, Some(lp_bound), stats, clock));
    }
    let mut r = sub.solve(points, eval, clock, true, found)?;
    (r.stats.generated, r.stats.rounds) = (lp.generated, lp.rounds);
    if !r.certified {
        let b = r.lower_bound.map_or(lp_bound, |b| b.max(lp_bound));
        r.lower_bound = Some(b.min(r.cost));
    }
    Ok(r)
}

/// Column generation of the whole LP (point 1 of the module doc).
///
/// `zero` is the bound at prices 0 with its reduced costs (the best so far);
/// the deadline is checked before every solve, whose own limit is what is
/// left of it.
fn lp_phase(
    model: &Model,
    edge_cost: &[f64],
    tri_cost: &[f64],
    seeds: &[Vec<usize>],
    zero: (f64, Vec<f64>, Vec<f64>),
    clock: &Clock,
) -> Result<LpPhase, BaselineError> {
    let lmt = model.lmt;
    let n_tris = lmt.tris.len();
    let batch = (16 * lmt.ps.len()).max(64);
    let mut rm = Restricted {
        ecol: vec![None; lmt.edges.len()],
        rows: vec![[None; 2]; lmt.edges.len()],
        n_rows: 0,
        tri_in: vec![false; n_tris],
        tri_cols: Vec::new(),
        generated: 0,
    };
    // HiGHS measures its time limit from the model's creation, over all the
    // solves of this one model: it gets the time from now to the deadline.
    let created = std::time::Instant::now();
    let mut highs = RowProblem::default()
        .try_optimise(Sense::Minimise)
        .map_err(|e| internal(format!("HiGHS refused the empty model: {e:?}")))?;
    super::set_options(&mut highs, &Limits::default())?;
    // The fixed edges first (the hull: in every triangulation).
    for e in 0..lmt.edges.len() {
        if model.edge_on[e] && model.edge_fixed[e] {
            add_edge(&mut highs, &mut rm, model, edge_cost, e)?;
        }
    }
    let mut entering: Vec<usize> = seeds.iter().flatten().copied().collect();
    entering.sort_unstable();
    entering.dedup();
    let mut rounds = 0;
    let (mut tri_reduced, mut edge_reduced) = (vec![0.0; n_tris], vec![0.0; lmt.edges.len()]);
    let mut best = zero;
    let mut integral = None;
    while rounds < MAX_ROUNDS && !clock.passed() {
        for &t in &entering {
            add_triangle(&mut highs, &mut rm, model, edge_cost, tri_cost, t)?;
        }
        if let Some(s) = clock.remaining() {
            if s <= 0.0 {
                break;
            }
            let total = created.elapsed().as_secs_f64() + s;
            super::set_option(highs.try_set_option("time_limit", total), "time_limit")?;
        }
        let solved = highs.try_solve().map_err(|e| internal(format!("HiGHS: {e:?}")))?;
        rounds += 1;
        match solved.status() {
            HighsModelStatus::Optimal => {}
            HighsModelStatus::ReachedTimeLimit => break,
            s => return Err(internal(format!("the restricted LP ended with status {s:?}"))),
        }
        let objective = solved.objective_value();
        let solution = solved.get_solution();
        let y = solution.dual_rows().to_vec();
        let x = solution.columns();
        integral = rm
            .tri_cols
            .iter()
            .all(|&(c, _)| x[c] <= 1e-9 || x[c] >= 1.0 - 1e-9)
            .then(|| rm.tri_cols.iter().filter(|&&(c, _)| x[c] > 0.5).map(|&(_, t)| t).collect());
        let price = |e: u32, s: usize| rm.rows[e as usize][s].map_or(0.0, |(_, r)| y[r]);
        let bound = reduced_costs(model, edge_cost, tri_cost, price, &mut tri_reduced, &mut edge_reduced);
        if bound > best.0 {
            best = (bound, tri_reduced.clone(), edge_reduced.clone());
        }
        let tol = -PRICE_TOLERANCE * (1.0 + objective.abs());
        let mut negative: Vec<(f64, usize)> = (0..n_tris)
            .filter(|&t| model.tri_on[t] && !rm.tri_in[t] && tri_reduced[t] < tol)
            .map(|t| (tri_reduced[t], t))
            .collect();
        highs = solved.into();
        if negative.is_empty() {
            break;
        }
        // The `batch` most negative (ties by id: a total order, so the batch
        // is the same on every machine), selected in linear time: the first
        // rounds price nearly every triangle negative.
        let by_cost = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if negative.len() > batch {
            negative.select_nth_unstable_by(batch - 1, by_cost);
            negative.truncate(batch);
        }
        entering = negative.into_iter().map(|(_, t)| t).collect();
        entering.sort_unstable();
    }
    let (bound, tri_reduced, edge_reduced) = best;
    let edges = rm.ecol.iter().flatten().count();
    Ok(LpPhase { bound, integral, tri_reduced, edge_reduced, generated: rm.generated, edges, rows: rm.n_rows, rounds })
}

/// The reduced costs of every variable of the model at row prices `price`
/// (edge, side), into `tri_reduced` and `edge_reduced`, and their
/// Lagrangian bound.
fn reduced_costs(
    model: &Model,
    edge_cost: &[f64],
    tri_cost: &[f64],
    price: impl Fn(u32, usize) -> f64,
    tri_reduced: &mut [f64],
    edge_reduced: &mut [f64],
) -> f64 {
    let lmt = model.lmt;
    let mut bound = 0.0;
    for (e, r) in edge_reduced.iter_mut().enumerate() {
        if !model.edge_on[e] {
            continue;
        }
        // The edge's variable is -1 in its covering rows.
        *r = edge_cost[e] + price(e as u32, 0) + price(e as u32, 1);
        bound += if model.edge_fixed[e] { *r } else { r.min(0.0) };
    }
    for (t, r) in tri_reduced.iter_mut().enumerate() {
        if !model.tri_on[t] {
            continue;
        }
        let (tv, es) = (lmt.tris[t], lmt.tri_edges[t]);
        *r = tri_cost[t] - (0..3).map(|k| price(es[k], usize::from(tv[k] > tv[(k + 1) % 3]))).sum::<f64>();
        bound += r.min(0.0);
    }
    bound
}

/// Adds edge `e`'s variable and its covering rows to the restricted LP.
///
/// Edges enter lazily, with the first triangle that has them as a side: an
/// edge outside the restricted LP has neither a variable nor rows there, and
/// its rows are priced 0 ([`lp_phase`]). Those prices are still a vector of
/// row prices of the whole program, so the Lagrangian bound over all of its
/// variables (that edge's reduced cost being its cost) stays a proven bound
/// (module doc).
fn add_edge(
    highs: &mut highs::Model,
    rm: &mut Restricted,
    model: &Model,
    edge_cost: &[f64],
    e: usize,
) -> Result<Col, BaselineError> {
    if let Some(c) = rm.ecol[e] {
        return Ok(c);
    }
    let mut entries = Vec::with_capacity(2);
    for s in 0..2 {
        if model.side_on[e][s] {
            let row = highs
                .try_add_row(0.0..=0.0, std::iter::empty::<(Col, f64)>())
                .map_err(|e| internal(format!("HiGHS: {e:?}")))?;
            rm.rows[e][s] = Some((row, rm.n_rows));
            rm.n_rows += 1;
            entries.push((row, -1.0));
        }
    }
    let lo = if model.edge_fixed[e] { 1.0 } else { 0.0 };
    let c = highs.try_add_column(edge_cost[e], lo..=1.0, entries).map_err(|e| internal(format!("HiGHS: {e:?}")))?;
    rm.ecol[e] = Some(c);
    Ok(c)
}

/// Adds triangle `t`'s variable (and its sides, if new) to the restricted LP.
fn add_triangle(
    highs: &mut highs::Model,
    rm: &mut Restricted,
    model: &Model,
    edge_cost: &[f64],
    tri_cost: &[f64],
    t: usize,
) -> Result<(), BaselineError> {
    if rm.tri_in[t] {
        return Ok(());
    }
    let lmt = model.lmt;
    let tv = lmt.tris[t];
    let es = lmt.tri_edges[t];
    let mut entries = Vec::with_capacity(3);
    for k in 0..3 {
        let e = es[k] as usize;
        add_edge(highs, rm, model, edge_cost, e)?;
        let s = usize::from(tv[k] > tv[(k + 1) % 3]);
        let (row, _) = rm.rows[e][s].ok_or_else(|| internal(format!("triangle {t} is outside hull edge {e}")))?;
        entries.push((row, 1.0));
    }
    let c = highs.try_add_column(tri_cost[t], 0.0..=1.0, entries).map_err(|e| internal(format!("HiGHS: {e:?}")))?;
    rm.tri_in[t] = true;
    rm.tri_cols.push((c.index(), t));
    rm.generated += 1;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::costs_agree;
    use crate::grid::Grid;
    use crate::ip::{candidate_graph, Model, Pruning};
    use trivolve_criteria::Objective;
    use trivolve_geom::generate;

    #[test]
    fn reduced_cost_fixing_keeps_the_whole_programs_optimum() {
        // The integral-LP shortcut off, so every solve goes through the fixing and the program over the survivors.
        let mut pruned = 0;
        for (n, seed, text) in [
            (30, 5, "0.33*mw + 0.33*mimas + 0.33*mamis"),
            (40, 6, "0.6*mw + 0.4*mamis"),
            (40, 7, "mimas + 0.2*msr"),
            (50, 8, "0.33*mw + 0.33*mimas + 0.33*mamis; normalize=reference"),
        ] {
            let ps = PointSet::new(generate::uniform(n, seed)).unwrap().points;
            let o = Objective::parse(text).unwrap();
            let eval = Evaluator::new(&o, &ps);
            assert!(applies(&eval), "{text}");
            let grid = Grid::new(&ps, 2.0);
            let clock = &mut Clock::new(None);
            let lmt = candidate_graph(&ps, &grid, Pruning::None, clock).unwrap().unwrap();
            let model = Model::whole(&lmt, Pruning::None).unwrap();
            let whole = model.solve(&ps, &eval, clock, true, crate::ip::start(&ps, &eval)).unwrap();
            let fixed = solve(&ps, &eval, clock, true, false).unwrap();
            assert!(whole.certified && fixed.certified, "{text}");
            assert!(
                costs_agree(whole.cost, fixed.cost),
                "{n}/{seed} {text}: fixed {} vs whole {}",
                fixed.cost,
                whole.cost
            );
            assert!(fixed.stats.triangles <= whole.stats.triangles);
            pruned += usize::from(fixed.stats.triangles < whole.stats.triangles);
        }
        assert!(pruned >= 3, "the fixing removed no triangle in {} of 4 sets", 4 - pruned);
    }
}
