"""Type hints of the compiled bindings (crates/trivolve-python); use trivolve.optimize and trivolve.evaluate."""

from typing import Any, Callable, Dict, List, Optional, Tuple

VERSION: str

def optimize(
    points: bytes,
    options: Dict[str, Any],
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, float], object]] = None,
) -> Dict[str, Any]: ...
def evaluate(
    points: bytes, triangles: bytes, objective: str, normalize: Optional[str] = None
) -> Tuple[float, List[Tuple[str, float]]]: ...
