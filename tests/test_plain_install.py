"""``qfpflow`` with only the base dependencies: the optional extras are import-blocked in a subprocess.

The subprocess sees the working tree's entry points (tests/source_dist.py) and a ``sys.meta_path`` finder
that refuses every module of the extras, as a fresh ``pip install -e .`` would lack them. .ci/run repeats
these commands in a real fresh venv.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import SOURCE_DIST

ROOT = Path(__file__).resolve().parents[1]
EXTRAS = ("gymnasium", "torch", "stable_baselines3", "matplotlib", "ray")

BLOCKER = f"""
import sys

sys.path.insert(0, {str(SOURCE_DIST)!r})  # before the cwd, which may hold an install's stale egg-info

class Blocker:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {EXTRAS!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked)", name=name)
        return None

sys.meta_path.insert(0, Blocker())
from qfp_circuits.cli import main
sys.exit(main(sys.argv[1:]))
"""


def qfpflow(*argv: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.fspath(ROOT)}
    return subprocess.run([sys.executable, "-c", BLOCKER, *argv], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=120)


def test_help_lists_every_subcommand_and_marks_the_unavailable():
    res = qfpflow("--help")
    assert res.returncode == 0, res.stderr
    for name in ("circuit", "qae", "verify", "complexity", "annealed", "train", "reproduce"):
        assert name in res.stdout
    assert "pip install quantfpflow[agent]" in res.stdout  # train and reproduce say what they need


def test_base_subcommands_work():
    res = qfpflow("verify", "--quick")
    assert res.returncode == 0, res.stderr
    res = qfpflow("circuit", "bell", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["count_ops"] == {"h": 1, "cx": 1}


@pytest.mark.parametrize("argv", [
    ("train", "--agent", "random", "--seeds", "0", "--out", "unused"),
    ("train", "--help"),
    ("reproduce", "--quick"),
])
def test_subcommand_of_a_missing_extra_names_it(argv):
    res = qfpflow(*argv)
    assert res.returncode == 2
    assert res.stdout == ""
    assert res.stderr.strip() == (f"qfpflow {argv[0]}: error: gymnasium is not installed; install the "
                                  f"'agent' extra: pip install quantfpflow[agent]")
    assert not (ROOT / "unused").exists()
