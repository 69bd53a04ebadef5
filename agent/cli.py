"""``qfpflow train``: the CLI of agent.training.train (registered as an entry point in pyproject.toml).

    qfpflow train --agent {quantfpflow,sac,ddpg,random} [--backend NAME] [--variant paper|corrected]
                  [--index-qubits n] [backend knobs: --eval-qubits m --shots K (circuit, analytic),
                  --grover-iterations G --annealing-steps S (annealed)] [--start origin|deceptive]
                  [--fp-potential double_well|negative_reward|critic] --episodes N --seeds S... --out DIR
                  [--resume] [--no-progress] [--jobs N | --ray ADDRESS]

Options left out keep QuantFPFlowConfig's defaults (the paper's values); the backend knobs' options
are made from the backend configs' fields (qfp_circuits.backends), one option per knob. Exit status:
0 when every seed finished, 1 when a seed was stopped (train prints its message to stderr; its finished
episodes are kept).
``--jobs N`` trains N seeds at once in local processes; ``--ray ADDRESS`` ("local", "auto",
"ray://host:port") runs each seed as a Ray task (pip install quantfpflow[distributed]). Both write the
same files as a serial run (wall_time aside).
"""

from __future__ import annotations

import argparse
import dataclasses

from agent.common.env import START_NAMES
from agent.quantfpflow.config import BACKEND_NAMES, FP_POTENTIALS, VARIANTS, QuantFPFlowConfig
from agent.training import AGENTS, train
from qfp_circuits.backends import BackendConfigs

__all__ = ["add_train_parser", "config_from_args", "run_train"]

_CONFIG_OPTIONS = ("backend", "variant", "index_qubits", "start", "fp_potential", "policy_bias", "alpha",
                   *(k.name for k in BackendConfigs.knob_fields()))
"""Attributes of the parsed options that set QuantFPFlowConfig's flat keys of the same name."""


def add_train_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``train`` subcommand to ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    defaults = QuantFPFlowConfig()
    p = subparsers.add_parser("train", help="train QuantFPFlow or a baseline on MultimodalRewardEnv",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--agent", required=True, choices=AGENTS)
    p.add_argument("--backend", choices=BACKEND_NAMES, help=f"density backend (default {defaults.backend})")
    p.add_argument("--variant", choices=VARIANTS, help=f"QuantFPFlow update (default {defaults.variant})")
    p.add_argument("--index-qubits", type=int, help=f"QAE index qubits n (default {defaults.index_qubits})")
    for name, cls in BackendConfigs.classes().items():
        for k in dataclasses.fields(cls):
            p.add_argument("--" + k.name.replace("_", "-"), type=int,
                           help=f"{k.metadata['help']} ({', '.join(cls.backends)} backend; default "
                                f"{getattr(getattr(defaults.backends, name), k.name)})")
    p.add_argument("--start", choices=START_NAMES, help=f"env start state (default {defaults.start})")
    p.add_argument("--fp-potential", choices=FP_POTENTIALS, help=f"V_FP (default {defaults.fp_potential})")
    p.add_argument("--policy-bias", action="store_true", default=None,
                   help="learn a bias b in the QuantFPFlow mean s^T mu/||s|| + b (ours; default off, as "
                        "in the paper, whose mean is odd in s)")
    p.add_argument("--alpha", type=float, help=f"exploration coefficient alpha (default {defaults.alpha})")
    p.add_argument("--episodes", type=int, default=defaults.episodes,
                   help=f"episodes per seed (default {defaults.episodes})")
    p.add_argument("--seeds", type=int, nargs="+", required=True, help="training seeds (ints >= 0)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=1, help="seeds trained at once in local processes "
                       "(default 1: one after another in this process)")
    where.add_argument("--ray", metavar="ADDRESS", help="run the seeds as Ray tasks on the cluster at "
                       "ADDRESS: 'local' (start one here), 'auto' or 'ray://host:port'")
    p.set_defaults(func=run_train)
    return p


def config_from_args(args: argparse.Namespace) -> QuantFPFlowConfig:
    """The config the options describe (ValueError from QuantFPFlowConfig for bad values)."""
    given = {name: getattr(args, name) for name in _CONFIG_OPTIONS if getattr(args, name, None) is not None}
    return QuantFPFlowConfig().replace(**given)


def run_train(args: argparse.Namespace) -> int:
    """Run ``train`` from parsed options; returns the exit status."""
    summary = train(args.agent, config_from_args(args), args.seeds, args.episodes, args.out,
                    resume=args.resume, progress=not args.no_progress, jobs=args.jobs,
                    ray_address=args.ray)
    for seed, entry in summary["per_seed"].items():
        t1 = entry.get("table1_metrics", {})
        print(f"seed {seed}: {entry['status']}, {entry['episodes']} episodes, "
              f"final mean env return {t1.get('mean_return', float('nan')):.1f}, "
              f"global rate {t1.get('global_rate', float('nan')):.3f}")
    return 1 if summary["stopped"] else 0

