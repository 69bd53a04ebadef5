"""The working tree's pyproject.toml as installed metadata, so that tests see its entry points.

``qfpflow`` finds its subcommands in the installed metadata of the ``quantfpflow`` distribution, which an
older install (or none) may not match. :func:`write_dist_info` writes ``quantfpflow-<version>.dist-info``
(METADATA with the extras' Requires-Dist, entry_points.txt, top_level.txt) from pyproject.toml into a
folder; with that folder first on ``sys.path``, ``importlib.metadata`` reads it instead of the install.
"""

from __future__ import annotations

import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("statevector", "qfp_circuits", "agent")


def write_dist_info(dest) -> Path:
    """Write the dist-info folder into ``dest`` and return ``dest``."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    info = Path(dest) / f"{project['name']}-{project['version']}.dist-info"
    info.mkdir(parents=True, exist_ok=True)
    lines = ["Metadata-Version: 2.1", f"Name: {project['name']}", f"Version: {project['version']}"]
    lines += [f"Requires-Dist: {req}" for req in project.get("dependencies", [])]
    for extra, reqs in project.get("optional-dependencies", {}).items():
        lines.append(f"Provides-Extra: {extra}")
        lines += [f'Requires-Dist: {req}; extra == "{extra}"' for req in reqs]
    (info / "METADATA").write_text("\n".join(lines) + "\n")
    groups = {"console_scripts": project.get("scripts", {}), **project.get("entry-points", {})}
    text = "".join(f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()) + "\n"
                   for group, eps in groups.items())
    (info / "entry_points.txt").write_text(text)
    (info / "top_level.txt").write_text("\n".join(PACKAGES) + "\n")
    return Path(dest)
