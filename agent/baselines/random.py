"""The paper's random baseline: uniform actions on [-1, 1]^m from its own seeded generator.

Entropy m log 2 (uniform on the box); ``extra["sigma_sq"]`` is the per-dim variance 1/3. It steps the bare
env up to H steps, seeded as QuantFPFlow is (agent.common.seeding), and resumes from ``state_dict``
(which holds the predict stream too, so a resumed run's ``predict`` continues where it was).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from agent.baselines.config import RandomConfig
from agent.common.env import EnvConfig
from agent.common.metrics import EpisodeMetrics, uniform_box_entropy
from agent.common.protocol import EpisodeCallback
from agent.common.seeding import SeedStreams

__all__ = ["RandomAgent"]


class RandomAgent:
    """Uniform random actions on [-1, 1]^m from its own generator; steps the bare env up to H steps
    (``env_config``'s horizon; its d, m, start and TimeLimit must be the env's)."""

    def __init__(self, env, config: RandomConfig | None = None, seed: int = 0,
                 env_config: EnvConfig | None = None):
        self.config = config if config is not None else RandomConfig()
        if not isinstance(self.config, RandomConfig):
            raise ValueError(f"config must be a RandomConfig, but is {type(self.config).__name__}")
        self.env_config = env_config if env_config is not None else EnvConfig()
        self.env_config.check(env)
        self.seed, self.env, self._base = int(seed), env, env.unwrapped
        self._streams = SeedStreams(self.seed, self._base)
        self.episodes_done = 0

    def predict(self, obs, deterministic: bool = False):
        """A uniform action from a generator apart from training's (``deterministic`` is ignored: the policy
        has no mode)."""
        n = np.shape(obs)[:-1]
        a = self._streams.predict.uniform(-1.0, 1.0, (*n, self.env_config.action_dim))
        return a.astype(np.float32), None

    def learn(self, total_episodes: int, callback: EpisodeCallback | None = None) -> RandomAgent:
        m, H = self.env_config.action_dim, self.env_config.horizon
        ent = uniform_box_entropy(-np.ones(m), np.ones(m))
        for _ in range(int(total_episodes)):
            t0 = time.perf_counter()
            self._streams.reset_env()
            r, g, loc = np.empty(H), np.empty(H, dtype=bool), np.empty(H, dtype=bool)
            x1 = np.empty(H)
            n = H
            for t in range(H):
                _, r[t], terminated, _, info = self._base.step(self._streams.action.uniform(-1.0, 1.0, m))
                g[t], loc[t], x1[t] = info["in_global"], info["in_local"], info["x1"]
                if terminated:
                    n = t + 1
                    break
            metrics = EpisodeMetrics.without_bonus(r[:n], g[:n], loc[:n], np.full(n, ent), self.seed,
                                                   self.episodes_done, time.perf_counter() - t0)
            self.episodes_done += 1
            extra = {"oracle_queries": 0, "out_of_domain_steps": 0, "sigma_sq": 1.0 / 3.0,
                     "x1": tuple(x1[:n].tolist())}
            if callback is not None and callback(metrics, extra) is False:
                break
        return self

    def state_dict(self) -> dict[str, Any]:
        return {"format": "random-v1", "seed": self.seed, "episodes_done": self.episodes_done,
                **self._streams.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("format") != "random-v1" or state["seed"] != self.seed:
            raise ValueError("not a RandomAgent state for this seed")
        self.episodes_done = int(state["episodes_done"])
        self._streams.load_state_dict(state)

