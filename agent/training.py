"""One training loop and one writer for every agent: ``train(agent_name, config, seeds, episodes, out_dir)``.

Files in ``out_dir``:

* ``config.json``: the run (agent, seeds, the full QuantFPFlowConfig with the effective episode count,
  the agent's hyperparameters, env settings, the visitation bins ``"visitation": {"low": -3.0,
  "high": 3.0, "bins": 60}``) plus library versions (not compared on resume).
* ``episodes.csv``: one row per finished episode (``CSV_COLUMNS``), appended with flush + fsync as the
  episode ends; floats are written with ``repr`` (exact round trip).
* ``visitation.csv``: one row per finished episode (``VISITATION_COLUMNS``: ``seed,episode,below,b0,...,
  b59,above``, integers), appended right after the episode's episodes.csv row, with flush + fsync: the
  histogram of x_1 of the states the episode's rewards were evaluated at (the state the global/local
  rates use), bin k counting ``edges[k] <= x_1 < edges[k + 1]`` for ``edges = linspace(low, high,
  bins + 1)``, ``below`` counting x_1 < low and ``above`` x_1 >= high; a row sums to the episode's
  ``steps``. ``read_visitation`` reads it back.
* ``checkpoints/seed_<s>.json``: written atomically (tmp + fsync + os.replace) after every episode
  (after both CSV rows): status (running / finished / stopped), episodes done and, for QuantFPFlow and
  Random, the agent's full state (parameters, density cache, bit-generator states of the agent and the
  env; JSON, no pickle). A run killed at any moment loses at most the episode in flight, and
  ``resume=True`` continues to the same rows in both CSVs as an uninterrupted run (``wall_time``
  aside): rows of episodes past a seed's checkpoint are dropped from both files on resume. A resume
  may extend the run by more seeds (the old seed list a prefix of the new one, everything else equal):
  the seeds already there are kept and the new ones trained, with the rows those of a run of all seeds.
* ``summary.json`` (written when the run ends; a resumed run rewrites it): per seed ``table1_metrics``
  over env returns (final min(80, n) episodes) plus status;
  across seeds ``aggregate_seeds`` (IQM, stratified bootstrap CI, rng 0) of the final mean return and
  of the final global rate.

Rows are ordered by seed, in the order of ``seeds``, then by episode, however the run was executed.

Seeds in parallel (``agent.parallel``): ``jobs > 1`` trains seeds side by side in spawned processes,
each appending its rows to ``out_dir/.seeds/seed_<s>/{episodes,visitation}.csv`` (the same writer and
fsync as above) and writing its checkpoint to ``checkpoints/seed_<s>.json``; when a seed ends, the
parent merges its rows into the two CSVs (atomic rewrite, rows in the order above) and deletes its
staging folder. While such a run is going, the CSVs hold the seeds that ended; a resume (serial or
parallel) first merges whatever staging rows a killed run left. ``ray_address`` runs each seed as a
Ray task (any node; nothing is written there): the task returns the seed's rows and final checkpoint
and the parent writes and merges them, so a killed Ray run loses the seeds in flight, not only their
current episode. Either way the CSVs (``wall_time`` aside) equal a serial run's.

SB3 agents (sac, ddpg) are not resumed mid-seed: SB3's ``model.save`` zip holds pickled parts and
this project never loads pickles from disk, so on resume their unfinished seeds are re-run from
scratch (their rows dropped first) and finished seeds are kept.

A ``TrainingStopped`` (non-finite parameters, sigma overflow, a zero density) ends that seed: its
finished episodes stay in the CSVs, its checkpoint is marked "stopped" with the message, the
message is printed, the other seeds go on, and ``summary["stopped"]`` lists it.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import platform
import shutil
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm

from agent.config import QuantFPFlowConfig
from agent.env import ENV_ID, register_env
from agent.metrics import ROW_KEYS, aggregate_seeds, table1_metrics
from agent.quantfpflow import EXTRA_KEYS, QuantFPFlow, TrainingStopped
from qfp_circuits.backends import make_backend
from qfp_circuits.paths import output_dir, read_json

__all__ = ["AGENTS", "CSV_COLUMNS", "VISITATION", "VISITATION_COLUMNS", "make_agent", "make_env",
           "read_episodes", "read_visitation", "train", "train_seed", "visitation_counts"]

AGENTS = ("quantfpflow", "sac", "ddpg", "random", "sac-fp")
CSV_COLUMNS = (*ROW_KEYS, *EXTRA_KEYS)
RESUMABLE = ("quantfpflow", "random")
SB3_AGENTS = ("sac", "ddpg", "sac-fp")
"""Agents built on stable-baselines3 (not resumed mid-seed; ``agent_kwargs`` go to SB3)."""
FINAL_EPISODES = 80
"""Table 1 averages over the final 80 episodes (fewer if a seed has fewer)."""
VISITATION = {"low": -3.0, "high": 3.0, "bins": 60}
"""Bins of the per-episode x_1 visitation histogram: ``bins`` equal bins on [low, high) (= fp_domain)."""
VISITATION_COLUMNS = ("seed", "episode", "below", *(f"b{k}" for k in range(VISITATION["bins"])), "above")
STAGING = ".seeds"
"""Folder of out_dir where parallel workers append their seeds' rows until the parent merges them."""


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
    from agent.baselines import RandomAgent, SB3Agent

    if agent_name == "random":
        return RandomAgent(env, config, seed=seed)
    return SB3Agent(agent_name, env, config, seed=seed, backend=backend, **agent_kwargs)


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for pkg in ("quantfpflow", "numpy", "scipy", "gymnasium", "stable-baselines3", "torch"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _agent_hyperparameters(agent_name: str, config: QuantFPFlowConfig, agent_kwargs: dict) -> dict[str, Any]:
    from agent import baselines

    if agent_name == "quantfpflow":
        return {"backend": config.backend, "backend_knobs": config.backend_knobs(), "variant": config.variant}
    if agent_name == "sac":
        return {**baselines.SAC_KWARGS, **agent_kwargs, "sb3_defaults": "all other SAC arguments"}
    if agent_name == "sac-fp":
        return {**baselines.SAC_KWARGS, **agent_kwargs, "sb3_defaults": "all other SAC arguments",
                "fp_bonus": {"alpha": config.alpha, "backend": config.backend,
                             "backend_knobs": config.backend_knobs(), "bonus_at": config.bonus_at}}
    if agent_name == "ddpg":
        return {"ou_sigma": baselines.OU_SIGMA, "ou_theta": baselines.OU_THETA, "ou_dt": baselines.OU_DT,
                **agent_kwargs, "sb3_defaults": "all other DDPG arguments"}
    return {"action_distribution": "uniform on [-1, 1]^m"}


def _diff_keys(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            key = f"{prefix}.{k}" if prefix else str(k)
            out += [key] if (k not in a or k not in b) else _diff_keys(a[k], b[k], key)
        return out
    return [] if a == b else [prefix]


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _format(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(int(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value))


def read_episodes(path) -> list[dict[str, str]]:
    """episodes.csv as a list of dicts of strings (empty if the file does not exist)."""
    return _read_csv(path)


def _read_csv(path) -> list[dict[str, str]]:
    path = Path(path)
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def visitation_edges(low: float = VISITATION["low"], high: float = VISITATION["high"],
                     bins: int = VISITATION["bins"]) -> np.ndarray:
    """The ``bins + 1`` bin edges ``linspace(low, high, bins + 1)`` of the visitation histogram."""
    if not (int(bins) == bins and bins >= 1 and np.isfinite(low) and np.isfinite(high) and low < high):
        raise ValueError(f"need an int bins >= 1 and finite low < high, but bins={bins!r}, low={low!r}, "
                         f"high={high!r}")
    return np.linspace(float(low), float(high), int(bins) + 1)


def visitation_counts(x1, edges: np.ndarray | None = None) -> np.ndarray:
    """``[below, b_0, ..., b_{bins-1}, above]`` (int64, length bins + 2) of the values ``x1``: b_k counts
    ``edges[k] <= x < edges[k + 1]``, below ``x < edges[0]``, above ``x >= edges[-1]``."""
    edges = visitation_edges() if edges is None else np.asarray(edges, dtype=np.float64)
    x = np.asarray(x1, dtype=np.float64).ravel()
    if not np.all(np.isfinite(x)):
        raise ValueError(f"x1 must be finite, but has {int(np.sum(~np.isfinite(x)))} non-finite values")
    idx = np.searchsorted(edges, x, side="right")  # 0: below, k + 1: bin k, len(edges): above
    return np.bincount(idx, minlength=edges.size + 1).astype(np.int64)


def read_visitation(path) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """(bin_edges, {seed: int64 array [episode, bins + 2]}) from visitation.csv (or its run folder).

    Columns of each array are ``below, b0, ..., b{bins-1}, above``; row i is episode i. The edges come
    from the run's config.json ``"visitation"`` entry (``VISITATION`` if there is none).
    """
    path = Path(path)
    if path.is_dir():
        path = path / "visitation.csv"
    cfg_path = path.with_name("config.json")
    spec = json.loads(cfg_path.read_text()).get("visitation", VISITATION) if cfg_path.exists() else VISITATION
    edges = visitation_edges(spec["low"], spec["high"], spec["bins"])
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[int(v) for v in row] for row in reader], dtype=np.int64)
    expected = ["seed", "episode", "below", *(f"b{k}" for k in range(edges.size - 1)), "above"]
    if header != expected:
        raise ValueError(f"{path}: header has {len(header)} columns, expected {len(expected)} "
                         f"(seed, episode, below, b0..b{edges.size - 2}, above) for the bins in config.json")
    out: dict[int, np.ndarray] = {}
    data = data.reshape(-1, len(expected))
    for seed in dict.fromkeys(data[:, 0].tolist()):
        mine = data[data[:, 0] == seed]
        mine = mine[np.argsort(mine[:, 1], kind="stable")]
        if not np.array_equal(mine[:, 1], np.arange(len(mine))):
            raise ValueError(f"{path}: seed {seed} has episodes {mine[:, 1].tolist()}, "
                             f"not 0..{len(mine) - 1}")
        out[int(seed)] = mine[:, 2:]
    return edges, out


def _csv_text(rows: list[dict[str, str]], columns=CSV_COLUMNS) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def _ordered(rows: list[dict[str, str]], seeds: list[int], done: dict[int, int]) -> list[dict[str, str]]:
    """The rows of ``seeds`` with episode < done[seed], one per (seed, episode) (the first), in the order
    of ``seeds`` then episode. A torn row (a kill mid-write: fields missing) is dropped."""
    rank = {s: i for i, s in enumerate(seeds)}
    unique: dict[tuple[int, int], dict[str, str]] = {}
    for r in rows:
        if None in r or None in r.values():
            continue
        try:
            key = (int(r["seed"]), int(r["episode"]))
        except ValueError:
            continue
        if key[0] in rank and key[1] < done.get(key[0], 0):
            unique.setdefault(key, r)
    return [unique[k] for k in sorted(unique, key=lambda k: (rank[k[0]], k[1]))]


def staging_dir(out, seed: int) -> Path:
    """Where a parallel worker appends seed ``seed``'s rows: ``out/.seeds/seed_<seed>``."""
    return Path(out) / STAGING / f"seed_{seed}"


def merge_rows(out, seeds: list[int], done: dict[int, int], staged_seeds: list[int] | None = None) -> None:
    """Merge the staged rows of ``staged_seeds`` (default: every folder in ``out/.seeds``) into
    episodes.csv and visitation.csv, keeping one row per (seed, episode < done[seed]) in the file order
    (atomic rewrites), then delete those staging folders."""
    out = Path(out)
    if staged_seeds is None:
        staged = sorted((out / STAGING).glob("seed_*")) if (out / STAGING).exists() else []
    else:
        staged = [staging_dir(out, s) for s in staged_seeds]
    for name, columns in (("episodes.csv", CSV_COLUMNS), ("visitation.csv", VISITATION_COLUMNS)):
        rows = _read_csv(out / name)
        for folder in staged:
            rows += _read_csv(folder / name)
        _atomic_write(out / name, _csv_text(_ordered(rows, seeds, done), columns))
    for folder in staged:  # only once both files hold their rows
        shutil.rmtree(folder)
    if (out / STAGING).exists() and not any((out / STAGING).iterdir()):
        (out / STAGING).rmdir()


def _start_csv(path: Path, columns) -> None:
    if not path.exists():
        _atomic_write(path, _csv_text([], columns))


def _summary(rows: list[dict[str, str]], seeds: list[int], status: dict[int, dict]) -> dict[str, Any]:
    per_seed: dict[str, Any] = {}
    finals, rates = [], []
    for seed in seeds:
        mine = [r for r in rows if int(r["seed"]) == seed]
        entry: dict[str, Any] = {"status": status.get(seed, {}).get("status", "not started"),
                                 "episodes": len(mine)}
        if status.get(seed, {}).get("message"):
            entry["message"] = status[seed]["message"]
        if mine:
            env_ret = np.array([float(r["env_return"]) for r in mine])
            glob = np.array([float(r["global_rate"]) for r in mine])
            steps = np.array([float(r["steps"]) for r in mine])
            entry["table1_metrics"] = table1_metrics(env_ret, glob, final=min(FINAL_EPISODES, len(mine)),
                                                     steps=steps)
            entry["final_sigma_sq"] = float(mine[-1]["sigma_sq"])
            entry["oracle_queries"] = int(sum(int(r["oracle_queries"]) for r in mine))
            entry["out_of_domain_steps"] = int(sum(int(r["out_of_domain_steps"]) for r in mine))
            finals.append(entry["table1_metrics"]["mean_return"])
            rates.append(entry["table1_metrics"]["global_rate"])
        per_seed[str(seed)] = entry
    across = {}
    if finals:
        across = {"mean_return": aggregate_seeds(finals, rng=0), "global_rate": aggregate_seeds(rates, rng=0),
                  "note": f"per-seed values over the final min({FINAL_EPISODES}, n) episodes"}
    stopped = {str(s): v["message"] for s, v in status.items() if v.get("status") == "stopped"}
    return {"per_seed": per_seed, "across_seeds": across, "stopped": stopped}


def train(agent_name: str, config: QuantFPFlowConfig, seeds, episodes: int | None, out_dir,
          resume: bool = False, progress: bool = True, agent_kwargs: dict | None = None, jobs: int = 1,
          ray_address: str | None = None) -> dict[str, Any]:
    """Train ``agent_name`` for ``episodes`` (default ``config.episodes``) per seed, writing ``out_dir``.

    ``jobs > 1`` trains up to ``jobs`` seeds at once in local processes; ``ray_address`` ("local" for a
    new local Ray instance, "auto", "ray://host:port" or a cluster address, as ``ray.init`` takes it)
    runs each seed as a Ray task (needs ``pip install quantfpflow[distributed]``). The files equal a
    serial run's either way (``wall_time`` aside). Refuses an ``out_dir`` holding a run unless ``resume``
    and the runs match (ValueError naming the differing keys). Returns the summary (also written to
    summary.json).
    """
    if agent_name not in AGENTS:
        raise ValueError(f"unknown agent {agent_name!r}; choose one of {AGENTS}")
    if not isinstance(config, QuantFPFlowConfig):
        raise ValueError(f"config must be a QuantFPFlowConfig, but is {type(config).__name__}")
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0:
        raise ValueError(f"seeds must be distinct ints >= 0, at least one, but are {seeds!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
        raise ValueError(f"jobs must be an int >= 1, but is {jobs!r}")
    if ray_address is not None and (not isinstance(ray_address, str) or not ray_address):
        raise ValueError(f"ray_address must be a non-empty string such as 'local', 'auto' or "
                         f"'ray://host:port', but is {ray_address!r}")
    if ray_address is not None and jobs != 1:
        raise ValueError(f"pass jobs > 1 (local processes) or ray_address (Ray schedules the seeds on its "
                         f"cluster's CPUs), not both; got jobs={jobs} and ray_address={ray_address!r}")
    if ray_address is not None:
        from agent.parallel import import_ray

        import_ray()  # before anything is written: ImportError naming the extra if Ray is missing
    if episodes is not None:
        config = dataclasses.replace(config, episodes=episodes)
    agent_kwargs = dict(agent_kwargs or {})
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"output directory {out} is a file; choose a directory")
    run = {"agent": agent_name, "seeds": seeds, "config": config.to_dict(),
           "agent_hyperparameters": _agent_hyperparameters(agent_name, config, agent_kwargs),
           "env": {"id": ENV_ID, "d": config.state_dim, "m": config.action_dim, "start": config.start,
                   "max_episode_steps": config.horizon},
           "visitation": dict(VISITATION)}
    cfg_path, csv_path, vis_path = out / "config.json", out / "episodes.csv", out / "visitation.csv"
    if not cfg_path.exists() and any(p.exists() for p in (csv_path, vis_path, out / "checkpoints")):
        raise ValueError(f"{out} holds episodes or checkpoints but no config.json saying what run they "
                         f"belong to; choose another output directory")
    created = [p for p in (out, out / "checkpoints") if not p.exists()]
    if cfg_path.exists():
        old = read_json(cfg_path)
        old.pop("versions", None)
        if not resume:
            raise ValueError(f"{out} already holds a run (config.json); pass resume=True (--resume) to "
                             f"continue it, or choose another output directory")
        if isinstance(old.get("config"), dict) and set(old["config"]) < set(run["config"]):
            # written before a config field existed: new fields are added with the old behaviour as
            # their default, so the missing ones take their defaults
            old["config"] = QuantFPFlowConfig.from_dict(old["config"]).to_dict()
        diff = _diff_keys(old, json.loads(json.dumps(run)))
        if diff == ["seeds"] and old["seeds"] == seeds[:len(old["seeds"])]:
            diff = []  # the same run extended by more seeds: the finished ones are kept
        if diff:
            raise ValueError(f"cannot resume {out}: its config.json differs from this run in {diff}")
    else:  # a new run: fail here, before anything is written, if the first seed cannot even be built
        _check_buildable(agent_name, config, seeds[0], agent_kwargs)
    fresh = not cfg_path.exists()
    try:
        output_dir(out)  # a folder that cannot be created or written is named, not a bare OSError
        (out / "checkpoints").mkdir(exist_ok=True)
        _atomic_write(cfg_path, json.dumps({**run, "versions": _versions()}, indent=2))
        return _train_into(out, agent_name, config, seeds, resume, progress, agent_kwargs, jobs, ray_address)
    except BaseException:
        staged = [f for f in (out / STAGING).glob("seed_*/episodes.csv")] if (out / STAGING).exists() else []
        if fresh and not _read_csv(csv_path) and not any(_read_csv(f) for f in staged):
            # nothing was trained: leave nothing that would make a corrected command "resume" this one
            for path in (cfg_path, csv_path, vis_path, out / "summary.json"):
                path.unlink(missing_ok=True)
            shutil.rmtree(out / "checkpoints", ignore_errors=True)
            shutil.rmtree(out / STAGING, ignore_errors=True)
            for path in reversed(created):
                if path.exists() and not any(path.iterdir()):
                    path.rmdir()
        raise


def _check_buildable(agent_name: str, config: QuantFPFlowConfig, seed: int, agent_kwargs: dict) -> None:
    """Build the env and the agent of one seed once and throw them away: bad knobs, a missing extra or
    a density backend over the memory limit fail before a run directory is written."""
    env = make_env(config)
    try:
        make_agent(agent_name, env, config, seed, **agent_kwargs)
    finally:
        env.close()


def _train_into(out: Path, agent_name: str, config: QuantFPFlowConfig, seeds: list[int], resume: bool,
                progress: bool, agent_kwargs: dict, jobs: int, ray_address: str | None) -> dict[str, Any]:
    csv_path, vis_path = out / "episodes.csv", out / "visitation.csv"

    # ---- reconcile what is on disk (including a killed parallel run's staging rows) with the checkpoints
    status: dict[int, dict] = {}
    states: dict[int, dict | None] = {}
    done: dict[int, int] = {}
    for seed in seeds:
        ck_path = out / "checkpoints" / f"seed_{seed}.json"
        ck = read_json(ck_path) if (resume and ck_path.exists()) else None
        if ck is None:
            done[seed] = 0
        elif ck["status"] in ("finished", "stopped") or agent_name in RESUMABLE:
            done[seed] = int(ck["episodes_done"])
        else:  # an unfinished SB3 seed restarts from scratch
            done[seed] = 0
        if done[seed] == 0:
            ck = None
        states[seed] = ck
        if ck is not None:
            status[seed] = {"status": ck["status"], "message": ck.get("message")}
    if not resume:
        for path in (csv_path, vis_path):
            path.unlink(missing_ok=True)
        shutil.rmtree(out / STAGING, ignore_errors=True)
    merge_rows(out, seeds, done)
    keys = [[(r["seed"], r["episode"]) for r in _read_csv(p)] for p in (csv_path, vis_path)]
    for seed in seeds:
        have = sum(1 for s, _ in keys[0] if s == str(seed))
        if have < done[seed]:
            raise ValueError(f"cannot resume {out}: checkpoints/seed_{seed}.json says {done[seed]} episodes "
                             f"are done but episodes.csv holds {have} of seed {seed}; a file was edited or "
                             f"lost, so start the run afresh in another directory")
    if keys[0] != keys[1]:
        raise ValueError(f"cannot resume {out}: episodes.csv and visitation.csv hold different episodes "
                         f"below the checkpoints ({len(keys[0])} and {len(keys[1])} rows); a file was edited "
                         f"or lost, so start the run afresh in another directory")

    pending = [s for s in seeds if states[s] is None or states[s]["status"] not in ("finished", "stopped")]
    tasks = [SeedTask(agent_name, config, s, states[s], agent_kwargs) for s in pending]
    bar = tqdm(total=len(seeds) * config.episodes, initial=len(keys[0]), disable=not progress,
               desc=agent_name, unit="ep")
    try:
        if ray_address is not None or jobs > 1:
            from agent import parallel

            def on_seed_end(seed: int, result: dict) -> None:
                done[seed] = result["episodes_done"]
                merge_rows(out, seeds, done, staged_seeds=[seed])
                _record(status, seed, result, bar)

            if ray_address is not None:
                parallel.run_on_ray(tasks, out, ray_address, bar, on_seed_end)
            else:
                parallel.run_in_processes(tasks, out, jobs, bar, on_seed_end)
        else:
            # one backend for all seeds: the circuit backend simulates each distinct circuit once and
            # re-samples its shots per call with the caller's seed, so sharing it changes no result
            backend = (make_backend(config.backend, **config.backend_knobs())
                       if agent_name in ("quantfpflow", "sac-fp") and tasks else None)
            for task in tasks:
                status[task.seed] = {"status": "running"}
                _record(status, task.seed, train_seed(task, out, backend=backend, bar=bar), bar)
    finally:
        bar.close()
    summary = _summary(read_episodes(csv_path), seeds, status)
    _atomic_write(out / "summary.json", json.dumps(summary, indent=2))
    return summary


def _record(status: dict[int, dict], seed: int, result: dict, bar) -> None:
    status[seed] = {"status": result["status"], "message": result.get("message")}
    if result["status"] == "stopped":
        bar.write(result["message"], file=sys.stderr)


@dataclasses.dataclass(frozen=True)
class SeedTask:
    """One seed's share of a run: what ``train_seed`` needs (picklable, for worker processes)."""

    agent_name: str
    config: QuantFPFlowConfig
    seed: int
    checkpoint: dict | None
    """The seed's checkpoint to continue from (None: from scratch)."""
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
    ep_path, vis_path = rows_dir / "episodes.csv", rows_dir / "visitation.csv"
    _start_csv(ep_path, CSV_COLUMNS)
    _start_csv(vis_path, VISITATION_COLUMNS)
    edges = visitation_edges()
    env = make_env(config)
    agent = make_agent(agent_name, env, config, seed, backend=backend, **task.agent_kwargs)
    done = 0
    if ck is not None:
        agent.load_state_dict(ck["agent_state"])
        done = int(ck["episodes_done"])
    resumable = hasattr(agent, "state_dict")
    last = {"episodes_done": done, "agent_state": ck["agent_state"] if ck else None}

    with open(ep_path, "a", newline="") as f_ep, open(vis_path, "a", newline="") as f_vis:
        ep_writer = csv.DictWriter(f_ep, fieldnames=CSV_COLUMNS, lineterminator="\n")
        vis_writer = csv.writer(f_vis, lineterminator="\n")

        def on_episode(metrics, extra) -> bool:
            row = {**metrics.to_row(), **extra}
            ep_writer.writerow({k: _format(row[k]) for k in CSV_COLUMNS})
            f_ep.flush()
            os.fsync(f_ep.fileno())
            counts = visitation_counts(extra["x1"], edges)
            assert counts.sum() == metrics.steps
            vis_writer.writerow([seed, metrics.episode, *counts.tolist()])
            f_vis.flush()
            os.fsync(f_vis.fileno())
            last["episodes_done"] = metrics.episode + 1
            last["agent_state"] = agent.state_dict() if resumable else None
            fin = last["episodes_done"] >= config.episodes
            _atomic_write(ck_path, json.dumps({"status": "finished" if fin else "running", **last}))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(seed=seed, ret=f"{metrics.ret:.1f}", glob=f"{metrics.global_rate:.2f}")
            return True

        try:
            agent.learn(config.episodes - done, callback=on_episode)
        except TrainingStopped as exc:
            msg = str(exc)
            _atomic_write(ck_path, json.dumps({"status": "stopped", "message": msg, **last}))
            return {"status": "stopped", "episodes_done": last["episodes_done"], "message": msg}
        finally:
            env.close()
    return {"status": "finished", "episodes_done": last["episodes_done"]}
