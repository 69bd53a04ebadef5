"""Run directories written before the current code resume unchanged: the committed results are such runs.

Every ``docs/results/*/runs/*/config.json`` must equal what ``train`` would record today for the same
agent, config and seeds (so ``--resume`` accepts it), and a finished run resumes without training and
recomputes its committed summary.
"""

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from agent.config import TrainConfig, resume_mismatch
from agent.training import train

RUNS = sorted((Path(__file__).resolve().parents[2] / "docs" / "results").glob("*/runs/*/config.json"))


def test_there_are_committed_runs():
    assert len(RUNS) >= 20


@pytest.mark.parametrize("path", RUNS, ids=lambda p: f"{p.parents[2].name}/{p.parent.name}")
def test_committed_config_json_is_what_train_records_today(path):
    old = json.loads(path.read_text())
    config, run = TrainConfig.from_record(old)
    assert resume_mismatch(old, config.record(run)) == []
    more = dataclasses.replace(run, seeds=(*run.seeds, 99))
    assert resume_mismatch(old, config.record(more)) == []
    other = dataclasses.replace(config, env=dataclasses.replace(config.env, horizon=50))  # every agent's env
    assert resume_mismatch(old, other.record(run)) == ["config.horizon", "env.max_episode_steps"]
    if config.bonus is not None:  # and a setting of the agent's own config
        bonus = config.algorithm.bonus.replace(alpha=0.125)
        changed = dataclasses.replace(config, algorithm=dataclasses.replace(config.algorithm, bonus=bonus))
        assert "config.alpha" in resume_mismatch(old, changed.record(run))
    elif config.agent in ("sac", "ddpg"):
        changed = dataclasses.replace(config, algorithm=dataclasses.replace(config.algorithm, batch_size=7))
        assert resume_mismatch(old, changed.record(run)) == ["agent_hyperparameters.batch_size"]


def test_a_finished_committed_run_resumes_without_training(tmp_path):
    src = next(p.parent for p in RUNS if p.parent.name == "random-origin" and p.parents[2].name == "quick")
    out = tmp_path / "run"
    shutil.copytree(src, out)
    old = json.loads((src / "config.json").read_text())
    episodes_before = (out / "episodes.csv").read_text()
    config, run = TrainConfig.from_record(old)
    summary = train(config, dataclasses.replace(run, out=out, resume=True, progress=False))
    assert (out / "episodes.csv").read_text() == episodes_before
    committed = json.loads((src / "summary.json").read_text())
    assert summary["across_seeds"] == committed["across_seeds"]
    assert summary["per_seed"] == committed["per_seed"]
