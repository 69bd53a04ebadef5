"""Per-episode metrics, Table 1's summary, policy entropies and across-seed statistics.

Policy entropy, as logged in ``EpisodeMetrics.entropy``: the entropy in nats of the action
distribution at the visited states, averaged over the episode's steps;

* for a Gaussian policy N(mu, diag sigma^2) in closed form (``gaussian_entropy``);
* for SAC's tanh-squashed Gaussian (what SB3's SAC policy samples) by the change-of-variables
  formula with Monte Carlo over K samples (``squashed_gaussian_entropy``);
* for DDPG with Ornstein-Uhlenbeck noise, the entropy of the noise's stationary Gaussian,
  variance sigma_OU^2 / (2 theta) per action dim (``ou_stationary_entropy``), since the policy
  itself is deterministic (the clip to the action box is ignored);
* for Random, the uniform on [-1, 1]^m: m log 2 (``uniform_box_entropy``).

Across seeds we follow Agarwal et al. (2021), "Deep RL at the edge of the statistical precipice":
the interquartile mean (IQM) with a stratified percentile-bootstrap confidence interval.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable, Mapping

import numpy as np
from scipy import stats

from agent.common import paper
from qfp_circuits.rng import as_generator

Rng = np.random.Generator | int


@dataclasses.dataclass(frozen=True)
class EpisodeMetrics:
    """One training episode's record; ``to_row()`` gives a flat dict for CSV logging."""

    seed: int
    """Training seed of the run."""
    episode: int
    """Episode index within the run (0-based)."""
    ret: float
    """Return the agent optimised: env_return + bonus (equal to env_return without a bonus)."""
    env_return: float
    """Sum of the environment reward, eq. (reward), over the episode."""
    bonus: float
    """Sum of the exploration bonus alpha log(1 / rho*(s)), eq. (bonus); 0 for the baselines."""
    global_rate: float
    """Fraction of steps with |x_1 - 1.5| < 0.5 (Table 1's "Glob. rate")."""
    local_rate: float
    """Fraction of steps with |x_1 + 1.5| < 0.5."""
    entropy: float
    """Policy entropy in nats at the visited states, averaged over the episode (module docstring)."""
    steps: int
    """Number of steps in the episode."""
    wall_time: float
    """Wall-clock seconds spent on the episode."""

    def to_row(self) -> dict[str, float | int]:
        """Keys seed, episode, return, env_return, bonus, global_rate, local_rate, entropy, steps,
        wall_time."""
        row = dataclasses.asdict(self)
        row["return"] = row.pop("ret")
        return {k: row[k] for k in ROW_KEYS}

    @classmethod
    def without_bonus(cls, env_rewards, in_global, in_local, entropies, seed: int, episode: int,
                      wall_time: float) -> EpisodeMetrics:
        """``from_steps`` for an agent without an exploration bonus (the baselines)."""
        n = len(env_rewards)
        return cls.from_steps(seed, episode, np.asarray(env_rewards), np.zeros(n), np.asarray(in_global),
                              np.asarray(in_local), np.asarray(entropies), wall_time)

    @classmethod
    def from_steps(
        cls,
        seed: int,
        episode: int,
        env_rewards: np.ndarray,
        bonuses: np.ndarray,
        in_global: np.ndarray,
        in_local: np.ndarray,
        entropies: np.ndarray,
        wall_time: float,
    ) -> EpisodeMetrics:
        """Build the record from per-step arrays of equal length (the ``info`` fields of the env)."""
        arrays = [
            np.asarray(a, dtype=np.float64) for a in (env_rewards, bonuses, in_global, in_local, entropies)
        ]
        lengths = {a.shape for a in arrays}
        if len(lengths) != 1 or arrays[0].ndim != 1 or arrays[0].size == 0:
            raise ValueError(
                f"per-step arrays must be 1-D, non-empty and of equal length, but have shapes {lengths}"
            )
        env_r, bonus, glob, loc, ent = arrays
        return cls(
            seed=int(seed),
            episode=int(episode),
            ret=float(env_r.sum() + bonus.sum()),
            env_return=float(env_r.sum()),
            bonus=float(bonus.sum()),
            global_rate=float(glob.mean()),
            local_rate=float(loc.mean()),
            entropy=float(ent.mean()),
            steps=int(env_r.size),
            wall_time=float(wall_time),
        )


ROW_KEYS = (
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


# ---------------------------------------------------------------------------------------------- entropy


def gaussian_entropy(sigma) -> float | np.ndarray:
    """Entropy in nats of N(mu, diag sigma^2): sum_i 0.5 log(2 pi e sigma_i^2) over the last axis."""
    sigma = np.asarray(sigma, dtype=np.float64)
    if sigma.ndim == 0 or not np.all(sigma > 0):
        raise ValueError(f"sigma must have shape (..., m) with all entries > 0, but is {sigma!r}")
    h = np.sum(0.5 * np.log(2 * np.pi * np.e * sigma**2), axis=-1)
    return float(h) if h.ndim == 0 else h


def _log1m_tanh_sq(u: np.ndarray) -> np.ndarray:
    """log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)), stable for large |u|."""
    return 2.0 * (np.log(2.0) - u - np.logaddexp(0.0, -2.0 * u))


def squashed_gaussian_entropy(mu, log_std, rng: Rng, n_samples: int = 4096) -> float | np.ndarray:
    """Monte Carlo entropy in nats of a = tanh(u), u ~ N(mu, diag exp(log_std)^2), per leading index.

    Change of variables: p_a(a) = p_u(u) / |det da/du| with da/du = diag(1 - tanh(u)^2), so

        H(a) = -E[log p_a(a)] = H(u) + E[sum_i log(1 - tanh(u_i)^2)].

    The log-det Jacobian term is *added*; it is <= 0, so H(a) <= H(u) (squashing onto (-1, 1)
    only loses entropy). Equivalently SB3 *subtracts* sum log(1 - tanh^2) from log p_u to get
    log p_a. H(u) is exact; the expectation uses ``n_samples`` draws from ``rng`` (standard error
    ~ std / sqrt(n_samples)). ``mu`` and ``log_std`` broadcast; shapes (..., m) give results (...).
    """
    if int(n_samples) != n_samples or n_samples < 1:
        raise ValueError(f"n_samples must be a positive integer, but is {n_samples!r}")
    mu, log_std = np.broadcast_arrays(np.asarray(mu, dtype=np.float64), np.asarray(log_std, dtype=np.float64))
    if mu.ndim == 0 or not (np.all(np.isfinite(mu)) and np.all(np.isfinite(log_std))):
        raise ValueError(f"mu and log_std must be finite with shape (..., m), but are {mu!r}, {log_std!r}")
    sigma = np.exp(log_std)
    u = mu + sigma * as_generator(rng).standard_normal((int(n_samples), *mu.shape))
    correction = np.mean(np.sum(_log1m_tanh_sq(u), axis=-1), axis=0)
    h = gaussian_entropy(sigma) + correction
    return float(h) if np.ndim(h) == 0 else h


def ou_stationary_entropy(sigma, theta: float = 0.15, dt: float | None = None) -> float:
    """Entropy in nats of the stationary law of Ornstein-Uhlenbeck exploration noise, per dim of sigma.

    Continuous time (``dt=None``): variance sigma^2 / (2 theta). For SB3's discretisation
    x' = x - theta x dt + sigma sqrt(dt) N(0, 1) (defaults theta=0.15, dt=1e-2) the exact
    stationary variance is sigma^2 / (2 theta - theta^2 dt).
    """
    sigma = np.atleast_1d(np.asarray(sigma, dtype=np.float64))
    if not (theta > 0 and (dt is None or 0 < theta * dt < 2)):
        raise ValueError(f"need theta > 0 and 0 < theta*dt < 2, but theta={theta!r}, dt={dt!r}")
    var = sigma**2 / (2 * theta - (0.0 if dt is None else theta**2 * dt))
    return float(gaussian_entropy(np.sqrt(var)))


def uniform_box_entropy(low, high) -> float:
    """Entropy in nats of the uniform distribution on the box [low, high]: sum_i log(high_i - low_i)."""
    low, high = np.broadcast_arrays(np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64))
    if not np.all(high > low):
        raise ValueError(f"need high > low in every dim, but low={low!r}, high={high!r}")
    return float(np.sum(np.log(high - low)))


# ---------------------------------------------------------------------------------------------- Table 1


def table1_metrics(returns, global_rates, final: int = paper.FINAL_EPISODES,
                   steps=paper.HORIZON) -> dict[str, float]:
    """Table 1's columns from one run's per-episode arrays (in training order).

    * ``mean_return``, ``std_return``: mean and std (ddof=0) of the return over the final ``final``
      episodes ("averaged over final 80 episodes"). Pass env returns (eq. (reward)) so that methods
      with and without an exploration bonus compare.
    * ``peak``: the largest episode return over all episodes.
    * ``global_rate``: mean per-episode global-optimum rate over the final ``final`` episodes.
    * ``sample_efficiency``: our reading, mean over *all* episodes of return / steps, i.e. the mean
      per-step reward over training. The paper does not define it; its values match this
      (QuantFPFlow 5.877 vs 1295.7 / 200 = 6.48 late in training; Random -3.319 vs -670.4 / 200).

    ``steps`` is the episode length, a scalar or one per episode.
    """
    returns = np.asarray(returns, dtype=np.float64)
    global_rates = np.asarray(global_rates, dtype=np.float64)
    steps = np.broadcast_to(np.asarray(steps, dtype=np.float64), returns.shape)
    if returns.ndim != 1 or returns.shape != global_rates.shape:
        raise ValueError(
            f"returns and global_rates must be 1-D of equal length, "
            f"but have shapes {returns.shape} and {global_rates.shape}"
        )
    if int(final) != final or not 1 <= final <= returns.size:
        raise ValueError(f"final must be an integer in [1, {returns.size}], but is {final!r}")
    if not np.all((global_rates >= 0) & (global_rates <= 1)) or not np.all(steps > 0):
        raise ValueError("global_rates must lie in [0, 1] and steps must be > 0")
    tail = returns[-final:]
    return {
        "mean_return": float(tail.mean()),
        "std_return": float(tail.std()),
        "peak": float(returns.max()),
        "global_rate": float(global_rates[-final:].mean()),
        "sample_efficiency": float(np.mean(returns / steps)),
    }


# ---------------------------------------------------------------------------------------------- seeds


def resampled_t_intervals(values, n: int, reps: int, gen: np.random.Generator,
                          confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``reps`` simulated experiments of ``n`` values drawn with replacement from ``values`` (``gen``):
    (the samples, shape (reps, n); the low and the high end of each one's Student-t interval of the mean
    at ``confidence``). What coverage and power checks of the t interval resample."""
    x = np.asarray(values, dtype=np.float64)
    samples = x[gen.integers(0, x.size, size=(reps, n))]
    mean, sd = samples.mean(axis=1), samples.std(axis=1, ddof=1)
    half = stats.t.ppf(0.5 + confidence / 2, n - 1) * sd / np.sqrt(n)
    return samples, mean - half, mean + half


def iqm(x, axis=None) -> float | np.ndarray:
    """Interquartile mean: the mean of the middle 50 % (scipy.stats.trim_mean(x, 0.25))."""
    m = stats.trim_mean(np.asarray(x, dtype=np.float64), 0.25, axis=axis)
    return float(m) if np.ndim(m) == 0 else m


def _over_rows(statistic, samples: np.ndarray) -> np.ndarray | None:
    """``statistic`` of each row of ``samples`` in one call, where it takes numpy's ``axis=`` (iqm,
    np.mean, np.median: the same numbers as row by row, the IQM ~200x faster); None where it does not."""
    try:
        if "axis" not in inspect.signature(statistic).parameters:
            return None
    except (TypeError, ValueError):  # no signature to read (some builtins)
        return None
    out = np.asarray(statistic(samples, axis=1), dtype=np.float64)
    return out if out.shape == samples.shape[:1] else None


def stratified_bootstrap_ci(
    scores: Mapping[str, np.ndarray] | np.ndarray,
    statistic: Callable[[np.ndarray], float] = iqm,
    reps: int = 2000,
    confidence: float = 0.95,
    *,
    rng: Rng,
) -> tuple[float, float, float]:
    """Point estimate and percentile-bootstrap interval of ``statistic`` (Agarwal et al. 2021).

    ``scores`` is a 2-D array (runs x tasks), a 1-D array (runs of one task), or a mapping
    task -> 1-D array of runs (tasks may have different run counts). Each replicate resamples runs
    with replacement within each task independently, pools all tasks' scores into one 1-D array and
    applies ``statistic`` to it; with one task this is the plain bootstrap over seeds.
    Returns (point, low, high).
    """
    if isinstance(scores, Mapping):
        groups = [np.asarray(v, dtype=np.float64).ravel() for v in scores.values()]
    else:
        arr = np.asarray(scores, dtype=np.float64)
        if arr.ndim not in (1, 2):
            raise ValueError(f"scores must be 1-D or 2-D (runs x tasks), but has shape {arr.shape}")
        groups = [arr] if arr.ndim == 1 else list(arr.T)
    if not groups or any(g.size == 0 for g in groups):
        raise ValueError("every task needs at least one run")
    if int(reps) != reps or reps < 1 or not 0 < confidence < 1:
        raise ValueError(
            f"need reps >= 1 and 0 < confidence < 1, but reps={reps!r}, confidence={confidence!r}"
        )
    gen = as_generator(rng)
    point = float(statistic(np.concatenate(groups)))
    # row r: replicate r, every task's resampled runs pooled (the tasks' draws in order, as above)
    samples = np.concatenate([g[gen.integers(0, g.size, size=(int(reps), g.size))] for g in groups], axis=1)
    boot = _over_rows(statistic, samples)
    if boot is None:
        boot = np.array([statistic(row) for row in samples])
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(boot, [tail, 100 - tail])
    return point, float(low), float(high)


def aggregate_seeds(per_seed_final_returns, rng: Rng, reps: int = 2000, confidence: float = 0.95) -> dict:
    """IQM with a bootstrap CI over seeds, plus the mean: keys iqm, ci_low, ci_high, mean, n_seeds."""
    x = np.asarray(per_seed_final_returns, dtype=np.float64)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"per_seed_final_returns must be a non-empty 1-D array, but has shape {x.shape}")
    point, low, high = stratified_bootstrap_ci(x, iqm, reps, confidence, rng=rng)
    return {"iqm": point, "ci_low": low, "ci_high": high, "mean": float(x.mean()), "n_seeds": int(x.size)}


def run_summary(rows, seeds, status) -> dict:
    """summary.json of a run directory from its episodes.csv rows (dicts of strings), its ``seeds`` and
    each seed's checkpoint ``{"status": ..., "message": ...}``: per seed ``table1_metrics`` over env
    returns (final min(80, n) episodes), final sigma^2, oracle queries and out-of-domain steps; across
    seeds ``aggregate_seeds`` of the final mean return and global rate; the stopped seeds' messages."""
    per_seed: dict = {}
    finals, rates = [], []
    for seed in seeds:
        mine = [r for r in rows if int(r["seed"]) == seed]
        entry: dict = {"status": status.get(seed, {}).get("status", "not started"), "episodes": len(mine)}
        if status.get(seed, {}).get("message"):
            entry["message"] = status[seed]["message"]
        if mine:
            env_ret = np.array([float(r["env_return"]) for r in mine])
            glob = np.array([float(r["global_rate"]) for r in mine])
            steps = np.array([float(r["steps"]) for r in mine])
            final = min(paper.FINAL_EPISODES, len(mine))
            entry["table1_metrics"] = table1_metrics(env_ret, glob, final=final, steps=steps)
            entry["final_sigma_sq"] = float(mine[-1]["sigma_sq"])
            entry["oracle_queries"] = int(sum(int(r["oracle_queries"]) for r in mine))
            entry["out_of_domain_steps"] = int(sum(int(r["out_of_domain_steps"]) for r in mine))
            finals.append(entry["table1_metrics"]["mean_return"])
            rates.append(entry["table1_metrics"]["global_rate"])
        per_seed[str(seed)] = entry
    across = {}
    if finals:
        across = {"mean_return": aggregate_seeds(finals, rng=0), "global_rate": aggregate_seeds(rates, rng=0),
                  "note": f"per-seed values over the final min({paper.FINAL_EPISODES}, n) episodes"}
    stopped = {str(s): v["message"] for s, v in status.items() if v.get("status") == "stopped"}
    return {"per_seed": per_seed, "across_seeds": across, "stopped": stopped}
