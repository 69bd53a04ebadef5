"""Random-number plumbing: every stochastic function takes a ``Generator`` or an int seed.

:func:`as_generator` is the project's one coercion, defined in :mod:`statevector.rng` (the lowest
layer) and re-exported here for this package and every package above it; its rule for None: refused.
"""

from __future__ import annotations

from statevector.rng import as_generator

__all__ = ["as_generator"]
