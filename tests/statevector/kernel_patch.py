"""Tests change the kernels' tuning constants and spy on their branches where they are defined: each
name lives in one module of statevector.kernels, which reads it at call time."""

from __future__ import annotations

from statevector.kernels import compiled, dense, layout, onequbit, ucry

MODULES = (layout, onequbit, ucry, dense, compiled)


def owner(name: str):
    """The kernel module that defines ``name`` (not one that merely imports it)."""
    for mod in MODULES:
        value = mod.__dict__.get(name)
        if value is not None and getattr(value, "__module__", mod.__name__) in (mod.__name__, None):
            return mod
    raise AttributeError(f"no kernel module defines {name!r}")


def patch(monkeypatch, name: str, value) -> None:
    monkeypatch.setattr(owner(name), name, value)
