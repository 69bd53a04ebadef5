"""One function per paper figure: data in, PNG out (matplotlib Agg). Each returns the numbers it drew
(a JSON-able dict) so that the pipeline can store them beside the PNG (``data/fig_<name>.json``) and the
claims can cite them. Every panel is drawn from measured data except ``landscape`` (eq. (reward) is a
formula, as is the paper's figure); a panel whose input file is missing says so instead of drawing.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from agent.reproduce.data import (  # noqa: E402
    KL_EPS,
    VIS_BINS,
    VIS_EDGES,
    RunData,
    kl_smoothed,
    rho_star_bins,
    smooth,
)

__all__ = [
    "FINAL",
    "WINDOW",
    "draw_all",
    "fig_complexity",
    "fig_exploration",
    "fig_fp_distributions",
    "fig_landscape",
    "fig_learning",
    "fig_mode_collapse",
    "fig_phase",
    "fig_scaling",
]

WINDOW = 25
"""Smoothing window of the learning curves (the paper's)."""
FINAL = 80
"""Table 1 and the visitation panels use the final 80 episodes (fewer if a run has fewer)."""
KL_WINDOW = 10
"""KL over training: visitation pooled over 10-episode windows and over seeds."""
COLORS = {
    "QuantFPFlow (circuit)": "tab:red",
    "QuantFPFlow (annealed)": "tab:orange",
    "QuantFPFlow (exact)": "tab:pink",
    "QuantFPFlow (analytic)": "tab:brown",
    "QuantFPFlow (paper eqs.)": "tab:purple",
    "SAC": "tab:blue",
    "DDPG": "tab:green",
    "Random": "grey",
}
DPI = 110


def _color(label: str) -> str:
    return COLORS.get(label, "black")


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _missing(ax, text: str) -> None:
    ax.text(
        0.5,
        0.5,
        text,
        ha="center",
        va="center",
        transform=ax.transAxes,
        fontsize=8,
        wrap=True,
        color="dimgrey",
    )
    ax.set_xticks([])
    ax.set_yticks([])


def _starts(runs: list[RunData]) -> list[str]:
    order = ["origin", "deceptive"]
    found = {r.start for r in runs}
    return [s for s in order if s in found] + sorted(found - set(order))


def _mean_std(stack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return stack.mean(axis=0), stack.std(axis=0)


# ---------------------------------------------------------------------------------------------- landscape


def fig_landscape(path) -> dict:
    """Eq. (reward) along x_1 (other dims 0) with both optima and the barrier marked."""
    from agent.common.env import GLOBAL_CENTER, LOCAL_CENTER, reward

    x = np.linspace(-3, 3, 1201)
    r = reward(np.column_stack([x, np.zeros((x.size, 3))]))
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(x, r, color="black", lw=1.6, label="r(x$_1$, 0, 0, 0), eq. (reward)")
    for c, name, col in (
        (LOCAL_CENTER, "local optimum", "tab:blue"),
        (GLOBAL_CENTER, "global optimum", "tab:red"),
    ):
        ax.axvline(
            c,
            ls="--",
            color=col,
            lw=1,
            label=f"{name} x$_1$={c:+.1f}, r={reward(np.array([c, 0, 0, 0])):.2f}",
        )
        ax.axvspan(c - 0.5, c + 0.5, color=col, alpha=0.08)
    ax.axvline(0, ls=":", color="grey", lw=1, label=f"barrier x$_1$=0, r={reward(np.zeros(4)):.2f}")
    ax.set(
        xlabel="x$_1$",
        ylabel="reward",
        title="MultimodalRewardEnv reward landscape (shaded: |x$_1$ -+ 1.5| < 0.5)",
    )
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    _save(fig, path)
    i_loc, i_glob = np.argmax(np.where(x < 0, r, -np.inf)), np.argmax(np.where(x > 0, r, -np.inf))
    return {
        "local_max": [float(x[i_loc]), float(r[i_loc])],
        "global_max": [float(x[i_glob]), float(r[i_glob])],
        "barrier_min": [
            float(x[np.argmin(np.where(np.abs(x) < 1, r, np.inf))]),
            float(r[np.abs(x) < 1].min()),
        ],
    }


# ---------------------------------------------------------------------------------------------- learning


def _agent_runs(runs: list[RunData], start: str) -> list[RunData]:
    order = [
        "QuantFPFlow (circuit)",
        "QuantFPFlow (annealed)",
        "QuantFPFlow (exact)",
        "QuantFPFlow (analytic)",
        "QuantFPFlow (paper eqs.)",
        "SAC",
        "DDPG",
        "Random",
    ]
    mine = [r for r in runs if r.start == start and r.n_episodes > 0]
    return sorted(mine, key=lambda r: order.index(r.label) if r.label in order else 99)


def final_stats(run: RunData, column: str = "env_return", final: int = FINAL) -> dict:
    """Mean and std over the final min(final, n) episodes, pooled over seeds, and the per-seed means."""
    tails = [c[-min(final, c.size) :] for c in run.column(column) if c.size]
    if not tails:
        return {"mean": math.nan, "std": math.nan, "per_seed": [], "episodes": 0}
    pooled = np.concatenate(tails)
    return {
        "mean": float(pooled.mean()),
        "std": float(pooled.std()),
        "per_seed": [float(t.mean()) for t in tails],
        "episodes": int(min(t.size for t in tails)),
    }


def fig_learning(runs: list[RunData], path) -> dict:
    """Per start (row): smoothed env return (window 25) +- 1 s.d. over seeds; global-optimum rate per
    episode (smoothed); final-80-episode mean +- s.d. bars."""
    starts = _starts(runs) or ["origin"]
    fig, axes = plt.subplots(len(starts), 3, figsize=(16, 4.2 * len(starts)), squeeze=False)
    data: dict[str, Any] = {}
    for row, start in zip(axes, starts):
        mine = _agent_runs(runs, start)
        data[start] = {}
        if not mine:
            for ax in row:
                _missing(ax, f"no training runs for start={start}")
            continue
        bars = []
        for r in mine:
            ret = r.stacked("env_return")
            glob = r.stacked("global_rate")
            n_seeds, n = ret.shape
            if n == 0:
                continue
            sm = np.vstack([smooth(x, WINDOW) for x in ret])
            m, s = _mean_std(sm)
            ep = np.arange(n)
            c = _color(r.label)
            lab = f"{r.label} ({n_seeds} seed{'s' * (n_seeds > 1)})"
            mark = "o" if n < 5 else None
            row[0].plot(ep, m, color=c, label=lab, marker=mark, ms=3)
            row[0].fill_between(ep, m - s, m + s, color=c, alpha=0.15)
            gm = np.vstack([smooth(x, WINDOW) for x in glob]).mean(axis=0)
            row[1].plot(ep, gm, color=c, label=lab, marker=mark, ms=3)
            fs = final_stats(r)
            stopped = bool(r.summary.get("stopped"))
            bars.append((r.label, fs["mean"], fs["std"], c, fs["episodes"], stopped))
            data[start][r.label] = {
                "seeds": n_seeds,
                "episodes": n,
                "final": fs,
                "final_global_rate": final_stats(r, "global_rate")["mean"],
                "smoothed_mean": m,
                "stopped": stopped,
            }
        row[0].set(
            xlabel="episode",
            ylabel=f"env return (window {WINDOW})",
            title=f"start={start}: learning curves (bands: +-1 s.d. over seeds)",
        )
        row[0].axhline(0, color="k", lw=0.5)
        row[0].legend(fontsize=7)
        row[1].set(
            xlabel="episode",
            ylabel="fraction of steps with |x$_1$-1.5|<0.5",
            title=f"start={start}: global-optimum rate (window {WINDOW})",
            ylim=(-0.02, 1.02),
        )
        ax = row[2]
        xs = np.arange(len(bars))
        ax.bar(
            xs,
            [b[1] for b in bars],
            yerr=[b[2] for b in bars],
            color=[b[3] for b in bars],
            capsize=4,
            alpha=0.8,
        )
        for i, b in enumerate(bars):
            note = f"last {b[4]}" + (" (stopped)" if b[5] else "")
            ax.text(
                i, b[1], f"{b[1]:.0f}\n{note}", ha="center", va="bottom" if b[1] >= 0 else "top", fontsize=6
            )
        ax.set_xticks(xs, [b[0].replace("QuantFPFlow ", "QFP\n") for b in bars], fontsize=7)
        ax.axhline(0, color="k", lw=0.5)
        ax.set(ylabel="env return", title=f"start={start}: mean +- s.d. over final <= {FINAL} episodes")
    fig.tight_layout()
    _save(fig, path)
    return data


# ---------------------------------------------------------------------------------------------- exploration


def _final_visitation(run: RunData, final: int = FINAL) -> np.ndarray | None:
    """In-range counts (60 bins) over each seed's final min(final, n) episodes, summed over seeds."""
    if not run.visitation:
        return None
    tot = np.zeros(VIS_BINS)
    for _, counts in run.visitation.values():
        if counts.size:
            tot += counts[-min(final, counts.shape[0]) :, 1:-1].sum(axis=0)
    return tot if tot.sum() > 0 else None


def _vis_runs(runs: list[RunData], start: str) -> list[RunData]:
    return [r for r in _agent_runs(runs, start) if r.label != "QuantFPFlow (paper eqs.)"]


def fig_exploration(runs: list[RunData], path) -> dict:
    """Per start: QuantFPFlow env return vs bonus per episode; policy entropy per episode for every agent;
    state-visitation density along x_1 over the final 80 episodes (visitation.csv)."""
    starts = _starts(runs) or ["origin"]
    fig, axes = plt.subplots(len(starts), 3, figsize=(16, 4.2 * len(starts)), squeeze=False)
    centres = 0.5 * (VIS_EDGES[1:] + VIS_EDGES[:-1])
    width = VIS_EDGES[1] - VIS_EDGES[0]
    data: dict[str, Any] = {}
    for row, start in zip(axes, starts):
        mine = _agent_runs(runs, start)
        data[start] = {"entropy": {}, "visitation": {}}
        qfp = next((r for r in mine if r.label == "QuantFPFlow (circuit)"), None) or next(
            (r for r in mine if r.agent == "quantfpflow" and r.variant == "corrected"), None
        )
        ax = row[0]
        if qfp is None:
            _missing(ax, "no corrected QuantFPFlow run")
        else:
            env = qfp.stacked("env_return")
            bon = qfp.stacked("bonus")
            steps = qfp.stacked("steps")
            ep = np.arange(env.shape[1])
            ax.plot(ep, env.mean(0), "k--", lw=1, label="env return (left)")
            ax.set(
                xlabel="episode",
                ylabel="env return per episode",
                title=f"start={start}: {qfp.label}\nreward decomposition ({env.shape[0]} seeds)",
            )
            ax2 = ax.twinx()
            per_step = (bon / steps).mean(0)
            ax2.fill_between(ep, 0, per_step, color="tab:red", alpha=0.3, label="bonus per step (right)")
            ax2.set_ylabel("bonus alpha log(1/rho*) per step", color="tab:red")
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = ax2.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower right")
            data[start]["bonus"] = {
                "label": qfp.label,
                "per_step_mean": per_step,
                "per_episode_mean": bon.mean(0),
                "env_return_mean": env.mean(0),
            }
        ax = row[1]
        for r in mine:
            ent = r.stacked("entropy")
            if ent.size == 0:
                continue
            m = ent.mean(0)
            ax.plot(
                np.arange(m.size),
                m,
                color=_color(r.label),
                label=r.label,
                marker="o" if m.size < 5 else None,
                ms=3,
            )
            data[start]["entropy"][r.label] = {
                "first": float(m[0]),
                "last": float(m[-1]),
                "final_mean": final_stats(r, "entropy")["mean"],
            }
        ax.axhline(
            2 * 0.5 * math.log(2 * math.pi * math.e * 0.3),
            color="k",
            ls=":",
            lw=0.8,
            label="2-D Gaussian, sigma$^2$=D=0.3: 1.63 nats",
        )
        ax.axhline(
            2 * math.log(2), color="tab:blue", ls=":", lw=0.8, label="max on [-1,1]$^2$: 2 log 2 = 1.39"
        )
        ax.set(
            xlabel="episode",
            ylabel="policy entropy (nats, episode mean)",
            title=f"start={start}: policy entropy",
        )
        ax.legend(fontsize=6)
        ax = row[2]
        drew = False
        for r in _vis_runs(runs, start):
            tot = _final_visitation(r)
            if tot is None:
                continue
            dens = tot / (tot.sum() * width)
            ax.plot(centres, dens, color=_color(r.label), label=r.label, drawstyle="steps-mid")
            data[start]["visitation"][r.label] = dens
            drew = True
        if drew:
            ax.axvline(-1.5, color="k", ls="--", lw=0.6)
            ax.axvline(1.5, color="k", ls="--", lw=0.6)
            ax.set(
                xlabel="x$_1$",
                ylabel="density",
                title=f"start={start}: state visitation, final <= {FINAL} episodes",
            )
            ax.legend(fontsize=7)
        else:
            _missing(
                ax,
                "state visitation: no visitation.csv in the run directories\n"
                "(agent.training does not write it yet); not measured",
            )
    fig.tight_layout()
    _save(fig, path)
    return data


# ---------------------------------------------------------------------------------------------- FP


def fig_fp_distributions(fp: dict | None, path) -> dict:
    """V(x); rho* exact vs circuit QAE vs Algorithm 1 vs FP PDE (one panel per grid); FP evolution heatmap."""
    if not fp:
        fig, ax = plt.subplots(figsize=(6, 3))
        _missing(ax, "data/fp_distributions.json missing")
        _save(fig, path)
        return {}
    grids = list(fp["grids"].values())
    fig, axes = plt.subplots(1, 2 + len(grids), figsize=(5 * (2 + len(grids)), 4))
    g0 = grids[0]
    axes[0].plot(g0["x"], g0["V"], color="black")
    axes[0].set(xlabel="x", ylabel="V(x)", title="V(x) = 0.5(x$^2$-2)$^2$ + 0.3 sin 3x")
    out: dict[str, Any] = {}
    for ax, g in zip(axes[1:], grids):
        ax.plot(g["x"], g["rho_exact"], "k--", lw=1.5, label="exact exp(-V/D)/Z$_N$ (ground truth)")
        ax.plot(
            g["x"], g["rho_circuit"], color="tab:red", lw=1, label=f"circuit QAE, TV {g['tv_circuit']:.1e}"
        )
        ax.plot(
            g["x"],
            g["rho_annealed"],
            color="tab:orange",
            lw=1,
            label=f"Algorithm 1 (annealed), TV {g['tv_annealed']:.2f}",
        )
        ax.plot(
            g["x"],
            g["rho_pde"],
            color="tab:blue",
            lw=1,
            ls=":",
            label=f"FP PDE stationary, TV {g['tv_pde']:.0e}",
        )
        ax.set(xlabel="x", ylabel="rho*(x)", title=f"rho*, D=0.3, n={g['n']} ({g['N']} points)")
        ax.legend(fontsize=6)
        out[str(g["n"])] = {k: g[k] for k in ("tv_circuit", "tv_annealed", "tv_pde", "max_rel_err_pde")}
        out[str(g["n"])]["peak_exact"] = float(np.max(g["rho_exact"]))
        out[str(g["n"])]["peak_circuit"] = float(np.max(g["rho_circuit"]))
        out[str(g["n"])]["peak_annealed"] = float(np.max(g["rho_annealed"]))
    ev = fp["evolution"]
    t = np.asarray(ev["times"])
    rho_t = np.asarray(ev["rho_t"])
    ax = axes[-1]
    mesh = ax.pcolormesh(ev["x"], t[1:], rho_t[1:], shading="nearest", cmap="viridis")
    ax.set_yscale("log")
    fig.colorbar(mesh, ax=ax, label="rho(x, t)")
    ax.set(
        xlabel="x",
        ylabel="t (log)",
        title=f"FP evolution from uniform, n={ev['n']} (relaxation time {ev['relaxation_time']:.0f})",
    )
    tv = np.asarray(ev["tv_to_stationary"])
    out["evolution"] = {
        "relaxation_time": ev["relaxation_time"],
        "tv_final": float(tv[-1]),
        "t_tv_below_0.01": float(t[np.argmax(tv < 0.01)]) if np.any(tv < 0.01) else None,
    }
    fig.tight_layout()
    _save(fig, path)
    return out


# ---------------------------------------------------------------------------------------------- complexity


def fig_complexity(summary: dict | None, runs: list[RunData], path, problem: str = "paper") -> dict:
    """Error vs oracle queries (complexity study), per-step env reward over the first 100 episodes, and
    policy entropy against update steps (start origin)."""
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.4))
    data: dict[str, Any] = {}
    ax = axes[0]
    if not summary:
        _missing(ax, "complexity/complexity_summary.json missing")
    else:
        slopes = {}
        for m in summary["methods"].values():
            if m["problem"] != problem or m["method"] == "quadrature":
                continue
            q = [p["mean_oracle_queries"] for p in m["points"]]
            e = [max(p["median_abs_error"], 1e-9) for p in m["points"]]
            s = "n/a" if m["slope"] is None else f"{m['slope']:.2f}"
            ax.plot(q, e, "o-", ms=3, label=f"{m['method']} (slope {s})")
            slopes[m["method"]] = {
                "slope": m["slope"],
                "slope_ci": m["slope_ci"],
                "queries": q,
                "median_error": e,
            }
        mc, can = slopes.get("monte_carlo"), slopes.get("canonical")
        if mc and can:
            lo = max(min(can["queries"]), min(mc["queries"]))
            hi = min(max(can["queries"]), max(mc["queries"]))
            qs = np.geomspace(lo, max(hi, lo * 1.001), 50)
            cq = np.interp(np.log(qs), np.log(can["queries"]), np.log(can["median_error"]))
            cm = np.interp(
                np.log(qs),
                np.log(sorted(mc["queries"])),
                np.log([e for _, e in sorted(zip(mc["queries"], mc["median_error"]))]),
            )
            ax.fill_between(
                qs,
                np.exp(cq),
                np.exp(cm),
                where=cm > cq,
                color="grey",
                alpha=0.15,
                label="gap canonical QAE vs MC (measured)",
            )
        ax.set(
            xscale="log",
            yscale="log",
            xlabel="oracle queries N$_A$ (MC: samples of p$_i$)",
            ylabel="median |a_est - a|",
            title=f"query complexity, problem '{problem}' (measured)",
        )
        ax.legend(fontsize=6)
        data["slopes"] = slopes
        data["ratios"] = summary.get("ratios")
    origin = _agent_runs(runs, "origin") or _agent_runs(runs, (_starts(runs) or ["origin"])[0])
    ax = axes[1]
    data["sample_efficiency"] = {}
    for r in origin:
        ret, steps = r.stacked("env_return"), r.stacked("steps")
        if ret.size == 0:
            continue
        per = (ret / steps)[:, :100]
        m = np.vstack([smooth(x, 10) for x in per]).mean(0)
        ax.plot(
            np.arange(m.size),
            m,
            color=_color(r.label),
            label=r.label,
            marker="o" if m.size < 5 else None,
            ms=3,
        )
        data["sample_efficiency"][r.label] = {
            "mean_first_100": float(per.mean()),
            "episodes": int(per.shape[1]),
        }
    ax.set(
        xlabel="episode",
        ylabel="env reward per step (window 10)",
        title="sample efficiency, first 100 episodes",
    )
    ax.legend(fontsize=6)
    ax = axes[2]
    for r in origin:
        ent, steps = r.stacked("entropy"), r.stacked("steps")
        if ent.size == 0:
            continue
        x = np.cumsum(steps.mean(0))
        ax.plot(
            x, ent.mean(0), color=_color(r.label), label=r.label, marker="o" if x.size < 5 else None, ms=3
        )
    ax.set(
        xlabel="environment (update) steps",
        ylabel="policy entropy (nats)",
        title="policy entropy during training",
    )
    ax.legend(fontsize=6)
    fig.tight_layout()
    _save(fig, path)
    return data


# ---------------------------------------------------------------------------------------------- scaling


def fig_scaling(time_rows: list[dict], exponents: dict | None, ablation_rows: list[dict], path) -> dict:
    """Wall time vs d (log-log) with fitted exponents; rho* MSE vs index qubits per backend."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    ax = axes[0]
    data: dict[str, Any] = {"exponents": exponents}
    fits = {e["series"]: e for e in (exponents or {}).get("all", [])}
    if not time_rows:
        _missing(ax, "data/scaling_time.csv missing")
    for name in dict.fromkeys(r["series"] for r in time_rows):
        sel = [r for r in time_rows if r["series"] == name]
        d = np.array([float(r["d"]) for r in sel])
        t = np.array([float(r["seconds"]) for r in sel])
        dims = np.unique(d)
        med = np.array([np.median(t[d == k]) for k in dims])
        f = fits.get(name)
        lab = name if not f else f"{name}: k={f['k']:.2f} [{f['ci_low']:.2f}, {f['ci_high']:.2f}]"
        (line,) = ax.plot(dims, med, "o-", label=lab)
        ax.scatter(d, t, s=8, color=line.get_color(), alpha=0.4)
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="state dimension d",
        ylabel="seconds",
        title="time vs d (fit log t = c + k log d, 95% CI, all repeats)",
    )
    if time_rows:
        ax.set_xticks(
            sorted({int(r["d"]) for r in time_rows}),
            [str(v) for v in sorted({int(r["d"]) for r in time_rows})],
        )
        ax.legend(fontsize=6)
    ax = axes[1]
    data["ablation"] = {}
    if not ablation_rows:
        _missing(ax, "data/qubit_ablation.csv missing")
    for backend in dict.fromkeys(r["backend"] for r in ablation_rows):
        sel = [r for r in ablation_rows if r["backend"] == backend]
        ns = sorted({int(r["n"]) for r in sel})
        mse = [float(np.mean([float(r["mse_continuum"]) for r in sel if int(r["n"]) == n])) for n in ns]
        ax.plot(ns, np.maximum(mse, 1e-32), "o-", label=backend)
        data["ablation"][backend] = dict(zip(map(str, ns), mse))
    if ablation_rows:
        ax.axhline(8.4e-2, color="k", ls="--", lw=0.8, label="paper: 8.4e-2 for n >= 5")
        ax.set(
            yscale="log",
            xlabel="index qubits n",
            ylabel="MSE of rho* vs continuum (floor 1e-32)",
            title="qubit ablation (paper's 1-D problem)",
        )
        ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)
    return data


# ---------------------------------------------------------------------------------------------- phase


def fig_phase(phase: dict | None, path) -> dict:
    """Drift field -grad V coloured by |drift| and the 2-D stationary density with contours."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    if not phase:
        for ax in axes:
            _missing(ax, "data/phase.json missing")
        _save(fig, path)
        return {}
    drift, speed, rho = np.asarray(phase["drift"]), np.asarray(phase["speed"]), np.asarray(phase["rho"])
    ax = axes[0]
    axis = np.asarray(phase["axis"])
    strm = ax.streamplot(
        axis, axis, drift[0], drift[1], color=speed, cmap="plasma", density=1.2, linewidth=0.8
    )
    fig.colorbar(strm.lines, ax=ax, label="|drift|")
    # attractors: connected groups of grid local minima of V (ties across a symmetric axis are one)
    from scipy import ndimage

    V = np.asarray(phase["potential"])
    is_min = V <= ndimage.minimum_filter(V, size=3, mode="nearest")
    labels, k = ndimage.label(is_min, structure=np.ones((3, 3)))
    mins = [
        (float(axis[np.nonzero(labels == i)[1]].mean()), float(axis[np.nonzero(labels == i)[0]].mean()))
        for i in range(1, k + 1)
    ]
    for mx, my in mins:
        ax.plot(mx, my, "k*", ms=10)
    ax.set(
        xlabel="x$_1$",
        ylabel="x$_2$",
        title=f"drift -grad V (stars: attractors), V = {phase.get('potential_text', '?')}",
        aspect="equal",
    )
    ax.title.set_fontsize(8)
    ax = axes[1]
    mesh = ax.pcolormesh(axis, axis, rho, shading="nearest", cmap="viridis")
    ax.contour(axis, axis, rho, levels=6, colors="white", linewidths=0.7)
    fig.colorbar(mesh, ax=ax, label="rho*(x$_1$, x$_2$)")
    ax.set(
        xlabel="x$_1$",
        ylabel="x$_2$",
        title=f"2-D stationary density exp(-V/D)/Z, D={phase['D']}",
        aspect="equal",
    )
    fig.tight_layout()
    _save(fig, path)
    return {"attractors": mins}


# ---------------------------------------------------------------------------------------------- mode collapse


def _kl_curve(run: RunData, q: np.ndarray, window: int = KL_WINDOW) -> tuple[np.ndarray, np.ndarray]:
    counts = [c[:, 1:-1] for _, c in run.visitation.values() if c.size]
    n = min(c.shape[0] for c in counts)
    xs, ys = [], []
    for start in range(0, n - window + 1 if n >= window else 1, max(1, window // 2)):
        stop = min(n, start + window)
        pooled = sum(c[start:stop].sum(axis=0) for c in counts)
        xs.append(0.5 * (start + stop - 1))
        ys.append(kl_smoothed(pooled, q))
    return np.array(xs), np.array(ys)


def fig_mode_collapse(runs: list[RunData], path, start: str = "origin", beta: float = 1.5) -> dict:
    """Visitation (final 80 episodes) vs rho* on the same 60 bins; KL(visitation || rho*) over training
    (10-episode windows pooled over seeds, +1e-6 smoothing); coverage P(rho > tau) over the bins."""
    q = rho_star_bins(beta)
    width = VIS_EDGES[1] - VIS_EDGES[0]
    centres = 0.5 * (VIS_EDGES[1:] + VIS_EDGES[:-1])
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.4))
    starts = _starts(runs)
    start = start if start in starts else (starts[0] if starts else start)
    vis = [r for r in _vis_runs(runs, start) if r.visitation]
    axes[0].plot(centres, q / width, "k--", lw=1.5, label=f"rho* (beta={beta}), bin masses / width")
    data: dict[str, Any] = {
        "rho_star_bins": q,
        "kl_eps": KL_EPS,
        "start": start,
        "final_kl": {},
        "coverage": {},
    }
    taus = np.geomspace(1e-3, 2.0, 40)
    axes[2].plot(taus, [(q / width > t).mean() for t in taus], "k--", label="rho*")
    if not vis:
        for ax in axes[1:]:
            _missing(
                ax,
                "no visitation.csv in the run directories\n(agent.training does not write it yet); "
                "KL and coverage not measured",
            )
        axes[0].set_title("rho* only: no visitation.csv to compare")
    for r in vis:
        c = _color(r.label)
        tot = _final_visitation(r)
        dens = tot / (tot.sum() * width)
        axes[0].plot(centres, dens, color=c, drawstyle="steps-mid", label=r.label)
        x, y = _kl_curve(r, q)
        axes[1].plot(x, y, color=c, label=r.label, marker="o" if x.size < 5 else None, ms=3)
        cov = [(dens > t).mean() for t in taus]
        axes[2].plot(taus, cov, color=c, label=r.label)
        data["final_kl"][r.label] = kl_smoothed(tot, q)
        data["coverage"][r.label] = dict(zip([f"{t:.3g}" for t in taus[::8]], cov[::8]))
        data.setdefault("mode", {})[r.label] = float(centres[np.argmax(dens)])
        data.setdefault("mass_global", {})[r.label] = float(
            tot[np.abs(centres - 1.5) < 0.5].sum() / tot.sum()
        )
        data.setdefault("mass_local", {})[r.label] = float(tot[np.abs(centres + 1.5) < 0.5].sum() / tot.sum())
    axes[0].set(
        xlabel="x$_1$", ylabel="density", title=f"start={start}: visitation (final <= {FINAL} ep.) vs rho*"
    )
    axes[0].legend(fontsize=7)
    if vis:
        axes[1].set(
            xlabel="episode",
            ylabel="KL(visitation || rho*) (nats)",
            title=f"KL over training ({KL_WINDOW}-episode windows, +{KL_EPS:g} smoothing)",
        )
        axes[1].legend(fontsize=7)
        axes[2].set(
            xscale="log",
            xlabel="density threshold tau",
            ylabel="P(rho > tau) over the 60 bins",
            title="state-space coverage",
        )
        axes[2].legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)
    return data


# ---------------------------------------------------------------------------------------------- all


def _read_json(path: Path):
    return json.loads(path.read_text()) if path.exists() else None


def _read_csv(path: Path) -> list[dict]:
    import csv

    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def draw_all(out, runs: list[RunData], progress: bool = False) -> dict[str, dict]:
    """Every figure from the files under ``out``; writes <name>.png and data/fig_<name>.json."""
    from tqdm.auto import tqdm

    out = Path(out)
    d = out / "data"
    jobs = {
        "landscape": lambda p: fig_landscape(p),
        "learning": lambda p: fig_learning(runs, p),
        "exploration": lambda p: fig_exploration(runs, p),
        "fp_distributions": lambda p: fig_fp_distributions(_read_json(d / "fp_distributions.json"), p),
        "complexity": lambda p: fig_complexity(
            _read_json(out / "complexity" / "complexity_summary.json"), runs, p
        ),
        "scaling": lambda p: fig_scaling(
            _read_csv(d / "scaling_time.csv"),
            _read_json(d / "scaling_exponents.json"),
            _read_csv(d / "qubit_ablation.csv"),
            p,
        ),
        "phase": lambda p: fig_phase(_read_json(d / "phase.json"), p),
        "mode_collapse": lambda p: fig_mode_collapse(runs, p),
    }
    drawn = {}
    from agent.reproduce.pipeline import _write_json

    for name, fn in tqdm(jobs.items(), desc="figures", unit="fig", disable=not progress):
        drawn[name] = fn(out / f"{name}.png")
        _write_json(d / f"fig_{name}.json", drawn[name])
    return drawn
