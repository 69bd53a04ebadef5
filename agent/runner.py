"""One seed's run: build the env and the agent, train, append each episode to the run directory and
checkpoint after it. ``train_seed`` is what ``agent.training.train`` runs per seed, in this process or
in a worker (``agent.parallel``). Checkpoints go through ``agent.common.checkpoint`` (JSON, plus an npz
for the arrays of an SB3 agent's state).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import gymnasium as gym

from agent.baselines.random import RandomAgent
from agent.common.checkpoint import write_checkpoint
from agent.common.env import ENV_ID, register_env
from agent.common.protocol import TrainingStopped
from agent.common.rundir import EpisodeWriter
from agent.quantfpflow import QuantFPFlow, QuantFPFlowConfig

__all__ = ["AGENTS", "SB3_AGENTS", "SeedTask", "make_agent", "make_env", "train_seed"]

AGENTS = ("quantfpflow", "sac", "ddpg", "random", "sac-fp")
SB3_AGENTS = ("sac", "ddpg", "sac-fp")
"""Agents built on stable-baselines3 (``agent_kwargs`` go to SB3; their checkpoints keep arrays in an npz)."""


def make_env(config: QuantFPFlowConfig) -> gym.Env:
    """``gymnasium.make`` of MultimodalRewardEnv with the config's d, m, start and horizon (TimeLimit)."""
    register_env()
    return gym.make(ENV_ID, d=config.state_dim, m=config.action_dim, start=config.start,
                    max_episode_steps=config.horizon)


def make_agent(agent_name: str, env, config: QuantFPFlowConfig, seed: int, backend=None, **agent_kwargs):
    """An agent by name (``AGENTS``); ``backend`` is QuantFPFlow's density backend (default: built from
    the config); ``agent_kwargs`` go to the SB3 constructor (sac/ddpg only)."""
    if agent_name not in AGENTS:
        raise ValueError(f"unknown agent {agent_name!r}; choose one of {AGENTS}")
    if agent_kwargs and agent_name not in SB3_AGENTS:
        raise ValueError(f"agent_kwargs are for {'/'.join(SB3_AGENTS)} only, but got {sorted(agent_kwargs)} "
                         f"for {agent_name!r}")
    if agent_name == "quantfpflow":
        return QuantFPFlow(env, config, seed=seed, backend=backend)
    if agent_name == "random":
        return RandomAgent(env, config, seed=seed)
    from agent.baselines.sb3 import SB3Agent  # needs the baselines extra (torch, stable-baselines3)

    return SB3Agent(agent_name, env, config, seed=seed, backend=backend, **agent_kwargs)


@dataclasses.dataclass(frozen=True)
class SeedTask:
    """One seed's share of a run: what ``train_seed`` needs (picklable, for worker processes)."""

    agent_name: str
    config: QuantFPFlowConfig
    seed: int
    checkpoint: dict | None
    """The seed's checkpoint to continue from, its ``agent_state`` with the npz arrays joined in
    (``agent.common.checkpoint.read_agent_state``); None: from scratch."""
    agent_kwargs: dict


def train_seed(task: SeedTask, rows_dir, ck_path=None, backend=None, bar=None) -> dict[str, Any]:
    """Train one seed to ``task.config.episodes``, appending each episode's rows to ``rows_dir``'s
    episodes.csv and visitation.csv (created with their headers if missing; flush + fsync) and then
    writing its checkpoint atomically to ``ck_path`` (default ``rows_dir/checkpoints/seed_<s>.json``).

    Returns ``{"status": "finished" | "stopped", "episodes_done": n, "message": ...}``; a
    ``TrainingStopped`` is caught and reported, any other exception propagates.
    """
    agent_name, config, seed, ck = task.agent_name, task.config, task.seed, task.checkpoint
    rows_dir = Path(rows_dir)
    ck_path = Path(ck_path) if ck_path is not None else rows_dir / "checkpoints" / f"seed_{seed}.json"
    env = make_env(config)
    agent = make_agent(agent_name, env, config, seed, backend=backend, **task.agent_kwargs)
    done = 0
    if ck is not None:
        agent.load_state_dict(ck["agent_state"])
        done = int(ck["episodes_done"])
    resumable = hasattr(agent, "state_dict")
    last = {"episodes_done": done, "state": ck["agent_state"] if ck else None}

    with EpisodeWriter(rows_dir, seed) as writer:

        def on_episode(metrics, extra) -> bool:
            writer.write(metrics, extra)
            last["episodes_done"] = metrics.episode + 1
            last["state"] = agent.state_dict() if resumable else None
            fin = last["episodes_done"] >= config.episodes
            write_checkpoint(ck_path, {"status": "finished" if fin else "running",
                                       "episodes_done": last["episodes_done"]}, last["state"], ended=fin)
            if bar is not None:
                bar.update(1)
                bar.set_postfix(seed=seed, ret=f"{metrics.ret:.1f}", glob=f"{metrics.global_rate:.2f}")
            return True

        try:
            agent.learn(config.episodes - done, callback=on_episode)
        except TrainingStopped as exc:
            msg = str(exc)
            record = {"status": "stopped", "message": msg, "episodes_done": last["episodes_done"]}
            write_checkpoint(ck_path, record, last["state"], ended=True)
            return {"status": "stopped", "episodes_done": last["episodes_done"], "message": msg}
        finally:
            env.close()
    return {"status": "finished", "episodes_done": last["episodes_done"]}
