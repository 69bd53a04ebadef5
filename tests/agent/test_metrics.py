import dataclasses
import math

import numpy as np
import pytest
from scipy import integrate, stats

from agent.common.metrics import (
    ROW_KEYS,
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

# ---------------------------------------------------------------------------------------------- records


def _record(**overrides):
    fields = {
        "seed": 1,
        "episode": 2,
        "ret": 3.0,
        "env_return": 2.5,
        "bonus": 0.5,
        "global_rate": 0.25,
        "local_rate": 0.5,
        "entropy": 1.6,
        "steps": 200,
        "wall_time": 0.1,
    }
    return EpisodeMetrics(**{**fields, **overrides})


def test_to_row_keys_and_return_name():
    row = _record().to_row()
    assert (
        tuple(row)
        == ROW_KEYS
        == (
            "seed",
            "episode",
            "return",
            "env_return",
            "bonus",
            "global_rate",
            "local_rate",
            "entropy",
            "steps",
            "wall_time",
        )
    )
    assert row["return"] == 3.0


def test_episode_metrics_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        _record().ret = 0.0


def test_from_steps():
    m = EpisodeMetrics.from_steps(
        0,
        4,
        env_rewards=[1.0, 2.0, 3.0, 4.0],
        bonuses=[0.5] * 4,
        in_global=[True, False, False, False],
        in_local=[0, 1, 1, 0],
        entropies=[1.0, 2.0, 3.0, 2.0],
        wall_time=0.2,
    )
    assert (m.ret, m.env_return, m.bonus) == (12.0, 10.0, 2.0)
    assert (m.global_rate, m.local_rate, m.entropy, m.steps) == (0.25, 0.5, 2.0, 4)
    with pytest.raises(ValueError, match="equal length"):
        EpisodeMetrics.from_steps(0, 0, [1.0], [1.0, 2.0], [0], [0], [0], 0.0)


# ---------------------------------------------------------------------------------------------- entropy


def test_gaussian_entropy_at_paper_diffusion():
    # The FP consistency loss drives sigma^2 -> D = 0.3 (appendix). A 2-D Gaussian policy with that
    # variance has entropy log(2 pi e 0.3) = 1.63 nats, far below the paper's claimed 6.5-nat plateau.
    h = gaussian_entropy([math.sqrt(0.3)] * 2)
    assert h == pytest.approx(math.log(2 * math.pi * math.e * 0.3), rel=1e-14)
    assert h == pytest.approx(1.634, abs=1e-3)


def test_gaussian_entropy_vectorised_and_validated():
    sigma = np.array([[1.0, 2.0], [0.5, 0.5]])
    np.testing.assert_allclose(
        gaussian_entropy(sigma),
        [stats.norm(0, 1).entropy() + stats.norm(0, 2).entropy(), 2 * stats.norm(0, 0.5).entropy()],
    )
    with pytest.raises(ValueError, match="> 0"):
        gaussian_entropy([1.0, 0.0])


def _squashed_entropy_1d(mu, sigma):
    """Reference by quadrature: H(u) + int N(u; mu, sigma) log(1 - tanh(u)^2) du, with
    log(1 - tanh(u)^2) = -2 log cosh(u) = 2 log 2 - 2 |u| - 2 log1p(exp(-2 |u|))."""

    def f(u):
        return stats.norm.pdf(u, mu, sigma) * (
            2 * math.log(2) - 2 * abs(u) - 2 * math.log1p(math.exp(-2 * abs(u)))
        )

    corr, _ = integrate.quad(f, mu - 12 * sigma, mu + 12 * sigma, limit=200)
    return stats.norm(mu, sigma).entropy() + corr


@pytest.mark.parametrize("mu, log_std", [(0.0, 0.0), (1.5, -1.0), (-0.5, 0.5)])
def test_squashed_entropy_matches_quadrature(mu, log_std):
    est = squashed_gaussian_entropy([mu], [log_std], rng=0, n_samples=200_000)
    assert est == pytest.approx(_squashed_entropy_1d(mu, math.exp(log_std)), abs=0.01)


def test_squashed_entropy_below_gaussian_additive_and_seeded():
    mu, log_std = np.array([0.3, -1.0]), np.log([math.sqrt(0.3), 1.0])
    h = squashed_gaussian_entropy(mu, log_std, rng=1, n_samples=100_000)
    assert h < gaussian_entropy(np.exp(log_std))
    assert h == pytest.approx(
        sum(_squashed_entropy_1d(m, math.exp(s)) for m, s in zip(mu, log_std)), abs=0.02
    )
    assert squashed_gaussian_entropy(mu, log_std, rng=np.random.default_rng(1), n_samples=100_000) == h


def test_squashed_entropy_converges():
    ref = _squashed_entropy_1d(0.7, 0.8)
    errors = [
        abs(squashed_gaussian_entropy([0.7], [math.log(0.8)], rng=s, n_samples=n) - ref)
        for n in (100, 100_000)
        for s in range(5)
    ]
    assert np.mean(errors[5:]) < np.mean(errors[:5]) / 5


def test_squashed_entropy_small_sigma_limit_and_batch():
    # For sigma -> 0, u ~ mu and the log-det Jacobian is log(1 - tanh(mu)^2) < 0 (subtracted entropy).
    mu = np.array([[0.0], [2.0]])
    h = squashed_gaussian_entropy(mu, np.full_like(mu, -8.0), rng=0, n_samples=1000)
    assert h.shape == (2,)
    np.testing.assert_allclose(
        h, gaussian_entropy([[math.exp(-8)]] * 2) + np.log1p(-(np.tanh(mu[:, 0]) ** 2)), atol=1e-3
    )


def test_uniform_and_ou_entropies():
    assert uniform_box_entropy([-1.0, -1.0], [1.0, 1.0]) == pytest.approx(2 * math.log(2))
    var = 0.2**2 / (2 * 0.15)
    assert ou_stationary_entropy([0.2, 0.2], theta=0.15) == pytest.approx(
        math.log(2 * math.pi * math.e * var)
    )
    # SB3's discretisation is an AR(1) with coefficient 1 - theta dt and innovation variance sigma^2 dt.
    rho, q = 1 - 0.15 * 1e-2, 0.2**2 * 1e-2
    assert ou_stationary_entropy(0.2, 0.15, dt=1e-2) == pytest.approx(
        0.5 * math.log(2 * math.pi * math.e * q / (1 - rho**2))
    )
    with pytest.raises(ValueError, match="high > low"):
        uniform_box_entropy([1.0], [1.0])


# ---------------------------------------------------------------------------------------------- Table 1


def test_table1_metrics_on_synthetic_run():
    returns = np.concatenate([np.full(320, -100.0), np.arange(80.0)])
    rates = np.concatenate([np.zeros(320), np.full(80, 0.5)])
    steps = np.full(400, 200)
    steps[0] = 100
    out = table1_metrics(returns, rates, steps=steps)
    assert out["mean_return"] == pytest.approx(39.5)
    assert out["std_return"] == pytest.approx(np.std(np.arange(80.0)))
    assert out["peak"] == 79.0
    assert out["global_rate"] == 0.5
    per_step = np.concatenate([[-1.0], np.full(319, -0.5), np.arange(80.0) / 200])
    assert out["sample_efficiency"] == pytest.approx(per_step.mean())


def test_table1_sample_efficiency_matches_paper_scale():
    # A run whose every episode returns -670.4 in 200 steps has per-step reward -3.352 (paper: -3.319).
    out = table1_metrics(np.full(400, -670.4), np.zeros(400))
    assert out["sample_efficiency"] == pytest.approx(-3.352)


def test_table1_metrics_validation():
    with pytest.raises(ValueError, match="equal length"):
        table1_metrics(np.zeros(100), np.zeros(99))
    with pytest.raises(ValueError, match=r"\[1, 50\].*80"):
        table1_metrics(np.zeros(50), np.zeros(50))


# ---------------------------------------------------------------------------------------------- seeds


def test_iqm_known_arrays():
    assert iqm(np.arange(1.0, 9.0)) == 4.5
    assert iqm([-100.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 100.0]) == 1.5
    np.testing.assert_allclose(iqm(np.array([np.arange(1.0, 9.0), np.arange(8.0)]), axis=1), [4.5, 3.5])


def test_bootstrap_one_task_is_plain_bootstrap():
    x = np.random.default_rng(0).normal(size=10)
    point, low, high = stratified_bootstrap_ci(x, reps=500, rng=42)
    gen = np.random.default_rng(42)
    boot = iqm(x[gen.integers(0, 10, size=(500, 10))], axis=1)
    assert point == iqm(x)
    assert (low, high) == tuple(np.percentile(boot, [2.5, 97.5]))
    assert low <= point <= high


@pytest.mark.parametrize("statistic", [iqm, np.mean, np.median])
def test_bootstrap_over_all_replicates_at_once_equals_replicate_by_replicate(statistic):
    """A statistic that takes ``axis=`` (the IQM, np.mean, np.median) computes its replicates in one
    call over a (reps, runs) array; one that does not (here a wrapper) takes the row-by-row path: both
    give the same interval, bit for bit."""
    gen = np.random.default_rng(3)
    for k in range(12):
        scores = {f"task{j}": gen.normal(size=int(gen.integers(1, 12))) * 10.0 ** int(gen.integers(-3, 4))
                  for j in range(int(gen.integers(1, 4)))}
        reps = int(gen.integers(1, 300))
        assert (stratified_bootstrap_ci(scores, statistic, reps=reps, rng=k)
                == stratified_bootstrap_ci(scores, lambda x: statistic(x), reps=reps, rng=k))


@pytest.mark.slow
def test_bootstrap_is_deterministic_and_stratified():
    scores = np.random.default_rng(1).normal(size=(5, 3)) + np.arange(3)
    a = stratified_bootstrap_ci(scores, rng=7)
    assert a == stratified_bootstrap_ci(scores, rng=np.random.default_rng(7))
    assert a != stratified_bootstrap_ci(scores, rng=8)
    assert a == stratified_bootstrap_ci({f"task{j}": scores[:, j] for j in range(3)}, rng=7)
    assert a[1] <= a[0] <= a[2]
    # Stratification: a task's runs only ever come from that task, so the mean's bootstrap
    # distribution is degenerate when every task has identical runs.
    const = np.tile([1.0, 5.0, 9.0], (4, 1))
    assert stratified_bootstrap_ci(const, np.mean, reps=50, rng=0) == (5.0, 5.0, 5.0)


def test_bootstrap_unequal_runs_and_validation():
    point, low, high = stratified_bootstrap_ci(
        {"a": [1.0, 2.0, 3.0], "b": [10.0, 11.0]}, np.mean, reps=200, rng=0
    )
    assert point == pytest.approx(5.4) and low <= point <= high
    with pytest.raises(ValueError, match="confidence"):
        stratified_bootstrap_ci(np.ones(3), confidence=1.5, rng=0)


@pytest.mark.slow
def test_aggregate_seeds():
    x = np.array([1200.0, 1300.0, 900.0, 1500.0, 1250.0, 1100.0, 40.0, 1400.0])
    out = aggregate_seeds(x, rng=0)
    assert set(out) == {"iqm", "ci_low", "ci_high", "mean", "n_seeds"}
    assert out["n_seeds"] == 8 and out["mean"] == x.mean()
    assert out["iqm"] == pytest.approx(np.mean(np.sort(x)[2:6]))
    assert out["ci_low"] <= out["iqm"] <= out["ci_high"]
    assert out == aggregate_seeds(x, rng=0)
