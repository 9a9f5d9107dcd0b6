#!/usr/bin/env python3
"""Submit a job to a trivolve coordinator, follow it with a progress bar,
write its best triangulation as BEST.json and plot its convergence.

    pip install ./clients/python tqdm matplotlib
    python clients/python/examples/submit.py --coordinator http://127.0.0.1:7070 \\
        --points points.txt --objective "0.6*mw + 0.4*mamis" -o out/best.json --plot out/convergence.png

Without --points it submits 200 seeded uniform points. The token comes from
--token-file or TRIVOLVE_TOKEN, the URL from --coordinator or
TRIVOLVE_COORDINATOR, as for the `trivolve` commands.
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
from tqdm import tqdm  # noqa: E402

import trivolve  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--coordinator", help="the coordinator's URL (default: $TRIVOLVE_COORDINATOR)")
    ap.add_argument("--token-file", help="the client token (default: $TRIVOLVE_TOKEN)")
    ap.add_argument("--ca", help="the CA certificate (PEM) of an https:// coordinator")
    ap.add_argument("--points", help="a point file, 'x y' per line (default: 200 uniform points)")
    ap.add_argument("--objective", default="0.6*mw + 0.4*mamis")
    ap.add_argument("--generations", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("-o", "--output", default="best.json", help="BEST.json to write")
    ap.add_argument("--plot", default="convergence.png", help="the convergence plot (PNG) to write")
    args = ap.parse_args()

    if args.points:
        points = trivolve.read_points(args.points)
    else:
        rng = random.Random(args.seed)
        points = [(rng.random(), rng.random()) for _ in range(200)]

    with trivolve.Client(args.coordinator, token_file=args.token_file, ca=args.ca) as client:
        job = client.submit(
            points, args.objective, name="examples/submit.py", generations=args.generations, seed=args.seed
        )
        print(f"submitted {job.job_id}: {job.points} points, {args.objective}", file=sys.stderr)
        with tqdm(total=job.total_generations, unit="gen", desc=job.job_id) as bar:
            for event in client.watch(job.job_id):
                if isinstance(event, trivolve.Progress):
                    bar.update(event.generation - bar.n)
                    bar.set_postfix(best=f"{event.best_cost:.6f}", workers=event.workers)
                elif event.state in ("failed", "cancelled"):
                    print(f"{job.job_id} {event.state}: {event.error}", file=sys.stderr)
                    return 1
        result = client.result(job.job_id, include_stats=True)

    result.write_best_json(args.output)
    print(f"wrote {args.output}: cost {result.cost} ({len(result.triangles)} triangles)", file=sys.stderr)
    plot(result, args.plot)
    print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def plot(result: trivolve.Result, path: str) -> None:
    """Best and mean cost per generation, one colour per island."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, stats in enumerate(result.islands):
        gens = [g.generation for g in stats]
        (line,) = ax.plot(gens, [g.best for g in stats], label=f"island {i} best")
        ax.plot(gens, [g.mean for g in stats], color=line.get_color(), alpha=0.4, linestyle="--")
    ax.set_xlabel("generation")
    ax.set_ylabel("cost")
    ax.set_title(f"{result.objective}   best {result.cost:.6f}  (dashed: mean)")
    ax.legend(fontsize="small")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
