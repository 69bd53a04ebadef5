import argparse
import json
import re

import numpy as np
import pytest

from agent.cli import add_train_parser, config_from_args, run_train
from agent.common.env import EnvConfig, make_env
from agent.common.rundir import (
    CSV_COLUMNS,
    VISITATION_COLUMNS,
    read_episodes,
    read_visitation,
    visitation_counts,
    visitation_edges,
)
from agent.config import RunConfig
from agent.quantfpflow import QuantFPFlow
from agent.training import train
from qfp_circuits.cli import main
from tests.agent.configs import train_config

CFG = dict(backend="circuit", variant="corrected", eval_qubits=5, shots=4)


def _rows(out):
    """episodes.csv without wall_time, plus visitation.csv's text: what must match across runs."""
    rows = read_episodes(out / "episodes.csv")
    for r in rows:
        r.pop("wall_time")
    return rows, (out / "visitation.csv").read_text()


def _check_visitation_sums(out):
    """Every visitation row sums to its episode's steps, and both files hold the same episodes."""
    steps = {
        (int(r["seed"]), int(r["episode"])): int(r["steps"]) for r in read_episodes(out / "episodes.csv")
    }
    _, vis = read_visitation(out / "visitation.csv")
    assert {(s, e) for s, a in vis.items() for e in range(len(a))} == set(steps)
    for seed, counts in vis.items():
        assert counts.dtype == np.int64 and counts.shape[1] == 62 and counts.min() >= 0
        assert counts.sum(axis=1).tolist() == [steps[seed, e] for e in range(len(counts))]


@pytest.mark.slow
def test_writes_config_episodes_summary(tmp_path):
    summary = train(train_config("quantfpflow", **CFG), RunConfig(2, [0, 1], tmp_path, progress=False))
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert cfg["agent"] == "quantfpflow" and cfg["seeds"] == [0, 1]
    assert cfg["config"]["episodes"] == 2 and cfg["config"]["variant"] == "corrected"
    assert cfg["config"]["backend"] == "circuit" and "numpy" in cfg["versions"]
    header = (tmp_path / "episodes.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == CSV_COLUMNS
    rows = read_episodes(tmp_path / "episodes.csv")
    assert [(r["seed"], r["episode"]) for r in rows] == [("0", "0"), ("0", "1"), ("1", "0"), ("1", "1")]
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(summary))
    assert set(summary["per_seed"]["0"]["table1_metrics"]) == {
        "mean_return",
        "std_return",
        "peak",
        "global_rate",
        "sample_efficiency",
    }
    assert summary["across_seeds"]["mean_return"]["n_seeds"] == 2 and summary["stopped"] == {}
    ck = json.loads((tmp_path / "checkpoints" / "seed_1.json").read_text())
    assert ck["status"] == "finished" and ck["episodes_done"] == 2
    assert cfg["visitation"] == {"low": -3.0, "high": 3.0, "bins": 60}
    lines = (tmp_path / "visitation.csv").read_text().splitlines()
    assert lines[0] == "seed,episode,below," + ",".join(f"b{k}" for k in range(60)) + ",above"
    assert tuple(lines[0].split(",")) == VISITATION_COLUMNS and len(lines) == 5
    assert [tuple(line.split(",")[:2]) for line in lines[1:]] == [
        ("0", "0"),
        ("0", "1"),
        ("1", "0"),
        ("1", "1"),
    ]
    _check_visitation_sums(tmp_path)
    edges, vis = read_visitation(tmp_path)  # the run folder works too
    assert np.array_equal(edges, np.linspace(-3, 3, 61)) and sorted(vis) == [0, 1]
    assert vis[1].shape == (2, 62)


def test_visitation_counts_bins_and_edges():
    edges = visitation_edges()
    x = [-3.5, -3.0, -2.95, edges[1], 0.0, 2.95, 2.99, 3.0, 7.0, -1e-12]
    c = visitation_counts(x, edges)
    assert c.shape == (62,) and c.sum() == len(x)
    assert c[0] == 1 and c[-1] == 2  # x < -3: below; x >= 3: above
    assert c[1] == 2 and c[2] == 1  # bin 0 is [edges[0], edges[1]): -3.0 and -2.95; edges[1] opens bin 1
    assert c[1 + 29] == 1 and c[1 + 30] == 1 and c[1 + 59] == 2  # -1e-12 in bin 29, 0.0 in bin 30
    assert visitation_counts([], edges).tolist() == [0] * 62
    with pytest.raises(ValueError, match="finite"):
        visitation_counts([0.0, float("nan")])
    with pytest.raises(ValueError, match="low < high"):
        visitation_edges(1.0, -1.0, 60)


def test_visitation_equals_histogram_of_rerun_trajectory(tmp_path):
    """Random with seed 5: re-run its env by hand (same seed derivation) and histogram x_1 of s_{t+1}."""
    cfg = dict(horizon=50, start="deceptive")
    train(train_config("random", **cfg), RunConfig(3, [5], tmp_path, progress=False))
    edges, vis = read_visitation(tmp_path / "visitation.csv")
    env_config = EnvConfig(horizon=50, start="deceptive")
    env = make_env(env_config).unwrapped
    ss_action, ss_env, _ = np.random.SeedSequence(5).spawn(3)
    rng = np.random.default_rng(ss_action)
    env.reset(seed=int(ss_env.generate_state(1)[0]))
    for episode in range(3):
        if episode:
            env.reset()
        x1 = []
        for _ in range(env_config.horizon):
            env.step(rng.uniform(-1.0, 1.0, env_config.action_dim))
            x1.append(env.state[0])  # reward_at="next": the reward is evaluated at s_{t+1}
        x1 = np.array(x1)
        inside = x1[(x1 >= -3) & (x1 < 3)]
        expected = [
            int(np.sum(x1 < -3)),
            *np.histogram(inside, bins=np.linspace(-3, 3, 61))[0].tolist(),
            int(np.sum(x1 >= 3)),
        ]
        assert vis[5][episode].tolist() == expected
    assert vis[5][:, 1 + 10 : 1 + 20].sum() > 0  # deceptive start: x_1 near -1.5


@pytest.mark.slow
def test_seeded_determinism(tmp_path):
    train(train_config("quantfpflow", **CFG), RunConfig(3, [3], tmp_path / "a", progress=False))
    train(train_config("quantfpflow", **CFG), RunConfig(3, [3], tmp_path / "b", progress=False))
    train(train_config("quantfpflow", **CFG), RunConfig(3, [4], tmp_path / "c", progress=False))
    assert _rows(tmp_path / "a") == _rows(tmp_path / "b")
    assert [r["return"] for r in _rows(tmp_path / "a")[0]] != [r["return"] for r in _rows(tmp_path / "c")[0]]
    assert _rows(tmp_path / "a")[1] != _rows(tmp_path / "c")[1]


@pytest.mark.parametrize("agent_name", ["quantfpflow", "random"])
@pytest.mark.slow
def test_kill_and_resume_equals_uninterrupted(tmp_path, monkeypatch, agent_name):
    train(train_config(agent_name, **CFG), RunConfig(4, [0, 1], tmp_path / "full", progress=False))

    # kill in the middle of seed 1's third episode (the episode in flight is lost)
    if agent_name == "quantfpflow":
        original, calls = QuantFPFlow._run_episode, {"n": 0}

        def dying(self):
            calls["n"] += 1
            if calls["n"] == 7:
                raise KeyboardInterrupt
            return original(self)

        monkeypatch.setattr(QuantFPFlow, "_run_episode", dying)
    else:
        from agent.baselines.random import RandomAgent

        original = RandomAgent.learn

        def dying(self, total_episodes, callback=None):
            def cb(m, e):
                callback(m, e)
                if self.seed == 1 and m.episode == 1:
                    raise KeyboardInterrupt

            return original(self, total_episodes, cb)

        monkeypatch.setattr(RandomAgent, "learn", dying)
    with pytest.raises(KeyboardInterrupt):
        train(train_config(agent_name, **CFG), RunConfig(4, [0, 1], tmp_path / "part", progress=False))
    monkeypatch.undo()
    part = tmp_path / "part"
    assert len(read_episodes(part / "episodes.csv")) == 6
    # a kill between the CSV append and the checkpoint write leaves an extra row: resume drops it
    assert len((part / "visitation.csv").read_text().splitlines()) == 7
    with open(part / "episodes.csv", "a") as f:
        f.write(",".join(["1", "2"] + ["0"] * (len(CSV_COLUMNS) - 2)) + "\n")
    with open(part / "visitation.csv", "a") as f:
        f.write("1,2,0,5\n")  # and a torn row
    train(train_config(agent_name, **CFG), RunConfig(4, [0, 1], part, resume=True, progress=False))
    assert _rows(part) == _rows(tmp_path / "full")
    assert json.loads((part / "summary.json").read_text()) == json.loads(
        (tmp_path / "full" / "summary.json").read_text()
    )


def test_out_dir_holding_another_run_is_refused(tmp_path):
    train(train_config("random", **CFG), RunConfig(1, [0], tmp_path, progress=False))
    with pytest.raises(ValueError, match="resume"):
        train(train_config("random", **CFG), RunConfig(1, [0], tmp_path, progress=False))
    differs = r"differs from this run in \['agent', .*'config.backend', .*'config.variant'\]"
    with pytest.raises(ValueError, match=differs):
        train(train_config("quantfpflow", backend="exact", variant="paper"),
              RunConfig(1, [0], tmp_path, resume=True, progress=False))
    with pytest.raises(ValueError, match=r"\['seeds'\]"):  # not an extension of [0]
        train(train_config("random", **CFG), RunConfig(1, [1, 0], tmp_path, resume=True, progress=False))
    rows = _rows(tmp_path)
    train(train_config("random", **CFG),
          RunConfig(1, [0], tmp_path, resume=True, progress=False))  # same run: nothing to do
    assert _rows(tmp_path) == rows


@pytest.mark.parametrize("agent_name", ["random", "quantfpflow"])
@pytest.mark.slow
def test_resume_with_more_seeds_extends_the_run(tmp_path, agent_name):
    """A finished run resumed with its seeds plus more keeps the old seeds and equals a run of all."""
    cfg = dict(backend="exact")
    train(train_config(agent_name, **cfg), RunConfig(2, [0, 1, 2], tmp_path / "full", progress=False))
    train(train_config(agent_name, **cfg), RunConfig(2, [0], tmp_path / "part", progress=False))
    with pytest.raises(ValueError, match=r"\['seeds'\]"):
        train(train_config(agent_name, **cfg),
              RunConfig(2, [1, 2], tmp_path / "part", resume=True, progress=False))
    train(train_config(agent_name, **cfg),
          RunConfig(2, [0, 1, 2], tmp_path / "part", resume=True, progress=False))
    assert _rows(tmp_path / "part") == _rows(tmp_path / "full")
    assert json.loads((tmp_path / "part" / "config.json").read_text())["seeds"] == [0, 1, 2]
    assert json.loads((tmp_path / "part" / "summary.json").read_text()) == json.loads(
        (tmp_path / "full" / "summary.json").read_text()
    )


@pytest.mark.slow
def test_stopped_seed_keeps_finished_episodes_and_others_go_on(tmp_path, capsys):
    cfg = dict(backend="exact", variant="paper")  # sigma_0 = 1: sigma overflows in episode 1
    summary = train(train_config("quantfpflow", **cfg), RunConfig(3, [0, 1], tmp_path, progress=False))
    rows = read_episodes(tmp_path / "episodes.csv")
    assert [(r["seed"], r["episode"]) for r in rows] == [("0", "0"), ("1", "0")]
    _check_visitation_sums(tmp_path)
    assert set(summary["stopped"]) == {"0", "1"}
    assert "seed 0, episode 1, step" in summary["stopped"]["0"]
    assert "seed 0, episode 1, step" in capsys.readouterr().err
    ck = json.loads((tmp_path / "checkpoints" / "seed_0.json").read_text())
    assert ck["status"] == "stopped" and ck["episodes_done"] == 1
    assert summary["per_seed"]["0"]["episodes"] == 1 and "table1_metrics" in summary["per_seed"]["0"]
    # resuming a stopped run changes nothing
    train(train_config("quantfpflow", **cfg), RunConfig(3, [0, 1], tmp_path, resume=True, progress=False))
    assert len(read_episodes(tmp_path / "episodes.csv")) == 2
    assert len((tmp_path / "visitation.csv").read_text().splitlines()) == 3


def test_resume_refuses_visitation_out_of_step_with_episodes(tmp_path):
    train(train_config("random", **CFG), RunConfig(2, [0], tmp_path, progress=False))
    lines = (tmp_path / "visitation.csv").read_text().splitlines()
    (tmp_path / "visitation.csv").write_text("\n".join(lines[:2]) + "\n")  # episode 1's row lost
    with pytest.raises(ValueError, match="different episodes"):
        train(train_config("random", **CFG), RunConfig(2, [0], tmp_path, resume=True, progress=False))


@pytest.mark.parametrize("agent_name", ["sac", "ddpg"])
@pytest.mark.slow
def test_sb3_agents_end_to_end_and_unfinished_seeds_rerun(tmp_path, agent_name):
    kw = {"learning_starts": 150, "batch_size": 32}
    train(train_config(agent_name, sb3=kw, **CFG), RunConfig(1, [0], tmp_path, progress=False))
    rows = _rows(tmp_path)
    assert len(rows[0]) == 1 and rows[0][0]["steps"] == "200" and rows[0][0]["oracle_queries"] == "0"
    _check_visitation_sums(tmp_path)
    ck_path = tmp_path / "checkpoints" / "seed_0.json"
    ck = json.loads(ck_path.read_text())
    assert ck["status"] == "finished" and ck["agent_state"] is None  # no SB3 pickles
    ck["status"] = "running"  # as if killed before the seed finished
    ck_path.write_text(json.dumps(ck))
    train(train_config(agent_name, sb3=kw, **CFG), RunConfig(1, [0], tmp_path, resume=True, progress=False))
    assert _rows(tmp_path) == rows  # re-run from scratch, same seed, same rows


def test_the_progress_bar_names_the_episode_values_and_the_summary_its_window(tmp_path, capsys):
    """The bar's ``ep_ret=`` / ``ep_glob=`` are the episode that just ended (the last row of episodes.csv
    once the run ends); the lines printed at the end are means over Table 1's final window, and say so."""
    argv = ["train", "--agent", "random", "--episodes", "2", "--seeds", "0", "--out", str(tmp_path / "r")]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    last = read_episodes(tmp_path / "r" / "episodes.csv")[-1]
    assert re.findall(r"ep_glob=([0-9.]+)", err)[-1] == f"{float(last['global_rate']):.2f}"
    assert re.findall(r"ep_ret=(-?[0-9.]+)", err)[-1] == f"{float(last['return']):.1f}"
    assert not re.search(r"[ ,]glob=", err)  # the old unnamed label
    assert "seed 0: finished, 2 episodes, final-2 mean env return " in out and "final-2 global rate" in out


@pytest.mark.slow
def test_cli(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_train_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(
        [
            "train",
            "--agent",
            "quantfpflow",
            "--backend",
            "exact",
            "--variant",
            "corrected",
            "--start",
            "deceptive",
            "--index-qubits",
            "6",
            "--episodes",
            "2",
            "--seeds",
            "0",
            "1",
            "--out",
            str(tmp_path / "q"),
            "--no-progress",
        ]
    )
    cfg = config_from_args(args)
    qff, bonus = cfg.algorithm, cfg.bonus
    assert (bonus.backend, qff.variant, cfg.env.start, bonus.index_qubits, bonus.backends.qae.shots) == (
        "exact",
        "corrected",
        "deceptive",
        6,
        16,
    )
    assert (qff.policy_bias, bonus.alpha) == (False, 0.5)  # defaults when the options are absent
    more = config_from_args(
        parser.parse_args(
            ["train", "--agent", "quantfpflow", "--policy-bias", "--alpha", "0", "--seeds", "0", "--out", "x"]
        )
    )
    assert (more.algorithm.policy_bias, more.bonus.alpha) == (True, 0.0)
    argv = ["train", "--agent", "sac-fp", "--alpha", "2", "--backend", "exact", "--start", "deceptive",
            "--seeds", "0", "--out", "x"]
    sac_fp = config_from_args(parser.parse_args(argv))
    assert (sac_fp.algorithm.bonus.alpha, sac_fp.bonus.backend, sac_fp.env.start) == (2.0, "exact",
                                                                                       "deceptive")
    # the fair test's control: --mirror is sac-fp's (its bonus); QuantFPFlow refuses it by name
    mirror = config_from_args(parser.parse_args(["train", "--agent", "sac-fp", "--mirror", "--seeds", "0",
                                                 "--out", "x"]))
    assert mirror.algorithm.bonus.mirror and mirror.bonus.mirror
    with pytest.raises(ValueError, match="QuantFPFlow refuses it"):
        config_from_args(parser.parse_args(["train", "--agent", "quantfpflow", "--mirror", "--seeds", "0",
                                            "--out", "x"]))
    refusals = ((["--agent", "sac", "--alpha", "2"], "--alpha: --agent sac does not take it (only --agent "
                                                     "quantfpflow / sac-fp)"),
                (["--agent", "sac-fp", "--variant", "paper"], "--variant: --agent sac-fp does not take it "
                                                              "(only --agent quantfpflow)"))
    for argv, named in refusals:
        assert main(["train", *argv, "--seeds", "0", "--out", str(tmp_path / "refused")]) == 2
        assert f"qfpflow train: error: {named}" in capsys.readouterr().err
    assert not (tmp_path / "refused").exists()
    assert run_train(args) == 0
    assert len(read_episodes(tmp_path / "q" / "episodes.csv")) == 4
    assert "seed 1: finished, 2 episodes" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        parser.parse_args(["train", "--agent", "ppo", "--seeds", "0", "--out", "x"])
    assert (
        main(["train", "--agent", "random", "--shots", "0", "--seeds", "0", "--out", str(tmp_path / "r")])
        == 2
    )
    assert "qfpflow train: error: shots must be an int >= 1, but is 0" in capsys.readouterr().err
    assert (
        main(
            [
                "train",
                "--agent",
                "random",
                "--episodes",
                "1",
                "--seeds",
                "0",
                "--out",
                str(tmp_path / "r"),
                "--no-progress",
            ]
        )
        == 0
    )
    args = parser.parse_args(["train", "--agent", "random", "--seeds", "0", "--out", "x", "--jobs", "3"])
    assert (args.jobs, args.ray) == (3, None)
    args = parser.parse_args(["train", "--agent", "random", "--seeds", "0", "--out", "x", "--ray", "auto"])
    assert (args.jobs, args.ray) == (1, "auto")
    with pytest.raises(SystemExit):
        parser.parse_args(
            ["train", "--agent", "random", "--seeds", "0", "--out", "x", "--jobs", "2", "--ray", "auto"]
        )


@pytest.mark.slow
def test_resume_of_a_run_written_before_a_config_field_existed(tmp_path, monkeypatch):
    """A config.json and checkpoints without a later field (policy_bias) resume with its default."""
    cfg = dict(backend="exact", variant="corrected")
    train(train_config("quantfpflow", **cfg), RunConfig(4, [0], tmp_path / "full", progress=False))
    part = tmp_path / "part"
    original, calls = QuantFPFlow._run_episode, {"n": 0}

    def dying(self):  # killed in the third episode
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self)

    with monkeypatch.context() as mp:
        mp.setattr(QuantFPFlow, "_run_episode", dying)
        with pytest.raises(KeyboardInterrupt):
            train(train_config("quantfpflow", **cfg), RunConfig(4, [0], part, progress=False))
    run = json.loads((part / "config.json").read_text())
    del run["config"]["policy_bias"]
    (part / "config.json").write_text(json.dumps(run))
    ck_path = part / "checkpoints" / "seed_0.json"
    ck = json.loads(ck_path.read_text())
    del ck["agent_state"]["config"]["policy_bias"]
    ck_path.write_text(json.dumps(ck))
    train(train_config("quantfpflow", **cfg), RunConfig(4, [0], part, resume=True, progress=False))
    assert _rows(part) == _rows(tmp_path / "full")
    # a field that is present with another value is still a different run
    with pytest.raises(ValueError, match=r"\['config.policy_bias'\]"):
        train(train_config("quantfpflow", **cfg, policy_bias=True),
              RunConfig(4, [0], part, resume=True, progress=False))


def test_a_run_refused_before_its_first_episode_leaves_nothing_behind(tmp_path, monkeypatch):
    """A late refusal (here: the density backend runs out of memory at its first call) must not leave a
    config.json that makes the corrected command "already hold a run"."""
    out = tmp_path / "new" / "run"

    def no_memory(self):
        raise MemoryError("the density needs 40 GiB, 20 GiB available")

    monkeypatch.setattr(QuantFPFlow, "refresh_density", no_memory)
    with pytest.raises(MemoryError, match="40 GiB"):
        train(train_config("quantfpflow", **CFG), RunConfig(2, [0, 1], out, progress=False))
    assert not out.exists() and (tmp_path / "new").is_dir()
    monkeypatch.undo()
    train(train_config("quantfpflow", **CFG),
          RunConfig(2, [0, 1], out, progress=False))  # the corrected command, no --resume
    assert len(read_episodes(out / "episodes.csv")) == 4
    # an existing empty directory stays, emptied of what the failed call wrote
    (tmp_path / "empty").mkdir()
    monkeypatch.setattr(QuantFPFlow, "refresh_density", no_memory)
    with pytest.raises(MemoryError):
        train(train_config("quantfpflow", **CFG), RunConfig(2, [0], tmp_path / "empty", progress=False))
    assert (tmp_path / "empty").is_dir() and not any((tmp_path / "empty").iterdir())


def test_bad_knobs_fail_before_the_run_directory_is_written(tmp_path):
    with pytest.raises(TypeError, match="no_such_argument"):
        train(train_config("sac", sb3={"no_such_argument": 1}, **CFG),
              RunConfig(1, [0], tmp_path / "run", progress=False))
    assert not (tmp_path / "run").exists()


def test_resume_refuses_a_checkpoint_ahead_of_the_csv_naming_both_counts(tmp_path):
    train(train_config("random", **CFG), RunConfig(3, [0, 1], tmp_path, progress=False))
    lines = (tmp_path / "episodes.csv").read_text().splitlines(keepends=True)
    (tmp_path / "episodes.csv").write_text("".join(lines[:-1]))  # seed 1 lost its last row
    with pytest.raises(ValueError, match=r"seed_1\.json says 3 episodes are done but episodes\.csv holds 2"):
        train(train_config("random", **CFG), RunConfig(3, [0, 1], tmp_path, resume=True, progress=False))


def test_unreadable_run_files_are_named(tmp_path):
    train(train_config("random", **CFG), RunConfig(2, [0], tmp_path, progress=False))
    ck = tmp_path / "checkpoints" / "seed_0.json"
    ck.write_text(ck.read_text()[:10])
    with pytest.raises(ValueError, match=r"cannot read .*seed_0\.json"):
        train(train_config("random", **CFG), RunConfig(2, [0], tmp_path, resume=True, progress=False))
    (tmp_path / "config.json").write_text('{"agent": "ran')
    with pytest.raises(ValueError, match=r"cannot read .*config\.json"):
        train(train_config("random", **CFG), RunConfig(2, [0], tmp_path, resume=True, progress=False))


def test_out_that_is_a_file_or_holds_orphan_checkpoints_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(ValueError, match="is a file"):
        train(train_config("random", **CFG), RunConfig(1, [0], tmp_path / "f", progress=False))
    (tmp_path / "orphan" / "checkpoints").mkdir(parents=True)
    with pytest.raises(ValueError, match="no config.json"):
        train(train_config("random", **CFG),
              RunConfig(1, [0], tmp_path / "orphan", resume=True, progress=False))


def sigkill_and_resume(tmp_path, agent_name, cfg, seeds, episodes, agent_kwargs=None, launches=8, seed=2024):
    """Train into ``tmp_path/killed`` in subprocesses, each SIGKILLed (no handler runs) at a seeded random
    moment after it has written a row, resumed each time; then one runs to the end. Asserts that a kill
    landed mid-run and that the rows and summary equal those of an uninterrupted run in ``tmp_path/full``.
    Returns the killed run's folder."""
    import os
    import signal
    import subprocess
    import sys
    import time

    config = train_config(agent_name, sb3=agent_kwargs, **cfg)
    train(config, RunConfig(episodes, seeds, tmp_path / "full", progress=False))
    out = tmp_path / "killed"
    script = (  # the run as its config.json records it: TrainConfig.from_record gives it back
        "import dataclasses, json, sys; from agent.config import TrainConfig; "
        "from agent.training import train; "
        "config, run = TrainConfig.from_record(json.loads(sys.argv[2])); "
        "train(config, dataclasses.replace(run, out=sys.argv[1], resume=True, progress=False))"
    )
    args = [str(out), json.dumps(config.record(RunConfig(episodes, seeds)))]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([os.getcwd(), os.environ.get("PYTHONPATH", "")])}
    rng = np.random.default_rng(seed)
    kills, seen = 0, []
    total = len(seeds) * episodes

    def launch():
        return subprocess.Popen([sys.executable, "-c", script, *args], env=env)

    for _ in range(launches):
        proc, before = launch(), len(read_episodes(out / "episodes.csv"))
        deadline = time.monotonic() + 120
        # wait until this process has made progress, then kill it a seeded random moment later
        while proc.poll() is None and len(read_episodes(out / "episodes.csv")) <= before:
            assert time.monotonic() < deadline, "the training process made no progress in 120 s"
            time.sleep(0.02)
        time.sleep(float(rng.uniform(0.0, 0.3)))
        if proc.poll() is not None:
            break
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        kills += 1
        seen.append(len(read_episodes(out / "episodes.csv")))
    else:
        proc = launch()
    assert proc.wait(timeout=300) == 0
    assert kills >= 1 and any(0 < n < total for n in seen), seen  # at least one kill landed mid-run
    assert _rows(out) == _rows(tmp_path / "full")
    assert json.loads((out / "summary.json").read_text()) == json.loads(
        (tmp_path / "full" / "summary.json").read_text()
    )
    return out


@pytest.mark.long
@pytest.mark.slow
def test_sigkill_at_random_moments_and_resume_equals_uninterrupted(tmp_path):
    """A real kill (SIGKILL of a training process at seeded random moments, no handler runs), resumed
    each time, ends with the rows of an uninterrupted run."""
    sigkill_and_resume(tmp_path, "quantfpflow", {**CFG, "backend": "exact"}, [0, 1], 30)
