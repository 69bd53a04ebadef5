"""The stages of ``qfpflow reproduce``; each writes its files under ``out`` as it goes and is skipped when
its files are already there (training resumes via ``train(..., resume=True)``; figures, claims and the
report are always recomputed from the files).

Layout of ``out``::

    runs/<key>/                 one agent.training.train directory per (agent, variant, backend, start)
    complexity/                 qfp_circuits.studies.complexity study (trials CSV/JSON, summary, its own PNG)
    data/fp_distributions.json  V, rho* exact / circuit / Algorithm 1 / FP PDE at n = 7 and 9, evolution
    data/phase.json             drift field and 2-D stationary density (scaling.phase_portrait)
    data/qubit_ablation.csv     scaling.qubit_ablation rows
    data/scaling_time.csv       scaling.time_vs_dimension rows; data/scaling_exponents.json their fits
    data/fig_<figure>.json      the numbers each figure drew (derived from the files above)
    <figure>.png, claims.json, claims.csv, report.md, stages.json (what ran, how long), run_meta.json
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import os
import platform
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from qfp_circuits.paths import output_dir, read_json

__all__ = ["SCALES", "Scale", "TrainRun", "machine_info", "run_pipeline", "train_runs"]


@dataclass(frozen=True)
class Scale:
    """How much of everything to run."""

    name: str
    episodes: int
    """Episodes per seed for QuantFPFlow and Random (the paper: 400 of 200 steps)."""
    qfp_seeds: int
    random_seeds: int
    sb3_seeds: int
    sb3_episodes: int
    starts: tuple[str, ...] = ("origin", "deceptive")
    backends: tuple[str, ...] = ("circuit", "annealed", "exact")
    """Density backends of the corrected QuantFPFlow (the paper variant runs on ``circuit``)."""
    sb3_kwargs: tuple[tuple[str, Any], ...] = ()
    complexity: str = "quick"
    """"tiny", "quick" (qfpflow complexity --quick) or "full" (its defaults)."""
    tvd_kwargs: tuple[tuple[str, Any], ...] = ()
    ablation_n: tuple[int, ...] = tuple(range(3, 9))
    ablation_seeds: tuple[int, ...] = (0, 1)
    fp_qubits: tuple[int, ...] = (7, 9)
    """The paper's 1-D problem at n = 7 (its table) and n = 9 (its text: "2^9 = 512 grid")."""
    agents: tuple[str, ...] = ("quantfpflow", "random", "sac", "ddpg")
    """Agents whose training runs this invocation performs (the report marks the others not run)."""

    def with_seeds(self, k: int | None) -> Scale:
        if k is None:
            return self
        if k < 1:
            raise ValueError(f"--seeds must be >= 1, but is {k}")
        return dataclasses.replace(
            self,
            qfp_seeds=k,
            random_seeds=k,
            sb3_seeds=min(self.sb3_seeds, k),
        )


SCALES: dict[str, Scale] = {
    "tiny": Scale(
        "tiny",
        episodes=2,
        qfp_seeds=1,
        random_seeds=1,
        sb3_seeds=1,
        sb3_episodes=1,
        backends=("circuit", "exact"),
        sb3_kwargs=(("learning_starts", 190), ("batch_size", 16)),
        complexity="tiny",
        tvd_kwargs=(
            ("dims", (1, 2)),
            ("repeats", 1),
            ("n_per_dim", 2),
            ("m", 3),
            ("n_classical", 3),
            ("projection_eval_qubits", 4),
        ),
        ablation_n=(3, 4, 5),
        ablation_seeds=(0,),
        fp_qubits=(5, 6),
    ),
    "quick": Scale(
        "quick",
        episodes=100,
        qfp_seeds=3,
        random_seeds=3,
        sb3_seeds=1,
        sb3_episodes=12,
        tvd_kwargs=(("dims", (1, 2, 3, 4)), ("repeats", 2)),
    ),
    "full": Scale(
        "full",
        episodes=400,
        qfp_seeds=10,
        random_seeds=10,
        sb3_seeds=10,  # rliable: 3-5 runs give unreliable intervals (Agarwal et al., 2021)
        sb3_episodes=400,
        complexity="full",
        tvd_kwargs=(("dims", (1, 2, 3, 4)), ("repeats", 5)),
        ablation_n=tuple(range(3, 11)),
        ablation_seeds=(0, 1, 2, 3, 4),
    ),
}

LABELS = {"sac": "SAC", "ddpg": "DDPG", "random": "Random"}


@dataclass(frozen=True)
class TrainRun:
    """One call of agent.training.train."""

    key: str
    agent: str
    label: str
    start: str
    seeds: tuple[int, ...]
    episodes: int
    overrides: tuple[tuple[str, Any], ...] = ()
    agent_kwargs: tuple[tuple[str, Any], ...] = ()
    cost: float = 1.0
    """Rough seconds per episode on the 2-core box (orders the process pool)."""

    def config(self):
        from agent.quantfpflow.config import QuantFPFlowConfig

        return dataclasses.replace(QuantFPFlowConfig(), start=self.start, **dict(self.overrides))


def train_runs(scale: Scale) -> list[TrainRun]:
    """Every training run of a scale, QuantFPFlow first (only the agents in ``scale.agents``)."""
    return [r for r in _all_train_runs(scale) if r.agent in scale.agents]


def _all_train_runs(scale: Scale) -> list[TrainRun]:
    runs = []
    for start in scale.starts:
        q = tuple(range(scale.qfp_seeds))
        for backend in scale.backends:
            runs.append(
                TrainRun(
                    f"quantfpflow-corrected-{backend}-{start}",
                    "quantfpflow",
                    f"QuantFPFlow ({backend})",
                    start,
                    q,
                    scale.episodes,
                    (("backend", backend), ("variant", "corrected")),
                    cost=0.2 if backend == "circuit" else 0.07,
                )
            )
        runs.append(
            TrainRun(
                f"quantfpflow-paper-circuit-{start}",
                "quantfpflow",
                "QuantFPFlow (paper eqs.)",
                start,
                q,
                scale.episodes,
                (("backend", "circuit"), ("variant", "paper")),
                cost=0.01,
            )
        )
        runs.append(
            TrainRun(
                f"random-{start}",
                "random",
                "Random",
                start,
                tuple(range(scale.random_seeds)),
                scale.episodes,
                cost=0.06,
            )
        )
        for agent, cost in (("sac", 7.0), ("ddpg", 4.7)):
            runs.append(
                TrainRun(
                    f"{agent}-{start}",
                    agent,
                    LABELS[agent],
                    start,
                    tuple(range(scale.sb3_seeds)),
                    scale.sb3_episodes,
                    agent_kwargs=scale.sb3_kwargs,
                    cost=cost,
                )
            )
    return runs


def run_labels(scale: Scale) -> dict[str, str]:
    return {r.key: r.label for r in train_runs(scale)}


# ---------------------------------------------------------------------------------------------- helpers


def _write_json(path: Path, obj) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, default=_jsonable) + "\n")
    os.replace(tmp, path)


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-able: {type(o).__name__}")


def _git_commit() -> str:
    try:
        here = Path(__file__).resolve().parent
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain"], cwd=here, capture_output=True, text=True, timeout=10
        ).stdout.strip()
        return sha + (" (working tree has uncommitted changes)" if dirty else "") if sha else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def machine_info() -> dict[str, Any]:
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }


class _Stages:
    """stages.json: per stage its status and seconds; ``done(name)`` tells a re-run to skip it."""

    def __init__(self, out: Path):
        self.path = out / "stages.json"
        self.data = read_json(self.path) if self.path.exists() else {}

    def done(self, name: str, *files: Path) -> bool:
        return self.data.get(name, {}).get("status") == "done" and all(Path(f).exists() for f in files)

    def mark(self, name: str, seconds: float, status: str = "done", **extra) -> None:
        self.data[name] = {"status": status, "seconds": round(seconds, 2), **extra}
        _write_json(self.path, self.data)


# ---------------------------------------------------------------------------------------------- stages


def stage_fp(out: Path, scale: Scale, progress: bool = True) -> None:
    """V, rho* (exact, continuum, circuit, Algorithm 1, FP PDE) at each n, and the FP evolution."""
    from qfp_circuits.backends import make_backend
    from qfp_circuits.physics.annealed import run_annealed
    from qfp_circuits.physics.divergence import total_variation
    from qfp_circuits.physics.fp_solver import evolve, fp_operator, stationary
    from qfp_circuits.physics.problem import FPProblem
    from qfp_circuits.studies.scaling import continuum_density

    result: dict[str, Any] = {
        "problem": "V = 0.5 (x^2 - 2)^2 + 0.3 sin(3x), D = 0.3, domain (-3, 3)",
        "circuit_knobs": {"eval_qubits": 8, "shots": 16, "seed": 0},
        "grids": {},
    }
    for n in tqdm(scale.fp_qubits, desc="fp_distributions", unit="grid", disable=not progress):
        p = FPProblem.paper(n)
        L = fp_operator(p.values, p.h, p.D)
        circ = make_backend("circuit", eval_qubits=8, shots=16).density(p, 0)
        ann = run_annealed(p)
        rho_cont, _ = continuum_density(p)
        rho_pde = stationary(L, cell_volume=p.h)
        result["grids"][str(n)] = {
            "n": n,
            "N": p.N,
            "x": p.axis,
            "V": p.values,
            "rho_exact": p.rho_exact,
            "rho_continuum": rho_cont,
            "rho_circuit": circ.rho,
            "rho_annealed": ann.masses / p.h,
            "rho_pde": rho_pde,
            "circuit_oracle_queries": circ.cost.oracle_queries,
            "annealed_inversions": ann.grover_iterations,
            "annealed_potential_evaluations": ann.potential_evaluations,
            "tv_annealed": total_variation(ann.masses, p.masses_exact),
            "tv_circuit": total_variation(circ.rho * p.h / (circ.rho * p.h).sum(), p.masses_exact),
            "tv_pde": total_variation(rho_pde * p.h / (rho_pde * p.h).sum(), p.masses_exact),
            "max_rel_err_pde": float(np.max(np.abs(rho_pde - p.rho_exact) / p.rho_exact)),
        }
    # the agent's density: beta = 1.5 on n = 7 (Algorithm 2's QAE(V_FP, beta))
    pa = FPProblem.from_beta(FPProblem.paper().potential, 1.5, (-3.0, 3.0), 7)
    result["agent_beta_1.5_tv_annealed"] = total_variation(run_annealed(pa).masses, pa.masses_exact)
    n0 = scale.fp_qubits[0]
    p = FPProblem.paper(n0)
    L = fp_operator(p.values, p.h, p.D)
    times = np.concatenate([[0.0], np.geomspace(1e-2, 5e3, 90)])
    rho_t = evolve(np.full(p.N, 1.0 / (p.h * p.N)), L, times)
    # slowest relaxation rate: second eigenvalue of the generator (relaxation time 1/|lambda_2|)
    lam = np.sort(np.linalg.eigvals(L.toarray()).real)[::-1]
    result["evolution"] = {
        "n": n0,
        "x": p.axis,
        "times": times,
        "rho_t": rho_t,
        "relaxation_time": float(-1.0 / lam[1]),
        "tv_to_stationary": [total_variation(r * p.h / (r * p.h).sum(), p.masses_exact) for r in rho_t],
    }
    _write_json(out / "data" / "fp_distributions.json", result)


def stage_phase(out: Path, scale: Scale, progress: bool = True) -> None:
    from qfp_circuits.studies.scaling import PHASE_POTENTIAL, phase_portrait

    pp = phase_portrait(num_index_qubits=5 if scale.name != "tiny" else 4)
    _write_json(
        out / "data" / "phase.json",
        {
            "potential_text": PHASE_POTENTIAL,
            "D": 0.3,
            **{f.name: getattr(pp, f.name) for f in dataclasses.fields(pp)},
        },
    )


def complexity_config(scale: Scale):
    from qfp_circuits.studies.complexity import QUICK_EPS, QUICK_TRIALS, StudyConfig

    if scale.complexity == "tiny":
        return StudyConfig(
            eps=(0.1, 0.03, 0.01), trials=2, methods=("canonical", "monte_carlo"), problems=("paper",)
        )
    if scale.complexity == "quick":
        return StudyConfig(eps=QUICK_EPS, trials=QUICK_TRIALS)
    return StudyConfig()


def stage_complexity(out: Path, scale: Scale, progress: bool = True) -> None:
    """qfp_circuits.studies.complexity (``qfpflow complexity --quick --out DIR/complexity``, quick scale)."""
    from qfp_circuits.studies.complexity import plot_study, run_study, summarize

    config = complexity_config(scale)
    cdir = out / "complexity"
    rows = run_study(config, cdir, progress=progress)
    summary = summarize(rows)
    summary["config"] = {
        "eps": list(config.eps),
        "trials": config.trials,
        "seed": config.seed,
        "source": config.engine,
        "max_circuit_m": config.max_circuit_m,
        "num_index_qubits": config.num_index_qubits,
    }
    _write_json(cdir / "complexity_summary.json", summary)
    plot_study(rows, summary, cdir / "complexity.png", config.num_index_qubits)


def stage_ablation(out: Path, scale: Scale, progress: bool = True) -> None:
    from qfp_circuits.studies.scaling import qubit_ablation, write_rows_csv

    path = out / "data" / "qubit_ablation.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    rows = []
    for n in tqdm(scale.ablation_n, desc="qubit_ablation", unit="n", disable=not progress):
        rows = qubit_ablation([n], seeds=scale.ablation_seeds)
        write_rows_csv(rows, path)


def stage_scaling(out: Path, scale: Scale, progress: bool = True) -> None:
    from qfp_circuits.studies.scaling import scaling_exponents, time_vs_dimension, write_rows_csv

    kwargs = dict(scale.tvd_kwargs)
    dims = kwargs.pop("dims", (1, 2, 3, 4))
    path = out / "data" / "scaling_time.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    rows = []
    for d in tqdm(dims, desc="scaling", unit="d", disable=not progress):
        new = time_vs_dimension(dims=(d,), **kwargs)
        write_rows_csv(new, path)
        rows += new
    _write_json(
        out / "data" / "scaling_exponents.json",
        {
            "median": scaling_exponents(rows, "median"),
            "all": scaling_exponents(rows, "all"),
            "kwargs": {"dims": list(dims), **kwargs},
        },
    )


def _run_complete(path: Path, run: TrainRun) -> bool:
    if not (path / "summary.json").exists():
        return False
    for s in run.seeds:
        ck = path / "checkpoints" / f"seed_{s}.json"
        if not ck.exists() or json.loads(ck.read_text()).get("status") not in ("finished", "stopped"):
            return False
    return True


def _train_one(
    run: TrainRun, out: str, progress: bool, ray_address: str | None = None, jobs: int = 1
) -> tuple[str, float]:
    from agent.training import train

    path = Path(out) / "runs" / run.key
    t0 = time.perf_counter()
    kwargs: dict[str, Any] = {}
    params = inspect.signature(train).parameters
    if ray_address is not None:
        kwargs["ray_address"] = ray_address
        if "jobs" in params:
            kwargs["jobs"] = jobs
    train(
        run.agent,
        run.config(),
        list(run.seeds),
        run.episodes,
        path,
        resume=(path / "config.json").exists(),
        progress=progress,
        agent_kwargs=dict(run.agent_kwargs) or None,
        **kwargs,
    )
    return run.key, time.perf_counter() - t0


def stage_train(
    out: Path, scale: Scale, jobs: int, ray_address: str | None, progress: bool, stages: _Stages
) -> None:
    """Every TrainRun; finished runs are skipped, unfinished ones resumed."""
    if ray_address is not None:
        from agent.training import train

        if "ray_address" not in inspect.signature(train).parameters:
            raise ValueError(
                "--ray needs agent.training.train(..., ray_address=...), which this checkout "
                "does not have yet; run without --ray (use --jobs N for local processes)"
            )
    runs = sorted(train_runs(scale), key=lambda r: -r.cost * r.episodes * len(r.seeds))
    todo = [r for r in runs if not _run_complete(out / "runs" / r.key, r)]
    bar = tqdm(total=len(runs), initial=len(runs) - len(todo), desc="train", unit="run", disable=not progress)
    times = dict(stages.data.get("train", {}).get("runs", {}))
    try:
        if jobs <= 1 or ray_address is not None or len(todo) <= 1:
            for r in todo:
                key, sec = _train_one(r, str(out), progress, ray_address, jobs)
                times[key] = round(sec, 2)
                bar.update(1)
                bar.set_postfix(last=key)
        else:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                futs = {pool.submit(_train_one, r, str(out), False): r for r in todo}
                for fut in as_completed(futs):
                    key, sec = fut.result()
                    times[key] = round(sec, 2)
                    bar.update(1)
                    bar.set_postfix(last=key)
    finally:
        bar.close()
        stages.data.setdefault("train", {})["runs"] = times


def stage_outputs(out: Path, scale: Scale, meta: dict, progress: bool) -> list[dict]:
    """Figures (PNG + data/<name>.json), claims (claims.json/csv) and report.md, from the files."""
    from agent.reproduce import claims as claims_mod
    from agent.reproduce import figures
    from agent.reproduce import report as report_mod
    from agent.reproduce.data import load_runs

    runs = load_runs(out / "runs", run_labels(scale))
    drawn = figures.draw_all(out, runs, progress=progress)
    rows = claims_mod.measure_claims(out, runs, scale, meta, drawn)
    claims_mod.write_claims(out, rows)
    report_mod.write_report(out, rows, scale, meta)
    return rows


# ---------------------------------------------------------------------------------------------- driver


def run_pipeline(
    out,
    scale: str | Scale = "quick",
    seeds: int | None = None,
    jobs: int | None = None,
    ray_address: str | None = None,
    progress: bool = True,
    command: str | None = None,
    agents=None,
) -> dict:
    """Run (or resume) every stage into ``out``; returns {"claims": rows, "seconds": wall time}."""
    t_start = time.perf_counter()
    sc = SCALES[scale] if isinstance(scale, str) else scale
    if isinstance(scale, str) and scale not in SCALES:
        raise ValueError(f"scale must be one of {sorted(SCALES)}, but is {scale!r}")
    sc = sc.with_seeds(seeds)
    if agents is not None:
        known = Scale.__dataclass_fields__["agents"].default
        bad = [a for a in agents if a not in known]
        if bad or not agents:
            raise ValueError(f"--agents must be a non-empty subset of {known}, but is {list(agents)}")
        sc = dataclasses.replace(sc, agents=tuple(a for a in known if a in agents))
    jobs = min(2, os.cpu_count() or 1) if jobs is None else int(jobs)
    if jobs < 1:
        raise ValueError(f"--jobs must be >= 1, but is {jobs}")
    out = output_dir(out)
    stages = _Stages(out)
    meta_path = out / "run_meta.json"
    old_meta = read_json(meta_path) if meta_path.exists() else {}
    if old_meta and old_meta.get("scale") != sc.name:
        raise ValueError(f"{out} holds a {old_meta.get('scale')!r} run; use another --out for {sc.name!r}")
    meta = {
        "scale": sc.name,
        "scale_settings": dataclasses.asdict(sc),
        "jobs": jobs,
        "ray_address": ray_address,
        "command": command or " ".join(["qfpflow", "reproduce", *sys.argv[1:]]),
        "machine": machine_info(),
        "git_commit": _git_commit(),
        "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "first_started": old_meta.get("first_started") or time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }
    _write_json(meta_path, meta)
    compute = [
        ("fp", stage_fp, [out / "data" / "fp_distributions.json"]),
        ("phase", stage_phase, [out / "data" / "phase.json"]),
        ("complexity", stage_complexity, [out / "complexity" / "complexity_summary.json"]),
        ("ablation", stage_ablation, [out / "data" / "qubit_ablation.csv"]),
        ("scaling", stage_scaling, [out / "data" / "scaling_exponents.json"]),
    ]
    for name, fn, files in compute:
        if stages.done(name, *files):
            continue
        t0 = time.perf_counter()
        fn(out, sc, progress)
        stages.mark(name, time.perf_counter() - t0)
    t0 = time.perf_counter()
    stage_train(out, sc, jobs, ray_address, progress, stages)
    runs_times = stages.data.get("train", {}).get("runs", {})
    stages.mark("train", time.perf_counter() - t0, runs=runs_times)
    total = time.perf_counter() - t_start
    meta["seconds_this_invocation_before_outputs"] = round(total, 1)
    meta["stages"] = stages.data
    _write_json(meta_path, meta)
    t0 = time.perf_counter()
    rows = stage_outputs(out, sc, meta, progress)
    stages.mark("outputs", time.perf_counter() - t0)
    seconds = time.perf_counter() - t_start
    meta["seconds_this_invocation"] = round(seconds, 1)
    meta["invocations"] = [
        *old_meta.get("invocations", []),
        {
            "started": meta["started"],
            "seconds": round(seconds, 1),
            "command": meta["command"],
            "git_commit": meta["git_commit"],
        },
    ]
    _write_json(meta_path, meta)
    from agent.reproduce import report as report_mod

    report_mod.write_report(out, rows, sc, meta)
    return {"claims": rows, "seconds": seconds}
