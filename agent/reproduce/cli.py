"""``qfpflow reproduce``: run every experiment of the paper, draw its figures and judge its claims.

    qfpflow reproduce [--quick | --full] [--out DIR] [--num-seeds K] [--jobs N] [--ray ADDRESS]

``--quick`` (default) is a smaller version of every stage for a first look, under 3 minutes on an idle
2-core machine (190 CPU seconds measured: 40 episodes, 3 seeds for QuantFPFlow and Random, 3 SAC/DDPG
episodes; it prints each stage's wall and CPU seconds at the end); ``--full`` is the paper's scale
(400 episodes of 200 steps, 10 seeds for every agent; more with --num-seeds). Re-running into the
same --out skips finished stages and resumes training. Writes DIR/report.md, one PNG per paper figure and
the CSV/JSON behind each (see agent.reproduce.pipeline).
"""

from __future__ import annotations

import argparse
import sys

from qfp_circuits.commands.options import add_num_seeds

__all__ = ["add_parser", "extras", "main", "run", "stage_table"]


def _build(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.add_argument(
        "target",
        nargs="?",
        choices=("table1",),
        default=None,
        help="'table1': only train the four agents of Table 1 (--num-seeds, --episodes) and write "
        "table1.md, ours beside the paper's",
    )
    p.add_argument("--episodes", type=int, default=400, help="episodes per seed for 'table1' (default 400)")
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--quick",
        dest="scale",
        action="store_const",
        const="quick",
        help="a smaller version of every stage, under 3 minutes on 2 idle cores (default)",
    )
    g.add_argument("--full", dest="scale", action="store_const", const="full", help="the paper's scale")
    g.add_argument("--tiny", dest="scale", action="store_const", const="tiny", help=argparse.SUPPRESS)
    p.set_defaults(scale="quick")
    p.add_argument("--out", default=None, help="output directory (default results/reproduce/<scale>)")
    add_num_seeds(p, None, "number of seeds for QuantFPFlow and Random, 0..K-1 (SAC and DDPG keep theirs, "
                  "at most K)")
    p.add_argument("--jobs", type=int, default=None, help="training runs in parallel (default min(2, cores))")
    p.add_argument("--ray", dest="ray_address", default=None, help="Ray cluster address, passed to training")
    p.add_argument(
        "--agents",
        nargs="+",
        default=None,
        metavar="AGENT",
        help="train only these agents (quantfpflow random sac ddpg sac-fp; default all); the report "
        "marks the claims of the others as not measured, and a later run without "
        "--agents into the same --out adds them",
    )
    p.add_argument(
        "--report-only",
        action="store_true",
        help="train and compute nothing: redraw figures, claims and report.md from what --out holds now "
        "(the seeds that ended), e.g. while its runs are still training elsewhere; a figure whose "
        "numbers and drawing code are unchanged keeps its PNG",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``reproduce`` to ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    p = subparsers.add_parser(
        "reproduce",
        help="every figure and claim of the paper, measured",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _build(p)
    p.set_defaults(func=run, targets=("table1",), extras=extras)  # errors of 'reproduce table1' are named so
    return p


def extras(args: argparse.Namespace) -> tuple[str, ...]:
    """The optional extras the run will need, checked before its first stage: the env ('agent'), SB3 and
    torch when it trains an SB3 agent ('baselines'), matplotlib for the figures ('plots', not for
    'table1'), Ray with ``--ray`` ('distributed')."""
    from agent.cli import needs_baselines
    from agent.reproduce.registry import RUNS

    if getattr(args, "target", None) == "table1":
        return ("agent", "baselines")
    trains = not getattr(args, "report_only", False)
    agents = getattr(args, "agents", None) or [spec.agent for spec in RUNS]
    return ("agent", *(("baselines",) if trains and needs_baselines(agents) else ()), "plots",
            *(("distributed",) if args.ray_address else ()))


def run(args: argparse.Namespace) -> int:
    """Run the pipeline from parsed options; prints the verdict counts and returns 0 (2 on a bad option)."""
    from collections import Counter

    from agent.reproduce.pipeline import run_pipeline

    if getattr(args, "target", None) == "table1":
        from agent.reproduce.table1_run import run_table1

        try:
            md = run_table1(args.out or "results/reproduce/table1",  # None is the default; 0 is an error
                            seeds=3 if args.seeds is None else args.seeds,
                            episodes=args.episodes, jobs=1 if args.jobs is None else args.jobs,
                            progress=not getattr(args, "no_progress", False))
        except ValueError as exc:
            print(f"qfpflow reproduce table1: error: {exc}", file=sys.stderr)
            return 2
        print(md.read_text())
        return 0
    out = args.out or f"results/reproduce/{args.scale}"
    flag = {"quick": "--quick", "full": "--full", "tiny": "--tiny"}[args.scale]
    cmd = " ".join(
        ["qfpflow reproduce", flag, f"--out {out}"]
        + ([f"--num-seeds {args.seeds}"] if args.seeds is not None else [])
        + ([f"--jobs {args.jobs}"] if args.jobs is not None else [])
        + ([f"--ray {args.ray_address}"] if args.ray_address else [])
        + ([f"--agents {' '.join(args.agents)}"] if getattr(args, "agents", None) else [])
        + (["--report-only"] if getattr(args, "report_only", False) else [])
    )
    try:
        res = run_pipeline(
            out,
            args.scale,
            seeds=args.seeds,
            jobs=args.jobs,
            ray_address=args.ray_address,
            progress=not getattr(args, "no_progress", False),
            command=cmd,
            agents=getattr(args, "agents", None),
            report_only=getattr(args, "report_only", False),
        )
    except ValueError as exc:
        print(f"qfpflow reproduce: error: {exc}", file=sys.stderr)
        return 2
    counts = Counter(r.verdict for r in res["claims"])
    if res["stages"]:
        print(stage_table(res["stages"]))
    print(
        f"{len(res['claims'])} claims: "
        + ", ".join(f"{v} {k}" for k, v in counts.items())
        + f"; {res['seconds']:.0f} s; wrote {out}/report.md"
    )
    return 0


def stage_table(stages: dict) -> str:
    """The stages an invocation ran, one line each: wall seconds and CPU seconds (user + system, the
    training pool's workers included), and their sums."""
    width = max(len(k) for k in stages)
    lines = [f"{'stage':<{width}}  {'wall s':>8}  {'CPU s':>8}"]
    for name, st in stages.items():
        cpu = st.get("cpu_seconds")
        lines.append(f"{name:<{width}}  {st['seconds']:>8.1f}  {'-' if cpu is None else f'{cpu:.1f}':>8}")
    wall = sum(st["seconds"] for st in stages.values())
    cpu = sum(st.get("cpu_seconds") or 0.0 for st in stages.values())
    return "\n".join([*lines, f"{'total':<{width}}  {wall:>8.1f}  {cpu:>8.1f}"])


def main(argv=None) -> int:
    """Stand-alone entry point (``python -m agent.reproduce.cli``) until the top-level parser wires it."""
    return run(
        _build(argparse.ArgumentParser(prog="qfpflow reproduce", description=__doc__)).parse_args(argv)
    )


if __name__ == "__main__":
    sys.exit(main())
