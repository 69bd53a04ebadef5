"""A figure's key moves with its numbers, the study files it reads and the drawing code, and with nothing
else; the drawing code is what agent.reproduce.figures imports. (That a render draws exactly the
figures whose key moved is checked on the quick reproduction, tests/agent/test_quick_report.py.)"""

import json

import pytest

pytest.importorskip("matplotlib")

from agent.reproduce import figure_keys as fk  # noqa: E402


def test_the_drawing_code_is_what_the_figures_import_and_not_the_claims():
    mods = set(fk.drawing_modules())
    # the colours of the registry, the paper's window and the styles are drawn, so they count
    assert {"agent.reproduce.figures", "agent.reproduce.figures_studies", "agent.reproduce.figure_style",
            "agent.reproduce.registry", "agent.reproduce.paper", "qfp_circuits.backends"} <= mods
    assert not mods & {"agent.reproduce.claims_all", "agent.reproduce.outputs", "agent.reproduce.pipeline",
                       "agent.reproduce.report", "agent.reproduce"}
    assert all(m.split(".")[0] in fk.PROJECT_PACKAGES for m in mods)


def test_the_key_moves_with_the_numbers_the_study_files_and_the_drawing_code(tmp_path, monkeypatch):
    numbers = {"x": [0.0, 1.0], "label": "a"}
    phase = tmp_path / "phase.json"
    phase.write_text(json.dumps({"D": 0.3}))
    key = fk.figure_key(numbers, [phase])
    assert fk.figure_key(json.loads(json.dumps(numbers)), [phase]) == key
    assert fk.figure_key({**numbers, "x": [0.0, 1.5]}, [phase]) != key
    assert fk.figure_key(numbers) != key
    phase.write_text(json.dumps({"D": 0.4}))
    assert fk.figure_key(numbers, [phase]) != key
    phase.write_text(json.dumps({"D": 0.3}))
    monkeypatch.setattr(fk, "drawing_code_digest", lambda: "another drawing code")
    assert fk.figure_key(numbers, [phase]) != key


def test_the_code_digest_reads_every_drawing_module(monkeypatch):
    """One changed byte in any module of the closure (here: as read) moves the digest."""
    import importlib
    from pathlib import Path

    base = fk.drawing_code_digest()
    real = Path.read_bytes
    for name in ("agent.reproduce.figure_style", "agent.reproduce.registry"):
        target = Path(importlib.import_module(name).__file__)
        monkeypatch.setattr(Path, "read_bytes", lambda p, t=target: real(p) + b"#" * (p == t))
        assert fk.drawing_code_digest.__wrapped__() != base, name
    monkeypatch.setattr(Path, "read_bytes", real)
    assert fk.drawing_code_digest.__wrapped__() == base
