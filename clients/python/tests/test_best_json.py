"""BEST.json's layout: floats as serde_json writes them, and whole meshes
as the binary writes them."""

from __future__ import annotations

import json
import math

import pytest
from harness import run

from trivolve.best_json import format_float, format_value, mesh_json

# serde_json's text of each f64 (its writer is the zmij crate).
SERDE = [
    (0.1, "0.1"),
    (1.0, "1.0"),
    (100.0, "100.0"),
    (-2.5, "-2.5"),
    (0.0, "0.0"),
    (-0.0, "-0.0"),
    (1e-5, "0.00001"),
    (1.234e-5, "0.00001234"),
    (1e-7, "1e-7"),
    (1.5e-7, "1.5e-7"),
    (1e15, "1000000000000000.0"),
    (1e16, "1e+16"),
    (1.2345678901234567e19, "1.2345678901234567e+19"),
    (5e-324, "5e-324"),
    (1.7976931348623157e308, "1.7976931348623157e+308"),
    (1 / 3, "0.3333333333333333"),
    (123456789012345.6, "123456789012345.6"),
]


@pytest.mark.parametrize("x, text", SERDE)
def test_floats_are_written_as_serde_json_writes_them(x, text):
    assert format_float(x) == text
    assert float(text) == x or (x == 0 and math.copysign(1, float(text)) == math.copysign(1, x))


def test_non_finite_values_are_null():
    assert [format_float(x) for x in (math.inf, -math.inf, math.nan)] == ["null"] * 3


def test_values_are_compact_json():
    assert format_value({"b": [1, 2.0, None, True], "a": 'q"\n'}) == '{"b":[1,2.0,null,true],"a":"q\\"\\n"}'


def test_meshes_are_written_as_trivolve_writes_them(tmp_path):
    # Coordinates in every layout: exponents up and down, tiny fixed, fixed.
    huge = [(1e16, 2e16), (3.5e16, 1.25e17), (1.0000000000000002e16, 9e16), (6e16, 3e16), (1.5e17, 1e17)]
    tiny = [(1e-7, 2.5e-7), (3e-6, 1.5e-5), (1.2e-5, 8e-7), (0.00002, 0.000031), (5e-6, 1e-5)]
    plain = [(0.0, 0.0), (1.0, 0.0), (0.5, 2.25), (-0.1, 0.3), (123456.789, 1e15)]
    for n, pts in enumerate((huge, tiny, plain)):
        (tmp_path / f"{n}.txt").write_text("".join(f"{x!r} {y!r}\n" for x, y in pts))
        run(["triangulate", str(tmp_path / f"{n}.txt"), "--method", "delaunay", "-o", str(tmp_path / f"{n}.json")])
        text = (tmp_path / f"{n}.json").read_text()
        data = json.loads(text)
        extra = {k: v for k, v in data.items() if k not in ("points", "triangles")}
        assert mesh_json([tuple(p) for p in data["points"]], [tuple(t) for t in data["triangles"]], extra) == text


def test_an_empty_mesh_keeps_the_layout():
    assert mesh_json([], [], {"cost": 1.0}) == '{\n  "points": [],\n  "triangles": [],\n  "cost": 1.0\n}\n'


def test_the_readme_examples_use_only_what_the_package_has():
    import ast

    import numpy as np
    from harness import REPO

    import trivolve

    section = (REPO / "README.md").read_text().split("### From Python", 1)[1].split("\n### ", 1)[0]
    blocks = [block.split("```", 1)[0] for block in section.split("```python\n")[1:]]
    assert len(blocks) == 3, "the in-process example, then the client's, then a domain's and a terrain's"
    # What each name of the examples is.
    kinds = {
        "trivolve": trivolve,
        "np": np,
        "result": trivolve.OptimizeResult,
        "c": trivolve.Client,
        "job": trivolve.Job,
        "event": trivolve.Progress,
    }
    fields = {k: {f.name for f in getattr(v, "__dataclass_fields__", {}).values()} for k, v in kinds.items()}
    attributes = set()
    for block in blocks:
        tree = ast.parse(block)
        used = [
            (n.value.id, n.attr)
            for n in ast.walk(tree)
            if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id in kinds
        ]
        assert used
        for owner, attr in used:
            assert hasattr(kinds[owner], attr) or attr in fields[owner], f"{owner}.{attr}"
        attributes |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    assert {"write_best_json", "optimize", "evaluate", "write"} <= attributes
    assert hasattr(trivolve.Result, "write_best_json")


@pytest.mark.parametrize("example", ["domain/square-two-holes.poly", "terrain/ridge.xyz"])
def test_meshes_of_a_domain_and_of_a_terrain_are_written_as_trivolve_writes_them(tmp_path, example):
    from harness import REPO

    run(["triangulate", str(REPO / "examples" / example), "-o", str(tmp_path / "mesh.json")])
    text = (tmp_path / "mesh.json").read_text()
    data = json.loads(text)
    points = [tuple(p[:2]) for p in data["points"]]
    heights = [p[2] for p in data["points"]] if len(data["points"][0]) == 3 else None
    domain = "segments" in data
    segments = [tuple(s) for s in data["segments"]] if domain else None
    holes = [tuple(h) for h in data.get("holes", [])]
    extra = {k: v for k, v in data.items() if k not in ("points", "triangles", "segments", "holes")}
    triangles = [tuple(t) for t in data["triangles"]]
    written = mesh_json(points, triangles, extra, heights=heights, segments=segments, holes=holes)
    assert written == text
    assert (heights is not None) == (example.startswith("terrain")) and domain == example.startswith("domain")


def test_a_height_count_other_than_the_point_count_is_refused():
    with pytest.raises(ValueError) as e:
        mesh_json([(0.0, 0.0), (1.0, 0.0)], [], {}, heights=[1.0])
    assert str(e.value) == "heights: 1 values for 2 points"
