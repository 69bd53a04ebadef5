"""``qfpflow verify``: the circuits against theory, as a table; non-zero exit on any failure."""

from __future__ import annotations

import argparse
import json

from qfp_circuits.verify import format_table, run_checks

__all__ = ["add_parser", "run"]


def add_parser(subparsers):
    from qfp_circuits import verify

    p = subparsers.add_parser("verify", help="verify A, Q and canonical QAE against theory",
                              description=verify.__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="fewer and smaller problems")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    rows = run_checks(quick=args.quick)
    if args.json:
        print(json.dumps({"checks": [r.to_dict() for r in rows],
                          "passed": sum(r.passed for r in rows), "failed": sum(not r.passed for r in rows)}))
    else:
        print(format_table(rows))
    return 0 if all(r.passed for r in rows) else 1
