"""QuantFPFlow (Algorithm 2): the agent (:mod:`agent.quantfpflow.agent`) and its config
(:mod:`agent.quantfpflow.config`); its bonus is :mod:`agent.common.bonus`."""

from agent.quantfpflow.agent import QuantFPFlow, actor_gradient, fp_consistency_step
from agent.quantfpflow.config import VARIANTS, QuantFPFlowConfig

__all__ = ["QuantFPFlow", "QuantFPFlowConfig", "VARIANTS", "actor_gradient", "fp_consistency_step"]
