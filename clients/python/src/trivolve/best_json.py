"""BEST.json: a job's best mesh in the JSON mesh contract, byte for byte as
`trivolve result -o BEST.json` writes it.

The contract (trivolve-geom's `formats::mesh_json`): one point and one
triangle per line (a terrain's points `[x, y, z]`), a domain's
`"segments": [[a, b], ...]` and `"holes": [[x, y], ...]` on one line each,
then the result keys sorted by name (`cost`, `criteria`,
`objective`, `seed`, `trivolve_version`), each on its own line in compact
JSON. Numbers are serde_json's: the shortest text that reads back to the
identical float, in zmij's layout (serde_json's float writer: "1e-7",
"1e+16", "1.5e+300", "0.00001", "100.0"), which differs from Python's
`repr` ("1e-07", "1e+16", "1e-05"); non-finite values are `null`. This module writes that layout and never reads a file.
"""

from __future__ import annotations

import json
import math
from decimal import Decimal
from typing import Any, Iterable, Mapping, Optional, Sequence, Tuple


def format_float(x: float) -> str:
    """`x` as serde_json writes an f64."""
    if not math.isfinite(x):
        return "null"
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    # repr is the shortest round-trip digit string; only its layout differs.
    sign, digits, exponent = Decimal(repr(x)).as_tuple()
    text = "".join(map(str, digits)).rstrip("0")
    exponent += len(digits) - len(text)
    length = len(text)
    kk = length + exponent  # 10^(kk-1) <= |x| < 10^kk
    if 0 <= exponent and kk <= 16:
        body = text + "0" * exponent + ".0"
    elif 0 < kk <= 16:
        body = text[:kk] + "." + text[kk:]
    elif -5 < kk <= 0:
        body = "0." + "0" * -kk + text
    else:
        # The exponent has its sign and no padding: e+16, e-7.
        mantissa = text if length == 1 else f"{text[0]}.{text[1:]}"
        body = f"{mantissa}e{kk - 1:+d}"
    return ("-" if sign else "") + body


def format_value(value: Any) -> str:
    """A JSON value in serde_json's compact form (objects keep their order)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return format_float(value)
    if isinstance(value, str):
        # serde_json escapes exactly what json.dumps escapes without ensure_ascii.
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, Mapping):
        return "{" + ",".join(f"{format_value(str(k))}:{format_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    raise TypeError(f"not a JSON value: {type(value).__name__}")


#: The keys the mesh itself writes, never taken from the extra keys.
MESH_KEYS = ("points", "triangles", "segments", "holes")


def mesh_json(
    points: Sequence[Tuple[float, float]],
    triangles: Iterable[Tuple[int, int, int]],
    extra: Mapping[str, Any],
    *,
    heights: Optional[Sequence[float]] = None,
    segments: Optional[Sequence[Tuple[int, int]]] = None,
    holes: Sequence[Tuple[float, float]] = (),
) -> str:
    """A JSON mesh: `points` (`[x, y, z]` with `heights`), `triangles`, a
    domain's `segments` and `holes` when `segments` is given (its
    constrained edges; an empty list is still a domain), then `extra`'s keys
    sorted by name (keys the mesh writes are skipped: the mesh always wins),
    with nested objects sorted too, as serde_json's map keeps them."""
    if heights is not None and len(heights) != len(points):
        raise ValueError(f"heights: {len(heights)} values for {len(points)} points")
    out = ['{\n  "points": [']
    zs = [f", {format_float(z)}" for z in heights] if heights is not None else [""] * len(points)
    out.append(",".join(f"\n    [{format_float(x)}, {format_float(y)}{z}]" for (x, y), z in zip(points, zs)))
    out.append("\n  ],\n" if points else "],\n")
    tris = [f"\n    [{a}, {b}, {c}]" for a, b, c in triangles]
    out.append('  "triangles": [' + ",".join(tris) + ("\n  ]" if tris else "]"))
    if segments is not None:
        out.append(',\n  "segments": [' + ", ".join(f"[{a}, {b}]" for a, b in segments) + "]")
        out.append(',\n  "holes": [' + ", ".join(f"[{format_float(x)}, {format_float(y)}]" for x, y in holes) + "]")
    for key in sorted(extra):
        if key in MESH_KEYS:
            continue
        out.append(f",\n  {format_value(key)}: {format_value(_sorted(extra[key]))}")
    out.append("\n}\n")
    return "".join(out)


def _sorted(value: Any) -> Any:
    """serde_json's default map is sorted by key, at every depth."""
    if isinstance(value, Mapping):
        return {k: _sorted(value[k]) for k in sorted(value)}
    if isinstance(value, (list, tuple)):
        return [_sorted(v) for v in value]
    return value
