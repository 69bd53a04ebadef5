"""The episode API every agent implements (QuantFPFlow, the SB3 baselines, Random).

``agent.learn(total_episodes, callback)`` calls ``callback(EpisodeMetrics, extra)`` after each episode
(a False return stops) and returns the agent; ``extra`` holds :data:`EXTRA_KEYS` and ``"x1"`` (a tuple
of floats, x_1 of the state each step's reward was evaluated at, the env's ``info["x1"]``).
``predict(obs, deterministic)`` returns ``(action, None)`` as SB3's does. Agents that can resume
mid-run (all of them) also have ``state_dict()`` / ``load_state_dict(state)``: JSON values, plus numpy
arrays for the SB3 agents, which ``agent.common.checkpoint`` stores in an npz; never pickles.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from agent.common.metrics import EpisodeMetrics

__all__ = ["EXTRA_KEYS", "Agent", "EpisodeCallback", "ResumableAgent", "TrainingStopped"]

EXTRA_KEYS = ("oracle_queries", "out_of_domain_steps", "sigma_sq")
"""Columns every agent reports per episode besides EpisodeMetrics' (sigma_sq: mean sigma^2 at the end).
Every agent's ``extra`` also carries ``"x1"``, from which the run directory bins the state visitation."""

EpisodeCallback = Callable[[EpisodeMetrics, dict], "bool | None"]


class TrainingStopped(RuntimeError):
    """Training cannot go on (non-finite parameters, sigma overflow, a zero density); carries where."""

    def __init__(self, message: str, seed: int, episode: int, step: int):
        super().__init__(message)
        self.seed, self.episode, self.step = seed, episode, step


@runtime_checkable
class Agent(Protocol):
    seed: int
    episodes_done: int

    def learn(self, total_episodes: int, callback: EpisodeCallback | None = None) -> Agent: ...

    def predict(self, obs, deterministic: bool = False): ...


@runtime_checkable
class ResumableAgent(Agent, Protocol):
    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...
