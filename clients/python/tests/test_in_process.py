"""trivolve.optimize and trivolve.evaluate in this process, against the CLI:
the same options and seed give the same BEST.json bytes as `trivolve
optimize -o`, evaluate agrees with `trivolve eval --json`, and bad input is a
ValueError with the CLI's message."""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest
from harness import run

import trivolve

# Small runs: a few generations of small populations on 40 points.
SMALL = {"population": 10, "generations": 8, "islands": 2, "migration_interval": 4, "seed": 3}
OBJECTIVE = "0.6*mw + 0.4*mamis"


def flags(options: dict) -> list:
    """`trivolve optimize`'s flags for keyword options (True: the bare flag)."""
    out = []
    for key, value in options.items():
        flag = f"--{key.replace('_', '-')}"
        out += [flag] if value is True else [flag, str(value)]
    return out


def cli_best_json(points_file, tmp_path, objective: str, options: dict, extra=()) -> bytes:
    out = tmp_path / "cli-best.json"
    run(["optimize", str(points_file), "--objective", objective, *flags(options), *extra, "-o", str(out), "--quiet"])
    return out.read_bytes()


def test_the_result_has_numpy_arrays_and_the_runs_statistics(points_file):
    points = trivolve.read_points(points_file)
    result = trivolve.optimize(np.array(points), OBJECTIVE, **SMALL)
    assert result.points.shape == (40, 2) and result.points.dtype == np.float64
    assert result.triangles.dtype == np.uint32 and result.triangles.ndim == 2 and result.triangles.shape[1] == 3
    assert 0 < len(result.triangles) and int(result.triangles.max()) < 40
    assert result.stop_reason == "generations" and result.generations == 8
    assert result.seed == 3 and result.objective == OBJECTIVE
    assert len(result.stats) == 2 and all(len(island) == 8 for island in result.stats)
    first = result.stats[0][0]
    assert isinstance(first, trivolve.GenerationStats) and first.generation == 1
    best_ever = [s.best_ever for s in result.stats[result.best_island]]
    assert best_ever == sorted(best_ever, reverse=True)
    assert result.cost <= result.initial_best_cost
    assert set(result.criteria) >= {"mw", "mamis", "msr"}
    document = json.loads(result.to_json())
    assert document["cost"] == result.cost and document["criteria"] == result.criteria
    assert document["triangles"] == result.triangles.tolist()


def test_same_seed_same_bytes_another_seed_another_run(points_file):
    points = trivolve.read_points(points_file)
    paper = dict(SMALL, preset="paper", islands=1)
    one = trivolve.optimize(points, OBJECTIVE, **paper)
    assert trivolve.optimize(points, OBJECTIVE, **paper, threads=1).to_json() == one.to_json()
    other = trivolve.optimize(points, OBJECTIVE, **dict(paper, seed=4))
    assert other.to_json() != one.to_json()


@pytest.mark.parametrize(
    "objective,options",
    [
        (OBJECTIVE, SMALL),
        ("0.33*mw + 0.33*mimas + 0.33*mamis", dict(SMALL, preset="paper", islands=1)),
        ("mw*mimas*mamis", dict(SMALL, topology="full", crossover="full", no_local=True)),
        ("0.5*mw + 0.5*msr; normalize=reference", dict(SMALL, initial="delaunay", window_size="4..12")),
    ],
)
def test_best_json_is_byte_identical_to_the_clis(points_file, tmp_path, objective, options):
    expected = cli_best_json(points_file, tmp_path, objective, options)
    result = trivolve.optimize(trivolve.read_points(points_file), objective, **options)
    assert result.to_json().encode() == expected
    result.write(tmp_path / "py" / "best.json")
    assert (tmp_path / "py" / "best.json").read_bytes() == expected


def test_duplicate_points_are_merged_as_the_cli_merges_them(points_file, tmp_path):
    lines = points_file.read_text().splitlines()
    with_duplicates = tmp_path / "dups.txt"
    with_duplicates.write_text("\n".join(lines + lines[:3]) + "\n")
    expected = cli_best_json(with_duplicates, tmp_path, OBJECTIVE, SMALL)
    result = trivolve.optimize(trivolve.read_points(with_duplicates), OBJECTIVE, **SMALL)
    assert result.points.shape == (40, 2)
    assert result.to_json().encode() == expected


def test_evaluate_agrees_with_trivolve_eval(points_file, tmp_path):
    result = trivolve.optimize(trivolve.read_points(points_file), OBJECTIVE, **SMALL)
    result.write(tmp_path / "best.json")
    for objective in (OBJECTIVE, "mw*mimas*mamis", "mw; normalize=reference"):
        shown = json.loads(run(["eval", str(tmp_path / "best.json"), "--objective", objective, "--json"]).stdout)
        cost, criteria = trivolve.evaluate(result.points, result.triangles, objective)
        assert cost == shown["cost"] and criteria == shown["criteria"], objective
    cost, _ = trivolve.evaluate(result.points.tolist(), result.triangles.tolist(), OBJECTIVE)
    assert cost == result.cost
    plain, _ = trivolve.evaluate(result.points, result.triangles, "mw; normalize=reference", normalize="none")
    assert plain == result.criteria["mw"]


def cli_error(points_file, *args) -> str:
    proc = run(["optimize", str(points_file), *args], check=False)
    assert proc.returncode == 2, proc.stderr
    return proc.stderr.strip().removeprefix("trivolve: ")


@pytest.mark.parametrize(
    "flag,value,keyword",
    [
        ("--pc", "1.5", {"pc": 1.5}),
        ("--time-limit", "-1", {"time_limit": -1}),
        ("--objective", "0.6*mw + 0.4*mamiss", {"objective": "0.6*mw + 0.4*mamiss"}),
        ("--islands", "0", {"islands": 0}),
        ("--window-size", "6-30", {"window_size": "6-30"}),
        ("--initial", "mwt,bogus", {"initial": ["mwt", "bogus"]}),
    ],
)
def test_bad_options_are_value_errors_with_the_clis_message(points_file, flag, value, keyword):
    expected = cli_error(points_file, flag, value)
    reason = expected.split(": ", 1)[1]
    points = trivolve.read_points(points_file)
    with pytest.raises(ValueError) as caught:
        trivolve.optimize(points, **keyword)
    assert str(caught.value) == f"{flag[2:].replace('-', '_')}: {reason}"


def test_bad_points_and_choices_are_value_errors():
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    with pytest.raises(ValueError, match=r"^points: point 2 has a coordinate that is not a finite number"):
        trivolve.optimize([(0.0, 0.0), (1.0, 0.0), (float("nan"), 1.0), (0.0, 1.0)])
    with pytest.raises(ValueError, match=r"^points: expected an \(N, 2\) array .* got shape \(4, 3\)"):
        trivolve.optimize(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"^points: a triangulation needs at least 3 distinct points, found 2"):
        trivolve.optimize([(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)])
    with pytest.raises(ValueError, match=r"^preset: expected one of paper, default, got 'papr'$"):
        trivolve.optimize(square, preset="papr")
    with pytest.raises(ValueError, match=r"^population: "):
        trivolve.optimize(square, population=-1)
    with pytest.raises(ValueError, match=r"^generations: "):
        trivolve.optimize(square, generations=1.5)
    with pytest.raises(TypeError):
        trivolve.optimize(square, generation=5)
    with pytest.raises(ValueError, match=r"^objective: unknown criterion 'mamiss' .*did you mean 'mamis'"):
        trivolve.evaluate(square, [(0, 1, 2), (0, 2, 3)], "mamiss")
    with pytest.raises(ValueError, match=r"^triangles: not a valid triangulation: "):
        trivolve.evaluate(square, [(0, 1, 2)], "mw")
    with pytest.raises(ValueError, match=r"^triangles: expected an \(M, 3\) array"):
        trivolve.evaluate(square, [(0, 1)], "mw")
    with pytest.raises(ValueError, match=r"^points: point 3 duplicates point 0"):
        trivolve.evaluate(square[:3] + [(0.0, 0.0)], [(0, 1, 2)], "mw")


def test_progress_is_called_after_every_epoch_and_its_exception_stops_the_run(points_file):
    points = trivolve.read_points(points_file)
    seen = []
    trivolve.optimize(points, OBJECTIVE, **SMALL, progress=lambda g, best: seen.append((g, best)))
    assert [g for g, _ in seen] == [4, 8]

    def fail(generation, best):
        raise RuntimeError(f"stop at {generation}")

    with pytest.raises(RuntimeError, match="stop at 4"):
        trivolve.optimize(points, OBJECTIVE, **dict(SMALL, generations=1000), progress=fail)


def test_ctrl_c_stops_the_run_with_its_best(points_file):
    points = trivolve.read_points(points_file)

    def ctrl_c(generation, best):
        os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(trivolve.Interrupted) as caught:
        trivolve.optimize(points, OBJECTIVE, **dict(SMALL, generations=10**6), progress=ctrl_c)
    assert isinstance(caught.value, KeyboardInterrupt)
    result = caught.value.result
    assert result.stop_reason == "interrupted" and result.generations < 10**6
    assert '\n  "stop": "interrupted"' in result.to_json()
    cost, _ = trivolve.evaluate(result.points, result.triangles, OBJECTIVE)
    assert cost == result.cost


def test_a_time_limit_ends_the_run_with_its_best(points_file):
    points = trivolve.read_points(points_file)
    result = trivolve.optimize(points, OBJECTIVE, **dict(SMALL, generations=10**9), time_limit=0.3)
    assert result.stop_reason == "time-limit" and 0 < result.generations < 10**9
    assert '"stop"' not in result.to_json()
