"""One seeding scheme for the agents that draw their own numbers (QuantFPFlow, Random).

The agent seed s is split by ``numpy.random.SeedSequence(s).spawn(3)`` into the action stream, the
env's reset seed and the ``predict`` stream, so that evaluating the policy never moves training's
numbers. :class:`SeedStreams` holds them and saves / restores their states (and the env's) for resume.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["SeedStreams"]


class SeedStreams:
    """The random streams of one agent seed, and the env it resets."""

    def __init__(self, seed: int, base_env):
        ss_action, ss_env, ss_predict = np.random.SeedSequence(int(seed)).spawn(3)
        self.action = np.random.default_rng(ss_action)
        self.predict = np.random.default_rng(ss_predict)
        self.env_seed = int(ss_env.generate_state(1)[0])
        self.env_seeded = False
        self._base = base_env

    def reset_env(self):
        """Reset the bare env: with the env seed the first time, from its own generator after that."""
        if self.env_seeded:
            return self._base.reset()
        self.env_seeded = True
        return self._base.reset(seed=self.env_seed)

    def state_dict(self) -> dict[str, Any]:
        """The keys ``rng``, ``predict_rng``, ``env_seeded``, ``env_rng`` of an agent's checkpoint."""
        return {"rng": self.action.bit_generator.state, "predict_rng": self.predict.bit_generator.state,
                "env_seeded": self.env_seeded,
                "env_rng": self._base.np_random.bit_generator.state if self.env_seeded else None}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of ``state_dict``; a state without ``predict_rng`` (older checkpoints) keeps the
        predict stream at its start."""
        self.action.bit_generator.state = state["rng"]
        if state.get("predict_rng") is not None:
            self.predict.bit_generator.state = state["predict_rng"]
        self.env_seeded = bool(state["env_seeded"])
        if self.env_seeded:
            gen = np.random.Generator(np.random.PCG64())
            gen.bit_generator.state = state["env_rng"]
            self._base.np_random = gen
