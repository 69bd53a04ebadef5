"""The tests' runs spelled as flat settings: ``train_config("random", **CFG)`` with one dict ``CFG``
shared by the runs of several agents (each takes the settings its config has)."""

from __future__ import annotations

from agent.common.env import EnvConfig
from agent.config import AGENT_CONFIGS, TrainConfig


def train_config(agent: str, sb3: dict | None = None, **flat) -> TrainConfig:
    """``agent``'s TrainConfig: ``flat`` names of the env's and the agent's settings (QuantFPFlow's,
    the bonus's, a backend knob; a name only another agent's config has is left to that agent), and
    ``sb3``: SB3 arguments (the config's settings by name, any other one into ``sb3_kwargs``)."""
    cls = AGENT_CONFIGS[agent]
    env_names, own = set(EnvConfig.flat_names()), set(cls.flat_names())
    env = EnvConfig().replace(**{k: v for k, v in flat.items() if k in env_names})
    settings = {k: v for k, v in flat.items() if k in own}
    if sb3:
        extra = {k: v for k, v in sb3.items() if k not in own}
        settings.update({k: v for k, v in sb3.items() if k in own})
        if extra:
            settings["sb3_kwargs"] = extra
    return TrainConfig(agent, cls().replace(**settings), env)
