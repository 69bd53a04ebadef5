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

__all__ = ["add_problem_args", "problem_from_args", "DomainAction"]


class DomainAction(argparse.Action):
    """``--domain A B`` or ``--domain=A,B`` as two floats (negative values included: ``--domain -1e3 1e3``,
    ``--domain=-3,3``); anything else is refused naming what was given."""

    def __call__(self, parser, namespace, values, option_string=None):
        parts = values[0].split(",") if len(values) == 1 else list(values)
        if len(parts) != 2:
            parser.error(f"argument {option_string}: expected two numbers A B (or A,B), "
                         f"got {' '.join(values)!r}")
        try:
            pair = [float(v) for v in parts]
        except ValueError:
            parser.error(f"argument {option_string}: invalid float value in {' '.join(values)!r}")
        setattr(namespace, self.dest, pair)


def add_problem_args(p: argparse.ArgumentParser, index_qubits: int = PAPER_NUM_INDEX_QUBITS) -> None:
    g = p.add_argument_group("problem")
    g.add_argument("--potential", default=PAPER_POTENTIAL,
                   help="V(x) as an expression over x (or x1..xd), e.g. '0.5*x**2' (default: the paper's)")
    temp = g.add_mutually_exclusive_group()
    temp.add_argument("--D", type=float, default=None, help=f"diffusion D > 0 (default {PAPER_D})")
    temp.add_argument("--beta", type=float, default=None, help="inverse temperature beta = 1/D")
    g.add_argument("--domain", nargs="+", action=DomainAction, metavar="A B", default=list(PAPER_DOMAIN),
                   help="box [A, B] in every dimension, also written --domain=A,B (default %(default)s)")
    g.add_argument("--index-qubits", type=int, default=index_qubits,
                   help="n: index qubits per dimension, N = 2^(n d) grid points (default %(default)s)")
    g.add_argument("--dim", type=int, default=1, help="d: number of dimensions (default 1)")


def problem_from_args(args) -> FPProblem:
    if args.beta is not None:
        return FPProblem.from_beta(args.potential, args.beta, tuple(args.domain), args.index_qubits, args.dim)
    D = PAPER_D if args.D is None else args.D
    return FPProblem(args.potential, D, tuple(args.domain), args.index_qubits, args.dim)
