//! `JobSpec` <-> [`RunSpec`]: the whole of a run's settings on the wire.
//!
//! [`run_spec_from_job_spec`] is the edge of the service: it fills absent
//! fields with trivolve's defaults (those of `trivolve optimize` without
//! flags: [`EvolveSpec::default`], [`ArchipelagoSpec::default`], 100
//! generations, seed 1; except `evolve.local`, the memetic operators: absent
//! means off, the behaviour of jobs from before they existed), refuses every
//! unknown enum value, and validates the
//! result; every error names the field's path inside `JobSpec`
//! (`evolve.p_mutation`, `objective.structure.terms[0].region[1]`).
//!
//! [`job_spec_from_run_spec`] writes the canonical form: every field
//! explicit, the objective as a structure (exact floats, no text round trip),
//! so `run_spec_from_job_spec(&job_spec_from_run_spec(s)) == s` for every
//! valid `s`, bit for bit, except that a time limit travels as seconds in a
//! double (exact to the nanosecond for any limit below about 100 days; a time
//! limit makes a run irreproducible anyway). The coordinator stores and
//! forwards that form.
//!
//! The seeded initial members (`JobSpec.initial`, `--initial`) are not part
//! of a [`RunSpec`] (the optimizer knows nothing of baselines): a job is a
//! `RunSpec` and a [`SeedList`] ([`run_and_initial_from_job_spec`],
//! [`job_spec_from_run_and_initial`]). The list is checked by
//! [`SeedList::new`], the rule `--initial` follows too; an empty list is the
//! behaviour from before the field (Delaunay alone when
//! `evolve.seed_delaunay`), and a list decides `seed_delaunay`.

use std::time::Duration;

use trivolve_baselines::{Seed, SeedList};
use trivolve_criteria::{
    Axis, Cmp, Combine, Criterion, EdgeWeight, Normalize, Objective, ObjectiveError, Region, Term,
};
use trivolve_evolve::pareto::{check_terms, Selection as FrontSelection};
use trivolve_evolve::{
    ArchipelagoSpec, CrossoverKind, EvolveSpec, InitKind, LocalSearch, RunSpec, Selection, SpecError, Stagnation,
    StopReason, Termination, Topology, VertexOrder,
};
use trivolve_geom::FlipPolicy;

use crate::mesh::{points_from_proto, points_to_proto};
use crate::{v1, FieldError};

/// The default job seed (that of `trivolve optimize`).
pub const DEFAULT_SEED: u64 = 1;
/// The default generation budget (that of `trivolve optimize`).
pub const DEFAULT_GENERATIONS: u64 = 100;
/// The longest time limit accepted, in seconds (about 31 years).
pub const MAX_TIME_LIMIT_SECONDS: f64 = 1e9;

/// Converts and validates a job spec; see the [module docs](self).
pub fn run_spec_from_job_spec(j: &v1::JobSpec) -> Result<RunSpec, FieldError> {
    run_and_initial_from_job_spec(j).map(|(spec, _)| spec)
}

/// Converts and validates a job spec and its seeded initial members; see
/// the [module docs](self). The spec's `evolve.seed_delaunay` is whether
/// the list has Delaunay.
pub fn run_and_initial_from_job_spec(j: &v1::JobSpec) -> Result<(RunSpec, SeedList), FieldError> {
    let objective = objective_from_proto(j.objective.as_ref())?;
    let wire_evolve = j.evolve.as_ref().cloned().unwrap_or_default();
    let mut evolve = evolve_from_proto(&wire_evolve)?;
    let archipelago =
        archipelago_from_proto(j.archipelago.as_ref().unwrap_or(&v1::Archipelago::default()), evolve.population)?;
    let termination = termination_from_proto(j.termination.as_ref().unwrap_or(&v1::Termination::default()))?;
    let initial = if j.initial.is_empty() {
        if evolve.seed_delaunay {
            SeedList::delaunay()
        } else {
            SeedList::none()
        }
    } else {
        let kinds = j
            .initial
            .iter()
            .enumerate()
            .map(|(i, &v)| match known::<v1::InitialMember>(&format!("initial[{i}]"), v)? {
                v1::InitialMember::Unspecified => {
                    Err(FieldError::new(format!("initial[{i}]"), "unspecified (expected DELAUNAY, GREEDY or MWT)"))
                }
                v1::InitialMember::Delaunay => Ok(Seed::Delaunay),
                v1::InitialMember::Greedy => Ok(Seed::Greedy),
                v1::InitialMember::Mwt => Ok(Seed::Mwt),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let list = SeedList::new(kinds, &objective).map_err(|e| {
            let field = e.index().map_or_else(|| "initial".to_string(), |i| format!("initial[{i}]"));
            FieldError::new(field, e.to_string())
        })?;
        let listed = list.contains(Seed::Delaunay);
        if let Some(set) = wire_evolve.seed_delaunay.filter(|&set| set != listed) {
            return Err(FieldError::new(
                "evolve.seed_delaunay",
                format!(
                    "{set}, but initial {} DELAUNAY (leave it unset, or make the two agree)",
                    if listed { "lists" } else { "does not list" }
                ),
            ));
        }
        evolve.seed_delaunay = listed;
        list
    };
    let vertex_order = match known::<v1::VertexOrder>("vertex_order", j.vertex_order)? {
        v1::VertexOrder::Unspecified | v1::VertexOrder::Input => VertexOrder::Input,
        v1::VertexOrder::Hilbert => VertexOrder::Hilbert,
    };
    let seed = j.seed.unwrap_or(DEFAULT_SEED);
    let spec = RunSpec { objective, evolve, archipelago, termination, seed, vertex_order };
    Ok((spec, initial))
}

/// The canonical job spec of `s` (every field explicit), its initial
/// members Delaunay alone when `s.evolve.seed_delaunay`, else none.
pub fn job_spec_from_run_spec(s: &RunSpec) -> v1::JobSpec {
    let initial = if s.evolve.seed_delaunay { SeedList::delaunay() } else { SeedList::none() };
    job_spec_from_run_and_initial(s, &initial)
}

/// The canonical job spec of `s` with the seeded members `initial` (which
/// decide `evolve.seed_delaunay`: `trivolve optimize` sets it from the same
/// list).
pub fn job_spec_from_run_and_initial(s: &RunSpec, initial: &SeedList) -> v1::JobSpec {
    let mut evolve = evolve_to_proto(&s.evolve);
    evolve.seed_delaunay = Some(initial.contains(Seed::Delaunay));
    v1::JobSpec {
        objective: Some(objective_to_proto(&s.objective)),
        evolve: Some(evolve),
        archipelago: Some(archipelago_to_proto(&s.archipelago)),
        termination: Some(termination_to_proto(&s.termination)),
        seed: Some(s.seed),
        initial: initial.seeds().iter().map(|&k| initial_member_to_proto(k) as i32).collect(),
        pareto: None,
        // The input's numbering stays unset, so a spec that does not renumber
        // has the bytes it had before the field existed.
        vertex_order: match s.vertex_order {
            VertexOrder::Input => v1::VertexOrder::Unspecified,
            VertexOrder::Hilbert => v1::VertexOrder::Hilbert,
        } as i32,
    }
}

/// A job's Pareto part (`JobSpec.pareto`): its criteria, checked by the
/// rule `trivolve optimize --pareto` follows ([`check_terms`]: 2 to 4,
/// distinct, unweighted), and how survival truncates a front. Errors are
/// relative to `pareto` (`criteria[1].weight`). Whether the job's points
/// carry what a criterion measures (heights for `abn`, check points for
/// `ipe`) depends on its region, so the coordinator checks that at
/// submission, as it checks the objective.
pub fn pareto_from_proto(p: &v1::Pareto) -> Result<(Vec<Term>, FrontSelection), FieldError> {
    let criteria = p
        .criteria
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let field = format!("criteria[{i}]");
            let term = term_from_proto(t).map_err(|e| e.under(&field))?;
            // A bad region or direction weight, as an objective refuses it.
            Objective::new(Combine::Sum, vec![term.clone()], Normalize::None)
                .map_err(|e| FieldError::new(field, e.to_string()))?;
            Ok(term)
        })
        .collect::<Result<Vec<_>, _>>()?;
    check_terms(&criteria).map_err(|e| {
        let weighted = criteria.iter().position(|t| t.weight != 1.0);
        let repeated = (0..criteria.len()).find(|&i| criteria[..i].contains(&criteria[i]));
        let field = match (&e, weighted, repeated) {
            (trivolve_evolve::pareto::ParetoError::Weighted(_), Some(i), _) => format!("criteria[{i}].weight"),
            (trivolve_evolve::pareto::ParetoError::Duplicate(_), _, Some(i)) => format!("criteria[{i}]"),
            _ => "criteria".to_string(),
        };
        FieldError::new(field, e.to_string())
    })?;
    let selection = match known::<v1::ParetoSelection>("selection", p.selection)? {
        v1::ParetoSelection::Unspecified | v1::ParetoSelection::Crowding => FrontSelection::Crowding,
        v1::ParetoSelection::Hypervolume => FrontSelection::Hypervolume,
    };
    Ok((criteria, selection))
}

/// The canonical `JobSpec.pareto` of `criteria` and `selection` (every field explicit).
pub fn pareto_to_proto(criteria: &[Term], selection: FrontSelection) -> v1::Pareto {
    v1::Pareto {
        criteria: criteria.iter().map(term_to_proto).collect(),
        selection: match selection {
            FrontSelection::Crowding => v1::ParetoSelection::Crowding,
            FrontSelection::Hypervolume => v1::ParetoSelection::Hypervolume,
        } as i32,
    }
}

fn initial_member_to_proto(k: Seed) -> v1::InitialMember {
    match k {
        Seed::Delaunay => v1::InitialMember::Delaunay,
        Seed::Greedy => v1::InitialMember::Greedy,
        Seed::Mwt => v1::InitialMember::Mwt,
    }
}

/// The stop reason as the protocol's enum.
pub fn stop_reason_to_proto(r: StopReason) -> v1::StopReason {
    match r {
        StopReason::Generations => v1::StopReason::Generations,
        StopReason::Stagnation => v1::StopReason::Stagnation,
        StopReason::TimeLimit => v1::StopReason::TimeLimit,
        StopReason::Target => v1::StopReason::Target,
        StopReason::Interrupted => v1::StopReason::Interrupted,
    }
}

/// `None` for `STOP_REASON_UNSPECIFIED`, for the coordinator's wall-time
/// limit (a local run has no such reason) and for unknown values.
pub fn stop_reason_from_proto(r: i32) -> Option<StopReason> {
    match v1::StopReason::try_from(r).ok()? {
        v1::StopReason::Unspecified | v1::StopReason::WallTimeLimit => None,
        v1::StopReason::Generations => Some(StopReason::Generations),
        v1::StopReason::Stagnation => Some(StopReason::Stagnation),
        v1::StopReason::TimeLimit => Some(StopReason::TimeLimit),
        v1::StopReason::Target => Some(StopReason::Target),
        v1::StopReason::Interrupted => Some(StopReason::Interrupted),
    }
}

/// An enum field's value, refusing numbers the schema does not define.
fn known<E: TryFrom<i32>>(field: &str, value: i32) -> Result<E, FieldError> {
    E::try_from(value).map_err(|_| FieldError::new(field, format!("unknown enum value {value}")))
}

fn spec_error(prefix: &str, e: SpecError) -> FieldError {
    let field = match e.field {
        // The selection is set by the tournament size on the wire.
        "selection" => "tournament",
        f => f,
    };
    FieldError::new(format!("{prefix}.{field}"), e.reason)
}

fn objective_from_proto(o: Option<&v1::Objective>) -> Result<Objective, FieldError> {
    let o = o.ok_or_else(|| FieldError::new("objective", "required (text or structure)"))?;
    let objective = match &o.form {
        None => return Err(FieldError::new("objective", "required (text or structure)")),
        Some(v1::objective::Form::Text(text)) => {
            Objective::parse(text).map_err(|e| FieldError::new("objective.text", e.to_string()))?
        }
        Some(v1::objective::Form::Structure(s)) => {
            structure_from_proto(s).map_err(|e| e.under("objective.structure"))?
        }
    };
    // Terrain criteria need the heights (and check points) of the job's
    // `JobGeometry`: the coordinator checks them against it, not here.
    Ok(match known::<v1::Normalize>("objective.normalize", o.normalize)? {
        v1::Normalize::Unspecified => objective,
        v1::Normalize::None => objective.with_normalize(Normalize::None),
        v1::Normalize::Reference => objective.with_normalize(Normalize::Reference),
    })
}

fn structure_from_proto(s: &v1::ObjectiveStructure) -> Result<Objective, FieldError> {
    let combine = match known::<v1::Combine>("combine", s.combine)? {
        v1::Combine::Unspecified | v1::Combine::Sum => Combine::Sum,
        v1::Combine::Product => Combine::Product,
    };
    let terms = s
        .terms
        .iter()
        .enumerate()
        .map(|(i, t)| term_from_proto(t).map_err(|e| e.under(&format!("terms[{i}]"))))
        .collect::<Result<Vec<_>, _>>()?;
    Objective::new(combine, terms, Normalize::None).map_err(|e| {
        let term = |i: usize, f: &str| format!("terms[{i}].{f}");
        let field = match &e {
            ObjectiveError::Empty | ObjectiveError::ProductOfOne => "terms".to_string(),
            ObjectiveError::NonFiniteWeight { term: i }
            | ObjectiveError::NegativeWeight { term: i, .. }
            | ObjectiveError::WeightInProduct { term: i } => term(*i, "weight"),
            ObjectiveError::EdgeWeightsOnTriangles { term: i, .. } | ObjectiveError::BadEdgeWeight { term: i, .. } => {
                term(*i, "edge_weights")
            }
            ObjectiveError::BadRegion { term: i, .. } => term(*i, "region"),
            ObjectiveError::NeedsHeights { term: i, .. } | ObjectiveError::NeedsCheckPoints { term: i, .. } => {
                term(*i, "criterion")
            }
        };
        FieldError::new(field, e.to_string())
    })
}

fn term_from_proto(t: &v1::Term) -> Result<Term, FieldError> {
    let criterion: Criterion = t.criterion.parse().map_err(|_| {
        FieldError::new(
            "criterion",
            format!("unknown criterion '{}' (expected one of {})", t.criterion, trivolve_criteria::valid_criteria()),
        )
    })?;
    let region = t
        .region
        .iter()
        .enumerate()
        .map(|(k, r)| region_from_proto(r).map_err(|e| e.under(&format!("region[{k}]"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Term {
        weight: t.weight.unwrap_or(1.0),
        criterion,
        edge_weights: t
            .edge_weights
            .iter()
            .map(|w| EdgeWeight { from_deg: w.from_deg, to_deg: w.to_deg, factor: w.factor })
            .collect(),
        region,
    })
}

fn region_from_proto(r: &v1::Region) -> Result<Region, FieldError> {
    use v1::region::Kind;
    match &r.kind {
        None => Err(FieldError::new("kind", "required (half_plane, rectangle or polygon)")),
        Some(Kind::HalfPlane(h)) => {
            let axis = match known::<v1::Axis>("half_plane.axis", h.axis)? {
                v1::Axis::Unspecified => return Err(FieldError::new("half_plane.axis", "required (x or y)")),
                v1::Axis::X => Axis::X,
                v1::Axis::Y => Axis::Y,
            };
            let op = match known::<v1::Comparison>("half_plane.op", h.op)? {
                v1::Comparison::Unspecified => {
                    return Err(FieldError::new("half_plane.op", "required (lt, le, gt or ge)"))
                }
                v1::Comparison::Lt => Cmp::Lt,
                v1::Comparison::Le => Cmp::Le,
                v1::Comparison::Gt => Cmp::Gt,
                v1::Comparison::Ge => Cmp::Ge,
            };
            Ok(Region::HalfPlane { axis, op, value: h.value })
        }
        Some(Kind::Rectangle(b)) => Ok(Region::Box { x_min: b.x_min, y_min: b.y_min, x_max: b.x_max, y_max: b.y_max }),
        Some(Kind::Polygon(p)) => {
            let vertices = p.vertices.as_ref().ok_or_else(|| FieldError::new("polygon.vertices", "required"))?;
            let vertices = points_from_proto(vertices).map_err(|e| e.under("polygon.vertices"))?;
            Ok(Region::Polygon { vertices })
        }
    }
}

fn objective_to_proto(o: &Objective) -> v1::Objective {
    let structure = v1::ObjectiveStructure {
        combine: match o.combine() {
            Combine::Sum => v1::Combine::Sum,
            Combine::Product => v1::Combine::Product,
        } as i32,
        terms: o.terms().iter().map(term_to_proto).collect(),
    };
    v1::Objective {
        form: Some(v1::objective::Form::Structure(structure)),
        normalize: match o.normalize() {
            Normalize::None => v1::Normalize::None,
            Normalize::Reference => v1::Normalize::Reference,
        } as i32,
    }
}

fn term_to_proto(t: &Term) -> v1::Term {
    v1::Term {
        weight: Some(t.weight),
        criterion: t.criterion.code().to_string(),
        edge_weights: t
            .edge_weights
            .iter()
            .map(|w| v1::EdgeWeight { from_deg: w.from_deg, to_deg: w.to_deg, factor: w.factor })
            .collect(),
        region: t.region.iter().map(region_to_proto).collect(),
    }
}

fn region_to_proto(r: &Region) -> v1::Region {
    use v1::region::Kind;
    let kind = match r {
        Region::HalfPlane { axis, op, value } => Kind::HalfPlane(v1::HalfPlane {
            axis: match axis {
                Axis::X => v1::Axis::X,
                Axis::Y => v1::Axis::Y,
            } as i32,
            op: match op {
                Cmp::Lt => v1::Comparison::Lt,
                Cmp::Le => v1::Comparison::Le,
                Cmp::Gt => v1::Comparison::Gt,
                Cmp::Ge => v1::Comparison::Ge,
            } as i32,
            value: *value,
        }),
        Region::Box { x_min, y_min, x_max, y_max } => {
            Kind::Rectangle(v1::Rectangle { x_min: *x_min, y_min: *y_min, x_max: *x_max, y_max: *y_max })
        }
        Region::Polygon { vertices } => Kind::Polygon(v1::Polygon { vertices: Some(points_to_proto(vertices)) }),
    };
    v1::Region { kind: Some(kind) }
}

fn evolve_from_proto(e: &v1::Evolve) -> Result<EvolveSpec, FieldError> {
    let d = EvolveSpec::default();
    let spec = EvolveSpec {
        population: e.population.map_or(d.population, |v| v as usize),
        p_crossover: e.p_crossover.unwrap_or(d.p_crossover),
        p_mutation: e.p_mutation.unwrap_or(d.p_mutation),
        crossover: match known::<v1::Crossover>("evolve.crossover", e.crossover)? {
            v1::Crossover::Unspecified => d.crossover,
            v1::Crossover::Reduced => CrossoverKind::Reduced,
            v1::Crossover::Full => CrossoverKind::Full,
        },
        selection: e.tournament.map_or(d.selection, Selection::Tournament),
        elitism: e.elitism.map_or(d.elitism, |v| v as usize),
        init_flips: match known::<v1::FlipPolicy>("evolve.init_flips", e.init_flips)? {
            v1::FlipPolicy::Unspecified => d.init_flips,
            v1::FlipPolicy::None => FlipPolicy::None,
            v1::FlipPolicy::Delaunay => FlipPolicy::Delaunay,
        },
        seed_delaunay: e.seed_delaunay.unwrap_or(d.seed_delaunay),
        validate_individuals: e.validate_individuals,
        local: e.local.as_ref().map_or_else(LocalSearch::off, |l| LocalSearch {
            incremental: l.incremental,
            p_local: l.p_local,
            descent_flips: l.descent_flips,
            windows: l.windows,
            window_min: l.window_min,
            window_max: l.window_max,
            partition_crossover: l.partition_crossover,
            edge_insertions: l.edge_insertions,
            vertex_windows: l.vertex_windows,
            vertex_window_max: l.vertex_window_max,
        }),
        init: init_from_proto(e.init.as_ref()),
    };
    spec.validate().map_err(|e| spec_error("evolve", e))?;
    Ok(spec)
}

fn evolve_to_proto(e: &EvolveSpec) -> v1::Evolve {
    v1::Evolve {
        population: Some(e.population as u32),
        p_crossover: Some(e.p_crossover),
        p_mutation: Some(e.p_mutation),
        crossover: match e.crossover {
            CrossoverKind::Reduced => v1::Crossover::Reduced,
            CrossoverKind::Full => v1::Crossover::Full,
        } as i32,
        tournament: match e.selection {
            Selection::Roulette => None,
            Selection::Tournament(k) => Some(k),
        },
        elitism: Some(e.elitism as u32),
        init_flips: match e.init_flips {
            FlipPolicy::None => v1::FlipPolicy::None,
            FlipPolicy::Delaunay => v1::FlipPolicy::Delaunay,
        } as i32,
        seed_delaunay: Some(e.seed_delaunay),
        validate_individuals: e.validate_individuals,
        local: Some(v1::LocalSearch {
            incremental: e.local.incremental,
            p_local: e.local.p_local,
            descent_flips: e.local.descent_flips,
            windows: e.local.windows,
            window_min: e.local.window_min,
            window_max: e.local.window_max,
            partition_crossover: e.local.partition_crossover,
            edge_insertions: e.local.edge_insertions,
            vertex_windows: e.local.vertex_windows,
            vertex_window_max: e.local.vertex_window_max,
        }),
        init: init_to_proto(e.init),
    }
}

/// Absent (a client from before the field) is the paper's random insertion.
fn init_from_proto(init: Option<&v1::Init>) -> InitKind {
    use v1::init::Kind;
    match init.and_then(|i| i.kind.as_ref()) {
        None | Some(Kind::RandomInsertion(_)) => InitKind::RandomInsertion,
        Some(Kind::PerturbedDelaunay(p)) => InitKind::PerturbedDelaunay { p_flip: p.p_flip },
    }
}

fn init_to_proto(init: InitKind) -> Option<v1::Init> {
    use v1::init::Kind;
    let kind = match init {
        InitKind::RandomInsertion => Kind::RandomInsertion(v1::RandomInsertion {}),
        InitKind::PerturbedDelaunay { p_flip } => Kind::PerturbedDelaunay(v1::PerturbedDelaunay { p_flip }),
    };
    Some(v1::Init { kind: Some(kind) })
}

fn archipelago_from_proto(a: &v1::Archipelago, population: usize) -> Result<ArchipelagoSpec, FieldError> {
    let d = ArchipelagoSpec::default();
    let spec = ArchipelagoSpec {
        islands: a.islands.map_or(d.islands, |v| v as usize),
        migration_interval: a.migration_interval.unwrap_or(d.migration_interval),
        migrants: a.migrants.map_or(d.migrants, |v| v as usize),
        topology: match known::<v1::Topology>("archipelago.topology", a.topology)? {
            v1::Topology::Unspecified => d.topology,
            v1::Topology::Ring => Topology::Ring,
            v1::Topology::Full => Topology::Full,
            v1::Topology::Random => Topology::Random,
        },
    };
    spec.validate(population).map_err(|e| spec_error("archipelago", e))?;
    Ok(spec)
}

fn archipelago_to_proto(a: &ArchipelagoSpec) -> v1::Archipelago {
    v1::Archipelago {
        islands: Some(a.islands as u32),
        migration_interval: Some(a.migration_interval),
        migrants: Some(a.migrants as u32),
        topology: match a.topology {
            Topology::Ring => v1::Topology::Ring,
            Topology::Full => v1::Topology::Full,
            Topology::Random => v1::Topology::Random,
        } as i32,
    }
}

fn termination_from_proto(t: &v1::Termination) -> Result<Termination, FieldError> {
    let time_limit = match t.time_limit_seconds {
        None => None,
        // Below a nanosecond a positive limit would become a zero Duration,
        // which the canonical form could not carry back (found by fuzzing).
        Some(s) => match Duration::try_from_secs_f64(s) {
            Ok(d) if s <= MAX_TIME_LIMIT_SECONDS && !d.is_zero() => Some(d),
            _ => {
                return Err(FieldError::new(
                    "termination.time_limit_seconds",
                    format!("must be a number of seconds from 1e-9 up to {MAX_TIME_LIMIT_SECONDS:e}, got {s}"),
                ))
            }
        },
    };
    let stagnation = t.stagnation.as_ref().map(|s| {
        let d = Stagnation::default();
        Stagnation {
            window: s.window.unwrap_or(d.window),
            min_improvement: s.min_improvement.unwrap_or(d.min_improvement),
        }
    });
    let spec = Termination {
        generations: t.generations.unwrap_or(DEFAULT_GENERATIONS),
        stagnation,
        time_limit,
        target: t.target,
    };
    spec.validate().map_err(|e| spec_error("termination", e))?;
    Ok(spec)
}

fn termination_to_proto(t: &Termination) -> v1::Termination {
    v1::Termination {
        generations: Some(t.generations),
        stagnation: t
            .stagnation
            .map(|s| v1::Stagnation { window: Some(s.window), min_improvement: Some(s.min_improvement) }),
        time_limit_seconds: t.time_limit.map(|d| d.as_secs_f64()),
        target: t.target,
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;
    use prost::Message;
    use trivolve_geom::Point;

    use super::*;

    fn text_spec(text: &str) -> v1::JobSpec {
        v1::JobSpec {
            objective: Some(v1::Objective { form: Some(v1::objective::Form::Text(text.into())), normalize: 0 }),
            ..Default::default()
        }
    }

    fn field_of(j: &v1::JobSpec) -> String {
        run_spec_from_job_spec(j).unwrap_err().field
    }

    fn pareto_of(codes: &[&str]) -> v1::Pareto {
        let criteria = codes.iter().map(|c| v1::Term { criterion: c.to_string(), ..Default::default() }).collect();
        v1::Pareto { criteria, selection: 0 }
    }

    #[test]
    fn pareto_criteria_round_trip_and_bad_lists_are_refused_by_field() {
        let (terms, selection) = pareto_from_proto(&pareto_of(&["mw", "mamis"])).unwrap();
        assert_eq!(terms.iter().map(Term::to_string).collect::<Vec<_>>(), ["mw", "mamis"]);
        assert_eq!(selection, FrontSelection::Crowding);
        let canonical = pareto_to_proto(&terms, FrontSelection::Hypervolume);
        assert_eq!(pareto_from_proto(&canonical).unwrap(), (terms, FrontSelection::Hypervolume));
        let field = |p: &v1::Pareto| {
            let e = pareto_from_proto(p).unwrap_err();
            format!("{}: {}", e.field, e.reason)
        };
        assert_eq!(field(&pareto_of(&["mw"])), "criteria: a Pareto front needs 2 to 4 criteria, got 1");
        assert_eq!(field(&pareto_of(&["mw", "mamis", "mw"])), "criteria[2]: criterion 'mw' is given twice");
        let mut weighted = pareto_of(&["mw", "mamis"]);
        weighted.criteria[1].weight = Some(0.5);
        assert!(
            field(&weighted).starts_with("criteria[1].weight: criterion '0.5*mamis' has a weight"),
            "{}",
            field(&weighted)
        );
        assert!(field(&pareto_of(&["mw", "mamiss"])).starts_with("criteria[1].criterion: unknown criterion 'mamiss'"));
        // A terrain criterion is the region's business (heights come with the geometry).
        assert_eq!(pareto_from_proto(&pareto_of(&["mw", "abn"])).unwrap().0[1].criterion, Criterion::Abn);
        let unknown = v1::Pareto { selection: 7, ..pareto_of(&["mw", "mamis"]) };
        assert_eq!(field(&unknown), "selection: unknown enum value 7");
    }

    #[test]
    fn a_job_spec_without_pareto_is_unchanged_by_the_field() {
        // A client built before `pareto` sends no field 20: the bytes, the
        // conversion and the canonical form are what they were.
        let spec = run_spec_from_job_spec(&text_spec("mw")).unwrap();
        let canonical = job_spec_from_run_spec(&spec);
        assert_eq!(canonical.pareto, None);
        let bytes = canonical.encode_to_vec();
        let with = v1::JobSpec { pareto: Some(pareto_of(&["mw", "mamis"])), ..canonical.clone() };
        assert!(with.encode_to_vec().starts_with(&bytes), "field 20 is appended after the fields of before");
        assert_eq!(run_spec_from_job_spec(&with).unwrap(), spec);
    }

    #[test]
    fn absent_fields_take_the_defaults_of_trivolve_optimize() {
        let s = run_spec_from_job_spec(&text_spec("0.6*mw + 0.4*mamis")).unwrap();
        // Except the memetic operators: absent means off (jobs from before them).
        assert_eq!(s.evolve, EvolveSpec { local: LocalSearch::off(), ..EvolveSpec::default() });
        assert_eq!(s.archipelago, ArchipelagoSpec::default());
        assert_eq!(s.termination, Termination::generations(100));
        assert_eq!(s.seed, 1);
        assert_eq!(s.objective, Objective::parse("0.6*mw + 0.4*mamis").unwrap());
    }

    #[test]
    fn terrain_criteria_convert_and_are_checked_against_the_jobs_geometry_elsewhere() {
        for text in ["abn", "0.5*abn + 0.5*mw", "mw*area3d", "0.5*ipe + 0.5*mw"] {
            let o = v1::Objective { form: Some(v1::objective::Form::Text(text.into())), ..Default::default() };
            let objective = objective_from_proto(Some(&o)).unwrap();
            assert_eq!(objective, Objective::parse(text).unwrap(), "{text}");
        }
    }

    #[test]
    fn text_and_structure_give_the_same_objective() {
        let text =
            "0.5*mw[dir=30..50:0.1]{x>=0 & box(0,0,2,3)} + 0.5*maxweight{poly((0,0),(1,0),(0,1))}; normalize=reference";
        let from_text = run_spec_from_job_spec(&text_spec(text)).unwrap();
        let canonical = job_spec_from_run_spec(&from_text);
        assert!(matches!(canonical.objective.as_ref().unwrap().form, Some(v1::objective::Form::Structure(_))));
        assert_eq!(run_spec_from_job_spec(&canonical).unwrap(), from_text);
        assert_eq!(from_text.objective.normalize(), Normalize::Reference);
    }

    #[test]
    fn normalize_overrides_the_text() {
        let mut j = text_spec("mw; normalize=reference");
        j.objective.as_mut().unwrap().normalize = v1::Normalize::None as i32;
        assert_eq!(run_spec_from_job_spec(&j).unwrap().objective.normalize(), Normalize::None);
    }

    #[test]
    fn a_job_without_init_builds_its_members_by_random_insertion() {
        let mut j = text_spec("mw");
        j.evolve.get_or_insert_with(Default::default).init = None;
        assert_eq!(run_spec_from_job_spec(&j).unwrap().evolve.init, InitKind::RandomInsertion);
        let mut bad = text_spec("mw");
        bad.evolve.get_or_insert_with(Default::default).init =
            Some(v1::Init { kind: Some(v1::init::Kind::PerturbedDelaunay(v1::PerturbedDelaunay { p_flip: 2.0 })) });
        assert_eq!(field_of(&bad), "evolve.init");
    }

    #[test]
    fn the_canonical_form_survives_encoding() {
        let s = RunSpec {
            objective: Objective::parse("mw*mimas*mamis").unwrap(),
            evolve: EvolveSpec {
                selection: Selection::Tournament(3),
                crossover: CrossoverKind::Full,
                init_flips: FlipPolicy::None,
                init: InitKind::PerturbedDelaunay { p_flip: 0.125 },
                ..EvolveSpec::paper()
            },
            archipelago: ArchipelagoSpec { islands: 3, migration_interval: 7, migrants: 1, topology: Topology::Random },
            termination: Termination {
                generations: 30,
                stagnation: Some(Stagnation { window: 0.5, min_improvement: 0.02 }),
                time_limit: Some(Duration::from_millis(1500)),
                target: Some(-3.25),
            },
            seed: u64::MAX,
            vertex_order: VertexOrder::Hilbert,
        };
        let j = job_spec_from_run_spec(&s);
        let decoded = v1::JobSpec::decode(j.encode_to_vec().as_slice()).unwrap();
        assert_eq!(decoded, j);
        assert_eq!(run_spec_from_job_spec(&decoded).unwrap(), s);
        assert_eq!(job_spec_from_run_spec(&run_spec_from_job_spec(&decoded).unwrap()), j);
    }

    #[test]
    fn the_input_numbering_is_left_unset_and_an_unknown_order_is_refused() {
        let j = text_spec("mw");
        let s = run_spec_from_job_spec(&j).unwrap();
        assert_eq!(s.vertex_order, VertexOrder::Input);
        assert_eq!(job_spec_from_run_spec(&s).vertex_order, 0, "the bytes of a spec from before the field");
        let explicit = v1::JobSpec { vertex_order: v1::VertexOrder::Input as i32, ..j.clone() };
        assert_eq!(run_spec_from_job_spec(&explicit).unwrap().vertex_order, VertexOrder::Input);
        let bad = v1::JobSpec { vertex_order: 9, ..j };
        assert_eq!(field_of(&bad), "vertex_order");
    }

    fn initial_spec(text: &str, initial: &[v1::InitialMember]) -> v1::JobSpec {
        v1::JobSpec { initial: initial.iter().map(|&k| k as i32).collect(), ..text_spec(text) }
    }

    #[test]
    fn initial_members_round_trip_in_order_and_decide_seed_delaunay() {
        use v1::InitialMember::{Delaunay, Greedy, Mwt};
        let (s, list) = run_and_initial_from_job_spec(&initial_spec("mw", &[Mwt, Greedy, Delaunay])).unwrap();
        assert_eq!(list.to_string(), "mwt,greedy,delaunay");
        assert!(s.evolve.seed_delaunay);
        let (s, list) = run_and_initial_from_job_spec(&initial_spec("mw", &[Greedy])).unwrap();
        assert_eq!(list.to_string(), "greedy");
        assert!(!s.evolve.seed_delaunay, "a list without DELAUNAY turns the default seed_delaunay off");
        let canonical = job_spec_from_run_and_initial(&s, &list);
        assert_eq!(canonical.initial, [Greedy as i32]);
        assert_eq!(canonical.evolve.as_ref().unwrap().seed_delaunay, Some(false));
        let decoded = v1::JobSpec::decode(canonical.encode_to_vec().as_slice()).unwrap();
        assert_eq!(run_and_initial_from_job_spec(&decoded).unwrap(), (s, list));
    }

    #[test]
    fn a_job_without_initial_members_runs_as_before_the_field_from_seed_delaunay() {
        let (s, list) = run_and_initial_from_job_spec(&text_spec("mw")).unwrap();
        assert!(s.evolve.seed_delaunay);
        assert_eq!(list, SeedList::delaunay());
        let mut off = text_spec("mw");
        off.evolve = Some(v1::Evolve { seed_delaunay: Some(false), ..Default::default() });
        let (s, list) = run_and_initial_from_job_spec(&off).unwrap();
        assert!(!s.evolve.seed_delaunay);
        assert!(list.is_empty());
        // The canonical form of either lists what runs.
        assert_eq!(job_spec_from_run_spec(&s).initial, Vec::<i32>::new());
        let on = run_spec_from_job_spec(&text_spec("mw")).unwrap();
        assert_eq!(job_spec_from_run_spec(&on).initial, [v1::InitialMember::Delaunay as i32]);
    }

    #[test]
    fn bad_initial_members_are_refused_in_one_line_naming_the_place() {
        use v1::InitialMember::{Delaunay, Greedy, Mwt, Unspecified};
        let refused = |j: v1::JobSpec| {
            let e = run_spec_from_job_spec(&j).unwrap_err();
            assert!(!e.to_string().contains('\n'), "{e}");
            (e.field.clone(), e.to_string())
        };
        let (field, msg) = refused(initial_spec("0.5*mamis + 0.5*msr", &[Delaunay, Mwt]));
        assert_eq!(field, "initial[1]");
        assert!(msg.contains("mwt needs an objective that weights mw"), "{msg}");
        let (field, msg) = refused(initial_spec("mw", &[Greedy, Delaunay, Greedy]));
        assert_eq!((field.as_str(), msg.as_str()), ("initial[2]", "initial[2]: greedy is listed twice"));
        let (field, _) = refused(initial_spec("mw", &[Unspecified]));
        assert_eq!(field, "initial[0]");
        let mut unknown = initial_spec("mw", &[Delaunay]);
        unknown.initial.push(9);
        let (field, msg) = refused(unknown);
        assert_eq!(field, "initial[1]");
        assert!(msg.contains("unknown enum value 9"), "{msg}");
        let mut contradicting = initial_spec("mw", &[Greedy]);
        contradicting.evolve = Some(v1::Evolve { seed_delaunay: Some(true), ..Default::default() });
        let (field, msg) = refused(contradicting);
        assert_eq!(field, "evolve.seed_delaunay");
        assert!(msg.contains("does not list DELAUNAY"), "{msg}");
    }

    #[test]
    fn every_bad_field_is_named() {
        let base = job_spec_from_run_spec(&RunSpec::paper(Objective::parse("mw").unwrap(), 1));
        let with = |f: &dyn Fn(&mut v1::JobSpec)| {
            let mut j = base.clone();
            f(&mut j);
            field_of(&j)
        };
        type Edit = Box<dyn Fn(&mut v1::JobSpec)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("objective", Box::new(|j| j.objective = None)),
            ("objective", Box::new(|j| j.objective.as_mut().unwrap().form = None)),
            ("objective.text", Box::new(|j| *j = text_spec("0.5*nosuch"))),
            ("objective.text", Box::new(|j| *j = text_spec("mw +"))),
            ("objective.normalize", Box::new(|j| j.objective.as_mut().unwrap().normalize = 9)),
            ("objective.structure.terms", Box::new(|j| structure(j).terms.clear())),
            ("objective.structure.combine", Box::new(|j| structure(j).combine = 7)),
            ("objective.structure.terms", Box::new(|j| structure(j).combine = v1::Combine::Product as i32)),
            ("objective.structure.terms[0].criterion", Box::new(|j| structure(j).terms[0].criterion = "xx".into())),
            ("objective.structure.terms[0].weight", Box::new(|j| structure(j).terms[0].weight = Some(-1.0))),
            ("objective.structure.terms[0].weight", Box::new(|j| structure(j).terms[0].weight = Some(f64::NAN))),
            (
                "objective.structure.terms[0].edge_weights",
                Box::new(|j| {
                    structure(j).terms[0].edge_weights.push(v1::EdgeWeight {
                        from_deg: 50.0,
                        to_deg: 30.0,
                        factor: 1.0,
                    })
                }),
            ),
            (
                "objective.structure.terms[0].edge_weights",
                Box::new(|j| {
                    let t = &mut structure(j).terms[0];
                    t.criterion = "mamis".into();
                    t.edge_weights.push(v1::EdgeWeight { from_deg: 0.0, to_deg: 30.0, factor: 1.0 });
                }),
            ),
            (
                "objective.structure.terms[0].region[0].kind",
                Box::new(|j| structure(j).terms[0].region.push(v1::Region { kind: None })),
            ),
            (
                "objective.structure.terms[0].region[0].half_plane.axis",
                Box::new(|j| structure(j).terms[0].region.push(half_plane(0, 1, 0.0))),
            ),
            (
                "objective.structure.terms[0].region[0].half_plane.op",
                Box::new(|j| structure(j).terms[0].region.push(half_plane(1, 0, 0.0))),
            ),
            (
                "objective.structure.terms[0].region[0].half_plane.op",
                Box::new(|j| structure(j).terms[0].region.push(half_plane(1, 42, 0.0))),
            ),
            (
                "objective.structure.terms[0].region",
                Box::new(|j| structure(j).terms[0].region.push(half_plane(1, 1, f64::INFINITY))),
            ),
            (
                "objective.structure.terms[0].region",
                Box::new(|j| {
                    structure(j).terms[0].region.push(v1::Region {
                        kind: Some(v1::region::Kind::Rectangle(v1::Rectangle {
                            x_min: 1.0,
                            y_min: 0.0,
                            x_max: 0.0,
                            y_max: 1.0,
                        })),
                    })
                }),
            ),
            (
                "objective.structure.terms[0].region[0].polygon.vertices.xy",
                Box::new(|j| {
                    structure(j).terms[0].region.push(v1::Region {
                        kind: Some(v1::region::Kind::Polygon(v1::Polygon {
                            vertices: Some(v1::Points { xy: vec![0.0, 1.0, 2.0] }),
                        })),
                    })
                }),
            ),
            (
                "objective.structure.terms[0].region",
                Box::new(|j| {
                    structure(j).terms[0].region.push(v1::Region {
                        kind: Some(v1::region::Kind::Polygon(v1::Polygon {
                            vertices: Some(v1::Points { xy: vec![0.0, 1.0, 2.0, 3.0] }),
                        })),
                    })
                }),
            ),
            ("evolve.population", Box::new(|j| evolve(j).population = Some(1))),
            ("evolve.p_crossover", Box::new(|j| evolve(j).p_crossover = Some(1.5))),
            ("evolve.p_crossover", Box::new(|j| evolve(j).p_crossover = Some(f64::NAN))),
            ("evolve.p_mutation", Box::new(|j| evolve(j).p_mutation = Some(-0.1))),
            ("evolve.crossover", Box::new(|j| evolve(j).crossover = 3)),
            ("evolve.tournament", Box::new(|j| evolve(j).tournament = Some(0))),
            ("evolve.tournament", Box::new(|j| evolve(j).tournament = Some(51))),
            ("evolve.elitism", Box::new(|j| evolve(j).elitism = Some(50))),
            ("evolve.init_flips", Box::new(|j| evolve(j).init_flips = -1)),
            ("archipelago.islands", Box::new(|j| archipelago(j).islands = Some(0))),
            ("archipelago.migration_interval", Box::new(|j| archipelago(j).migration_interval = Some(0))),
            ("archipelago.migrants", Box::new(|j| archipelago(j).migrants = Some(50))),
            ("archipelago.topology", Box::new(|j| archipelago(j).topology = 8)),
            ("termination.generations", Box::new(|j| termination(j).generations = Some(0))),
            (
                "termination.stagnation.window",
                Box::new(|j| {
                    termination(j).stagnation = Some(v1::Stagnation { window: Some(0.0), min_improvement: None })
                }),
            ),
            (
                "termination.stagnation.min_improvement",
                Box::new(|j| {
                    termination(j).stagnation = Some(v1::Stagnation { window: None, min_improvement: Some(-1.0) })
                }),
            ),
            ("termination.time_limit_seconds", Box::new(|j| termination(j).time_limit_seconds = Some(0.0))),
            ("termination.time_limit_seconds", Box::new(|j| termination(j).time_limit_seconds = Some(f64::NAN))),
            ("termination.time_limit_seconds", Box::new(|j| termination(j).time_limit_seconds = Some(1e300))),
            // Positive, but below a nanosecond: it would become a zero Duration (fuzzing found it).
            ("termination.time_limit_seconds", Box::new(|j| termination(j).time_limit_seconds = Some(1e-12))),
            ("termination.target", Box::new(|j| termination(j).target = Some(f64::NEG_INFINITY))),
        ];
        for (field, f) in cases {
            assert_eq!(with(&*f), field);
        }
        run_spec_from_job_spec(&base).unwrap();
    }

    fn structure(j: &mut v1::JobSpec) -> &mut v1::ObjectiveStructure {
        match j.objective.as_mut().unwrap().form.as_mut().unwrap() {
            v1::objective::Form::Structure(s) => s,
            v1::objective::Form::Text(_) => unreachable!(),
        }
    }

    fn evolve(j: &mut v1::JobSpec) -> &mut v1::Evolve {
        j.evolve.as_mut().unwrap()
    }

    fn archipelago(j: &mut v1::JobSpec) -> &mut v1::Archipelago {
        j.archipelago.as_mut().unwrap()
    }

    fn termination(j: &mut v1::JobSpec) -> &mut v1::Termination {
        j.termination.as_mut().unwrap()
    }

    fn half_plane(axis: i32, op: i32, value: f64) -> v1::Region {
        v1::Region { kind: Some(v1::region::Kind::HalfPlane(v1::HalfPlane { axis, op, value })) }
    }

    fn criterion() -> impl Strategy<Value = Criterion> {
        prop::sample::select(Criterion::ALL.to_vec())
    }

    fn region() -> impl Strategy<Value = Region> {
        prop_oneof![
            (any::<bool>(), 0..4u8, -1e6..1e6f64).prop_map(|(x, op, value)| Region::HalfPlane {
                axis: if x { Axis::X } else { Axis::Y },
                op: [Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge][op as usize],
                value
            }),
            (-1e3..0.0f64, -1e3..0.0f64, 0.0..1e3f64, 0.0..1e3f64)
                .prop_map(|(x_min, y_min, x_max, y_max)| Region::Box { x_min, y_min, x_max, y_max }),
            prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 3..6)
                .prop_map(|v| Region::Polygon { vertices: v.into_iter().map(|(x, y)| Point::new(x, y)).collect() }),
        ]
    }

    fn term(product: bool) -> impl Strategy<Value = Term> {
        (criterion(), 0.0..10.0f64, prop::collection::vec(region(), 0..3), 0.0..90.0f64, 90.0..180.0f64, 0.0..2.0f64)
            .prop_map(move |(c, w, region, a, b, factor)| Term {
                weight: if product { 1.0 } else { w },
                criterion: c,
                edge_weights: if c.kind().on_edges() {
                    vec![EdgeWeight { from_deg: a, to_deg: b, factor }]
                } else {
                    vec![]
                },
                region,
            })
    }

    fn run_spec() -> impl Strategy<Value = RunSpec> {
        let objective = any::<bool>().prop_flat_map(|product| {
            (prop::collection::vec(term(product), if product { 2..4 } else { 1..4 }), any::<bool>()).prop_map(
                move |(terms, norm)| {
                    let combine = if product { Combine::Product } else { Combine::Sum };
                    let n = if norm { Normalize::Reference } else { Normalize::None };
                    Objective::new(combine, terms, n).unwrap()
                },
            )
        });
        let evolve = (2..200usize, 0.0..=1.0f64, 0.0..=1.0f64, any::<bool>(), any::<bool>(), any::<bool>())
            .prop_flat_map(|(population, pc, pm, full, flips, seeded)| {
                (Just((population, pc, pm, full, flips, seeded)), 0..population, 0..=population as u32)
            })
            .prop_map(|((population, p_crossover, p_mutation, full, flips, seed_delaunay), elitism, tournament)| {
                EvolveSpec {
                    population,
                    p_crossover,
                    p_mutation,
                    crossover: if full { CrossoverKind::Full } else { CrossoverKind::Reduced },
                    selection: if tournament == 0 { Selection::Roulette } else { Selection::Tournament(tournament) },
                    elitism,
                    init_flips: if flips { FlipPolicy::Delaunay } else { FlipPolicy::None },
                    init: if flips {
                        InitKind::RandomInsertion
                    } else {
                        InitKind::PerturbedDelaunay { p_flip: p_crossover }
                    },
                    seed_delaunay,
                    validate_individuals: false,
                    local: if seed_delaunay { LocalSearch::default() } else { LocalSearch::off() },
                }
            });
        (objective, evolve, 1..16usize, 1..50u64, 0..3u8, 1..10_000u64, any::<u64>(), prop::option::of(-1e9..1e9f64))
            .prop_map(|(objective, evolve, islands, interval, topology, generations, seed, target)| {
                let migrants = (evolve.population - 1).min(3);
                RunSpec {
                    objective,
                    archipelago: ArchipelagoSpec {
                        islands,
                        migration_interval: interval,
                        migrants,
                        topology: [Topology::Ring, Topology::Full, Topology::Random][topology as usize],
                    },
                    evolve,
                    termination: Termination {
                        generations,
                        stagnation: None,
                        time_limit: Some(Duration::from_nanos(seed % 1_000_000_000_000 + 1)),
                        target,
                    },
                    seed,
                    vertex_order: VertexOrder::Input,
                }
            })
    }

    proptest! {
        #[test]
        fn run_specs_round_trip_through_the_wire(s in run_spec()) {
            let j = job_spec_from_run_spec(&s);
            let decoded = v1::JobSpec::decode(j.encode_to_vec().as_slice()).unwrap();
            let back = run_spec_from_job_spec(&decoded).unwrap();
            prop_assert_eq!(&back.objective, &s.objective);
            prop_assert_eq!(&back.evolve, &s.evolve);
            prop_assert_eq!(&back.archipelago, &s.archipelago);
            prop_assert_eq!(back.termination.generations, s.termination.generations);
            prop_assert_eq!(back.termination.target.map(f64::to_bits), s.termination.target.map(f64::to_bits));
            prop_assert_eq!(back.seed, s.seed);
            // A duration survives as seconds in a double: exact to the nanosecond for any sane limit.
            let (a, b) = (back.termination.time_limit.unwrap(), s.termination.time_limit.unwrap());
            prop_assert!(a.abs_diff(b) <= Duration::from_nanos(1), "{:?} vs {:?}", a, b);
            // The canonical form is a fixed point (but for the time limit's last nanosecond).
            let strip = |mut j: v1::JobSpec| { j.termination.as_mut().unwrap().time_limit_seconds = None; j };
            prop_assert_eq!(strip(job_spec_from_run_spec(&back)), strip(j));
        }
    }
}
