"""The committed quick report (docs/results/quick) is what ``qfpflow reproduce --quick`` gives today:
rendered from a committed tree at today's quick scale, and a fresh quick run's verdicts equal its
verdicts row by row, but for the claims judged on wall-clock timings (``WALL_CLOCK_CLAIMS``, each with
its reason in the report's row). That fresh run is also the pipeline's end-to-end test (the files it
writes, a rerun that redoes no stage, a killed invocation, --report-only): the suite runs the whole
pipeline once."""

import csv
import dataclasses
import json
from pathlib import Path

import pytest

from agent.reproduce.claims_studies import WALL_CLOCK_CLAIMS
from agent.reproduce.pipeline import train_runs
from agent.reproduce.scales import SCALES
from tests.figure_layout import png_ok

QUICK = Path(__file__).resolve().parents[2] / "docs" / "results" / "quick"


def _committed() -> dict[str, dict]:
    return {r["id"]: r for r in json.loads((QUICK / "claims.json").read_text())}


def test_committed_quick_report_is_of_todays_scale_from_a_committed_tree():
    meta = json.loads((QUICK / "run_meta.json").read_text())
    assert meta["scale"] == "quick"
    assert meta["scale_settings"] == json.loads(json.dumps(dataclasses.asdict(SCALES["quick"])))
    assert "uncommitted" not in meta["git_commit"]
    assert all("uncommitted" not in i["git_commit"] for i in meta["invocations"])
    assert "uncommitted" not in (QUICK / "report.md").read_text()
    runs = {p.name for p in (QUICK / "runs").iterdir() if p.is_dir()}
    assert runs == {r.key for r in train_runs(SCALES["quick"])}


def test_wall_clock_rows_say_why_they_may_differ():
    """A judged wall-clock row says so in its row; at the quick scale (d = 1..3) they are not judged (the
    exponent rule needs 4 values of d), which no machine changes."""
    rows = _committed()
    for claim_id, why in WALL_CLOCK_CLAIMS.items():
        row = rows[claim_id]
        unjudged = row["verdict"] == "cannot be measured" and "the rule needs" in row["why"]
        assert why in row["why"] or unjudged
    assert all(r["id"] in WALL_CLOCK_CLAIMS for r in rows.values() if "wall-clock seconds" in r["why"])


def _episode_stamps(out: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*/episodes.csv")}


def _figure_files(out: Path) -> dict[str, tuple[int, bytes]]:
    """Per figure: its PNG's modification time and its numbers' file (data/fig_<figure>.json)."""
    from agent.reproduce import figures

    return {n: ((out / f"{n}.png").stat().st_mtime_ns, (out / "data" / f"fig_{n}.json").read_bytes())
            for n in figures.FIGURES}


def _check_files_written(out: Path, res: dict) -> None:
    from agent.reproduce import figures

    assert (out / "report.md").exists() and res["claims"]
    for name in figures.FIGURES:
        png_ok(out / f"{name}.png")
        assert (out / "data" / f"fig_{name}.json").exists(), name
    assert (out / "runs" / "sac-origin" / "episodes.csv").exists()
    assert (out / "runs" / "sac-fp-deceptive" / "episodes.csv") in _episode_stamps(out)


def _check_a_rerun_redoes_nothing(out: Path) -> None:
    """The rerun trains nothing (no run's rows are rewritten) and recomputes no finished stage."""
    from agent.reproduce.pipeline import run_pipeline

    stamp = (out / "complexity" / "complexity_summary.json").stat().st_mtime_ns
    episodes = (out / "runs" / "quantfpflow-corrected-circuit-origin" / "episodes.csv").read_text()
    trained, drawn = _episode_stamps(out), _figure_files(out)
    run_pipeline(out, "quick", jobs=1, progress=False, command="test")
    assert _episode_stamps(out) == trained, "the rerun trained"
    assert _figure_files(out) == drawn, "the rerun drew a figure whose numbers and code are unchanged"
    assert (out / "complexity" / "complexity_summary.json").stat().st_mtime_ns == stamp, "recomputed a stage"
    assert (out / "runs" / "quantfpflow-corrected-circuit-origin" / "episodes.csv").read_text() == episodes
    stages = json.loads((out / "stages.json").read_text())
    want = {"fp", "phase", "bonus", "complexity", "noise", "ablation", "scaling", "train", "outputs"}
    assert want <= set(stages)
    with pytest.raises(ValueError, match="holds a 'quick' run"):
        run_pipeline(out, "tiny", jobs=1, progress=False)


def _check_a_killed_invocation_and_report_only(out: Path, empty: Path, monkeypatch) -> None:
    """An invocation killed while training keeps the earlier invocations on record, and itself from its
    start; --report-only while a run is "still training" trains nothing and reads no seed in flight."""
    from agent.reproduce import pipeline

    trained = _episode_stamps(out)
    ck = out / "runs" / "sac-origin" / "checkpoints" / "seed_0.json"
    ck.write_text(json.dumps({**json.loads(ck.read_text()), "status": "running"}))

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(pipeline, "stage_train", killed)
        with pytest.raises(KeyboardInterrupt):
            pipeline.run_pipeline(out, "quick", jobs=1, progress=False, command="killed")
    meta = json.loads((out / "run_meta.json").read_text())
    # ... and itself, from its start: command, commit and machine, with no seconds (it did not end)
    assert meta["command"] == "killed"
    assert [i["command"] for i in meta["invocations"]] == ["test", "test", "killed"]
    assert [i["seconds"] is None for i in meta["invocations"]] == [False, False, True]
    assert meta["invocations"][-1]["machine"] == meta["machine"]
    drawn = _figure_files(out)
    pipeline.run_pipeline(out, "quick", jobs=1, progress=False, command="after", report_only=True)
    assert _episode_stamps(out) == trained, "--report-only trained"
    # the figures of trained agents lost sac-origin's seed, so they (and only they) are drawn again
    now = _figure_files(out)
    moved = {n for n in now if now[n][1] != drawn[n][1]}
    assert {"learning", "mode_collapse"} <= moved
    redrawn = {n for n in now if now[n][0] != drawn[n][0]}
    assert redrawn == moved, "drawn again: exactly the figures whose numbers moved"
    report = (out / "report.md").read_text()
    assert "1 still training (sac-origin 0/1 seeds ended)" in report
    assert "Rendered again without training:** `after`" in report
    assert "3 on record, 1 of them did not end" in report
    assert "| `killed` |" in report
    assert "| did not end (stopped, or running as this report was rendered) |" in report
    # every run's training time is its ended seeds' episode wall times, whichever invocation ran them
    table = {r["key"]: r for r in json.loads((out / "data" / "runs.json").read_text())}
    assert table["sac-origin"]["finished"] == [] and table["sac-origin"]["planned"] == [0]
    assert table["sac-origin"]["train_seconds"] == 0.0
    with open(out / "runs" / "sac-deceptive" / "episodes.csv", newline="") as f:
        sac = list(csv.DictReader(f))
    assert table["sac-deceptive"]["train_seconds"] == pytest.approx(sum(float(r["wall_time"]) for r in sac),
                                                                    abs=0.1)
    with pytest.raises(ValueError, match="holds no run_meta.json"):
        pipeline.run_pipeline(empty, "quick", progress=False, report_only=True)


@pytest.mark.long
@pytest.mark.slow
def test_a_fresh_quick_run_gives_the_committed_verdicts(tmp_path, monkeypatch):
    """The whole quick reproduction (about 3 minutes on 2 idle cores), run once and read for four
    properties in turn: its verdicts equal the committed ones row by row; it writes every figure, its
    numbers and every run; a rerun redoes nothing; a killed invocation stays on record and --report-only
    renders a run still training without training it."""
    pytest.importorskip("stable_baselines3")
    from agent.reproduce.pipeline import run_pipeline

    committed = _committed()
    out = tmp_path / "quick"
    res = run_pipeline(out, "quick", progress=False, command="test")
    fresh = {r.id: r.verdict for r in res["claims"]}
    assert set(fresh) == set(committed)
    moved = {k: (committed[k]["verdict"], v) for k, v in fresh.items()
             if k not in WALL_CLOCK_CLAIMS and v != committed[k]["verdict"]}
    assert moved == {}, "verdicts that moved from the committed report (committed, fresh)"
    _check_files_written(out, res)
    _check_a_rerun_redoes_nothing(out)
    _check_a_killed_invocation_and_report_only(out, tmp_path / "empty", monkeypatch)


def test_stage_cpu_seconds_count_ended_children_and_the_table_sums_them():
    import subprocess
    import sys

    from agent.reproduce.cli import stage_table
    from agent.reproduce.pipeline import cpu_seconds

    c0 = cpu_seconds()
    subprocess.run([sys.executable, "-c", "sum(i * i for i in range(3_000_000))"], check=True)
    assert cpu_seconds() - c0 > 0.05  # the child's CPU time, not this process's
    table = stage_table({"fp": {"seconds": 1.5, "cpu_seconds": 1.0}, "old": {"seconds": 1.0},
                         "train": {"seconds": 2.0, "cpu_seconds": 3.0}})
    lines = [line.split() for line in table.splitlines()]
    assert lines[1:] == [["fp", "1.5", "1.0"], ["old", "1.0", "-"], ["train", "2.0", "3.0"],
                         ["total", "4.5", "4.0"]]
