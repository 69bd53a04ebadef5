"""SB3 seeds (sac, ddpg, sac-fp) resume mid-seed bit for bit, without pickle.

Tiny budgets: 30-step episodes, nets of 16 x 16, learning from step 40 with batches of 16, so the
episodes cross the warm-up, train, and the resumed ones draw from restored RNGs and replay buffers."""

import dataclasses
import json
import shutil
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from agent.baselines.sb3 import ENTROPY_EVERY, SB3Agent
from agent.common import checkpoint
from agent.common.env import make_env
from agent.common.rundir import read_episodes
from agent.config import RunConfig, TrainConfig
from agent.reproduce.provenance import machine_info
from agent.training import train
from tests.agent.configs import train_config
from tests.agent.test_training import _rows, sigkill_and_resume

CFG = dict(horizon=30, backend="exact")
AGENTS = ["sac", "ddpg", "sac-fp"]
COMMITTED = Path(__file__).resolve().parents[2] / "docs" / "results" / "full" / "runs"


def kw():
    """Fresh each time: SB3 writes into policy_kwargs."""
    return {"learning_starts": 40, "batch_size": 16, "policy_kwargs": {"net_arch": [16, 16]}}


def _no_wall(pairs):
    out = []
    for metrics, extra in pairs:
        row = metrics.to_row()
        row.pop("wall_time")
        out.append((row, extra))
    return out


def _single_call(agent: SB3Agent, episodes: int):
    """The driving of SB3 before checkpoints existed: one model.learn over all episodes, the episode's rows
    taken at its last step (before SB3 stores that transition), stopping after the last episode."""
    from stable_baselines3.common.callbacks import BaseCallback

    got = []

    class Collect(BaseCallback):
        def _on_training_start(self):
            self.buf = {k: [] for k in ("r", "bonus", "g", "l", "x1", "ent", "var")}
            self.t0 = time.perf_counter()

        def _on_step(self):
            info, b = self.locals["infos"][0], self.buf
            for key, value in (("r", info["env_reward"]), ("bonus", info.get("fp_bonus", 0.0)),
                               ("g", info["in_global"]), ("l", info["in_local"]), ("x1", info["x1"])):
                b[key].append(value)
            if agent.algorithm.samples_states and (len(b["r"]) - 1) % ENTROPY_EVERY == 0:
                h, var = agent._state_exploration(self.model._last_obs)
                b["ent"].append(h)
                b["var"].append(var)
            if not self.locals["dones"][0]:
                return True
            got.append(agent._end_episode(b, self.t0))
            agent.episodes_done += 1
            self._on_training_start()
            return agent.episodes_done < episodes

    agent.model.learn(total_timesteps=episodes * CFG["horizon"], callback=Collect(), progress_bar=False)
    return _no_wall(got)


def _learn(agent: SB3Agent, episodes: int, stop_after: int | None = None):
    got = []

    def cb(metrics, extra):
        got.append((metrics, extra))
        return stop_after is None or len(got) < stop_after

    agent.learn(episodes, callback=cb)
    return _no_wall(got)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ddpg"])
def test_committed_quick_rows_are_reproduced(tmp_path, name):
    """The committed quick-scale runs were written by the single model.learn call: their first two
    episodes (paper settings, SB3 defaults: one learn boundary crossed, where DDPG's OU noise is reset
    once more) come out of today's code unchanged. (sac: the tiny-net test above; both agents' whole
    12-episode quick seeds were checked once the same way.)

    Bit for bit on the CPU model that wrote them (run_meta.json's machine); on another, torch's kernels
    take other SIMD paths (measured: an AMD EPYC without AVX-512 against the Intel Xeon that wrote them
    gives returns 0.3 % apart in episode 0, 4e-6 in episode 1, the same visitation), so there the rows
    must agree to 2 % and the visitation counts to 5 % of the steps."""
    src = COMMITTED.parents[1] / "quick" / "runs" / f"{name}-origin"
    old = json.loads((src / "config.json").read_text())
    config, _ = TrainConfig.from_record(old)
    train(config, RunConfig(2, [0], tmp_path, progress=False))
    committed = [r for r in read_episodes(src / "episodes.csv") if r["seed"] == "0"][:2]
    for r in committed:
        r.pop("wall_time")
    header, *vis = (src / "visitation.csv").read_text().splitlines()
    vis = [line for line in vis if line.startswith("0,")][:2]
    want = (committed, "\n".join([header, *vis]) + "\n")
    got = _rows(tmp_path)
    writer = json.loads((COMMITTED.parents[1] / "quick" / "run_meta.json").read_text())["machine"]["cpu"]
    if machine_info()["cpu"] == writer:
        assert got == want
        return
    assert [r.keys() for r in got[0]] == [r.keys() for r in want[0]]
    for g, w in zip(got[0], want[0], strict=True):
        for key in ("seed", "episode", "steps"):
            assert g[key] == w[key]
        assert {k: float(v) for k, v in g.items()} == pytest.approx({k: float(v) for k, v in w.items()},
                                                                     rel=0.02, abs=1e-9)
    got_vis = np.loadtxt(got[1].splitlines()[1:], delimiter=",", ndmin=2)
    want_vis = np.loadtxt(vis, delimiter=",", ndmin=2)
    assert got[1].splitlines()[0] == header and got_vis.shape == want_vis.shape
    steps = float(committed[0]["steps"])
    assert np.all(np.abs(got_vis[:, 2:] - want_vis[:, 2:]).sum(axis=1) <= 0.05 * steps)


def _agent(name, seed=3):
    config = train_config(name, sb3=kw(), **CFG)
    return SB3Agent(name, make_env(config.env), config.algorithm, seed=seed, env_config=config.env)


@pytest.mark.parametrize("name", AGENTS)
@pytest.mark.slow
def test_one_learn_call_per_episode_gives_the_rows_of_one_call_for_all(name):
    """The committed 10-seed results were made by one model.learn call per seed: the per-episode calls
    that make checkpoints consistent must not change a row."""
    reference = _single_call(_agent(name), 4)
    assert len(reference) == 4 and len({r["return"] for r, _ in reference}) == 4
    assert _learn(_agent(name), 4) == reference


@pytest.mark.parametrize("name", AGENTS)
@pytest.mark.slow
def test_state_dict_into_a_fresh_agent_continues_bit_for_bit(name):
    """Stop after 2 of 4 episodes (callback returns False), carry the state through the npz format into a
    new agent (fresh torch/numpy RNG draws in between), and the last 2 episodes equal an unbroken run's."""
    full = _learn(_agent(name), 4)
    first = _agent(name)
    head = _learn(first, 4, stop_after=2)
    json_state, arrays = checkpoint.split_arrays(first.state_dict())
    json_state = json.loads(json.dumps(json_state))  # what the JSON file holds
    state = checkpoint.join_arrays(json_state, {k: np.array(v) for k, v in arrays.items()})
    np.random.default_rng(0).random(5)
    np.random.random(7)
    import torch

    torch.rand(3)
    second = _agent(name)
    second.load_state_dict(state)
    assert second.episodes_done == 2
    tail = _learn(second, 2)
    assert head + tail == full
    other = _agent(name, seed=4)
    with pytest.raises(ValueError, match="seed 4"):
        other.load_state_dict(state)


def _interrupting(monkeypatch, seed, episode):
    original = SB3Agent.learn

    def dying(self, total_episodes, callback=None):
        def cb(m, e):
            callback(m, e)
            if self.seed == seed and m.episode == episode:
                raise KeyboardInterrupt

        return original(self, total_episodes, cb)

    monkeypatch.setattr(SB3Agent, "learn", dying)


@pytest.mark.parametrize("name", AGENTS)
@pytest.mark.slow
def test_kill_and_resume_equals_uninterrupted(tmp_path, monkeypatch, name):
    train(train_config(name, sb3=kw(), **CFG), RunConfig(4, [0, 1], tmp_path / "full", progress=False))
    part = tmp_path / "part"
    with monkeypatch.context() as mp:
        _interrupting(mp, 1, 1)
        with pytest.raises(KeyboardInterrupt):
            train(train_config(name, sb3=kw(), **CFG), RunConfig(4, [0, 1], part, progress=False))
    ck = json.loads((part / "checkpoints" / "seed_1.json").read_text())
    assert ck["status"] == "running" and ck["episodes_done"] == 2 and ck["arrays"]["file"] == "seed_1.2.npz"
    assert sorted(p.name for p in (part / "checkpoints").iterdir()) == ["seed_0.json", "seed_1.2.npz",
                                                                       "seed_1.json"]
    with open(part / "episodes.csv", "a") as f:  # a kill between the row and the checkpoint
        f.write(open(tmp_path / "full" / "episodes.csv").read().splitlines()[7] + "\n")
    (part / "checkpoints" / "seed_1.3.npz.tmp").write_bytes(b"torn")  # a kill mid-write of the next npz
    train(train_config(name, sb3=kw(), **CFG), RunConfig(4, [0, 1], part, resume=True, progress=False))
    assert _rows(part) == _rows(tmp_path / "full")
    assert json.loads((part / "summary.json").read_text()) == json.loads(
        (tmp_path / "full" / "summary.json").read_text())
    # finished seeds keep no arrays: nothing of MB size stays in a finished run
    assert sorted(p.name for p in (part / "checkpoints").iterdir()) == ["seed_0.json", "seed_1.json"]
    assert json.loads((part / "checkpoints" / "seed_1.json").read_text())["agent_state"] is None


@pytest.mark.slow
def test_killed_parallel_run_resumes_from_the_npz(tmp_path, monkeypatch):
    """jobs=2 (workers as threads here, so that the patch reaches them): a worker's checkpoint and npz land
    in out/checkpoints, the resumed task carries the arrays, and the finished run holds no npz."""
    from concurrent.futures import ThreadPoolExecutor

    from agent import parallel

    train(train_config("ddpg", sb3=kw(), **CFG), RunConfig(3, [0, 1], tmp_path / "full", progress=False))
    part = tmp_path / "part"
    threads = lambda max_workers, mp_context: ThreadPoolExecutor(1)  # noqa: E731
    monkeypatch.setattr(parallel, "ProcessPoolExecutor", threads)
    with monkeypatch.context() as mp:
        _interrupting(mp, 1, 0)
        with pytest.raises(KeyboardInterrupt):
            train(train_config("ddpg", sb3=kw(), **CFG), RunConfig(3, [0, 1], part, progress=False, jobs=2))
    assert (part / "checkpoints" / "seed_1.1.npz").exists()
    train(train_config("ddpg", sb3=kw(), **CFG),
          RunConfig(3, [0, 1], part, resume=True, progress=False, jobs=2))
    assert _rows(part) == _rows(tmp_path / "full")
    assert sorted(p.name for p in (part / "checkpoints").iterdir()) == ["seed_0.json", "seed_1.json"]


@pytest.mark.slow
def test_old_format_checkpoint_restarts_its_seed(tmp_path, monkeypatch):
    """A running checkpoint from before SB3 state was saved (agent_state null, no npz) restarts that seed
    from scratch; so does one whose npz is lost (a RuntimeWarning names it); rows end as uninterrupted."""
    train(train_config("sac", sb3=kw(), **CFG), RunConfig(3, [0], tmp_path / "full", progress=False))
    for case in ("old", "lost"):
        part = tmp_path / case
        with monkeypatch.context() as mp:
            _interrupting(mp, 0, 1)
            with pytest.raises(KeyboardInterrupt):
                train(train_config("sac", sb3=kw(), **CFG), RunConfig(3, [0], part, progress=False))
        ck_path = part / "checkpoints" / "seed_0.json"
        (part / "checkpoints" / "seed_0.2.npz").unlink()
        if case == "old":
            ck_path.write_text(json.dumps({"status": "running", "episodes_done": 2, "agent_state": None}))
            train(train_config("sac", sb3=kw(), **CFG), RunConfig(3, [0], part, resume=True, progress=False))
        else:
            with pytest.warns(RuntimeWarning, match=r"seed_0\.2\.npz is missing; seed 0 restarts"):
                train(train_config("sac", sb3=kw(), **CFG),
                      RunConfig(3, [0], part, resume=True, progress=False))
        assert _rows(part) == _rows(tmp_path / "full")


@pytest.mark.parametrize("in_flight", [False, True], ids=["as-committed", "last-seed-in-flight"])
@pytest.mark.parametrize("key", ["sac-origin", "ddpg-origin"])
@pytest.mark.slow
def test_resuming_a_copy_of_a_committed_sb3_run_keeps_config_and_finished_seeds(tmp_path, monkeypatch, key,
                                                                                  in_flight):
    """A committed full-scale SB3 run resumes with the same config.json record, keeps its finished
    seeds, and restarts its unfinished ones from scratch: a running seed's checkpoint holds either
    agent_state null (as the old code wrote it) or arrays in an .npz that is not committed (a clean
    clone lacks it; the copy here drops it, as the training of this checkout may be writing one).
    A run whose seeds have all ended trains nothing. The committed runs are complete, so the
    in-flight case turns the copy's last seed back into a running one (agent_state null, its rows
    kept), as a stop mid-seed leaves it. Training is replaced by a recorder: no seed is trained here."""
    import agent.training as training

    src = COMMITTED / key
    out = tmp_path / key
    shutil.copytree(src, out, ignore=shutil.ignore_patterns("*.npz", "*.npz.tmp"))  # as in a clean clone
    old = json.loads((out / "config.json").read_text())
    if in_flight:
        ck_path = out / "checkpoints" / f"seed_{old['seeds'][-1]}.json"
        ck = json.loads(ck_path.read_text())
        ck_path.write_text(json.dumps({**ck, "status": "running", "agent_state": None}))
    cks = {int(p.stem.split("_")[1]): json.loads(p.read_text()) for p in (out / "checkpoints").glob("*.json")}
    finished = [s for s in old["seeds"] if cks.get(s, {}).get("status") == "finished"]
    assert finished and all(cks[s]["agent_state"] is None for s in finished)
    running = [s for s in cks if s not in finished]
    assert all(cks[s]["agent_state"] is None or not (out / "checkpoints" / cks[s]["arrays"]["file"]).exists()
               for s in running)
    tasks = []

    class Recorded(Exception):
        pass

    def recorder(task, *args, **kwargs):
        tasks.append(task)
        raise Recorded

    monkeypatch.setattr(training, "train_seed", recorder)
    config, run = TrainConfig.from_record(old)
    complete = len(finished) == len(old["seeds"])
    with warnings.catch_warnings():  # a running seed whose arrays are missing restarts, with a warning
        warnings.filterwarnings("ignore", r".*\.npz is missing; seed \d+ restarts", RuntimeWarning)
        if complete:
            train(config, dataclasses.replace(run, out=out, resume=True, progress=False))
        else:
            with pytest.raises(Recorded):
                train(config, dataclasses.replace(run, out=out, resume=True, progress=False))
    new = json.loads((out / "config.json").read_text())
    new.pop("versions")
    # settings added since the run was written are recorded at their defaults (mirror: the fair test's
    # control, off); every other key is the committed record's
    added = {k: v for k, v in new["config"].items() if k not in old["config"]}
    assert added == {k: v for k, v in {"mirror": False}.items() if k not in old["config"]}
    new["config"] = {k: v for k, v in new["config"].items() if k in old["config"]}
    assert new == {k: v for k, v in old.items() if k != "versions"}
    if complete:
        assert tasks == []
    else:
        first = next(s for s in old["seeds"] if s not in finished)
        assert tasks[0].seed == first and tasks[0].checkpoint is None
    rows = read_episodes(out / "episodes.csv")
    per_seed = {s: sum(r["seed"] == str(s) for r in rows) for s in old["seeds"]}
    assert per_seed == {s: (cks[s]["episodes_done"] if s in finished else 0) for s in old["seeds"]}


def test_checkpoint_arrays_round_trip_and_refusals(tmp_path):
    state = {"a": np.arange(6, dtype=np.float32).reshape(2, 3), "b": [1, {"c": np.array([True, False])}],
             "d": None, "e": 0.1}
    ck_path = tmp_path / "seed_0.json"
    checkpoint.write_checkpoint(ck_path, {"status": "running", "episodes_done": 5}, state, ended=False)
    ck = json.loads(ck_path.read_text())
    assert ck["agent_state"]["b"][1]["c"] == {"__npz__": "b/1/c"} and ck["arrays"]["file"] == "seed_0.5.npz"
    back = checkpoint.read_agent_state(ck_path, ck)
    assert back["a"].dtype == np.float32 and np.array_equal(back["a"], state["a"])
    assert back["b"][1]["c"].tolist() == [True, False] and back["e"] == 0.1 and back["d"] is None
    checkpoint.write_checkpoint(ck_path, {"status": "running", "episodes_done": 6}, state, ended=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seed_0.6.npz", "seed_0.json"]
    ck = json.loads(ck_path.read_text())
    data = bytearray((tmp_path / "seed_0.6.npz").read_bytes())
    data[len(data) // 2] ^= 0xFF  # one byte changed
    (tmp_path / "seed_0.6.npz").write_bytes(bytes(data))
    with pytest.raises(ValueError, match=r"seed_0\.6\.npz is not the arrays file"):
        checkpoint.read_agent_state(ck_path, ck)
    checkpoint.write_checkpoint(ck_path, {"status": "finished", "episodes_done": 7}, state, ended=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seed_0.json"]
    assert json.loads(ck_path.read_text()) == {"status": "finished", "episodes_done": 7, "agent_state": None}
    with pytest.raises(ValueError, match="is missing"):
        checkpoint.read_agent_state(ck_path, ck)
    with pytest.raises(ValueError, match="__npz__"):
        checkpoint.split_arrays({"x": {"__npz__": 1}})
    plain = {"w": [0.5, 1.5]}  # a JSON-only state (QuantFPFlow, Random) is written as before
    checkpoint.write_checkpoint(ck_path, {"status": "finished", "episodes_done": 1}, plain, ended=True)
    assert json.loads(ck_path.read_text()) == {"status": "finished", "episodes_done": 1, "agent_state": plain}


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.parametrize("name", ["sac-fp"])
def test_sigkill_at_random_moments_and_resume_equals_uninterrupted(tmp_path, name):
    """Real kills of an SB3 run (sac-fp: SAC plus the bonus wrapper, the largest state), resumed each time."""
    out = sigkill_and_resume(tmp_path, name, CFG, [0, 1], 4, agent_kwargs=kw(), launches=2, seed=7)
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["seed_0.json", "seed_1.json"]
