"""Options shared by several ``qfpflow`` subcommands, so that a word means one thing everywhere.

``--seeds`` lists seeds (``qfpflow train --seeds 0 1 2``); a number of seeds is ``--num-seeds K``
(``qfpflow reproduce``, ``qfpflow noise``). The old ``--seeds K`` of those commands still works and says
it is deprecated.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_num_seeds"]


class _DeprecatedAlias(argparse.Action):
    """Stores like the option it stands for and prints ``PROG: warning: ...`` to stderr."""

    def __init__(self, option_strings, dest, instead: str, **kwargs):
        self.instead = instead
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog}: warning: {option_string} {values} is deprecated: use {self.instead} {values} "
              f"(--seeds lists seeds, as in qfpflow train --seeds 0 1 2)", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_num_seeds(parser: argparse.ArgumentParser, default: int | None, help: str) -> None:
    """``--num-seeds K`` (into ``args.seeds``), and the deprecated ``--seeds K`` spelling of it."""
    parser.add_argument("--num-seeds", dest="seeds", type=int, default=default, metavar="K", help=help)
    parser.add_argument("--seeds", dest="seeds", type=int, action=_DeprecatedAlias, instead="--num-seeds",
                        metavar="K", help="deprecated spelling of --num-seeds")
