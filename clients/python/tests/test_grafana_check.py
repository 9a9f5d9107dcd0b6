"""deploy/grafana/check.py against the metrics a running coordinator and
worker export: the committed dashboard and Prometheus config pass, and each
kind of mistake in them is caught."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
import urllib.request

import pytest
from harness import REPO, Cluster

CHECK = REPO / "deploy" / "grafana" / "check.py"
DASHBOARD = REPO / "deploy" / "grafana" / "trivolve.json"
PROMETHEUS = REPO / "deploy" / "prometheus.yml"

pytest.importorskip("promql_parser", reason="the check needs promql-parser (ci.sh installs it)")
pytest.importorskip("yaml", reason="the check needs PyYAML (ci.sh installs it)")


@pytest.fixture(scope="module")
def metrics(tmp_path_factory):
    """Saved /metrics of a coordinator and a worker ($TRIVOLVE_TEST_METRICS: their URLs, else our own)."""
    d = tmp_path_factory.mktemp("metrics")
    urls = [u for u in os.environ.get("TRIVOLVE_TEST_METRICS", "").split(",") if u]
    cluster = None
    if not urls:
        cluster = Cluster(workers=1, worker_args=["--metrics", "127.0.0.1:0"])
        urls = [cluster.metrics_url, cluster.metrics_of("worker0")]
    try:
        files = []
        for i, url in enumerate(urls):
            with urllib.request.urlopen(url, timeout=10) as r:
                (d / f"{i}.txt").write_bytes(r.read())
            files.append(d / f"{i}.txt")
        yield files
    finally:
        if cluster:
            cluster.stop()


def check(metrics, tmp_path, dashboard=None, prometheus=None):
    args = [sys.executable, str(CHECK)]
    for f in metrics:
        args += ["--metrics-file", str(f)]
    if dashboard is not None:
        (tmp_path / "d.json").write_text(json.dumps(dashboard))
        args += ["--dashboard", str(tmp_path / "d.json")]
    if prometheus is not None:
        (tmp_path / "p.yml").write_text(prometheus)
        args += ["--prometheus", str(tmp_path / "p.yml")]
    return subprocess.run(args, capture_output=True, text=True)


def test_the_committed_dashboard_and_config_pass(metrics, tmp_path):
    r = check(metrics, tmp_path)
    assert r.returncode == 0, r.stderr
    assert "queries" in r.stdout


def with_expr(expr):
    d = json.loads(DASHBOARD.read_text())
    d = copy.deepcopy(d)
    d["panels"][0]["targets"][0]["expr"] = expr
    return d


@pytest.mark.parametrize(
    "expr, complaint",
    [
        ('sum(trivolve_coordinator_jobz{state="running"})', "not exported"),
        ('sum(trivolve_coordinator_jobs{state="runing"})', "never 'runing'"),
        ('sum(trivolve_coordinator_jobs{status="running"})', "no label status"),
        ("sum by (worker) (trivolve_coordinator_jobs)", "groups by worker"),
        ("rate(trivolve_coordinator_workers_connected[$__rate_interval])", "not a counter"),
        ("histogram_quantile(0.9, sum(rate(trivolve_coordinator_island_epoch_seconds_bucket[5m])))", "without le"),
        ("histogram_quantile(0.9, rate(trivolve_coordinator_island_epoch_seconds_sum[5m]))", "not _bucket"),
        ('sum(trivolve_coordinator_jobs{state="running"}', "not PromQL"),
        ("sum(trivolve_coordinator_jobs) / $job", "Grafana variable"),
    ],
)
def test_a_wrong_query_is_caught(metrics, tmp_path, expr, complaint):
    r = check(metrics, tmp_path, dashboard=with_expr(expr))
    assert r.returncode == 1 and complaint in r.stderr, r.stderr


def test_a_dashboard_without_a_required_metric_is_caught(metrics, tmp_path):
    d = json.loads(DASHBOARD.read_text())
    d["panels"] = [p for p in d["panels"] if "workers_lost" not in json.dumps(p)]
    r = check(metrics, tmp_path, dashboard=d)
    assert r.returncode == 1 and "shows no workers lost" in r.stderr, r.stderr


def test_overlapping_panels_are_caught(metrics, tmp_path):
    d = json.loads(DASHBOARD.read_text())
    d["panels"][1]["gridPos"] = dict(d["panels"][0]["gridPos"])
    r = check(metrics, tmp_path, dashboard=d)
    assert r.returncode == 1 and "overlaps" in r.stderr, r.stderr


def test_an_unscraped_compose_service_is_caught(metrics, tmp_path):
    text = PROMETHEUS.read_text().replace('names: ["worker"]', 'names: ["workers"]')
    r = check(metrics, tmp_path, prometheus=text)
    assert r.returncode == 1 and "worker serves metrics on 9100, not scraped" in r.stderr, r.stderr
