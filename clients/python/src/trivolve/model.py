"""The plain Python objects the client returns, built from the gRPC messages
here and nowhere else (callers never see a protobuf type).

States and stop reasons are the CLI's words: "queued", "running",
"succeeded", "failed", "cancelled"; "generations", "stagnation",
"time-limit", "target", "wall-time-limit", "interrupted" (None: none yet).
Times are timezone-aware UTC datetimes (None: not reached).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from .best_json import mesh_json
from .v1 import jobs_pb2 as pb

#: The version written into BEST.json's "trivolve_version": this package's,
#: which is the workspace's (pyproject.toml).
VERSION = metadata.version("trivolve")

STATES = {
    pb.JOB_STATE_QUEUED: "queued",
    pb.JOB_STATE_RUNNING: "running",
    pb.JOB_STATE_SUCCEEDED: "succeeded",
    pb.JOB_STATE_FAILED: "failed",
    pb.JOB_STATE_CANCELLED: "cancelled",
}
STATE_VALUES = {name: value for value, name in STATES.items()}
TERMINAL = ("succeeded", "failed", "cancelled")

STOP_REASONS = {
    pb.STOP_REASON_GENERATIONS: "generations",
    pb.STOP_REASON_STAGNATION: "stagnation",
    pb.STOP_REASON_TIME_LIMIT: "time-limit",
    pb.STOP_REASON_TARGET: "target",
    pb.STOP_REASON_WALL_TIME_LIMIT: "wall-time-limit",
    pb.STOP_REASON_INTERRUPTED: "interrupted",
}


def _state(value: int) -> str:
    return STATES.get(value, "unknown")


def _time(unix_ms: int) -> Optional[datetime]:
    return datetime.fromtimestamp(unix_ms / 1000, tz=timezone.utc) if unix_ms > 0 else None


@dataclass(frozen=True)
class Job:
    """A job's state and progress summary (`trivolve jobs`, one line)."""

    job_id: str
    name: str
    state: str
    points: int
    epoch: int
    generation: int
    total_generations: int
    best_cost: Optional[float]
    islands_running: int
    workers: int
    stop_reason: Optional[str]
    error: str
    created: Optional[datetime]
    started: Optional[datetime]
    finished: Optional[datetime]
    owner: str

    @property
    def done(self) -> bool:
        """Whether the job has ended (succeeded, failed or cancelled)."""
        return self.state in TERMINAL

    @staticmethod
    def from_proto(j: pb.Job) -> "Job":
        return Job(
            job_id=j.job_id,
            name=j.name,
            state=_state(j.state),
            points=j.points,
            epoch=j.epoch,
            generation=j.generation,
            total_generations=j.total_generations,
            best_cost=j.best_cost if j.HasField("best_cost") else None,
            islands_running=j.islands_running,
            workers=j.workers,
            stop_reason=STOP_REASONS.get(j.stop_reason),
            error=j.error,
            created=_time(j.created_unix_ms),
            started=_time(j.started_unix_ms),
            finished=_time(j.finished_unix_ms),
            owner=j.owner,
        )


@dataclass(frozen=True)
class IslandProgress:
    """One island's statistics for the last generation of an epoch."""

    island: int
    generation: int
    best_ever: float
    best: float
    mean: float
    worst: float
    worker: str


@dataclass(frozen=True)
class Progress:
    """An event after every epoch: where the job is and its best so far."""

    job_id: str
    sequence: int
    time: Optional[datetime]
    epoch: int
    generation: int
    total_generations: int
    best_cost: float
    best_criteria: Dict[str, float]
    islands: List[IslandProgress]
    islands_running: int
    workers: int


@dataclass(frozen=True)
class StateChange:
    """An event when the job changes state (the last one of a watch is terminal)."""

    job_id: str
    sequence: int
    time: Optional[datetime]
    state: str
    stop_reason: Optional[str]
    error: str


def event_from_proto(ev: pb.JobEvent):
    """A JobEvent as Progress or StateChange; None for an event kind this client does not know."""
    kind = ev.WhichOneof("event")
    if kind == "progress":
        p = ev.progress
        return Progress(
            job_id=ev.job_id,
            sequence=ev.sequence,
            time=_time(ev.unix_ms),
            epoch=p.epoch,
            generation=p.generation,
            total_generations=p.total_generations,
            best_cost=p.best_cost,
            best_criteria={c.criterion: c.value for c in p.best_criteria},
            islands=[
                IslandProgress(i.island, i.generation, i.best_ever, i.best, i.mean, i.worst, i.worker)
                for i in p.islands
            ],
            islands_running=p.islands_running,
            workers=p.workers,
        )
    if kind == "state":
        s = ev.state
        return StateChange(
            job_id=ev.job_id,
            sequence=ev.sequence,
            time=_time(ev.unix_ms),
            state=_state(s.state),
            stop_reason=STOP_REASONS.get(s.stop_reason),
            error=s.error,
        )
    return None


@dataclass(frozen=True)
class GenerationStats:
    """Statistics of one generation of one island."""

    generation: int
    best_ever: float
    best: float
    mean: float
    worst: float
    crossovers: int
    crossovers_incomplete: int
    flips: int


@dataclass(frozen=True)
class Result:
    """A job's best triangulation (final when `complete`), as `trivolve result` shows it.

    `points` are the job's points as stored (duplicates merged), `triangles`
    counter-clockwise vertex triples into them, `criteria` every criterion
    of the mesh, `islands` (with `include_stats`) each island's statistics
    per generation, in island order.
    """

    job_id: str
    state: str
    complete: bool
    epoch: int
    generation: int
    cost: float
    island: int
    points: List[Tuple[float, float]]
    triangles: List[Tuple[int, int, int]]
    criteria: Dict[str, float]
    stop_reason: Optional[str]
    objective: str
    seed: int
    islands: List[List[GenerationStats]] = field(default_factory=list)
    #: One height per point for a terrain job (None: no heights).
    heights: Optional[List[float]] = None
    #: A job on a domain: the constrained edges every mesh keeps, (a, b)
    #: with a < b, sorted (the segments split at the points on them), and
    #: the hole points, as BEST.json writes them (None: the convex hull).
    segments: Optional[List[Tuple[int, int]]] = None
    holes: List[Tuple[float, float]] = field(default_factory=list)
    #: Whether the job has a domain that the coordinator did not describe
    #: as its meshes keep it (JobResult.mesh_domain: a coordinator built
    #: before that field), so its BEST.json cannot be written here.
    domain_unknown: bool = False

    def best_json(self) -> str:
        """BEST.json's text, byte for byte as `trivolve result -o BEST.json`
        writes it: a terrain's points `[x, y, z]`, a domain's segments and
        holes. Raises ValueError for a domain the coordinator did not
        describe (an older coordinator: use `trivolve result -o BEST.json`)."""
        if self.domain_unknown:
            raise ValueError(
                f"{self.job_id}: the coordinator sent the job's domain without the segments its meshes keep "
                "(JobResult.mesh_domain, a newer coordinator's): use `trivolve result -o BEST.json`"
            )
        extra = {
            "trivolve_version": VERSION,
            "cost": self.cost,
            "objective": self.objective,
            "seed": self.seed,
            "criteria": dict(self.criteria),
        }
        return mesh_json(
            self.points, self.triangles, extra, heights=self.heights, segments=self.segments, holes=self.holes
        )

    def write_best_json(self, path) -> None:
        """Writes BEST.json to `path` (its directory is created when missing)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(self.best_json().encode("utf-8"))

    @staticmethod
    def from_proto(r: pb.JobResult) -> "Result":
        xy = list(r.points.xy)
        t = list(r.mesh.triangles)
        g = r.geometry
        segments = holes = None
        if r.HasField("mesh_domain"):
            s, h = list(r.mesh_domain.segments), list(r.mesh_domain.holes_xy)
            segments, holes = list(zip(s[0::2], s[1::2])), list(zip(h[0::2], h[1::2]))
        return Result(
            job_id=r.job_id,
            state=_state(r.state),
            complete=r.complete,
            epoch=r.epoch,
            generation=r.generation,
            cost=r.cost,
            island=r.island,
            points=list(zip(xy[0::2], xy[1::2])),
            triangles=list(zip(t[0::3], t[1::3], t[2::3])),
            criteria={c.criterion: c.value for c in r.criteria},
            stop_reason=STOP_REASONS.get(r.stop_reason),
            objective=r.objective,
            seed=r.seed,
            heights=list(g.heights) if r.HasField("geometry") and g.heights else None,
            segments=segments,
            holes=holes or [],
            domain_unknown=r.HasField("geometry") and g.HasField("domain") and segments is None,
            islands=[
                [
                    GenerationStats(
                        g.generation,
                        g.best_ever,
                        g.best,
                        g.mean,
                        g.worst,
                        g.crossovers,
                        g.crossovers_incomplete,
                        g.flips,
                    )
                    for g in i.generations
                ]
                for i in r.islands
            ],
        )
