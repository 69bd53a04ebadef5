"""Benchmark: the cost of an SB3 seed's per-episode checkpoint at the paper's scale, against a training
episode and against SB3's own (pickle-based) save, measured in the same run.

For SAC and DDPG with the paper's settings (``SB3Agent``, SB3 defaults otherwise: nets [256, 256] and
[400, 300], replay buffer of 1e6), the replay buffer is filled with ``--transitions`` seeded random
transitions (80,000 = 400 episodes x 200 steps, a seed's last episode) and Adam's moments are made
non-zero by a few gradient steps. Then, best and median of ``--repeats``:

* ours: ``agent.state_dict()`` + ``agent.common.checkpoint.write_checkpoint`` (JSON + npz, atomic,
  fsynced), the call ``train_seed`` makes after every episode; and its npz size;
* SB3: ``model.save(zip)`` + ``model.save_replay_buffer(pkl)`` (what SB3 offers; pickles, which this
  project never loads), for scale;
* one training episode: ``agent.learn(1)`` (200 env steps, a gradient step of batch 256 each), timed once
  per repeat after the checkpoints, so the ratio "checkpoint / episode" is the overhead a run pays.

Usage::

    python3 benchmarks/bench_checkpoint.py [--transitions 80000] [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agent.baselines.sb3 import SB3Agent  # noqa: E402
from agent.common.checkpoint import write_checkpoint  # noqa: E402
from agent.common.env import EnvConfig, make_env  # noqa: E402


def _filled_agent(name: str, transitions: int, seed: int = 0) -> SB3Agent:
    cfg = EnvConfig()
    agent = SB3Agent(name, make_env(cfg), seed=seed)
    agent.learn(1)  # warm-up steps, then gradient steps: every optimiser has its moments
    buf = agent.model.replay_buffer
    rng = np.random.default_rng(seed)
    n = int(transitions)
    for field in ("observations", "next_observations", "actions", "rewards"):
        arr = getattr(buf, field)
        arr[:n] = rng.standard_normal(arr[:n].shape).astype(arr.dtype)
    buf.timeouts[:n] = 0.0
    buf.timeouts[cfg.horizon - 1:n:cfg.horizon] = 1.0
    buf.dones[:n] = buf.timeouts[:n]
    buf.pos, buf.full = n, False
    return agent


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _time(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def bench(name: str, transitions: int, repeats: int) -> dict:
    agent = _filled_agent(name, transitions)
    ours, sb3, episode, size = [], [], [], 0
    with tempfile.TemporaryDirectory() as tmp:
        ck = Path(tmp) / "seed_0.json"
        for _ in range(repeats):
            def ours_save():
                record = {"status": "running", "episodes_done": agent.episodes_done}
                write_checkpoint(ck, record, agent.state_dict(), ended=False)
            ours.append(_time(ours_save))
            size = sum(p.stat().st_size for p in Path(tmp).glob("seed_0.*.npz"))

            def sb3_save():
                agent.model.save(Path(tmp) / "model.zip")
                agent.model.save_replay_buffer(Path(tmp) / "buffer.pkl")
            sb3.append(_time(sb3_save))
            episode.append(_time(lambda: agent.learn(1)))
    med = statistics.median
    return {"agent": name, "transitions": transitions, "npz_mb": size / 1e6,
            "ours_s": {"best": min(ours), "median": med(ours)},
            "sb3_save_s": {"best": min(sb3), "median": med(sb3)},
            "episode_s": {"best": min(episode), "median": med(episode)},
            "ours_over_episode": med(ours) / med(episode), "ours_over_sb3": med(ours) / med(sb3)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--transitions", type=int, default=80_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.transitions < 1 or args.repeats < 1:
        parser.error(f"--transitions and --repeats must be >= 1, got {args.transitions}, {args.repeats}")
    rows = [bench(name, args.transitions, args.repeats) for name in ("sac", "ddpg")]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    head = (f"{_cpu()}, {os.cpu_count()} cores, load {load:.1f}; "
            f"{args.transitions} transitions, {args.repeats} repeats (median, best)")
    lines = [head, "| agent | npz (MB) | checkpoint (s) | SB3 save + buffer (s) | episode (s) | "
             "checkpoint / episode | checkpoint / SB3 save |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        o, b, e = r["ours_s"], r["sb3_save_s"], r["episode_s"]
        lines.append(f"| {r['agent']} | {r['npz_mb']:.2f} | {o['median']:.3f} ({o['best']:.3f}) | "
                     f"{b['median']:.3f} ({b['best']:.3f}) | {e['median']:.2f} ({e['best']:.2f}) | "
                     f"{r['ours_over_episode']:.3f} | {r['ours_over_sb3']:.2f} |")
    print("\n".join(lines), file=sys.stderr if args.json else sys.stdout)
    if args.json:
        print(json.dumps({"machine": head, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
