"""Command-line arguments that describe an FPProblem, shared by the subcommands."""

from __future__ import annotations

import argparse

from qfp_circuits.physics.problem import (
    PAPER_D,
    PAPER_DOMAIN,
    PAPER_NUM_INDEX_QUBITS,
    PAPER_POTENTIAL,
    FPProblem,
)

__all__ = ["add_problem_args", "problem_from_args"]


def add_problem_args(p: argparse.ArgumentParser, index_qubits: int = PAPER_NUM_INDEX_QUBITS) -> None:
    g = p.add_argument_group("problem")
    g.add_argument("--potential", default=PAPER_POTENTIAL,
                   help="V(x) as an expression over x (or x1..xd), e.g. '0.5*x**2' (default: the paper's)")
    temp = g.add_mutually_exclusive_group()
    temp.add_argument("--D", type=float, default=None, help=f"diffusion D > 0 (default {PAPER_D})")
    temp.add_argument("--beta", type=float, default=None, help="inverse temperature beta = 1/D")
    g.add_argument("--domain", type=float, nargs=2, metavar=("A", "B"), default=list(PAPER_DOMAIN),
                   help="box [A, B] in every dimension (default %(default)s)")
    g.add_argument("--index-qubits", type=int, default=index_qubits,
                   help="n: index qubits per dimension, N = 2^(n d) grid points (default %(default)s)")
    g.add_argument("--dim", type=int, default=1, help="d: number of dimensions (default 1)")


def problem_from_args(args) -> FPProblem:
    if args.beta is not None:
        return FPProblem.from_beta(args.potential, args.beta, tuple(args.domain), args.index_qubits, args.dim)
    D = PAPER_D if args.D is None else args.D
    return FPProblem(args.potential, D, tuple(args.domain), args.index_qubits, args.dim)
