"""The IQM's stratified bootstrap (agent.common.metrics.stratified_bootstrap_ci, Agarwal et al. 2021): all
replicates in one ``trim_mean`` over a (reps, runs) array against the row-by-row path (one scipy call per
replicate, what a statistic other than ``iqm`` takes), measured in the same run, on the same draws.

Rows: seeds per task x tasks; ``reps`` replicates (2000, the default of every interval the reports
print). Each time is the minimum over ``--repeats`` repeats (process CPU time); every pair of intervals
is checked equal, bit for bit.

    PYTHONPATH=. python3 benchmarks/bench_bootstrap.py
    PYTHONPATH=. python3 benchmarks/bench_bootstrap.py --repeats 5 --json out.json
"""

from __future__ import annotations

import argparse
import json
import time
from functools import partial

import numpy as np

from agent.common.metrics import iqm, stratified_bootstrap_ci

CASES = ((5, 1), (10, 1), (20, 1), (5, 3))
"""(seeds per task, tasks): a quick run's seeds, the paper's 10, a larger run, three tasks pooled."""


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=2000, help="bootstrap replicates")
    ap.add_argument("--repeats", type=int, default=3, help="timing repeats (the minimum is kept)")
    ap.add_argument("--json", help="also write the rows here")
    args = ap.parse_args(argv)
    rows = []
    for seeds, tasks in CASES:
        scores = np.random.default_rng(seeds).normal(size=(seeds, tasks))
        one_call = stratified_bootstrap_ci(scores, reps=args.reps, rng=0)
        by_row = stratified_bootstrap_ci(scores, lambda x: iqm(x), reps=args.reps, rng=0)
        assert one_call == by_row, (seeds, tasks, one_call, by_row)
        fast = best(partial(stratified_bootstrap_ci, scores, reps=args.reps, rng=0), args.repeats)
        slow = best(partial(stratified_bootstrap_ci, scores, lambda x: iqm(x), reps=args.reps, rng=0),
                    args.repeats)
        rows.append({"seeds": seeds, "tasks": tasks, "reps": args.reps, "one_call_ms": 1e3 * fast,
                     "row_by_row_ms": 1e3 * slow, "ratio": slow / fast})
    print("| seeds x tasks | one trim_mean (ms) | row by row (ms) | row by row / one call |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['seeds']} x {r['tasks']} | {r['one_call_ms']:.2f} | {r['row_by_row_ms']:.0f} | "
              f"{r['ratio']:.0f} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return rows


if __name__ == "__main__":
    main()
