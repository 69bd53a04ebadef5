"""Test-session setup: the working tree's entry points (tests/source_dist.py) come first on sys.path."""

import atexit
import os
import shutil
import sys
import tempfile

from tests.source_dist import write_dist_info

SOURCE_DIST = write_dist_info(tempfile.mkdtemp(prefix="quantfpflow-dist-"))
"""A folder holding only quantfpflow's dist-info, read from pyproject.toml (for subprocesses too)."""
atexit.register(shutil.rmtree, SOURCE_DIST, True)
sys.path.insert(0, os.fspath(SOURCE_DIST))
