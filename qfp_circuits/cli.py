"""The ``qfpflow`` console command: one subcommand per job.

    qfpflow circuit    build, draw, count and export circuits (statevector demos and the theorem's)
    qfpflow qae        one amplitude-estimation run
    qfpflow verify     the circuits against theory
    qfpflow complexity query count versus precision
    qfpflow annealed   the paper's Algorithm 1 against the exact rho*, over its knobs
    qfpflow noise      where the quadratic speedup survives gate noise
    qfpflow train      train an agent (QuantFPFlow, SAC, DDPG, random)
    qfpflow reproduce  every table and figure of the paper, measured, and a claim-by-claim report
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "build_parser"]

#: (module, function adding the subparser); modules are imported only when the command line is parsed
SUBCOMMANDS = [
    ("qfp_circuits.commands.circuit", "add_parser"),
    ("qfp_circuits.commands.qae", "add_parser"),
    ("qfp_circuits.commands.verify", "add_parser"),
    ("qfp_circuits.commands.complexity", "add_parser"),
    ("qfp_circuits.commands.annealed", "add_parser"),
    ("qfp_circuits.commands.noise", "add_parser"),
    ("agent.cli", "add_train_parser"),
    ("agent.reproduce.cli", "add_parser"),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="qfpflow", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module, func in SUBCOMMANDS:
        try:
            mod = importlib.import_module(module)
        except ImportError as exc:  # an optional extra (e.g. gymnasium for `train`) is not installed
            if exc.name and exc.name.split(".")[0] in ("qfp_circuits", "agent", "statevector"):
                raise
            sub.add_parser(module.rsplit(".", 1)[-1], help=f"(unavailable: {exc.name} is not installed)")
            continue
        getattr(mod, func)(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ValueError, MemoryError, FileNotFoundError) as exc:
        print(f"qfpflow {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
