"""The stages of ``qfpflow reproduce``; each writes its files under ``out`` as it goes and is skipped when
its files are already there (training resumes via ``train(..., resume=True)``; claims and the report are
always recomputed from the files, and every figure whose numbers or drawing code moved is redrawn).

Layout of ``out``::

    runs/<key>/                 one agent.training.train directory per (agent, variant, backend, start)
    complexity/                 qfp_circuits.complexity study (trials CSV/JSON, summary, its own PNG)
    noise/                      qfp_circuits.noise_sweep on the paper's problem (sweep.csv/json/png, a
                                study folder per gate error)
    data/fp_distributions.json  V, rho* exact / circuit / Algorithm 1 / FP PDE at n = 7 and 9, evolution
    data/fp_order.json          the FP solver against the continuum on [a, b]: errors, observed order
    data/bonus_by_backend.json  the bonus alpha log(1/rho*) of every density backend on the agent's grid
    data/phase.json             drift field and 2-D stationary density (scaling.phase_portrait)
    data/qubit_ablation.csv     scaling.qubit_ablation rows
    data/scaling_time.csv       scaling.time_vs_dimension rows; data/scaling_exponents.json their fits
    data/fig_<figure>.json      the numbers each figure drew (derived from the files above)
    data/figure_keys.json       the key each PNG was drawn under (agent.reproduce.figure_keys)
    <figure>.png, claims.json, claims.csv, report.md, stages.json (what ran, how long), run_meta.json
"""

from __future__ import annotations

import dataclasses
import os
import resource
import sys
import time
from concurrent.futures import as_completed
from dataclasses import dataclass
from pathlib import Path

from tqdm.auto import tqdm

from agent.common.bonus import BonusConfig
from agent.common.env import EnvConfig
from agent.common.rundir import read_checkpoint
from agent.config import AGENT_CONFIGS, MAX_JOBS, RunConfig, TrainConfig, check_ray_address
from agent.reproduce.io import read_json, write_json
from agent.reproduce.outputs import write_outputs
from agent.reproduce.provenance import git_commit, machine_info
from agent.reproduce.registry import RUNS, expand
from agent.reproduce.report import write_report
from agent.reproduce.scales import SCALES, Scale
from qfp_circuits.parallel import import_ray, process_pool
from qfp_circuits.paths import output_dir
from statevector.jsonfile import Shape

__all__ = ["SCALES", "Scale", "TrainRun", "run_pipeline", "train_runs"]


@dataclass(frozen=True)
class TrainRun:
    """One call of agent.training.train: what to train (``config``) and how much (``episodes``, ``seeds``)."""

    key: str
    label: str
    config: TrainConfig
    seeds: tuple[int, ...]
    episodes: int
    cost: float = 1.0
    """Rough seconds per episode on the 2-core box (orders the process pool)."""

    def run_config(self, out, progress: bool = True, jobs: int = 1,
                   ray_address: str | None = None) -> RunConfig:
        """The RunConfig of training into ``out`` (resuming what is there)."""
        return RunConfig(episodes=self.episodes, seeds=self.seeds, out=out,
                         resume=(Path(out) / "config.json").exists(), progress=progress, jobs=jobs,
                         ray_address=ray_address)


def train_runs(scale: Scale) -> list[TrainRun]:
    """Every training run of a scale (only the agents in ``scale.agents``), from ``registry.RUNS``."""
    runs = []
    for start in scale.starts:
        for spec in RUNS:
            if spec.agent not in scale.agents or not spec.n_seeds(scale, start):
                continue
            if spec.starts is not None and start not in spec.starts:
                continue
            for key, label, _, backend, cost in expand(spec, scale.backends):
                algorithm = spec.algorithm if spec.algorithm is not None else AGENT_CONFIGS[spec.agent]()
                if backend:
                    algorithm = dataclasses.replace(algorithm, bonus=dataclasses.replace(algorithm.bonus,
                                                                                         backend=backend))
                if spec.sb3:
                    algorithm = dataclasses.replace(algorithm, **scale.sb3.kwargs())
                config = TrainConfig(spec.agent, algorithm, EnvConfig(start=start))
                seeds, episodes = tuple(range(spec.n_seeds(scale, start))), getattr(scale, spec.episodes)
                runs.append(TrainRun(f"{key}-{start}", label, config, seeds, episodes, cost))
    return runs


def run_labels(scale: Scale) -> dict[str, str]:
    """Run key -> label of every run of the scale (every agent, whatever ``scale.agents``)."""
    return {r.key: r.label for r in train_runs(dataclasses.replace(scale, agents=SCALES["full"].agents))}


def cpu_seconds() -> float:
    """User + system CPU seconds of this process and of its children that have ended (the training
    pool's workers are counted once the pool has shut down)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


class _Stages:
    """stages.json: per stage its status, wall seconds and CPU seconds (user + system, children
    included; ``cpu_seconds``); ``done(name)`` tells a re-run to skip it."""

    def __init__(self, out: Path):
        self.path = out / "stages.json"
        self.data = read_json(self.path, Shape(dict)) or {}

    def done(self, name: str, *files: Path) -> bool:
        return self.data.get(name, {}).get("status") == "done" and all(Path(f).exists() for f in files)

    def mark(self, name: str, seconds: float, status: str = "done", cpu: float | None = None,
             **extra) -> None:
        self.data[name] = {"status": status, "seconds": round(seconds, 2),
                           **({"cpu_seconds": round(cpu, 2)} if cpu is not None else {}), **extra}
        write_json(self.path, self.data)

    def ran(self, name: str, fn, *args) -> None:
        """Run ``fn(*args)`` as stage ``name`` and mark it done with its wall and CPU seconds."""
        t0, c0 = time.perf_counter(), cpu_seconds()
        fn(*args)
        self.mark(name, time.perf_counter() - t0, cpu=cpu_seconds() - c0)


# ---------------------------------------------------------------------------------------------- stages


def stage_fp(out: Path, scale: Scale, progress: bool = True) -> None:
    """V, rho* (exact, continuum, circuit, Algorithm 1, FP PDE) at each n, and the FP evolution
    (``qfp_circuits.studies.fp_distributions``)."""
    from qfp_circuits.studies.fp_distributions import fp_distributions

    write_json(out / "data" / "fp_distributions.json", fp_distributions(scale.fp_qubits, progress))


FP_ORDER_FIRST_N = 3
"""The coarsest grid of the solver's convergence table: on the paper's potential the discretisation error
is visible from n = 3 to 5 (2e-1, 2e-2, 2e-5) and at round-off from n = 6 on."""


def stage_fp_order(out: Path, scale: Scale, progress: bool = True) -> None:
    """The FP solver's stationary density against the continuum on the stated box, n from
    ``FP_ORDER_FIRST_N`` to the largest of ``scale.fp_qubits``, with the walls half a cell outside and at
    the grid ends
    (``qfp_circuits.fp_solver.continuum_order``): the errors and the observed orders."""
    from qfp_circuits.physics.fp_solver import WALLS, continuum_order
    from qfp_circuits.physics.problem import PAPER_D, PAPER_DOMAIN, PAPER_POTENTIAL

    ns = range(FP_ORDER_FIRST_N, max(scale.fp_qubits) + 1)
    write_json(
        out / "data" / "fp_order.json",
        {w: continuum_order(PAPER_POTENTIAL, PAPER_D, PAPER_DOMAIN, ns, walls=w) for w in WALLS},
    )


BONUS_REFRESHES = 20
"""Refreshes of each density backend's bonus grid in stage ``bonus`` (training: one per 10 episodes)."""


def stage_bonus(out: Path, scale: Scale, progress: bool = True) -> None:
    """The bonus alpha log(1/rho*) each density backend of the scale gives on the agent's grid
    (``agent.bonus_reward.bonus_by_backend``, the paper's config), over BONUS_REFRESHES refreshes."""
    from agent.bonus_reward import bonus_by_backend

    backends = tuple(dict.fromkeys(("exact", "circuit", *scale.backends)))
    write_json(out / "data" / "bonus_by_backend.json",
               bonus_by_backend(BonusConfig(), backends, refreshes=BONUS_REFRESHES))


def stage_phase(out: Path, scale: Scale, progress: bool = True) -> None:
    from qfp_circuits.studies.scaling import PHASE_POTENTIAL, phase_portrait

    pp = phase_portrait(num_index_qubits=5 if scale.name != "tiny" else 4)
    write_json(
        out / "data" / "phase.json",
        {
            "potential_text": PHASE_POTENTIAL,
            "D": 0.3,
            **{f.name: getattr(pp, f.name) for f in dataclasses.fields(pp)},
        },
    )


def stage_complexity(out: Path, scale: Scale, progress: bool = True) -> None:
    """qfp_circuits.complexity (``qfpflow complexity --quick --out DIR/complexity`` at quick scale)."""
    from qfp_circuits.studies.complexity import run_study, summarize

    config = scale.complexity
    cdir = out / "complexity"
    rows = run_study(config, cdir, progress=progress)
    summary = summarize(rows)
    summary["config"] = dataclasses.asdict(config)
    write_json(cdir / "complexity_summary.json", summary)


def stage_noise(out: Path, scale: Scale, progress: bool = True) -> None:
    """qfp_circuits.noise_sweep (``qfpflow noise``) into ``out/noise``."""
    from qfp_circuits.studies.noise_sweep import plot_sweep, run_sweep

    config = scale.noise
    rows = run_sweep(config, out / "noise")
    plot_sweep(rows, out / "noise" / "sweep.png",
               f"paper problem, n = {config.num_index_qubits}, depolarizing p2 (p1 = p2/10), "
               f"{config.trials} trials per point")


def stage_resources(out: Path, scale: Scale, progress: bool = True) -> None:
    """qfp_circuits.studies.resources_study (``qfpflow resources --study DIR``) into ``out/resources``: the
    whole grid at full scale, the paper's point (n = 7, d = 1) otherwise."""
    from qfp_circuits.studies import resources_study as st

    kw = {} if scale.name == "full" else {"n_values": (7,), "dims": (1,), "eps_values": (1e-3,)}
    rows = st.run_resource_study(out / "resources", progress=print if progress else (lambda _: None), **kw)
    write_json(out / "resources" / "summary.json", st.summarize_rows(rows))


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

    kwargs = scale.scaling.kwargs()
    dims = scale.scaling.dims
    path = out / "data" / "scaling_time.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    rows = []
    for d in tqdm(dims, desc="scaling", unit="d", disable=not progress):
        new = time_vs_dimension(dims=(d,), **kwargs)
        write_rows_csv(new, path)
        rows += new
    write_json(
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
        if not ck.exists() or read_checkpoint(ck)["status"] not in ("finished", "stopped"):
            return False
    return True


def _train_one(
    run: TrainRun, out: str, progress: bool, ray_address: str | None = None, jobs: int = 1,
    pooled: bool = False,
) -> tuple[str, float]:
    from agent.training import train

    if pooled:  # runs side by side: one torch thread each, as agent.parallel gives its seed workers (two
        # torch threads per run on a 2-core box oversubscribe it; one thread is as fast per SB3 gradient
        # step: 16.3 s vs 16.0 s for 4 SAC episodes, docs/fair_test.md)
        from agent.parallel import one_torch_thread

        one_torch_thread(run.config.agent)

    path = Path(out) / "runs" / run.key
    t0 = time.perf_counter()
    # jobs > 1 trains this run's seeds side by side (local processes, or Ray tasks); stage_train asks
    # for it with Ray, or when this is the only run left, and otherwise runs the runs side by side
    train(run.config, run.run_config(path, progress, jobs, ray_address))
    return run.key, time.perf_counter() - t0


def stage_train(
    out: Path, scale: Scale, jobs: int, ray_address: str | None, progress: bool, stages: _Stages
) -> None:
    """Every TrainRun; finished runs are skipped, unfinished ones resumed. Local parallelism is over runs
    (a process pool of ``jobs`` workers, each run's seeds in turn); a single run left to train gets the
    ``jobs`` workers for its seeds instead, as does every run with Ray."""
    runs = sorted(train_runs(scale), key=lambda r: -r.cost * r.episodes * len(r.seeds))
    todo = [r for r in runs if not _run_complete(out / "runs" / r.key, r)]
    bar = tqdm(total=len(runs), initial=len(runs) - len(todo), desc="train", unit="run", disable=not progress)
    times = dict(stages.data.get("train", {}).get("runs", {}))
    try:
        if jobs <= 1 or ray_address is not None or len(todo) <= 1:
            for r in todo:
                key, sec = _train_one(r, str(out), progress, ray_address, min(jobs, len(r.seeds)))
                times[key] = round(sec, 2)
                bar.update(1)
                bar.set_postfix(last=key)
        else:
            with process_pool(jobs) as pool:  # spawned workers, as every pool of the project
                futs = {pool.submit(_train_one, r, str(out), False, pooled=True): r for r in todo}
                for fut in as_completed(futs):
                    key, sec = fut.result()
                    times[key] = round(sec, 2)
                    bar.update(1)
                    bar.set_postfix(last=key)
    finally:
        bar.close()
        stages.data.setdefault("train", {})["runs"] = times


# ---------------------------------------------------------------------------------------------- driver


def _report_only(out: Path, sc: Scale, meta: dict, command: str | None, progress: bool,
                 t_start: float) -> dict:
    if not meta:
        raise ValueError(f"--report-only: {out} holds no run_meta.json, so no reproduction to report on; "
                         "run without --report-only first")
    meta = {
        **meta,
        "report_rendered": {
            "command": command or " ".join(["qfpflow", "reproduce", *sys.argv[1:]]),
            "git_commit": git_commit(),
            "at": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        },
    }
    rows = write_outputs(out, sc, run_labels(sc), meta, progress)
    return {"claims": rows, "seconds": time.perf_counter() - t_start, "stages": {}}


def run_pipeline(
    out,
    scale: str | Scale = "quick",
    seeds: int | None = None,
    jobs: int | None = None,
    ray_address: str | None = None,
    progress: bool = True,
    command: str | None = None,
    agents=None,
    report_only: bool = False,
) -> dict:
    """Run (or resume) every stage into ``out``; returns {"claims": rows, "seconds": wall time, "stages":
    the stages this invocation ran, each with its wall and CPU seconds (stages.json's entries)}.

    ``report_only``: train nothing and compute no stage; redraw the figures, claims and report.md from
    what ``out`` holds now (the seeds that ended; a run still training elsewhere is read as it stands),
    with run_meta.json left as the training wrote it."""
    t_start = time.perf_counter()
    sc = SCALES[scale] if isinstance(scale, str) else scale
    if isinstance(scale, str) and scale not in SCALES:
        raise ValueError(f"scale must be one of {sorted(SCALES)}, but is {scale!r}")
    sc = sc.with_seeds(seeds)
    sc = sc.with_agents(agents)
    jobs = min(2, os.cpu_count() or 1) if jobs is None else int(jobs)
    if not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"--jobs must be in 1..{MAX_JOBS}, but is {jobs}")
    check_ray_address(ray_address)  # before any stage runs, and Ray importable
    if ray_address is not None:
        import_ray()
    out = output_dir(out)
    stages = _Stages(out)
    meta_path = out / "run_meta.json"
    old_meta = read_json(meta_path, Shape(dict)) or {}
    if old_meta and old_meta.get("scale") != sc.name:
        raise ValueError(f"{out} holds a {old_meta.get('scale')!r} run; use another --out for {sc.name!r}")
    if report_only:
        return _report_only(out, sc, old_meta, command, progress, t_start)
    meta = {
        "scale": sc.name,
        "scale_settings": dataclasses.asdict(sc),
        "jobs": jobs,
        "ray_address": ray_address,
        "command": command or " ".join(["qfpflow", "reproduce", *sys.argv[1:]]),
        "machine": machine_info(),
        "git_commit": git_commit(),
        "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "first_started": old_meta.get("first_started") or time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }
    # this invocation goes on record as it starts ("seconds": None until it ends), so one that is killed
    # (a long training run usually is, and resumed later) still names its command, commit and machine
    invocation = {"started": meta["started"], "seconds": None, "command": meta["command"],
                  "git_commit": meta["git_commit"], "machine": meta["machine"]}
    meta["invocations"] = [*old_meta.get("invocations", []), invocation]
    write_json(meta_path, meta)
    compute = [
        ("fp", stage_fp, [out / "data" / "fp_distributions.json"]),
        ("fp_order", stage_fp_order, [out / "data" / "fp_order.json"]),
        ("phase", stage_phase, [out / "data" / "phase.json"]),
        ("bonus", stage_bonus, [out / "data" / "bonus_by_backend.json"]),
        ("complexity", stage_complexity, [out / "complexity" / "complexity_summary.json"]),
        ("noise", stage_noise, [out / "noise" / "sweep.csv"]),
        ("resources", stage_resources, [out / "resources" / "summary.json"]),
        ("ablation", stage_ablation, [out / "data" / "qubit_ablation.csv"]),
        ("scaling", stage_scaling, [out / "data" / "scaling_exponents.json"]),
    ]
    ran = []
    for name, fn, files in compute:
        if stages.done(name, *files):
            continue
        stages.ran(name, fn, out, sc, progress)
        ran.append(name)
    t0, c0 = time.perf_counter(), cpu_seconds()
    stage_train(out, sc, jobs, ray_address, progress, stages)
    runs_times = stages.data.get("train", {}).get("runs", {})
    stages.mark("train", time.perf_counter() - t0, cpu=cpu_seconds() - c0, runs=runs_times)
    ran.append("train")
    total = time.perf_counter() - t_start
    meta["seconds_this_invocation_before_outputs"] = round(total, 1)
    meta["stages"] = stages.data
    write_json(meta_path, meta)
    t0, c0 = time.perf_counter(), cpu_seconds()
    rows = write_outputs(out, sc, run_labels(sc), meta, progress)
    stages.mark("outputs", time.perf_counter() - t0, cpu=cpu_seconds() - c0)
    ran.append("outputs")
    seconds = time.perf_counter() - t_start
    meta["seconds_this_invocation"] = round(seconds, 1)
    meta["invocations"][-1] = {**invocation, "seconds": round(seconds, 1)}
    write_json(meta_path, meta)
    write_report(out, rows, sc, meta)
    return {"claims": rows, "seconds": seconds, "stages": {k: stages.data[k] for k in ran}}
