"""The paper's baselines: SAC and DDPG from stable-baselines3 (:mod:`agent.baselines.sb3`, needs the
``baselines`` extra) and a uniform random policy (:mod:`agent.baselines.random`)."""
