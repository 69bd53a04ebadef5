"""The suite's order and scheduling (tests/conftest.py, pyproject.toml's addopts): tests marked ``long``
run first, so that under pytest-xdist they start while every worker still has a queue, and a worker whose
queue runs dry takes tests from the other's (``--dist worksteal``)."""

from importlib.metadata import version
from pathlib import Path

from tests import conftest
from tests.source_dist import tomllib

ROOT = Path(__file__).resolve().parents[1]


class _Item:
    def __init__(self, name, long=False):
        self.name, self.long = name, long

    def get_closest_marker(self, name):
        return object() if name == "long" and self.long else None


def test_long_tests_come_first_each_group_in_collection_order():
    items = [_Item("a"), _Item("b", long=True), _Item("c"), _Item("d", long=True), _Item("e")]
    conftest.pytest_collection_modifyitems(None, items)
    assert [i.name for i in items] == ["b", "d", "a", "c", "e"]


def test_this_session_runs_its_long_tests_first(request):
    is_long = [item.get_closest_marker("long") is not None for item in request.session.items]
    assert is_long == sorted(is_long, reverse=True)


def test_the_workers_steal_work_and_this_xdist_can():
    opts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["addopts"]
    opts = opts.split()
    assert opts[opts.index("--dist") + 1] == "worksteal"
    assert tuple(int(x) for x in version("pytest-xdist").split(".")[:2]) >= (3, 2)  # worksteal: 3.2 on
