"""The import graph of the packages, walked from their source (imports inside functions included).

Layers point one way: ``statevector`` <- ``qfp_circuits`` <- ``agent``; a lower package imports no upper
one and does not even name one in a string (a module path such as ``agent.training``). No import
cycle among the modules (importing ``a.b.c`` counts as importing the packages ``a.b`` and ``a`` too,
as Python runs their ``__init__`` first), and no ``from x import _private`` across modules. Inside
statevector the modules sit in the ranks of :data:`STATEVECTOR_RANKS` and import only their own rank or
lower ones, at the top of the module only, so a cycle cannot hide in a function.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("statevector", "qfp_circuits", "agent")
EXEMPT: tuple[str, ...] = ()
"""Packages exempt from the cycle and private-import checks (none: agent/reproduce's last cycle, claims
<-> the claim modules, was hidden in a function until the gathering moved to claims_all)."""


STATEVECTOR_RANKS = (
    ("memory", "limits", "peaks", "blas", "threads", "kernels", "rng",
     "jsonfile"),  # guards, kernels and their threads, seeds
    ("parameter", "standard_gates", "gates", "classical", "instruction", "mcx", "ops"),  # data: angles,
    # the standard gates' table, gates, measure, Instruction, the per-class registries
    ("apply_gate", "fusion", "lowering", "compiled_circuit", "first_touch", "powers", "simulate", "ptm",
     "permutation", "binding", "sweep"),
    # running instruction lists
    ("conjugation", "decompose", "draw"),  # rewriting and drawing over gates and instructions
    ("circuit", "circuit_classical", "circuit_parameters"),  # QuantumCircuit: it calls the ranks below
    ("operator", "pauli", "state", "density", "sampler", "estimator", "trajectory", "noise", "qasm2",
     "interop"),  # what users run
)
"""statevector's modules bottom to top (a package counts with its modules)."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for pkg in LAYERS for p in sorted((ROOT / pkg).rglob("*.py"))}


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = module if MODULES[module].name == "__init__.py" else module.rpartition(".")[0]
    base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports(module: str) -> list[tuple[str, list[str], int]]:
    """(imported module, names taken from it, line) for every import statement of ``module``."""
    tree = ast.parse(MODULES[module].read_text())
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(alias.name, [], node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            out.append((_resolve(module, node), [a.name for a in node.names], node.lineno))
    return out


def _ancestors(module: str) -> list[str]:
    parts = module.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def edges(module: str) -> set[str]:
    """Our modules that ``module`` imports (``from pkg import sub`` counts as importing ``pkg.sub``),
    and the packages above each of them that are not above ``module`` itself (their ``__init__`` runs
    first: ``statevector.density`` importing ``statevector.noise.model`` runs ``statevector.noise``)."""
    out = set()
    for target, names, _ in imports(module):
        subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in MODULES]
        out.update(subs)
        if target in MODULES and len(subs) < len(names) or (target in MODULES and not names):
            out.add(target)
    mine = set(_ancestors(module)) | {module}
    out |= {a for t in list(out) for a in _ancestors(t) if a in MODULES and a not in mine}
    out.discard(module)
    return out


def _layer(module: str) -> int:
    return LAYERS.index(module.split(".")[0])


def test_the_walk_sees_imports_inside_functions():
    assert "agent.parallel" in {t for t, _, _ in imports("agent.training")}  # imported inside train()
    assert edges("qfp_circuits.cli") == {"qfp_circuits.extras"}  # no subcommand module, only the extras check


def test_importing_a_submodule_counts_its_packages():
    assert {"statevector.noise", "statevector.noise.model"} <= edges("statevector.density")
    assert "statevector.noise" not in edges("statevector.noise.shots")  # its own package


def _ours(node) -> bool:
    if isinstance(node, ast.ImportFrom):
        return bool(node.level) or (node.module or "").split(".")[0] in LAYERS
    return isinstance(node, ast.Import) and any(a.name.split(".")[0] in LAYERS for a in node.names)


def _function_imports(module: str) -> list[str]:
    out = []
    for fn in ast.walk(ast.parse(MODULES[module].read_text())):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out += [f"{module}:{node.lineno}: {ast.unparse(node)}" for node in ast.walk(fn) if _ours(node)]
    return out


def _rank(module: str) -> int:
    if module == "statevector":
        return len(STATEVECTOR_RANKS)  # the package's __init__ exports from every rank
    name = module.split(".")[1]
    ranks = [i for i, names in enumerate(STATEVECTOR_RANKS) if name in names]
    assert ranks, f"{module} is in no rank of STATEVECTOR_RANKS: place it there"
    return ranks[0]


def test_statevector_imports_only_its_own_rank_or_lower():
    mods = [m for m in MODULES if m.split(".")[0] == "statevector"]
    bad = [f"{m} (rank {_rank(m)}) imports {t} (rank {_rank(t)})" for m in mods for t in edges(m)
           if t.split(".")[0] == "statevector" and _rank(t) > _rank(m)]
    assert bad == []


def test_statevector_imports_its_modules_at_the_top_only():
    bad = [line for m in MODULES if m.split(".")[0] == "statevector" for line in _function_imports(m)]
    assert bad == []


def test_the_function_import_finder_finds_one(tmp_path, monkeypatch):
    path = tmp_path / "m.py"
    path.write_text("import os\n\ndef f():\n    from .circuit import QuantumCircuit\n    import json\n"
                    "    import statevector.gates\n")
    monkeypatch.setitem(MODULES, "statevector.fake", path)
    found = _function_imports("statevector.fake")
    assert found == ["statevector.fake:4: from .circuit import QuantumCircuit",
                     "statevector.fake:6: import statevector.gates"]


def test_no_lower_package_imports_an_upper_one():
    bad = [f"{m} imports {t}" for m in MODULES for t, _, _ in imports(m)
           if t.split(".")[0] in LAYERS and LAYERS.index(t.split(".")[0]) > _layer(m)]
    assert bad == []


@pytest.mark.parametrize("lower", LAYERS[:-1])
def test_no_lower_package_names_an_upper_one_in_a_string(lower):
    uppers = LAYERS[LAYERS.index(lower) + 1:]
    pattern = re.compile(r"\b(?:" + "|".join(uppers) + r")(?:[./][A-Za-z_]|\b(?=`))")
    bad = []
    for m, path in MODULES.items():
        if m.split(".")[0] != lower:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and pattern.search(node.value):
                bad.append(f"{m}:{node.lineno}: {pattern.search(node.value).group(0)!r}")
    assert bad == []


def _cycles(modules) -> list[list[str]]:
    graph = {m: sorted(e for e in edges(m) if e in modules) for m in modules}
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def strong(v):  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            strong(v)
    return out


def _checked(package: str) -> list[str]:
    return [m for m in MODULES if m.split(".")[0] == package and not m.startswith(EXEMPT)]


@pytest.mark.parametrize("package", LAYERS)
def test_no_import_cycle(package):
    assert _cycles(_checked(package)) == []


@pytest.mark.parametrize("package", LAYERS)
def test_no_private_name_imported_across_modules(package):
    bad = [f"{m}:{line}: from {t} import {n}" for m in _checked(package) for t, names, line in imports(m)
           for n in names if t.split(".")[0] in LAYERS and n.startswith("_") and not n.startswith("__")]
    assert bad == []


def test_the_cycle_finder_finds_a_cycle(monkeypatch):
    fake = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    monkeypatch.setattr(sys.modules[__name__], "edges", lambda m: fake[m])
    assert _cycles(list(fake)) == [["a", "b", "c"]]
