"""The pipeline's last stage, recomputed on every run from the files: the numbers of every figure
(:mod:`agent.reproduce.analysis`, stored as ``data/fig_<figure>.json``), the figures drawn from them (a
figure whose numbers, study files and drawing code are those its PNG was drawn from is not drawn again:
:mod:`agent.reproduce.figure_keys`), the claims measured from the same numbers and files, and the
report."""

from __future__ import annotations

from pathlib import Path

from tqdm.auto import tqdm

from agent.reproduce import analysis as an
from agent.reproduce import analysis_studies as st
from agent.reproduce import figure_keys as fk
from agent.reproduce.claims import write_claims
from agent.reproduce.claims_all import measure_claims
from agent.reproduce.data import load_runs
from agent.reproduce.fair_test import fair_test_data
from agent.reproduce.io import read_csv, read_json, write_json
from agent.reproduce.report import write_report

__all__ = ["figure_numbers", "run_table", "write_outputs"]


def run_table(runs) -> list[dict]:
    """Per run directory: key, agent, start, the seeds config.json plans, the seeds that ended (the only
    ones any figure or claim reads) and their training time (the sum of their episodes' wall_time, None
    where the rows have no wall_time), as report.md's "Runs" section shows them."""
    return [
        {"key": r.key, "agent": r.agent, "start": r.start, "planned": list(r.planned or r.seeds),
         "finished": list(r.seeds), "train_seconds": _train_seconds(r)}
        for r in runs
    ]


def _train_seconds(run) -> float | None:
    times = [t for t in run.column("wall_time") if t.size]
    if not run.seeds:
        return 0.0
    return round(float(sum(t.sum() for t in times)), 1) if len(times) == len(run.seeds) else None


def figure_numbers(out, runs) -> dict[str, dict]:
    """The numbers of every figure, from the runs and the study files under ``out``."""
    out = Path(out)
    d = out / "data"
    return {
        "landscape": st.landscape_data(),
        "learning": an.learning_data(runs),
        "exploration": an.exploration_data(runs),
        "fp_distributions": st.fp_data(read_json(d / "fp_distributions.json")),
        "complexity": {
            **st.complexity_study_data(read_json(out / "complexity" / "complexity_summary.json")),
            **an.complexity_run_data(runs),
        },
        "scaling": st.scaling_data(
            read_csv(d / "scaling_time.csv"),
            read_json(d / "scaling_exponents.json"),
            read_csv(d / "qubit_ablation.csv"),
        ),
        "phase": st.phase_data(read_json(d / "phase.json")),
        "mode_collapse": an.mode_collapse_data(runs),
        "bonus": st.bonus_data(read_json(d / "bonus_by_backend.json")),
    }


def draw_figures(out, numbers: dict[str, dict], progress: bool = False) -> list[str]:
    """Every figure's PNG under ``out`` from ``numbers`` (matplotlib is imported only here), but for those
    whose PNG was drawn under the key they have now (:mod:`agent.reproduce.figure_keys`: the same
    numbers and study files, the same drawing code); returns the names of the figures drawn."""
    from agent.reproduce import figures as fg

    out = Path(out)
    fp, phase = out / "data" / "fp_distributions.json", out / "data" / "phase.json"
    reads = {"fp_distributions": [fp], "phase": [phase]}  # the study files drawn beside the numbers
    draw = {
        "landscape": lambda p, n: fg.fig_landscape(n, p),
        "learning": lambda p, n: fg.fig_learning(n, p),
        "exploration": lambda p, n: fg.fig_exploration(n, p),
        "fp_distributions": lambda p, n: fg.fig_fp_distributions(read_json(fp), n, p),
        "complexity": lambda p, n: fg.fig_complexity(n, p),
        "scaling": lambda p, n: fg.fig_scaling(n, p),
        "phase": lambda p, n: fg.fig_phase(read_json(phase), n, p),
        "mode_collapse": lambda p, n: fg.fig_mode_collapse(n, p),
        "bonus": lambda p, n: fg.fig_bonus(n, p),
    }
    keys, drawn = fk.read_keys(out), []
    for name in tqdm(fg.FIGURES, desc="figures", unit="fig", disable=not progress):
        key = fk.figure_key(numbers[name], [p for p in reads.get(name, ()) if p.exists()])
        png = out / f"{name}.png"
        if keys.get(name) == key and png.exists():
            continue
        keys.pop(name, None)  # until the new PNG is written
        fk.write_keys(out, keys)
        draw[name](png, numbers[name])
        keys[name] = key
        fk.write_keys(out, keys)
        drawn.append(name)
    return drawn


def write_outputs(out, scale, labels: dict[str, str], meta: dict, progress: bool = False) -> list:
    """Figure numbers (data/fig_*.json), figures, claims (claims.json/csv) and report.md; returns the
    claim rows."""
    out = Path(out)
    runs = load_runs(out / "runs", labels)
    write_json(out / "data" / "runs.json", run_table(runs))
    write_json(out / "data" / "alpha_sweep.json", an.alpha_sweep_data(runs))
    write_json(out / "data" / "fair_test.json", fair_test_data(runs, scale.fair_seeds))
    write_json(out / "data" / "interval_coverage.json", an.table1_coverage(runs))
    numbers = figure_numbers(out, runs)
    for name, data in numbers.items():
        write_json(out / "data" / f"fig_{name}.json", data)
    draw_figures(out, numbers, progress)
    rows = measure_claims(out, runs, scale, meta, numbers)
    write_claims(out, rows)
    write_report(out, rows, scale, meta)
    return rows
