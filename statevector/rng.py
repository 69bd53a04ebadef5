"""Random-number plumbing: every stochastic function takes a ``numpy.random.Generator`` or an int seed.

:func:`as_generator` is the one coercion of the project (the packages above this one re-export it),
with one rule for ``None``: refused, so that no draw is ever unseeded by accident. Where Qiskit
takes ``seed=None`` for fresh entropy (``Sampler``, ``sample_counts``), pass
``np.random.default_rng()`` to ask for it explicitly.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["as_generator"]


def as_generator(seed_or_rng: np.random.Generator | int) -> np.random.Generator:
    """Return ``seed_or_rng`` if it is a ``numpy.random.Generator``, else ``default_rng(seed)``.

    The numpy global state is never used, so the same seed gives the same result bit for bit.
    ``None`` is rejected: pass an explicit seed to make a run reproducible.
    """
    if isinstance(seed_or_rng, np.random.Generator):
        return seed_or_rng
    if seed_or_rng is None:
        raise ValueError("a seed is needed (an int >= 0 or a numpy.random.Generator), got None: "
                         "pass an explicit seed to make the run reproducible")
    if isinstance(seed_or_rng, numbers.Integral) and not isinstance(seed_or_rng, bool) and seed_or_rng >= 0:
        return np.random.default_rng(int(seed_or_rng))
    raise ValueError(f"expected a numpy.random.Generator or an int seed >= 0, got {seed_or_rng!r}")
