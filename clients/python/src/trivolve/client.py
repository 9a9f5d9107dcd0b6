"""`Client`: a blocking connection to a coordinator's Jobs API, the one the
`trivolve submit`, `watch`, `result`, `cancel` and `jobs` commands use, with
the same URL, token and TLS rules (crates/trivolve-cluster/src/tls.rs).

It never writes a file except where asked (`Result.write_best_json`) and
never retries a request that changes anything; only `watch` resumes a broken
stream, as `trivolve watch` does.
"""

from __future__ import annotations

import ipaddress
import math
import os
import time
from pathlib import Path
from typing import Iterator, List, Optional, Sequence, Tuple, Union
from urllib.parse import urlsplit

import grpc

from . import spec as _spec
from .model import STATE_VALUES, Job, Progress, Result, StateChange, event_from_proto
from .v1 import jobs_pb2 as pb
from .v1 import jobs_pb2_grpc

#: The coordinator's URL when none is given (as the CLI's --coordinator).
COORDINATOR_ENV = "TRIVOLVE_COORDINATOR"
#: The token itself when neither token nor token_file is given.
TOKEN_ENV = "TRIVOLVE_TOKEN"
#: "1": send a token over plaintext http:// to a non-loopback address.
ALLOW_PLAINTEXT_ENV = "TRIVOLVE_ALLOW_PLAINTEXT"
#: The coordinator's default message limit (--max-message-bytes), both ways.
MAX_MESSAGE_BYTES = 256 << 20
#: Seconds a broken watch stream is retried for (once a second), as `trivolve watch`.
WATCH_RETRIES = 120
#: Jobs per ListJobs page (the coordinator's largest).
LIST_PAGE = 1000

_TRANSIENT = {
    grpc.StatusCode.UNAVAILABLE,
    grpc.StatusCode.UNKNOWN,
    grpc.StatusCode.CANCELLED,
    grpc.StatusCode.DEADLINE_EXCEEDED,
    grpc.StatusCode.ABORTED,
}


class TrivolveError(Exception):
    """A request the coordinator refused or could not serve.

    `code` is the gRPC status name ("INVALID_ARGUMENT", "NOT_FOUND",
    "UNAUTHENTICATED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
    "UNAVAILABLE", ...); `message` the coordinator's own, which names the
    field or the limit at fault (e.g. "spec.evolve.p_mutation: must be a
    probability in [0, 1], got 1.5").
    """

    def __init__(self, code: str, message: str):
        super().__init__(f"{code}: {message}" if message else code)
        self.code = code
        self.message = message

    @staticmethod
    def from_rpc(e: grpc.RpcError) -> "TrivolveError":
        code = e.code() if hasattr(e, "code") else None
        details = e.details() if hasattr(e, "details") else str(e)
        return TrivolveError(code.name if code is not None else "UNKNOWN", details or "")


def read_token_file(path: Union[str, Path]) -> str:
    """The one token of a token file (blank lines and # comments ignored;
    a `NAME:TOKEN` line presents TOKEN)."""
    lines = [ln.strip() for ln in Path(path).read_text().splitlines()]
    tokens = [ln for ln in lines if ln and not ln.startswith("#")]
    if len(tokens) != 1:
        raise ValueError(f"{path}: holds {len(tokens)} tokens; a client presents exactly one")
    parts = tokens[0].split(":")
    return parts[1] if len(parts) >= 2 else parts[0]


def check_url(url: str, token: bool, allow_plaintext: bool) -> Tuple[str, bool]:
    """(host:port, https) of a coordinator URL; refuses what the CLI refuses:
    another scheme, and a token over plaintext to a non-loopback address."""
    scheme, sep, _ = url.partition("://")
    if not sep:
        raise ValueError(
            f"{url}: not a URL; a coordinator URL starts with http:// or https://, e.g. http://127.0.0.1:7070"
        )
    scheme = scheme.lower()
    if scheme not in ("http", "https"):
        raise ValueError(f"{url}: the scheme {scheme}:// is not accepted; use http:// (plaintext) or https:// (TLS)")
    parts = urlsplit(f"{scheme}://{url.partition('://')[2]}")
    host = parts.hostname or ""
    if not host:
        raise ValueError(f"{url}: no host")
    https = scheme == "https"
    if not https and token and not allow_plaintext and not _loopback(host):
        raise ValueError(
            f"{url}: the token would travel in plaintext to a non-loopback address; use https://, or "
            f"allow_plaintext=True ({ALLOW_PLAINTEXT_ENV}=1) on a private network"
        )
    port = parts.port or (443 if https else 80)
    shown = f"[{host}]" if ":" in host else host
    return f"{shown}:{port}", https


def _loopback(host: str) -> bool:
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


_FILLS = {"enclosed": pb.DOMAIN_FILL_ENCLOSED, "convex-hull": pb.DOMAIN_FILL_CONVEX_HULL}


def job_geometry(
    points: int,
    segments: Optional[Sequence[Sequence[int]]] = None,
    holes: Optional[Sequence[Sequence[float]]] = None,
    fill: str = "enclosed",
    heights: Optional[Sequence[float]] = None,
    check_points: Optional[Sequence[Sequence[float]]] = None,
) -> Optional[pb.JobGeometry]:
    """The JobGeometry of a job of `points` points (see `Client.submit`), or
    None when there is no domain, heights or check points. Checks what needs
    no geometry: each segment two distinct indices below `points`, holes
    (x, y), one finite height per point, check points (x, y, z) finite."""
    if fill not in _FILLS:
        raise ValueError(f"fill: expected one of {', '.join(_FILLS)}, got {fill!r}")
    geometry = pb.JobGeometry()
    if segments is not None or holes is not None:
        pairs: List[int] = []
        for k, s in enumerate(segments or ()):
            if len(s) != 2:
                raise ValueError(f"segments[{k}]: expected (a, b), got {len(s)} values")
            for v in s:
                if not _index(v):
                    raise ValueError(f"segments[{k}]: {v!r} is not a point index")
                if not 0 <= v < points:
                    raise ValueError(f"segments[{k}]: index {int(v)} out of range ({points} points)")
            if s[0] == s[1]:
                raise ValueError(f"segments[{k}]: both ends are point {int(s[0])}")
            pairs.extend((int(s[0]), int(s[1])))
        holes_xy: List[float] = []
        for k, h in enumerate(holes or ()):
            if len(h) != 2 or not all(_finite(c) for c in h):
                raise ValueError(f"holes[{k}]: expected a finite (x, y), got {tuple(h)!r}")
            holes_xy.extend((float(h[0]), float(h[1])))
        geometry.domain.CopyFrom(pb.Domain(segments=pairs, holes_xy=holes_xy, fill=_FILLS[fill]))
    if heights is not None:
        if len(heights) != points:
            raise ValueError(f"heights: {len(heights)} values for {points} points (one per point, in order)")
        bad = next((i for i, z in enumerate(heights) if not _finite(z)), None)
        if bad is not None:
            raise ValueError(f"heights[{bad}]: {heights[bad]!r} is not a finite height")
        geometry.heights.extend(float(z) for z in heights)
    if check_points is not None:
        xyz: List[float] = []
        for k, c in enumerate(check_points):
            if len(c) != 3 or not all(_finite(v) for v in c):
                raise ValueError(f"check_points[{k}]: expected a finite (x, y, z), got {tuple(c)!r}")
            xyz.extend(float(v) for v in c)
        if not xyz:
            raise ValueError("check_points: empty (give at least one (x, y, z), or None)")
        geometry.check_points_xyz.extend(xyz)
    has = geometry.HasField("domain") or geometry.heights or geometry.check_points_xyz
    return geometry if has else None


def _index(v) -> bool:
    """Whether `v` is an integer (an int, a numpy integer, 3.0), not a bool."""
    try:
        return not isinstance(v, bool) and int(v) == v
    except (TypeError, ValueError):
        return False


def _finite(v) -> bool:
    try:
        return not isinstance(v, bool) and math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


class Client:
    """A connection to a coordinator's Jobs service.

    >>> from trivolve import Client
    >>> with Client("http://127.0.0.1:7070") as c:                # doctest: +SKIP
    ...     job = c.submit([(0, 0), (1, 0), (0, 1), (1, 1), (0.4, 0.6)], "0.6*mw + 0.4*mamis")
    ...     for event in c.watch(job.job_id):
    ...         print(event)
    ...     c.result(job.job_id).write_best_json("best.json")

    `url` defaults to TRIVOLVE_COORDINATOR; the token to `token`, else the
    file `token_file`, else TRIVOLVE_TOKEN; `ca` is the PEM file of the CA
    that signed an https:// coordinator's certificate (default: the system's
    roots). Connecting waits up to `connect_timeout` seconds for the
    coordinator and raises TrivolveError("UNAVAILABLE", ...) past it.
    """

    def __init__(
        self,
        url: Optional[str] = None,
        *,
        token: Optional[str] = None,
        token_file: Union[None, str, Path] = None,
        ca: Union[None, str, Path] = None,
        allow_plaintext: Optional[bool] = None,
        connect_timeout: float = 10.0,
    ):
        url = url or os.environ.get(COORDINATOR_ENV)
        if not url:
            raise ValueError(f"no coordinator: pass url or set {COORDINATOR_ENV}")
        if token is None and token_file is not None:
            token = read_token_file(token_file)
        if token is None:
            token = os.environ.get(TOKEN_ENV, "").strip() or None
        if token is not None and not (token.isascii() and token.isprintable()):
            raise ValueError("the token must be printable ASCII")
        if allow_plaintext is None:
            allow_plaintext = os.environ.get(ALLOW_PLAINTEXT_ENV, "") not in ("", "0", "false")
        target, https = check_url(url, token is not None, allow_plaintext)
        if ca is not None and not https:
            raise ValueError(f"{url}: a CA is given for a plaintext http:// URL; use https://")
        options = [
            ("grpc.max_receive_message_length", MAX_MESSAGE_BYTES),
            ("grpc.max_send_message_length", MAX_MESSAGE_BYTES),
        ]
        if https:
            roots = Path(ca).read_bytes() if ca is not None else None
            self._channel = grpc.secure_channel(target, grpc.ssl_channel_credentials(root_certificates=roots), options)
        else:
            self._channel = grpc.insecure_channel(target, options)
        self._metadata = (("authorization", f"Bearer {token}"),) if token is not None else ()
        self.url = url
        #: The generated stub (trivolve.v1.jobs_pb2_grpc.JobsStub), for what
        #: the plain methods do not cover; pass `metadata=client.metadata`.
        self.stub = jobs_pb2_grpc.JobsStub(self._channel)
        try:
            grpc.channel_ready_future(self._channel).result(timeout=connect_timeout)
        except grpc.FutureTimeoutError:
            self._channel.close()
            raise TrivolveError("UNAVAILABLE", f"{url}: no coordinator answered within {connect_timeout} s") from None

    @property
    def metadata(self):
        """The call metadata (the bearer token, when there is one)."""
        return self._metadata

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _call(self, method, request):
        try:
            return method(request, metadata=self._metadata)
        except grpc.RpcError as e:
            raise TrivolveError.from_rpc(e) from None

    def submit(
        self,
        points: Sequence[Sequence[float]],
        objective: str = _spec.PAPER_OBJECTIVE,
        *,
        name: str = "",
        strict: bool = False,
        segments: Optional[Sequence[Sequence[int]]] = None,
        holes: Optional[Sequence[Sequence[float]]] = None,
        fill: str = "enclosed",
        heights: Optional[Sequence[float]] = None,
        check_points: Optional[Sequence[Sequence[float]]] = None,
        **options,
    ) -> Job:
        """Submits a job: `points` as (x, y) pairs (any sequence of pairs, a
        numpy array of shape (N, 2) included), `objective` in the grammar of
        `trivolve optimize --objective`, and `options` the run options by the
        CLI flags' names (see `trivolve.spec.job_spec`): population,
        generations, seed, islands, time_limit, initial, preset, ... Exact
        duplicate points are merged (first kept) unless `strict`. The job is
        durable when this returns; the Job says its id.

        A domain, as `trivolve optimize` reads one from a .poly: `segments`,
        (a, b) pairs of indices into `points` that every member keeps as
        edges, and `holes`, (x, y) points whose region (up to the nearest
        segments) is left out; `fill` is "enclosed" (Triangle's convention:
        the region the segments enclose) or "convex-hull" (the segments are
        breaklines inside the hull). A terrain: `heights`, one z per point,
        for the criteria abn, maxabn, jnd, area3d; `check_points`, (x, y, z)
        triples inside the region, for ipe and maxipe. Malformed values
        (an index out of range, a height count that is not the point
        count) raise ValueError naming the argument; the coordinator checks
        the geometry itself (crossing segments, a check point outside) and
        names the field."""
        xy: List[float] = []
        for i, p in enumerate(points):
            if len(p) != 2:
                raise ValueError(f"points[{i}]: expected (x, y), got {len(p)} values")
            xy.extend((float(p[0]), float(p[1])))
        n = len(xy) // 2
        geometry = job_geometry(n, segments, holes, fill, heights, check_points)
        distinct = len(set(zip(xy[0::2], xy[1::2])))
        domain = geometry is not None and geometry.HasField("domain")
        request = pb.SubmitJobRequest(
            points=pb.Points(xy=xy),
            spec=_spec.job_spec(distinct, objective, domain=domain, **options),
            merge_duplicates=not strict,
            name=name,
            geometry=geometry,
        )
        job = self._call(self.stub.SubmitJob, request).job
        if geometry is not None and not job.has_geometry:
            # A coordinator built before JobGeometry ignored it: it would run the bare points.
            self._call(self.stub.CancelJob, pb.CancelJobRequest(job_id=job.job_id))
            raise TrivolveError(
                "FAILED_PRECONDITION",
                f"{job.job_id}: the coordinator ignored the job's domain, heights or check points (it predates "
                "them), so the job was cancelled; upgrade the coordinator",
            )
        return Job.from_proto(job)

    def job(self, job_id: str) -> Job:
        """The job's state and progress summary."""
        return Job.from_proto(self._call(self.stub.GetJob, pb.GetJobRequest(job_id=job_id)))

    def watch(self, job_id: str, after_sequence: int = 0) -> Iterator[Union[Progress, StateChange]]:
        """The job's events after `after_sequence` (stored ones first, then
        live ones) until it ends: Progress after every epoch, StateChange when
        its state changes. A stream broken by a restarting coordinator is
        resumed where it stopped (for up to WATCH_RETRIES seconds)."""
        last = after_sequence
        retries = 0
        while True:
            before = last
            try:
                request = pb.WatchJobRequest(job_id=job_id, after_sequence=last)
                for ev in self.stub.WatchJob(request, metadata=self._metadata):
                    last = ev.sequence
                    event = event_from_proto(ev)
                    if event is not None:
                        yield event
                got = self.stub.GetJob(pb.GetJobRequest(job_id=job_id), metadata=self._metadata)
                if Job.from_proto(got).done:
                    return
                # The stream ended before the job did (a coordinator stopping).
                retries += 1
            except grpc.RpcError as e:
                if e.code() not in _TRANSIENT or retries >= WATCH_RETRIES:
                    raise TrivolveError.from_rpc(e) from None
                # Only failures in a row count: a stream that delivered events made progress.
                retries = 1 if last > before else retries + 1
            if retries >= WATCH_RETRIES:
                raise TrivolveError("UNAVAILABLE", f"{job_id}: the coordinator keeps closing the stream")
            time.sleep(1)

    def wait(self, job_id: str) -> Job:
        """Follows the job until it ends; its final state."""
        for _ in self.watch(job_id):
            pass
        return self.job(job_id)

    def result(self, job_id: str, include_stats: bool = False) -> Result:
        """The best triangulation so far (final once the job has succeeded);
        with `include_stats`, every island's per-generation statistics too."""
        request = pb.GetResultRequest(job_id=job_id, include_stats=include_stats)
        reply = self._call(self.stub.GetResult, request)
        if reply.front_criteria:
            # A Pareto job's result has no one mesh: refused, never read as an empty one.
            raise TrivolveError(
                "FAILED_PRECONDITION",
                f"{job_id} is a Pareto job: its result is a front, which this client does not read "
                f"(trivolve result {job_id} -o FRONT.json writes it)",
            )
        return Result.from_proto(reply)

    def cancel(self, job_id: str) -> Job:
        """Stops a queued or running job (a finished one is left as it is)."""
        return Job.from_proto(self._call(self.stub.CancelJob, pb.CancelJobRequest(job_id=job_id)))

    def delete(self, job_id: str) -> None:
        """Removes a finished job and all its data (a queued or running one is refused: cancel it first)."""
        self._call(self.stub.DeleteJob, pb.DeleteJobRequest(job_id=job_id))

    def jobs(self, state: Optional[str] = None, limit: Optional[int] = None) -> List[Job]:
        """Jobs, newest first (only those in `state` when given; at most `limit`), without their specs."""
        value = 0
        if state is not None:
            if state not in STATE_VALUES:
                raise ValueError(f"state: expected one of {', '.join(STATE_VALUES)}, got {state!r}")
            value = STATE_VALUES[state]
        jobs: List[Job] = []
        token = ""
        while limit is None or len(jobs) < limit:
            page = LIST_PAGE if limit is None else min(LIST_PAGE, limit - len(jobs))
            response = self._call(self.stub.ListJobs, pb.ListJobsRequest(page_size=page, page_token=token, state=value))
            jobs.extend(Job.from_proto(j) for j in response.jobs)
            token = response.next_page_token
            if not token:
                break
        return jobs
