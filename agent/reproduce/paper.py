"""The paper's numbers that the reproduction compares against, in one place.

Until the project has one module of paper constants for every package, this is the home of those the
reproduction needs: Table 1 (tab:results), its final-80-episode window, the paper's training scale
(400 episodes of 200 steps) and the smoothing window of its learning curves (Fig. learning).
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = [
    "FINAL_EPISODES",
    "PAPER_EPISODES",
    "SMOOTHING_WINDOW",
    "STEPS_PER_EPISODE",
    "TABLE1",
    "TABLE1_COLUMNS",
]

PAPER_EPISODES = 400
"""Episodes per seed of every trained agent in the paper (Sec. 5.1)."""
STEPS_PER_EPISODE = 200
"""Environment steps per episode (Sec. 5.1)."""
FINAL_EPISODES = 80
"""Table 1 averages the final 80 episodes of each run."""
SMOOTHING_WINDOW = 25
"""Moving-average window of the paper's learning curves (Fig. learning)."""

TABLE1_COLUMNS = MappingProxyType(
    {
        "mean_return": "mean reward",
        "std_return": "reward s.d.",
        "peak": "peak",
        "global_rate": "glob. rate",
        "sample_efficiency": "samp. eff.",
    }
)
"""Table 1's columns: our field name -> the paper's heading."""

TABLE1 = MappingProxyType(
    {
        "quantfpflow": MappingProxyType(dict(zip(TABLE1_COLUMNS, (1295.7, 423.2, 2235.5, 0.339, 5.877)))),
        "sac": MappingProxyType(dict(zip(TABLE1_COLUMNS, (1284.0, 474.0, 2378.5, 0.307, 6.576)))),
        "ddpg": MappingProxyType(dict(zip(TABLE1_COLUMNS, (628.4, 1005.5, 2274.5, 0.223, 5.969)))),
        "random": MappingProxyType(dict(zip(TABLE1_COLUMNS, (-670.4, 73.6, -355.2, 0.001, -3.319)))),
    }
)
"""Table 1 (tab:results), per agent: mean +- std of the return over the final 80 episodes, peak,
global-optimum rate and sample efficiency."""
