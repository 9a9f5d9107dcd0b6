#!/usr/bin/env python3
"""Checks deploy/grafana/trivolve.json and deploy/prometheus.yml offline,
against what the binaries really export.

The metric names and labels come from running servers' /metrics (--metrics
URL, repeatable: a coordinator's and a worker's) or saved copies of it
(--metrics-file). Then:

- the dashboard is a Grafana JSON model: unique panel ids, panels inside the
  24-column grid and not overlapping, every panel and query on the
  `datasource` variable, unique refIds;
- every query parses as PromQL (the promql-parser package, Grafana's
  $__rate_interval / $__interval / $__range replaced by a duration), every
  metric it selects is exported, every label it matches or groups by is a
  label of those series (or Prometheus' own job and instance), every value
  it matches a label to exactly is a value seen, rate/increase/irate read
  counters or histogram series only, histogram_quantile reads _bucket series
  grouped by le;
- the metrics the dashboard must show (jobs by state, workers, islands per
  worker, the epoch latency histogram, bytes, workers lost) are all shown;
- every service of deploy/docker-compose.yml that serves --metrics is scraped
  by deploy/prometheus.yml on that port.

Exit 1 with one line per problem; needs promql-parser and PyYAML.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import urllib.request
from pathlib import Path

import promql_parser as pq
import yaml

HERE = Path(__file__).resolve().parent
DEPLOY = HERE.parent
# Labels Prometheus adds to every scraped series.
TARGET_LABELS = {"job", "instance"}
# What the dashboard has to show (issue 19, item 5).
REQUIRED = {
    "jobs by state": "trivolve_coordinator_jobs",
    "workers": "trivolve_coordinator_workers_connected",
    "islands per worker": "trivolve_coordinator_worker_islands",
    "epoch latency histogram": "trivolve_coordinator_island_epoch_seconds_bucket",
    "bytes sent": "trivolve_coordinator_sent_bytes_total",
    "bytes received": "trivolve_coordinator_received_bytes_total",
    "workers lost": "trivolve_coordinator_workers_lost_total",
}
RATE_FUNCTIONS = {"rate", "irate", "increase"}
GRAFANA_DURATIONS = re.compile(r"\$(__rate_interval|__interval|__range)\b|\$\{(__rate_interval|__interval|__range)\}")
SAMPLE = re.compile(r"^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{(.*)\})?\s+\S+")
LABEL = re.compile(r'([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)"')


class Exported:
    """Sample names, their family types and label values, from Prometheus text."""

    def __init__(self):
        self.types = {}  # family -> counter | gauge | histogram | ...
        self.labels = {}  # sample name -> {label: {values}}

    def add_text(self, text: str) -> None:
        for line in text.splitlines():
            if line.startswith("# TYPE "):
                _, _, name, kind = line.split(None, 3)
                self.types[name] = kind.strip()
                continue
            if not line or line.startswith("#"):
                continue
            m = SAMPLE.match(line)
            if not m:
                raise ValueError(f"not a Prometheus sample line: {line!r}")
            labels = self.labels.setdefault(m.group(1), {})
            for name, value in LABEL.findall(m.group(3) or ""):
                labels.setdefault(name, set()).add(value)

    def kind(self, sample: str) -> str:
        """The family type of a sample name (a histogram's _bucket, _sum and _count included)."""
        if sample in self.types:
            return self.types[sample]
        for suffix in ("_bucket", "_sum", "_count"):
            family = sample[: -len(suffix)]
            if sample.endswith(suffix) and self.types.get(family) == "histogram":
                return "histogram"
        return "untyped"


def selectors(expr):
    """Every vector selector under `expr`, matrix selectors' included."""
    found = []

    def visit(node):
        if isinstance(node, pq.VectorSelector):
            found.append(node)
        return True

    pq.walk(expr, visit)
    return found


def selector_name(sel) -> str:
    if sel.name:
        return sel.name
    for m in sel.matchers.matchers:
        if m.name == "__name__":
            return m.value
    return ""


def keeps_le(expr) -> bool:
    """Whether `expr` is bucket series with their le label: a selector, or
    aggregated by a list that has le."""
    if isinstance(expr, pq.AggregateExpr):
        m = expr.modifier
        return m is not None and m.type == pq.AggModifierType.By and "le" in m.labels
    if isinstance(expr, pq.ParenExpr):
        return keeps_le(expr.expr)
    return isinstance(expr, (pq.VectorSelector, pq.Call, pq.MatrixSelector))


def check_query(expr_text: str, where: str, exported: Exported, used: set, problems: list) -> None:
    text = GRAFANA_DURATIONS.sub("5m", expr_text)
    if "$" in text:
        problems.append(f"{where}: a Grafana variable this check does not know: {expr_text}")
        return
    try:
        expr = pq.parse(text)
    except Exception as e:  # the parser's own error type is not exported
        problems.append(f"{where}: not PromQL ({e}): {expr_text}")
        return
    for sel in selectors(expr):
        name = selector_name(sel)
        if name not in exported.labels:
            problems.append(f"{where}: {name or 'a selector without a name'} is not exported: {expr_text}")
            continue
        used.add(name)
        series = exported.labels[name]
        for m in sel.matchers.matchers:
            if m.name == "__name__" or m.name in TARGET_LABELS:
                continue
            if m.name not in series:
                problems.append(f"{where}: {name} has no label {m.name} (it has {sorted(series) or 'none'})")
            elif m.op == pq.MatchOp.Equal and m.value not in series[m.name]:
                problems.append(f"{where}: {name}{{{m.name}}} is never {m.value!r} (seen: {sorted(series[m.name])})")

    def visit(node):
        if isinstance(node, pq.AggregateExpr) and node.modifier is not None:
            labels = set(TARGET_LABELS)
            for sel in selectors(node.expr):
                labels |= set(exported.labels.get(selector_name(sel), {}))
            for label in node.modifier.labels:
                if label not in labels:
                    problems.append(f"{where}: groups by {label}, a label of none of its series: {expr_text}")
        if isinstance(node, pq.Call):
            fname = node.func.name
            args = node.args
            if fname in RATE_FUNCTIONS:
                for sel in selectors(args[0]):
                    name = selector_name(sel)
                    kind = exported.kind(name)
                    if name in exported.labels and kind not in ("counter", "histogram"):
                        problems.append(f"{where}: {fname}() of {name}, a {kind}, not a counter: {expr_text}")
            if fname == "histogram_quantile":
                inner = selectors(args[1])
                if not inner or not all(selector_name(s).endswith("_bucket") for s in inner):
                    problems.append(f"{where}: histogram_quantile() of series that are not _bucket: {expr_text}")
                if not keeps_le(args[1]):
                    problems.append(f"{where}: histogram_quantile() without le kept: {expr_text}")
        return True

    pq.walk(expr, visit)


def check_dashboard(path: Path, exported: Exported, problems: list) -> int:
    model = json.loads(path.read_text())
    for key in ("title", "uid", "panels", "schemaVersion", "templating"):
        if key not in model:
            problems.append(f"{path.name}: no top-level {key!r}")
    variables = {v.get("name"): v for v in model.get("templating", {}).get("list", [])}
    ds = variables.get("datasource")
    if not ds or ds.get("type") != "datasource" or ds.get("query") != "prometheus":
        problems.append(f"{path.name}: no datasource variable of type prometheus")
    ids = set()
    boxes = []
    used: set = set()
    queries = 0
    for panel in model.get("panels", []):
        where = f"{path.name}: panel {panel.get('id')} {panel.get('title')!r}"
        if panel.get("id") in ids:
            problems.append(f"{where}: id used twice")
        ids.add(panel.get("id"))
        g = panel.get("gridPos", {})
        x, y, w, h = (g.get(k) for k in ("x", "y", "w", "h"))
        if not all(isinstance(v, int) for v in (x, y, w, h)) or x < 0 or y < 0 or w <= 0 or h <= 0 or x + w > 24:
            problems.append(f"{where}: gridPos {g} is not inside the 24-column grid")
        else:
            for other, (ox, oy, ow, oh) in boxes:
                if x < ox + ow and ox < x + w and y < oy + oh and oy < y + h:
                    problems.append(f"{where}: overlaps panel {other}")
            boxes.append((panel.get("id"), (x, y, w, h)))
        if panel.get("datasource", {}).get("uid") != "${datasource}":
            problems.append(f"{where}: not on the datasource variable")
        refs = set()
        targets = panel.get("targets", [])
        if not targets:
            problems.append(f"{where}: no query")
        for t in targets:
            if t.get("refId") in refs:
                problems.append(f"{where}: refId {t.get('refId')} twice")
            refs.add(t.get("refId"))
            if t.get("datasource", {}).get("uid") != "${datasource}":
                problems.append(f"{where} query {t.get('refId')}: not on the datasource variable")
            if not t.get("expr"):
                problems.append(f"{where} query {t.get('refId')}: no expr")
                continue
            queries += 1
            check_query(t["expr"], f"{where} query {t.get('refId')}", exported, used, problems)
    for what, name in REQUIRED.items():
        if name not in used:
            problems.append(f"{path.name}: shows no {what} ({name})")
    return queries


def metrics_ports(command) -> list:
    ports = []
    for arg in command or []:
        m = re.match(r"--metrics[= ](\S+):(\d+)$", str(arg))
        if m:
            ports.append(int(m.group(2)))
    return ports


def check_prometheus(path: Path, compose: Path, problems: list) -> int:
    config = yaml.safe_load(path.read_text())
    services = yaml.safe_load(compose.read_text()).get("services", {})
    jobs = config.get("scrape_configs", [])
    names = [j.get("job_name") for j in jobs]
    if len(set(names)) != len(names):
        problems.append(f"{path.name}: a job_name twice: {names}")
    scraped = set()
    for job in jobs:
        for sc in job.get("static_configs", []):
            for target in sc.get("targets", []):
                host, _, port = target.rpartition(":")
                scraped.add((host, int(port)))
        for sd in job.get("dns_sd_configs", []):
            for name in sd.get("names", []):
                scraped.add((name, int(sd.get("port", 0))))
    checked = 0
    for service, spec in services.items():
        for port in metrics_ports(spec.get("command")):
            checked += 1
            if (service, port) not in scraped:
                problems.append(f"{path.name}: compose service {service} serves metrics on {port}, not scraped")
    if not checked:
        problems.append(f"{compose.name}: no service serves --metrics (is this the compose file?)")
    for host, port in scraped:
        if host not in services:
            problems.append(f"{path.name}: scrapes {host}:{port}, not a service of {compose.name}")
    return checked


def main() -> int:
    ap = argparse.ArgumentParser(description="Check the Grafana dashboard and the Prometheus config.")
    ap.add_argument("--metrics", action="append", default=[], help="a /metrics URL of a running server")
    ap.add_argument("--metrics-file", action="append", default=[], help="a saved /metrics text")
    ap.add_argument("--dashboard", type=Path, default=HERE / "trivolve.json")
    ap.add_argument("--prometheus", type=Path, default=DEPLOY / "prometheus.yml")
    ap.add_argument("--compose", type=Path, default=DEPLOY / "docker-compose.yml")
    args = ap.parse_args()
    if not args.metrics and not args.metrics_file:
        ap.error("give --metrics URL (a running coordinator's and worker's) or --metrics-file")
    exported = Exported()
    for url in args.metrics:
        with urllib.request.urlopen(url, timeout=10) as r:
            exported.add_text(r.read().decode())
    for f in args.metrics_file:
        exported.add_text(Path(f).read_text())
    problems: list = []
    queries = check_dashboard(args.dashboard, exported, problems)
    services = check_prometheus(args.prometheus, args.compose, problems)
    for p in problems:
        print(f"grafana: {p}", file=sys.stderr)
    if problems:
        return 1
    print(
        f"grafana: {args.dashboard.name}: {queries} queries over {len(exported.labels)} exported series names "
        f"parse and match; {args.prometheus.name} scrapes the {services} metrics endpoints of {args.compose.name}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
