"""The job spec `trivolve submit` would send for the same options.

Options are `trivolve optimize`'s flags as keyword arguments (`--pc` is
`pc`, `--window-size 6..30` is `window_size=(6, 30)`), resolved over a
preset exactly as the CLI resolves them (crates/trivolve-run, `RunOptions`),
so a job submitted from Python runs what `trivolve submit` runs and gives the
same BEST.json. tests/test_cluster.py submits both ways and compares the
specs the coordinator stores. Values are checked by the coordinator, which
names the field at fault; only what the CLI decides before sending (presets,
the member-points rule for large sets, the seeded-member list) is decided
here.
"""

from __future__ import annotations

import re
from typing import Optional, Sequence, Tuple, Union

from .v1 import jobs_pb2 as pb

#: The objective without --objective (the paper's benchmark objective, Fig. 16).
PAPER_OBJECTIVE = "0.33*mw + 0.33*mimas + 0.33*mamis"
#: From this many points on, the default preset builds its initial members as perturbed Delaunay triangulations.
PERTURBED_FROM_POINTS = 5_000
#: The default flip probability of a perturbed Delaunay member.
DEFAULT_P_FLIP = 0.05
#: The most member-points (islands x population x points) the default preset
#: holds when neither `islands` nor `population` is given (MEMBER_POINTS_BUDGET).
MEMBER_POINTS_BUDGET = 20_000_000
#: The population an island keeps while the budget removes islands (SCALED_POPULATION_FLOOR).
SCALED_POPULATION_FLOOR = 10
#: From this many points on, the default preset numbers the points along the Hilbert curve while
#: the job works, on a convex hull without `vertex_order` (HILBERT_FROM_POINTS).
HILBERT_FROM_POINTS = 10_000
#: Above this many points, the default preset without `initial` seeds Delaunay alone (BUILT_SEEDS_MAX_POINTS).
BUILT_SEEDS_MAX_POINTS = 200_000
#: The seeded initial members, in the order the CLI lists them.
SEEDS = ("delaunay", "greedy", "mwt")

_SEED_PROTO = {
    "delaunay": pb.INITIAL_MEMBER_DELAUNAY,
    "greedy": pb.INITIAL_MEMBER_GREEDY,
    "mwt": pb.INITIAL_MEMBER_MWT,
}


def _local_default() -> pb.LocalSearch:
    return pb.LocalSearch(
        incremental=True,
        p_local=1.0,
        descent_flips=100_000,
        windows=8,
        window_min=6,
        window_max=30,
        partition_crossover=True,
        edge_insertions=4,
        vertex_windows=1,
        vertex_window_max=60,
    )


def _local_off() -> pb.LocalSearch:
    return pb.LocalSearch(window_min=6, window_max=6, vertex_window_max=6)


def _local_paper() -> pb.LocalSearch:
    # The paper's operators, mutations priced by deltas (EvolveSpec::paper).
    return pb.LocalSearch(incremental=True, window_min=6, window_max=6, vertex_window_max=6)


def weights_mw(objective: str) -> bool:
    """Whether some term of `objective` is `mw` with a nonzero weight (the MWT
    seed applies only then). Direction weights and regions are ignored; a
    product's terms weigh 1."""
    body = objective.split(";", 1)[0]
    body = re.sub(r"\[[^\]]*\]|\{[^}]*\}", "", body)
    for term in body.split("+"):
        factors = [f.strip() for f in term.split("*")]
        weight = 1.0
        try:
            weight = float(factors[0])
            factors = factors[1:]
        except ValueError:
            pass
        if weight != 0.0 and "mw" in factors:
            return True
    return False


def initial_members(initial: Union[None, str, Sequence[str]], preset: str, objective: str) -> list:
    """`--initial`: a list of names or a comma-separated string ("none": no
    seeded member); None: every one that applies (none with the paper preset)."""
    if initial is None:
        if preset == "paper":
            return []
        return [s for s in SEEDS if s != "mwt" or weights_mw(objective)]
    words = initial.split(",") if isinstance(initial, str) else list(initial)
    words = [w.strip() for w in words]
    if words == ["none"]:
        return []
    seeds = []
    for w in words:
        if w not in SEEDS:
            raise ValueError(f"initial: unknown member '{w}' (valid: {', '.join(SEEDS)}, or none)")
        if w not in seeds:
            seeds.append(w)
    return seeds


def scaled(points: int, islands: int, population: int, migrants: int) -> Optional[Tuple[int, int]]:
    """The (islands, population) the default preset takes for `points` points
    when the preset's would exceed MEMBER_POINTS_BUDGET, or None when it fits
    (crates/trivolve-run, `Scaling::rule`): islands are dropped first, down
    to one, while each keeps SCALED_POPULATION_FLOOR members, then members,
    never below `migrants + 1`."""
    if islands * population * points <= MEMBER_POINTS_BUDGET:
        return None
    total = MEMBER_POINTS_BUDGET // max(points, 1)
    to_islands = min(max(total // SCALED_POPULATION_FLOOR, 1), max(islands, 1))
    to_population = max(min(total // to_islands, population), migrants + 1)
    return to_islands, to_population


def _enum(name: str, value: Optional[str], table: dict) -> int:
    if value is None:
        return 0
    try:
        return table[value]
    except KeyError:
        raise ValueError(f"{name}: expected one of {', '.join(table)}, got {value!r}") from None


def job_spec(
    points: int,
    objective: str = PAPER_OBJECTIVE,
    *,
    normalize: Optional[str] = None,
    preset: str = "default",
    population: Optional[int] = None,
    generations: int = 100,
    pc: Optional[float] = None,
    pm: Optional[float] = None,
    crossover: Optional[str] = None,
    tournament: Optional[int] = None,
    elitism: Optional[int] = None,
    init_kind: Optional[str] = None,
    init_p_flip: Optional[float] = None,
    islands: Optional[int] = None,
    migration_interval: Optional[int] = None,
    migrants: Optional[int] = None,
    topology: Optional[str] = None,
    seed: int = 1,
    stagnation: bool = False,
    time_limit: Optional[float] = None,
    target: Optional[float] = None,
    initial: Union[None, str, Sequence[str]] = None,
    local_p: Optional[float] = None,
    windows: Optional[int] = None,
    window_size: Optional[Tuple[int, int]] = None,
    descent_flips: Optional[int] = None,
    edge_insertions: Optional[int] = None,
    vertex_windows: Optional[int] = None,
    vertex_window_max: Optional[int] = None,
    no_local: bool = False,
    no_partition_crossover: bool = False,
    vertex_order: Optional[str] = None,
    domain: bool = False,
) -> pb.JobSpec:
    """The JobSpec of a job of `points` points with these options (each one
    the `trivolve optimize` flag of the same name; None: the preset's). With
    `domain` (the job has segments or holes) the seeded members are Delaunay
    (the constrained one) or none, as `trivolve optimize` seeds a domain:
    greedy and MWT members triangulate the convex hull, so asking for them
    raises ValueError."""
    if preset not in ("default", "paper"):
        raise ValueError(f"preset: expected default or paper, got {preset!r}")
    default = preset == "default"
    evolve = pb.Evolve(
        population=50,
        p_crossover=0.25,
        p_mutation=0.001,
        crossover=pb.CROSSOVER_REDUCED,
        elitism=1 if default else 0,
        init_flips=pb.FLIP_POLICY_DELAUNAY,
        validate_individuals=False,
        init=pb.Init(random_insertion=pb.RandomInsertion()),
    )
    evolve.local.CopyFrom(_local_default() if default else _local_paper())
    archipelago = (
        pb.Archipelago(islands=4, migration_interval=10, migrants=2, topology=pb.TOPOLOGY_RING)
        if default
        else pb.Archipelago(islands=1, migration_interval=1, migrants=0, topology=pb.TOPOLOGY_RING)
    )
    for field, value in (("population", population), ("p_crossover", pc), ("p_mutation", pm)):
        if value is not None:
            setattr(evolve, field, value)
    if crossover is not None:
        evolve.crossover = _enum("crossover", crossover, {"reduced": pb.CROSSOVER_REDUCED, "full": pb.CROSSOVER_FULL})
    if tournament is not None:
        evolve.tournament = tournament
    if elitism is not None:
        evolve.elitism = elitism
    local = evolve.local
    if no_local:
        local.CopyFrom(_local_off())
    if no_partition_crossover:
        local.partition_crossover = False
    for field, value in (
        ("p_local", local_p),
        ("windows", windows),
        ("descent_flips", descent_flips),
        ("edge_insertions", edge_insertions),
        ("vertex_windows", vertex_windows),
        ("vertex_window_max", vertex_window_max),
    ):
        if value is not None:
            setattr(local, field, value)
    if window_size is not None:
        local.window_min, local.window_max = window_size
    if any(v is not None for v in (local_p, windows, descent_flips, edge_insertions, vertex_windows)):
        # Asking for a memetic operator turns the incremental path on, as in the CLI.
        local.incremental = True
    if init_kind not in (None, "insertion", "perturbed"):
        raise ValueError(f"init_kind: expected insertion or perturbed, got {init_kind!r}")
    if init_kind == "insertion" and init_p_flip is not None:
        raise ValueError("init_p_flip: only with init_kind='perturbed'")
    if init_kind == "perturbed" or init_p_flip is not None:
        p_flip = DEFAULT_P_FLIP if init_p_flip is None else init_p_flip
        evolve.init.CopyFrom(pb.Init(perturbed_delaunay=pb.PerturbedDelaunay(p_flip=p_flip)))
    elif init_kind is None and default and points >= PERTURBED_FROM_POINTS:
        evolve.init.CopyFrom(pb.Init(perturbed_delaunay=pb.PerturbedDelaunay(p_flip=DEFAULT_P_FLIP)))
    for field, value in (("islands", islands), ("migration_interval", migration_interval), ("migrants", migrants)):
        if value is not None:
            setattr(archipelago, field, value)
    if topology is not None:
        archipelago.topology = _enum(
            "topology", topology, {"ring": pb.TOPOLOGY_RING, "full": pb.TOPOLOGY_FULL, "random": pb.TOPOLOGY_RANDOM}
        )
    if default and islands is None and population is None:
        rule = scaled(points, archipelago.islands, evolve.population, archipelago.migrants)
        if rule is not None:
            archipelago.islands, evolve.population = rule
    seeds = initial_members(initial, preset, objective)
    if initial is None and default and points > BUILT_SEEDS_MAX_POINTS:
        seeds = ["delaunay"]
    if domain and any(s != "delaunay" for s in seeds):
        # As `Plan::for_domain`: a list asked for is refused, the preset's reduced.
        if initial is not None:
            raise ValueError(
                "initial: greedy and mwt members triangulate the convex hull, not a domain: "
                "use delaunay (the constrained Delaunay triangulation) or none"
            )
        seeds = [s for s in seeds if s == "delaunay"]
    evolve.seed_delaunay = "delaunay" in seeds
    order = None
    if vertex_order is not None:
        orders = {"input": pb.VERTEX_ORDER_INPUT, "hilbert": pb.VERTEX_ORDER_HILBERT}
        order = _enum("vertex_order", vertex_order, orders)
    if domain and order == pb.VERTEX_ORDER_HILBERT:
        raise ValueError(
            "vertex_order: hilbert numbers the points of a convex hull; a domain keeps the input's numbering"
        )
    if order is None and default and not domain and points >= HILBERT_FROM_POINTS:
        order = pb.VERTEX_ORDER_HILBERT
    # The input's numbering stays unset, as the CLI's canonical spec has it.
    order = pb.VERTEX_ORDER_UNSPECIFIED if order in (None, pb.VERTEX_ORDER_INPUT) else order
    termination = pb.Termination(generations=generations)
    if stagnation:
        termination.stagnation.CopyFrom(pb.Stagnation(window=0.75, min_improvement=0.01))
    if time_limit is not None:
        if not (time_limit > 0 and time_limit != float("inf")):
            raise ValueError(f"time_limit: must be a positive number of seconds, got {time_limit}")
        termination.time_limit_seconds = float(time_limit)
    if target is not None:
        termination.target = target
    return pb.JobSpec(
        objective=pb.Objective(
            text=objective,
            normalize=_enum("normalize", normalize, {"none": pb.NORMALIZE_NONE, "reference": pb.NORMALIZE_REFERENCE}),
        ),
        evolve=evolve,
        archipelago=archipelago,
        termination=termination,
        seed=seed,
        initial=[_SEED_PROTO[s] for s in seeds],
        vertex_order=order,
    )
