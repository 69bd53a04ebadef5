"""Test-session setup: the working tree's entry points (tests/source_dist.py) come first on sys.path, the
``serial`` marker for tests that must not run beside each other under pytest-xdist, and the ``long``
marker for the tests that run first."""

import atexit
import fcntl
import os
import shutil
import sys
import tempfile

import pytest

from tests.source_dist import write_dist_info

SOURCE_DIST = write_dist_info(tempfile.mkdtemp(prefix="quantfpflow-dist-"))
"""A folder holding only quantfpflow's dist-info, read from pyproject.toml (for subprocesses too)."""
atexit.register(shutil.rmtree, SOURCE_DIST, True)
sys.path.insert(0, os.fspath(SOURCE_DIST))


@pytest.fixture(autouse=True)
def _serial(request, tmp_path_factory):
    """A test marked ``@pytest.mark.serial(NAME)`` holds the lock NAME while it runs, so that no two such
    tests of one ``pytest -n auto`` run at once (e.g. two that each start a local Ray cluster). The lock
    file lies in the run's temporary folder, which every xdist worker shares."""
    marker = request.node.get_closest_marker("serial")
    if marker is None or "PYTEST_XDIST_WORKER" not in os.environ:  # one process: nothing runs beside it
        yield
        return
    name = marker.args[0] if marker.args else "serial"
    with open(tmp_path_factory.getbasetemp().parent / f"serial-{name}.lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def pytest_collection_modifyitems(config, items):
    """Tests marked ``long`` run first (in collection order among themselves), so that under pytest-xdist
    the longest start while every worker still has a queue, and the workers end together instead of one
    running a long test alone at the end."""
    items.sort(key=lambda item: item.get_closest_marker("long") is None)
