import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import agent
from agent.common.env import ENV_ID, MultimodalRewardEnv, action_matrix, register_env, reward

# The paper's observation space is unbounded; gymnasium's checker warns about that and about
# render modes (the env has none). Anything else it says is a failure.
EXPECTED_WARNINGS = ("minimum value is -infinity", "maximum value is infinity", "alternative render modes")


def _unexpected(caught):
    return [str(w.message) for w in caught if not any(s in str(w.message) for s in EXPECTED_WARNINGS)]


def test_gymnasium_check_env():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(MultimodalRewardEnv())
        gym_check_env(gym.make(ENV_ID).unwrapped)
    assert _unexpected(caught) == []


def test_sb3_check_env():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(MultimodalRewardEnv(), warn=True)
        sb3_check_env(MultimodalRewardEnv(action_map="tile", start="deceptive"), warn=True)
    assert _unexpected(caught) == []


# ---------------------------------------------------------------------------------------------- reward


def test_reward_at_global_optimum():
    expected = 15.0 + 8.0 * math.exp(-(3.0**2) / 0.32) - 5.0 * math.exp(-(1.5**2) / 0.18)
    assert reward(np.array([1.5, 0.0, 0.0, 0.0])) == pytest.approx(expected, rel=1e-14)
    assert expected == pytest.approx(15.0, abs=1e-4)


def test_reward_at_local_optimum_with_penalty():
    x = np.array([-1.5, 1.0, -2.0, 0.5])
    expected = 8.0 + 15.0 * math.exp(-(3.0**2) / 0.32) - 5.0 * math.exp(-(1.5**2) / 0.18) - 0.05 * 5.25
    assert reward(x) == pytest.approx(expected, rel=1e-14)


def test_reward_at_barrier():
    bump = math.exp(-(1.5**2) / 0.32)
    assert reward(np.zeros(4)) == pytest.approx(8.0 * bump + 15.0 * bump - 5.0, rel=1e-14)
    assert reward(np.array([0.0, 0.0, 3.0, 0.0])) == pytest.approx(23.0 * bump - 5.0 - 0.45, rel=1e-14)


def test_reward_is_vectorised_and_ignores_x1_in_penalty():
    x = np.random.default_rng(0).normal(size=(3, 5, 4))
    r = reward(x)
    assert r.shape == (3, 5)
    np.testing.assert_allclose(r, [[reward(x[i, j]) for j in range(5)] for i in range(3)], rtol=1e-14)
    assert isinstance(reward(x[0, 0]), float)
    assert reward(np.array([1.5])) == reward(np.array([1.5, 0.0, 0.0, 0.0]))


def test_reward_rejects_scalars():
    with pytest.raises(ValueError, match=r"shape \(\)"):
        reward(np.float64(1.0))


# ---------------------------------------------------------------------------------------------- dynamics


@pytest.mark.parametrize(
    "action_map, drive", [("first", [1, 0, 0, 1, 0, 0, 0, 0]), ("tile", [1, 0, 0, 1, 1, 0, 0, 1])]
)
def test_action_matrix(action_map, drive):
    B = action_matrix(4, 2, action_map)
    np.testing.assert_array_equal(B, np.reshape(drive, (4, 2)))
    assert not B.flags.writeable


@pytest.mark.parametrize("action_map", ["first", "tile"])
def test_noiseless_step_is_exact(action_map):
    env = MultimodalRewardEnv(noise_scale=0.0, action_map=action_map)
    env.reset(seed=3)
    s = env.state
    a = np.array([0.3, -0.7])
    Ba = np.array([0.3, -0.7, 0.0, 0.0]) if action_map == "first" else np.array([0.3, -0.7, 0.3, -0.7])
    obs, r, terminated, truncated, info = env.step(a)
    np.testing.assert_array_equal(env.state, 0.92 * s + 0.15 * Ba)
    np.testing.assert_array_equal(obs, (0.92 * s + 0.15 * Ba).astype(np.float32))
    assert obs.dtype == np.float32 and env.state.dtype == np.float64
    assert r == reward(env.state) == info["env_reward"]
    assert (terminated, truncated) == (False, False)


def test_noisy_step_matches_hand_computation_from_same_stream():
    env = MultimodalRewardEnv()
    env.reset(seed=11)
    s = env.state
    twin = np.random.Generator(np.random.PCG64())
    twin.bit_generator.state = env.np_random.bit_generator.state
    a = np.array([-0.25, 0.9], dtype=np.float32)
    env.step(a)
    xi = twin.standard_normal(4)
    expected = 0.92 * s + 0.15 * np.array([a[0], a[1], 0.0, 0.0], dtype=np.float64) + 0.08 * xi
    np.testing.assert_allclose(env.state, expected, rtol=0, atol=1e-15)


def test_configurable_coefficients():
    env = MultimodalRewardEnv(decay=0.5, action_gain=2.0, noise_scale=0.0)
    env.reset(seed=0)
    s = env.state
    env.step(np.array([1.0, -1.0]))
    np.testing.assert_allclose(env.state, 0.5 * s + 2.0 * np.array([1.0, -1.0, 0.0, 0.0]), atol=1e-15)


@pytest.mark.parametrize("reward_at", ["next", "current"])
def test_reward_location_and_info(reward_at):
    env = MultimodalRewardEnv(reward_at=reward_at, start="deceptive")
    env.reset(seed=5)
    for _ in range(20):
        before = env.state
        _, r, _, _, info = env.step(env.action_space.sample())
        at = env.state if reward_at == "next" else before
        assert r == reward(at) == info["env_reward"]
        assert info["x1"] == at[0]
        assert info["in_global"] == (abs(at[0] - 1.5) < 0.5)
        assert info["in_local"] == (abs(at[0] + 1.5) < 0.5)


def test_global_optimum_is_reachable():
    # Constant a_1 = 0.8 has the noiseless fixed point x_1 = 0.15 * 0.8 / 0.08 = 1.5.
    env = MultimodalRewardEnv(noise_scale=0.0)
    env.reset(seed=0)
    for _ in range(300):
        _, r, _, _, info = env.step(np.array([0.8, 0.0]))
    assert info["in_global"] and r == pytest.approx(15.0, abs=1e-3)


def test_out_of_box_actions_clipped_by_default_and_rejected_otherwise():
    clipped, edge = MultimodalRewardEnv(noise_scale=0.0), MultimodalRewardEnv(noise_scale=0.0)
    clipped.reset(seed=1)
    edge.reset(seed=1)
    clipped.step(np.array([5.0, -3.0]))
    edge.step(np.array([1.0, -1.0]))
    np.testing.assert_array_equal(clipped.state, edge.state)
    strict = MultimodalRewardEnv(clip_actions=False)
    strict.reset(seed=1)
    with pytest.raises(ValueError, match=r"\[-1, 1\]\^2.*5\."):
        strict.step(np.array([5.0, 0.0]))


# ---------------------------------------------------------------------------------------------- resets


def test_start_distributions():
    env = MultimodalRewardEnv(start="deceptive")
    env.reset(seed=0)
    s0 = np.array([env.reset()[0] for _ in range(4000)], dtype=np.float64)
    np.testing.assert_allclose(s0.mean(axis=0), [-1.5, 0, 0, 0], atol=0.01)  # SE 0.1 / sqrt(4000)
    np.testing.assert_allclose(s0.std(axis=0), 0.1, rtol=0.05)
    origin = MultimodalRewardEnv()
    origin.reset(seed=0)
    x1 = [origin.reset()[0][0] for _ in range(2000)]
    assert abs(np.mean(x1)) < 0.01


def test_start_option_overrides_one_episode():
    env = MultimodalRewardEnv()
    obs, info = env.reset(seed=0, options={"start": "deceptive"})
    assert abs(obs[0] + 1.5) < 0.5 and info["in_local"] and info["x1"] == env.state[0]
    obs, _ = env.reset()
    assert abs(obs[0]) < 0.5


def test_seeded_determinism():
    def rollout(seed):
        env = gym.make(ENV_ID)
        env.action_space.seed(seed)
        obs = [env.reset(seed=seed)[0]]
        rewards = []
        for _ in range(50):
            o, r, *_ = env.step(env.action_space.sample())
            obs.append(o)
            rewards.append(r)
        return np.array(obs), np.array(rewards)

    (o1, r1), (o2, r2), (o3, _) = rollout(7), rollout(7), rollout(8)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    assert not np.array_equal(o1, o3)


# ---------------------------------------------------------------------------------------------- bad inputs


@pytest.mark.parametrize(
    "kwargs, bad",
    [
        ({"start": "nowhere"}, "'nowhere'"),
        ({"action_map": "diagonal"}, "'diagonal'"),
        ({"reward_at": "previous"}, "'previous'"),
        ({"noise_scale": -0.1}, "-0.1"),
        ({"d": 1, "m": 2}, "m=2"),
    ],
)
def test_bad_constructor_arguments(kwargs, bad):
    with pytest.raises(ValueError, match=re.escape(bad)):
        MultimodalRewardEnv(**kwargs)


def test_bad_reset_options():
    env = MultimodalRewardEnv()
    with pytest.raises(ValueError, match=re.escape("('origin', 'deceptive'), but is 'nowhere'")):
        env.reset(seed=0, options={"start": "nowhere"})
    with pytest.raises(ValueError, match="horizon"):
        env.reset(seed=0, options={"horizon": 10})


@pytest.mark.parametrize(
    "action, bad", [([np.nan, 0.0], "nan"), ([0.0, np.inf], "inf"), ([0.1, 0.2, 0.3], "(3,)")]
)
def test_bad_actions(action, bad):
    env = MultimodalRewardEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=re.escape(bad)):
        env.step(np.array(action))


def test_step_before_reset():
    with pytest.raises(RuntimeError, match="reset"):
        MultimodalRewardEnv().step(np.zeros(2))


# ---------------------------------------------------------------------------------------------- registration


def test_registered_env_truncates_at_200():
    env = gym.make(ENV_ID)
    assert env.spec.max_episode_steps == agent.HORIZON == 200
    env.reset(seed=0)
    flags = [env.step(env.action_space.sample())[2:4] for _ in range(200)]
    assert flags[:-1] == [(False, False)] * 199
    assert flags[-1] == (False, True)


def test_bare_env_never_ends():
    env = MultimodalRewardEnv()
    env.reset(seed=0)
    assert all(env.step(env.action_space.sample())[2:4] == (False, False) for _ in range(300))


def test_register_twice_is_harmless():
    register_env()
    register_env()
    assert ENV_ID in gym.registry
