"""Reading a plain text point file as `trivolve` reads one: `x y` or `x,y`
per line (a terrain's `x y z`), `#` comments and blank lines ignored, an
optional header line."""

from __future__ import annotations

import re
from pathlib import Path
from typing import List, Tuple, Union

_SPLIT = re.compile(r"[\s,]+")


def read_points(path: Union[str, Path]) -> List[Tuple[float, float]]:
    """The points of a text file; a bad line raises ValueError naming FILE:LINE."""
    return [(r[0], r[1]) for r in _rows(path, 2, "two numbers 'x y'")]


def read_terrain(path: Union[str, Path]) -> Tuple[List[Tuple[float, float]], List[float]]:
    """The points and heights of an `x y z` file, as `trivolve optimize`
    reads a terrain: `points, heights = read_terrain("ridge.xyz")`, then
    `client.submit(points, "abn", heights=heights)`. A bad line raises
    ValueError naming FILE:LINE."""
    rows = _rows(path, 3, "three numbers 'x y z'")
    return [(r[0], r[1]) for r in rows], [r[2] for r in rows]


def _rows(path: Union[str, Path], columns: int, expected: str) -> List[List[float]]:
    rows: List[List[float]] = []
    for number, line in enumerate(Path(path).read_text().splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = [f for f in _SPLIT.split(text) if f]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if not rows and all(not _numeric(f) for f in fields):
                continue  # the header line
            raise ValueError(f"{path}:{number}: expected {expected}, got {text!r}") from None
        if len(values) != columns:
            raise ValueError(f"{path}:{number}: expected {expected}, got {len(values)}")
        rows.append(values)
    return rows


def _numeric(field: str) -> bool:
    try:
        float(field)
        return True
    except ValueError:
        return False
