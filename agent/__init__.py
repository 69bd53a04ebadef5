"""QuantFPFlow's RL part: the MultimodalRewardEnv (eq. (reward)), the evaluation metrics, the QuantFPFlow
agent (Algorithm 2) with its config, the SB3/random baselines and one training loop for all of them.

Importing the package registers ``qfpflow/MultimodalReward-v0`` (horizon 200) with gymnasium.
"""

from agent.baselines.random import RandomAgent
from agent.baselines.sb3 import SB3Agent
from agent.common.env import ENV_ID, HORIZON, MultimodalRewardEnv, action_matrix, register_env, reward
from agent.common.metrics import (
    EpisodeMetrics,
    aggregate_seeds,
    gaussian_entropy,
    iqm,
    ou_stationary_entropy,
    squashed_gaussian_entropy,
    stratified_bootstrap_ci,
    table1_metrics,
    uniform_box_entropy,
)
from agent.common.protocol import TrainingStopped
from agent.quantfpflow import QuantFPFlow
from agent.quantfpflow.config import QuantFPFlowConfig
from agent.training import make_env, train

register_env()

__all__ = [
    "ENV_ID",
    "HORIZON",
    "EpisodeMetrics",
    "MultimodalRewardEnv",
    "QuantFPFlow",
    "QuantFPFlowConfig",
    "RandomAgent",
    "SB3Agent",
    "TrainingStopped",
    "action_matrix",
    "aggregate_seeds",
    "gaussian_entropy",
    "iqm",
    "make_env",
    "ou_stationary_entropy",
    "register_env",
    "reward",
    "squashed_gaussian_entropy",
    "stratified_bootstrap_ci",
    "table1_metrics",
    "train",
    "uniform_box_entropy",
]
