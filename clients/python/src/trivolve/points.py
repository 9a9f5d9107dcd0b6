"""Reading a plain text point file as `trivolve` reads one: `x y` or `x,y`
per line, `#` comments and blank lines ignored, an optional header line."""

from __future__ import annotations

import re
from pathlib import Path
from typing import List, Tuple, Union

_SPLIT = re.compile(r"[\s,]+")


def read_points(path: Union[str, Path]) -> List[Tuple[float, float]]:
    """The points of a text file; a bad line raises ValueError naming FILE:LINE."""
    points: List[Tuple[float, float]] = []
    for number, line in enumerate(Path(path).read_text().splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = [f for f in _SPLIT.split(text) if f]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if not points and all(not _numeric(f) for f in fields):
                continue  # the header line
            raise ValueError(f"{path}:{number}: expected two numbers 'x y', got {text!r}") from None
        if len(values) != 2:
            raise ValueError(f"{path}:{number}: expected two numbers 'x y', got {len(values)}")
        points.append((values[0], values[1]))
    return points


def _numeric(field: str) -> bool:
    try:
        float(field)
        return True
    except ValueError:
        return False
