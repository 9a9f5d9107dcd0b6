"""The client against a real coordinator and workers (the built binary on
127.0.0.1): what it submits, follows, fetches, cancels and lists, checked
against what the `trivolve` commands do with the same job."""

from __future__ import annotations

import json
import types

import pytest
from harness import REPO, Cluster, run
from trivolve.v1 import jobs_pb2 as pb

import trivolve

# A small job: seconds on one thread.
SMALL = dict(generations=12, islands=2, migration_interval=4, population=10, seed=5)


def stored_spec(client: trivolve.Client, job_id: str) -> bytes:
    """The spec the coordinator runs (its canonical form), as bytes."""
    job = client.stub.GetJob(pb.GetJobRequest(job_id=job_id), metadata=client.metadata)
    return job.spec.SerializeToString(deterministic=True)


def test_best_json_is_byte_identical_to_trivolve_result(client, url, points_file, tmp_path):
    job = client.submit(trivolve.read_points(points_file), "0.6*mw + 0.4*mamis", name="bytes", **SMALL)
    assert client.wait(job.job_id).state == "succeeded"
    result = client.result(job.job_id)
    assert result.complete and len(result.triangles) > 0
    result.write_best_json(tmp_path / "py" / "best.json")
    run(["result", job.job_id, "--coordinator", url, "-o", str(tmp_path / "cli.json")])
    assert (tmp_path / "py" / "best.json").read_bytes() == (tmp_path / "cli.json").read_bytes()


@pytest.mark.parametrize(
    "objective, flags, options",
    [
        ("0.6*mw + 0.4*mamis", [], {}),
        ("msr", ["--generations", "30", "--seed", "9"], dict(generations=30, seed=9)),
        (
            "0.5*mw + 0.5*msr; normalize=reference",
            ["--preset", "paper", "--population", "8", "--pc", "0.5", "--tournament", "3", "--stagnation"],
            dict(preset="paper", population=8, pc=0.5, tournament=3, stagnation=True),
        ),
        (
            "mw[dir=30..50:0.1]",
            [
                "--normalize",
                "none",
                "--islands",
                "3",
                "--topology",
                "random",
                "--migrants",
                "1",
                "--windows",
                "2",
                "--window-size",
                "4..9",
                "--init-kind",
                "perturbed",
                "--initial",
                "greedy",
                "--time-limit",
                "30",
                "--target",
                "0.5",
                "--crossover",
                "full",
                "--elitism",
                "2",
            ],
            dict(
                normalize="none",
                islands=3,
                topology="random",
                migrants=1,
                windows=2,
                window_size=(4, 9),
                init_kind="perturbed",
                initial="greedy",
                time_limit=30,
                target=0.5,
                crossover="full",
                elitism=2,
            ),
        ),
        ("mamis", ["--no-local", "--initial", "none", "--pm", "0.01"], dict(no_local=True, initial="none", pm=0.01)),
        (
            "mw",
            [
                "--no-partition-crossover",
                "--local-p",
                "0.5",
                "--descent-flips",
                "10",
                "--edge-insertions",
                "1",
                "--vertex-windows",
                "2",
            ],
            dict(no_partition_crossover=True, local_p=0.5, descent_flips=10, edge_insertions=1, vertex_windows=2),
        ),
    ],
)
def test_submit_sends_the_spec_trivolve_submit_sends(client, url, points_file, objective, flags, options):
    cli = run(["submit", str(points_file), "--objective", objective, "--coordinator", url, "--quiet", *flags])
    cli_id = cli.stdout.strip().splitlines()[-1]
    job = client.submit(trivolve.read_points(points_file), objective, **options)
    try:
        assert stored_spec(client, job.job_id) == stored_spec(client, cli_id)
    finally:
        for j in (cli_id, job.job_id):
            client.cancel(j)


def test_the_default_preset_perturbs_delaunay_from_5000_points():
    big = trivolve.job_spec(5000, "mw")
    small = trivolve.job_spec(4999, "mw")
    assert big.evolve.init.WhichOneof("kind") == "perturbed_delaunay"
    assert big.evolve.init.perturbed_delaunay.p_flip == 0.05
    assert small.evolve.init.WhichOneof("kind") == "random_insertion"
    assert trivolve.job_spec(5000, "mw", init_kind="insertion").evolve.init.WhichOneof("kind") == "random_insertion"


def test_the_default_preset_works_in_the_hilbert_numbering_from_10000_points():
    # The rule of trivolve-run's `RunOptions::resolve_for` (HILBERT_FROM_POINTS).
    def order(n, **kw):
        return trivolve.job_spec(n, "mw", **kw).vertex_order

    assert order(9_999) == pb.VERTEX_ORDER_UNSPECIFIED
    assert order(10_000) == pb.VERTEX_ORDER_HILBERT
    assert order(10_000, preset="paper") == pb.VERTEX_ORDER_UNSPECIFIED
    assert order(10_000, vertex_order="input") == pb.VERTEX_ORDER_UNSPECIFIED
    assert order(100, vertex_order="hilbert") == pb.VERTEX_ORDER_HILBERT
    assert order(10_000, domain=True) == pb.VERTEX_ORDER_UNSPECIFIED
    with pytest.raises(ValueError, match="vertex_order: hilbert numbers the points of a convex hull"):
        trivolve.job_spec(100, "mw", domain=True, vertex_order="hilbert")
    with pytest.raises(ValueError, match="vertex_order: expected one of input, hilbert"):
        trivolve.job_spec(100, "mw", vertex_order="morton")


def test_large_sets_get_the_clis_islands_population_and_seeds():
    # The same cases as trivolve-run's options tests (`Scaling::rule`).
    def shape(n, **kw):
        spec = trivolve.job_spec(n, "mw", **kw)
        return spec.archipelago.islands, spec.evolve.population

    assert shape(100_000) == (4, 50)
    assert shape(200_000) == (4, 25)
    assert shape(1_000_000) == (2, 10)
    assert shape(5_000_000) == (1, 4)
    assert shape(100_000_000) == (1, 3)
    assert shape(1_000_000, population=50) == (4, 50)
    assert shape(1_000_000, islands=3) == (3, 50)
    assert shape(1_000_000, preset="paper") == (1, 50)

    def seeds(n, **kw):
        return list(trivolve.job_spec(n, "mw", **kw).initial)

    assert len(seeds(200_000)) == 3
    assert len(seeds(200_001)) == 1 and trivolve.job_spec(200_001, "mw").evolve.seed_delaunay
    assert len(seeds(1_000_000, initial="greedy,mwt")) == 2


def test_watch_follows_the_job_to_its_end(client, points_file):
    job = client.submit(trivolve.read_points(points_file), "mw", **SMALL)
    events = list(client.watch(job.job_id))
    sequences = [e.sequence for e in events]
    assert sequences == sorted(sequences) and len(set(sequences)) == len(sequences)
    progress = [e for e in events if isinstance(e, trivolve.Progress)]
    assert progress, "no progress event"
    assert progress[-1].generation == SMALL["generations"] == progress[-1].total_generations
    assert all(len(p.islands) >= 1 and "mw" in p.best_criteria for p in progress)
    assert isinstance(events[-1], trivolve.StateChange)
    assert events[-1].state == "succeeded" and events[-1].stop_reason == "generations"
    # Resuming after the last event seen yields nothing more.
    assert list(client.watch(job.job_id, after_sequence=events[-1].sequence)) == []
    done = client.job(job.job_id)
    assert done.done and done.finished is not None and done.best_cost == client.result(job.job_id).cost


def test_result_with_stats_has_every_generation_of_every_island(client, points_file):
    job = client.submit(trivolve.read_points(points_file), "mw", **SMALL)
    client.wait(job.job_id)
    result = client.result(job.job_id, include_stats=True)
    assert len(result.islands) == SMALL["islands"]
    for island in result.islands:
        assert [g.generation for g in island] == list(range(1, SMALL["generations"] + 1))
        # Up to rounding: an island prices members by cost deltas between
        # its full evaluations (seen here: best_ever one ulp above best).
        slack = 1e-12 * abs(result.cost)
        assert all(g.best_ever <= g.best + slack and g.best <= g.mean + slack <= g.worst + 2 * slack for g in island)
    assert min(island[-1].best_ever for island in result.islands) == pytest.approx(result.cost, rel=1e-12)


def test_cancel_stops_a_running_job(client, points_file):
    job = client.submit(trivolve.read_points(points_file), "mw", generations=1_000_000, islands=1, population=10)
    for event in client.watch(job.job_id):
        if isinstance(event, trivolve.Progress):
            break
    cancelled = client.cancel(job.job_id)
    assert cancelled.state == "cancelled"
    assert client.wait(job.job_id).state == "cancelled"
    # A cancelled job keeps the best of its last finished epoch.
    assert client.result(job.job_id).generation > 0


def test_jobs_lists_newest_first_and_filters_by_state(client, points_file):
    a = client.submit(trivolve.read_points(points_file), "mw", name="list-a", **SMALL)
    b = client.submit(trivolve.read_points(points_file), "mw", name="list-b", **SMALL)
    client.wait(a.job_id)
    client.wait(b.job_id)
    ids = [j.job_id for j in client.jobs()]
    assert ids.index(b.job_id) < ids.index(a.job_id)
    succeeded = client.jobs(state="succeeded")
    assert {a.job_id, b.job_id} <= {j.job_id for j in succeeded}
    assert all(j.state == "succeeded" for j in succeeded)
    assert len(client.jobs(limit=1)) == 1
    with pytest.raises(ValueError):
        client.jobs(state="done")


def test_a_refused_spec_names_the_field(client, points_file):
    with pytest.raises(trivolve.TrivolveError) as e:
        client.submit(trivolve.read_points(points_file), "mw", pm=1.5)
    assert e.value.code == "INVALID_ARGUMENT"
    assert e.value.message.startswith("spec.evolve.p_mutation"), e.value.message
    with pytest.raises(trivolve.TrivolveError) as e:
        client.submit(trivolve.read_points(points_file), "mamiss")
    assert e.value.code == "INVALID_ARGUMENT" and "mamis" in e.value.message


def test_an_unknown_job_is_not_found(client):
    for call in (client.job, client.result, client.cancel):
        with pytest.raises(trivolve.TrivolveError) as e:
            call("j-999999")
        assert e.value.code in ("NOT_FOUND", "INVALID_ARGUMENT"), e.value


def test_watch_resumes_across_a_coordinator_restart(points_file, monkeypatch):
    cluster = Cluster(workers=1)
    # The coordinator comes back when the client first waits to retry: the
    # stream has broken by then, and nothing depends on timing.
    waits = []

    def wait_and_restart(seconds):
        if not waits:
            cluster.start_coordinator_again()
        waits.append(seconds)

    monkeypatch.setattr(trivolve.client, "time", types.SimpleNamespace(sleep=wait_and_restart))
    try:
        with trivolve.Client(cluster.url) as client:
            job = client.submit(
                trivolve.read_points(points_file), "mw", generations=300, islands=1, migration_interval=3, population=10
            )
            events = []
            for event in client.watch(job.job_id):
                events.append(event)
                if not waits and isinstance(event, trivolve.Progress) and cluster.coordinator.poll() is None:
                    assert client.job(job.job_id).state == "running", "the job ended before the restart"
                    cluster.stop_coordinator()
            assert waits, "the watch never saw the coordinator go"
            sequences = [e.sequence for e in events]
            # Every event once, in order, across the restart.
            assert sequences == sorted(set(sequences))
            assert isinstance(events[-1], trivolve.StateChange) and events[-1].state == "succeeded"
            assert client.result(job.job_id).generation == 300
    finally:
        cluster.stop()


@pytest.mark.parametrize(
    "objective, weighted",
    [
        ("mw", True),
        ("0.6*mw + 0.4*mamis", True),
        ("0*mw + mamis", False),
        ("mw*mimas*mamis", True),
        ("mamis{box(0,0,1,1)} + 0.5*mw[dir=30..50:0.1]", True),
        ("mw{x>=0} + maxweight{x<0}", True),
        ("maxweight + msr", False),
        ("0.5*mw + 0.5*msr; normalize=reference", True),
    ],
)
def test_the_mwt_member_is_seeded_only_when_mw_is_weighted(objective, weighted):
    initial = list(trivolve.job_spec(100, objective).initial)
    assert (pb.INITIAL_MEMBER_MWT in initial) == weighted
    assert initial[:2] == [pb.INITIAL_MEMBER_DELAUNAY, pb.INITIAL_MEMBER_GREEDY]


def test_submit_takes_a_numpy_array(client, points_file):
    np = pytest.importorskip("numpy")
    points = np.array(trivolve.read_points(points_file))
    job = client.submit(points, "mw", **SMALL)
    assert job.points == len(points)
    assert client.wait(job.job_id).state == "succeeded"
    assert client.result(job.job_id).points == [tuple(p) for p in points.tolist()]


def test_duplicates_are_merged_unless_strict(client, points_file):
    points = trivolve.read_points(points_file)
    job = client.submit(points + points[:3], "mw", **SMALL)
    assert job.points == len(points)
    client.cancel(job.job_id)
    with pytest.raises(trivolve.TrivolveError) as e:
        client.submit(points + points[:3], "mw", strict=True, **SMALL)
    assert e.value.code == "INVALID_ARGUMENT"


def test_jobs_pages_through_every_job(client, points_file, monkeypatch):
    for name in ("page-a", "page-b", "page-c"):
        client.cancel(client.submit(trivolve.read_points(points_file), "mw", name=name, **SMALL).job_id)
    everything = [j.job_id for j in client.jobs()]
    monkeypatch.setattr(trivolve.client, "LIST_PAGE", 2)
    assert [j.job_id for j in client.jobs()] == everything
    assert [j.job_id for j in client.jobs(limit=3)] == everything[:3]


EXAMPLES = REPO / "examples"


def domain_of(path, tmp_path):
    """The points, segments and holes of a domain file, as `trivolve
    triangulate` reads it (its mesh JSON: duplicates merged, segments over
    the points)."""
    mesh = tmp_path / "cdt.json"
    run(["triangulate", str(path), "-o", str(mesh)])
    data = json.loads(mesh.read_text())
    return [tuple(p) for p in data["points"]], [tuple(s) for s in data["segments"]], [tuple(h) for h in data["holes"]]


def test_a_domain_job_keeps_its_segments_and_writes_the_best_json_of_trivolve_result(client, url, tmp_path):
    points, segments, holes = domain_of(EXAMPLES / "domain" / "square-two-holes.poly", tmp_path)
    job = client.submit(points, "0.6*mw + 0.4*mamis", segments=segments, holes=holes, name="domain", **SMALL)
    assert client.wait(job.job_id).state == "succeeded"
    result = client.result(job.job_id)
    assert result.segments == sorted(segments) and result.holes == holes and result.heights is None
    result.write_best_json(tmp_path / "py.json")
    run(["result", job.job_id, "--coordinator", url, "-o", str(tmp_path / "cli.json")])
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    # The mesh keeps every segment and leaves the holes empty.
    assert "2 holes" in run(["validate", str(tmp_path / "py.json")]).stdout
    # The seeded members on a domain: the constrained Delaunay triangulation alone.
    stored = client.stub.GetJob(pb.GetJobRequest(job_id=job.job_id), metadata=client.metadata)
    assert list(stored.spec.initial) == [pb.INITIAL_MEMBER_DELAUNAY]


def test_a_terrain_job_writes_its_heights_in_the_best_json_of_trivolve_result(client, url, tmp_path):
    points, heights = trivolve.read_terrain(EXAMPLES / "terrain" / "ridge.xyz")
    check = [(x, y, z) for (x, y), z in zip(*trivolve.read_terrain(EXAMPLES / "terrain" / "ridge-check.xyz"))]
    job = client.submit(points, "0.4*ipe + 0.3*abn + 0.3*mw", heights=heights, check_points=check, **SMALL)
    assert client.wait(job.job_id).state == "succeeded"
    result = client.result(job.job_id)
    assert result.heights == heights and result.segments is None
    result.write_best_json(tmp_path / "py.json")
    run(["result", job.job_id, "--coordinator", url, "-o", str(tmp_path / "cli.json")])
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert json.loads((tmp_path / "py.json").read_text())["points"][0] == [*points[0], heights[0]]


@pytest.mark.parametrize(
    "geometry, message",
    [
        (dict(segments=[(0, 4)]), "segments[0]: index 4 out of range (4 points)"),
        (dict(segments=[(0, 1), (2, 2)]), "segments[1]: both ends are point 2"),
        (dict(segments=[(0, 1.5)]), "segments[0]: 1.5 is not a point index"),
        (dict(segments=[(0, 1, 2)]), "segments[0]: expected (a, b), got 3 values"),
        (dict(holes=[(0.5, float("nan"))]), "holes[0]: expected a finite (x, y)"),
        (dict(heights=[0.0, 1.0, 2.0]), "heights: 3 values for 4 points"),
        (dict(heights=[0.0, 1.0, float("inf"), 2.0]), "heights[2]: inf is not a finite height"),
        (dict(check_points=[(0.5, 0.5)]), "check_points[0]: expected a finite (x, y, z)"),
        (dict(segments=[(0, 1)], fill="hull"), "fill: expected one of enclosed, convex-hull, got 'hull'"),
    ],
)
def test_a_malformed_geometry_is_refused_before_sending(client, geometry, message):
    before = len(client.jobs())
    with pytest.raises(ValueError) as e:
        client.submit([(0, 0), (1, 0), (1, 1), (0, 1)], "mw", **geometry, **SMALL)
    assert str(e.value).startswith(message), str(e.value)
    assert len(client.jobs()) == before, "nothing was sent"


def test_the_coordinator_refuses_a_bad_domain_naming_the_field(client):
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with pytest.raises(trivolve.TrivolveError) as e:
        client.submit(square, "mw", segments=[(0, 2), (1, 3)], fill="convex-hull", **SMALL)
    assert e.value.code == "INVALID_ARGUMENT" and e.value.message.startswith("geometry.domain.segments: ")
    with pytest.raises(trivolve.TrivolveError) as e:
        client.submit(square, "abn", **SMALL)
    assert e.value.message.startswith("spec.objective: ") and "abn" in e.value.message


def test_a_domain_seeds_delaunay_alone_and_refuses_greedy_and_mwt():
    assert list(trivolve.job_spec(100, "mw", domain=True).initial) == [pb.INITIAL_MEMBER_DELAUNAY]
    assert list(trivolve.job_spec(100, "mw", domain=True, preset="paper").initial) == []
    with pytest.raises(ValueError) as e:
        trivolve.job_spec(100, "mw", domain=True, initial="delaunay,greedy")
    assert str(e.value).startswith("initial: greedy and mwt members triangulate the convex hull")
