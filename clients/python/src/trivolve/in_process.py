"""trivolve without a coordinator: optimize and evaluate in this process.

`optimize` runs the code `trivolve optimize` runs (the Rust crate
trivolve-run, through the bindings in crates/trivolve-python), so the same
points, options and seed give the same BEST.json, byte for byte::

    import numpy as np
    import trivolve

    points = np.random.default_rng(1).random((100, 2))
    result = trivolve.optimize(points, "0.6*mw + 0.4*mamis", generations=200, seed=1)
    print(result.cost, result.criteria["mw"], result.triangles.shape)
    result.write("best.json")

Options are `trivolve optimize`'s flags as keyword arguments, as in
`Client.submit` (`--pc` is `pc`, `--window-size 6..30` is
`window_size=(6, 30)`); a value the CLI refuses raises ValueError with the
CLI's message, naming the keyword. The optimizer runs with the GIL released;
Ctrl-C stops it at its next safe point and raises `Interrupted`, a
KeyboardInterrupt that carries the best result so far.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from .model import GenerationStats
from .spec import PAPER_OBJECTIVE

#: Points: an (N, 2) array of x, y (anything numpy turns into one: a list of pairs, too).
PointsLike = Union[np.ndarray, Sequence[Sequence[float]]]


@dataclass(frozen=True)
class OptimizeResult:
    """The best triangulation of a run, with what `trivolve optimize` reports about it."""

    #: The points as the run used them, (N, 2) float64: duplicates merged, first occurrence kept.
    points: np.ndarray = field(repr=False)
    #: Counter-clockwise triangles, (M, 3) uint32, indexing `points`.
    triangles: np.ndarray = field(repr=False)
    #: The objective's cost of the best triangulation (lower is better).
    cost: float
    #: Every criterion of the best triangulation, by code (`mw`, `mamis`, ...).
    criteria: Dict[str, float] = field(repr=False)
    #: Per island, per generation statistics.
    stats: List[List[GenerationStats]] = field(repr=False)
    #: Why the run stopped: generations, stagnation, time-limit, target or interrupted.
    stop_reason: str
    #: Generations run.
    generations: int
    #: The island that found the best.
    best_island: int
    #: The best cost among the initial populations.
    initial_best_cost: float
    #: The objective as the run spelt it (BEST.json's "objective").
    objective: str
    seed: int
    #: Seconds spent evolving (after the initial populations were built).
    evolve_seconds: float = field(repr=False)
    _best_json: str = field(repr=False)

    def to_json(self) -> str:
        """BEST.json: the bytes `trivolve optimize POINTS ... -o BEST.json` writes for the same run."""
        return self._best_json

    def write(self, path: Union[str, Path]) -> None:
        """Writes BEST.json (`to_json()`) to `path`, creating missing parent directories."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(self._best_json.encode("utf-8"))


class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped `optimize`; `result` is the best found until then
    (`result.stop_reason == "interrupted"`, as `trivolve optimize` marks it)."""

    def __init__(self, result: OptimizeResult):
        super().__init__("optimize interrupted; the best so far is in .result")
        self.result = result


def _points(points: PointsLike) -> np.ndarray:
    try:
        array = np.ascontiguousarray(points, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"points: expected an (N, 2) array of x, y coordinates: {e}") from None
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"points: expected an (N, 2) array of x, y coordinates, got shape {array.shape}")
    return array


def _triangles(triangles: Union[np.ndarray, Sequence[Sequence[int]]]) -> np.ndarray:
    array = np.asarray(triangles)
    if array.size == 0:
        array = array.reshape(0, 3)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"triangles: expected an (M, 3) array of vertex indices, got shape {array.shape}")
    if array.dtype.kind not in "iu":
        raise ValueError(f"triangles: expected integer vertex indices, got {array.dtype}")
    if array.size and (array.min() < 0 or array.max() > np.iinfo(np.uint32).max):
        raise ValueError("triangles: vertex indices must be in 0..2^32-1")
    return np.ascontiguousarray(array, dtype=np.uint32)


def optimize(
    points: PointsLike,
    objective: str = PAPER_OBJECTIVE,
    *,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, float], object]] = None,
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
    window_size: Union[None, str, Tuple[int, int]] = None,
    descent_flips: Optional[int] = None,
    edge_insertions: Optional[int] = None,
    vertex_windows: Optional[int] = None,
    vertex_window_max: Optional[int] = None,
    no_local: bool = False,
    no_partition_crossover: bool = False,
    vertex_order: Optional[str] = None,
) -> OptimizeResult:
    """Optimizes a triangulation of `points` for `objective`, as `trivolve optimize` does.

    Every option is the `trivolve optimize` flag of the same name (None: the
    preset's value; `trivolve optimize --help` lists them with their
    defaults). `threads` (None or 0: all cores) never changes the result.
    `progress(generation, best_cost)` is called after every epoch; an
    exception it raises stops the run and propagates. `time_limit` bounds
    the whole run, initialization included, and ends it with its best
    (stop_reason "time-limit"). Ctrl-C raises `Interrupted` carrying the
    best so far. Bad points or options raise ValueError.
    """
    array = _points(points)
    if isinstance(initial, (list, tuple)):
        initial = ",".join(initial)
    if isinstance(window_size, tuple):
        if len(window_size) != 2:
            raise ValueError(f"window_size: expected (MIN, MAX), got {window_size!r}")
        window_size = f"{window_size[0]}..{window_size[1]}"
    options = {
        "objective": objective,
        "normalize": normalize,
        "preset": preset,
        "population": population,
        "generations": generations,
        "pc": pc,
        "pm": pm,
        "crossover": crossover,
        "tournament": tournament,
        "elitism": elitism,
        "init_kind": init_kind,
        "init_p_flip": init_p_flip,
        "islands": islands,
        "migration_interval": migration_interval,
        "migrants": migrants,
        "topology": topology,
        "seed": seed,
        "stagnation": stagnation,
        "time_limit": time_limit,
        "target": target,
        "initial": initial,
        "local_p": local_p,
        "windows": windows,
        "window_size": window_size,
        "descent_flips": descent_flips,
        "edge_insertions": edge_insertions,
        "vertex_windows": vertex_windows,
        "vertex_window_max": vertex_window_max,
        "no_local": no_local,
        "no_partition_crossover": no_partition_crossover,
        "vertex_order": vertex_order,
    }
    out = _native.optimize(array.tobytes(), options, threads, progress)
    result = OptimizeResult(
        points=np.frombuffer(out["points"], dtype=np.float64).reshape(-1, 2).copy(),
        triangles=np.frombuffer(out["triangles"], dtype=np.uint32).reshape(-1, 3).copy(),
        cost=out["cost"],
        criteria=dict(out["criteria"]),
        stats=[[GenerationStats(*row) for row in island] for island in out["stats"]],
        stop_reason=out["stop_reason"],
        generations=out["generations"],
        best_island=out["best_island"],
        initial_best_cost=out["initial_best_cost"],
        objective=out["objective"],
        seed=out["seed"],
        evolve_seconds=out["evolve_seconds"],
        _best_json=out["best_json"],
    )
    error = out["error"]
    if isinstance(error, KeyboardInterrupt):
        raise Interrupted(result) from error
    if error is not None:
        raise error
    return result


def evaluate(
    points: PointsLike,
    triangles: Union[np.ndarray, Sequence[Sequence[int]]],
    objective: str = PAPER_OBJECTIVE,
    *,
    normalize: Optional[str] = None,
) -> Tuple[float, Dict[str, float]]:
    """The cost of `objective` and every criterion (by code) of the
    triangulation `triangles` ((M, 3) vertex indices, counter-clockwise) of
    `points`, as `trivolve eval MESH --objective EXPR --json` gives them.
    `normalize` ("none" or "reference") overrides the objective's own
    `;normalize=`. Duplicate points and invalid triangulations raise ValueError."""
    cost, criteria = _native.evaluate(_points(points).tobytes(), _triangles(triangles).tobytes(), objective, normalize)
    return cost, dict(criteria)
