"""Fixtures: one shared cluster for the tests that need no special
coordinator (or the one ci.sh started, at $TRIVOLVE_TEST_COORDINATOR), and
the point files they submit."""

from __future__ import annotations

import os

import pytest
from harness import Cluster, run

import trivolve


@pytest.fixture(scope="session")
def url():
    given = os.environ.get("TRIVOLVE_TEST_COORDINATOR")
    if given:
        yield given
        return
    cluster = Cluster(workers=2)
    try:
        yield cluster.url
    finally:
        cluster.stop()


@pytest.fixture()
def client(url):
    with trivolve.Client(url) as c:
        yield c


@pytest.fixture(scope="session")
def points_file(tmp_path_factory):
    """40 uniform points, as `trivolve generate` writes them."""
    path = tmp_path_factory.mktemp("points") / "points.txt"
    run(["generate", "--dist", "uniform", "-n", "40", "--seed", "3", "-o", str(path)])
    return path
