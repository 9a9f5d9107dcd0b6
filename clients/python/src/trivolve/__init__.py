"""trivolve from Python: the optimizer in-process, and a client of a trivolve coordinator.

In this process (the code `trivolve optimize` runs, compiled into the
package; BEST.json byte for byte as the CLI writes it)::

    import trivolve

    result = trivolve.optimize(points, "0.6*mw + 0.4*mamis", generations=200, seed=1)
    print(result.cost, result.triangles.shape)   # an (M, 3) uint32 array
    result.write("best.json")
    cost, criteria = trivolve.evaluate(points, result.triangles, "mw")

On a cluster:

Submit a point set and an objective as a job, follow its progress, fetch the
best triangulation (and write it as BEST.json, byte for byte as `trivolve
result -o BEST.json` does), cancel and list jobs::

    import trivolve

    with trivolve.Client("http://127.0.0.1:7070", token_file="client.token") as c:
        job = c.submit(trivolve.read_points("points.txt"), "0.6*mw + 0.4*mamis", generations=200)
        for event in c.watch(job.job_id):
            if isinstance(event, trivolve.Progress):
                print(event.generation, event.best_cost)
        result = c.result(job.job_id, include_stats=True)
        result.write_best_json("best.json")

Everything returned is a plain dataclass (Job, Progress, StateChange,
Result, GenerationStats); a refused request raises TrivolveError with the
coordinator's gRPC status and message. The gRPC stubs (`trivolve.v1`) are
generated from proto/trivolve/v1/jobs.proto when the package is built.
"""

from .client import Client, TrivolveError, read_token_file
from .in_process import Interrupted, OptimizeResult, evaluate, optimize
from .model import VERSION as __version__
from .model import GenerationStats, IslandProgress, Job, Progress, Result, StateChange
from .points import read_points, read_terrain
from .spec import PAPER_OBJECTIVE, job_spec

__all__ = [
    "Client",
    "GenerationStats",
    "Interrupted",
    "IslandProgress",
    "Job",
    "OptimizeResult",
    "PAPER_OBJECTIVE",
    "Progress",
    "Result",
    "StateChange",
    "TrivolveError",
    "evaluate",
    "job_spec",
    "optimize",
    "read_points",
    "read_terrain",
    "read_token_file",
    "__version__",
]
