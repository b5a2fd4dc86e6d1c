"""Shared test set-up: hypothesis profiles, paths, and a Dask cluster for the tests that
run searches on one.

Profiles (``tests/README.md``): ``ci`` is derandomised, so that a CI run is reproducible
and a failure there fails again on a laptop; it is selected when the environment
variable ``CI`` is set. ``dev`` (the default) draws new examples on every run.
``HYPOTHESIS_PROFILE=NAME`` picks a profile explicitly.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, settings

# No deadlines: the first z3 query of a process loads z3, and CI machines are slow;
# speed is measured by benchmarks/, never by a timed test.
settings.register_profile("dev", deadline=None)
settings.register_profile(
    "ci", derandomize=True, deadline=None, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI")
                                                              else "dev"))

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture
def specs_dir() -> Path:
    return SPECS


@pytest.fixture(scope="module")
def dask_cluster() -> Iterator[Any]:
    """A Dask LocalCluster of 2 workers (``fsmcheck.engine.dask_cluster.DaskCluster``),
    for the tests of one module; skipped without the dask extra."""
    pytest.importorskip("distributed", reason="the dask extra is not installed")
    from fsmcheck.engine.dask_cluster import DaskCluster

    cluster = DaskCluster("local:2")
    yield cluster
    cluster.close()
