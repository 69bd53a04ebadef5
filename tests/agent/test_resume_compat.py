"""Run directories written before the current code resume unchanged: the committed results are such runs.

Every ``docs/results/*/runs/*/config.json`` must equal what ``train`` would record today for the same
agent, config and seeds (so ``--resume`` accepts it), and a finished run resumes without training and
recomputes its committed summary.
"""

import json
import shutil
from pathlib import Path

import pytest

from agent.baselines import sb3
from agent.quantfpflow import QuantFPFlowConfig
from agent.training import resume_mismatch, run_record, train

RUNS = sorted((Path(__file__).resolve().parents[2] / "docs" / "results").glob("*/runs/*/config.json"))


def _agent_kwargs(old: dict) -> dict:
    hp = {k: v for k, v in old["agent_hyperparameters"].items() if k != "sb3_defaults"}
    if old["agent"] == "sac":
        return {k: v for k, v in hp.items() if sb3.SAC_KWARGS.get(k, object()) != v}
    if old["agent"] == "ddpg":
        return {k: v for k, v in hp.items() if not k.startswith("ou_")}
    return {}


def test_there_are_committed_runs():
    assert len(RUNS) >= 20


@pytest.mark.parametrize("path", RUNS, ids=lambda p: f"{p.parents[2].name}/{p.parent.name}")
def test_committed_config_json_is_what_train_records_today(path):
    old = json.loads(path.read_text())
    config = QuantFPFlowConfig.from_dict(old["config"])
    kwargs = _agent_kwargs(old)
    assert resume_mismatch(old, run_record(old["agent"], config, old["seeds"], kwargs)) == []
    assert resume_mismatch(old, run_record(old["agent"], config, [*old["seeds"], 99], kwargs)) == []
    other = QuantFPFlowConfig.from_dict({**old["config"], "gamma": 0.5})
    assert resume_mismatch(old, run_record(old["agent"], other, old["seeds"], kwargs)) == ["config.gamma"]


def test_a_finished_committed_run_resumes_without_training(tmp_path):
    src = next(p.parent for p in RUNS if p.parent.name == "random-origin" and p.parents[2].name == "quick")
    out = tmp_path / "run"
    shutil.copytree(src, out)
    old = json.loads((src / "config.json").read_text())
    episodes_before = (out / "episodes.csv").read_text()
    config = QuantFPFlowConfig.from_dict(old["config"])
    summary = train("random", config, old["seeds"], None, out, resume=True, progress=False)
    assert (out / "episodes.csv").read_text() == episodes_before
    committed = json.loads((src / "summary.json").read_text())
    assert summary["across_seeds"] == committed["across_seeds"]
    assert summary["per_seed"] == committed["per_seed"]
