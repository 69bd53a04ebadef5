"""``qfpflow noise``: where QAE's quadratic speedup survives gate noise (MLAE, global depolarising).

For each two-qubit gate error (one-qubit error a tenth of it) the decay per Grover operator comes
from the transpiled gate counts of Q; MLAE's counts are drawn from the noisy P(good) and read by the
noiseless likelihood, the depolarising one with the decay known, and the joint fit of amplitude and
decay (Tanaka et al. 2021). Prints per gate error and likelihood the error floor, the queries from
which QAE is ahead of Monte Carlo and those at which Monte Carlo reaches QAE's floor; ``--out``
writes survival.csv, curves.csv and curves.png (see docs/noise.md).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict

from qfp_circuits.circuits.grover import grover_operator
from qfp_circuits.commands.problem_args import add_problem_args, problem_from_args
from qfp_circuits.paths import output_dir
from qfp_circuits.studies.noise_study import speedup_survival, write_outputs
from statevector.decompose import count_ops_transpiled

__all__ = ["add_parser", "run"]


def add_parser(subparsers):
    p = subparsers.add_parser("noise", help="where the speedup survives gate noise (MLAE)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_problem_args(p)
    p.add_argument("--two-qubit-errors", type=float, nargs="+", default=[1e-5, 1e-4, 1e-3, 1e-2],
                   help="depolarizing errors of the two-qubit gates (default %(default)s)")
    p.add_argument("--shots", type=int, default=100, help="shots per MLAE circuit (default 100)")
    p.add_argument("--seeds", type=int, default=20, help="seeded trials per point (default 20)")
    p.add_argument("--max-m", type=int, default=11, help="MLAE schedules m = 2..MAX_M (default 11)")
    p.add_argument("--out", default=None, help="directory for survival.csv, curves.csv, curves.png")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    bad = [e for e in args.two_qubit_errors if not 0 <= e < 1]
    if bad:
        raise ValueError(f"--two-qubit-errors must lie in [0, 1), got {bad}")
    for name, value, low, high in (("--shots", args.shots, 1, 10**7), ("--seeds", args.seeds, 1, 10**4),
                                   ("--max-m", args.max_m, 2, 14)):
        if not low <= value <= high:
            raise ValueError(f"{name} must be in {low}..{high}, got {value}")
    if args.out:
        output_dir(args.out)  # before the study runs: a bad folder is refused at once
    problem = problem_from_args(args)
    curves: dict = {}
    rows = speedup_survival(problem, args.two_qubit_errors, range(2, args.max_m + 1), args.shots,
                            range(args.seeds), curves)
    if args.out:
        write_outputs(rows, curves, problem, args.out)
    if args.json:
        print(json.dumps([asdict(r) for r in rows]))
        return 0
    counts = count_ops_transpiled(grover_operator(problem), ("cx", "u"))
    print(f"a = {problem.amplitude:.6f}, Var(p) = {problem.p.var():.4g}; one Q in {{cx, u}}: {counts}")
    print(f"{'p2':>8} {'lambda/Q':>9} {'method':>12} {'floor':>10} {'QAE ahead from':>15} "
          f"{'MC overtakes at':>16}")
    for r in rows:
        ahead = r.qae_ahead_from or "never"
        print(f"{r.two_qubit_error:>8.0e} {r.lam:>9.4f} {r.method:>12} {r.floor:>10.2e} {ahead:>15} "
              f"{r.mc_overtakes_at:>16}")
    return 0
