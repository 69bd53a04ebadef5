"""The numbers behind the figures and the claims, from the studies' files (pure numpy/scipy; no
plotting): FP distributions, the query-complexity summary, scaling timings and their exponents, the
qubit ablation, the 2-D phase portrait and the reward landscape. Each function returns the JSON-able
dict stored as ``data/fig_<figure>.json`` (merged with the run numbers of :mod:`agent.reproduce.analysis`
where a figure has both)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import ndimage

__all__ = [
    "ablation_means",
    "complexity_study_data",
    "exponent_fit",
    "fp_data",
    "landscape_data",
    "phase_data",
    "scaling_data",
]


def landscape_data() -> dict:
    """Eq. (reward) along x_1 (other coordinates 0): the curve, both optima and the barrier."""
    from agent.common.env import GLOBAL_CENTER, LOCAL_CENTER, reward

    x = np.linspace(-3, 3, 1201)
    r = reward(np.column_stack([x, np.zeros((x.size, 3))]))
    i_loc, i_glob = np.argmax(np.where(x < 0, r, -np.inf)), np.argmax(np.where(x > 0, r, -np.inf))
    return {
        "x": x,
        "reward": r,
        "centres": {
            "local": [LOCAL_CENTER, float(reward(np.array([LOCAL_CENTER, 0, 0, 0])))],
            "global": [GLOBAL_CENTER, float(reward(np.array([GLOBAL_CENTER, 0, 0, 0])))],
            "barrier": [0.0, float(reward(np.zeros(4)))],
        },
        "local_max": [float(x[i_loc]), float(r[i_loc])],
        "global_max": [float(x[i_glob]), float(r[i_glob])],
        "barrier_min": [
            float(x[np.argmin(np.where(np.abs(x) < 1, r, np.inf))]),
            float(r[np.abs(x) < 1].min()),
        ],
    }


def bonus_data(raw: dict | None) -> dict:
    """From data/bonus_by_backend.json: the bonus per backend (mean over refreshes) on the grid, its
    deviation from the exact bonus, and the exact bonus at the barrier (the interior maximum between the
    two wells), at each well (interior minima, named by the nearer reward optimum) and at the edges."""
    if not raw:
        return {}
    from agent.common.env import GLOBAL_CENTER, LOCAL_CENTER

    x, exact = np.asarray(raw["x"]), np.asarray(raw["exact"])
    inner = np.arange(1, x.size - 1)
    minima = inner[(exact[inner] < exact[inner - 1]) & (exact[inner] <= exact[inner + 1])]
    wells = {}
    for i in minima:
        name = "global_well" if abs(x[i] - GLOBAL_CENTER) < abs(x[i] - LOCAL_CENTER) else "local_well"
        wells[name] = [float(x[i]), float(exact[i])]
    points = dict(wells)
    if len(minima) >= 2:
        lo, hi = int(minima.min()), int(minima.max())
        b = lo + int(np.argmax(exact[lo:hi + 1]))
        points["barrier"] = [float(x[b]), float(exact[b])]
    points["left_edge"] = [float(x[0]), float(exact[0])]
    points["right_edge"] = [float(x[-1]), float(exact[-1])]
    return {
        "x": x,
        "exact": exact,
        "alpha": raw["alpha"],
        "beta": raw["beta"],
        "points": points,
        "backends": {
            name: {
                "mean": np.asarray(b["mean"]),
                "minus_exact": np.asarray(b["mean"]) - exact,
                "max_shape_deviation": b["max_shape_deviation"],
                "offset_range": [float(min(b["offsets"])), float(max(b["offsets"]))],
            }
            for name, b in raw["backends"].items()
        },
    }


def _modes(y) -> int:
    """Local maxima above 1e-3 of the peak."""
    y = np.asarray(y)
    return int(np.sum((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 1e-3 * y.max())))


def fp_data(fp: dict | None) -> dict:
    """Per grid: the TVs, peaks, modes and solver errors of data/fp_distributions.json; the evolution's
    relaxation time, final TV and the first time the TV drops below 0.01."""
    if not fp:
        return {}
    out: dict[str, Any] = {}
    for g in fp["grids"].values():
        ex = np.asarray(g["rho_exact"])
        row = {k: g[k] for k in ("tv_circuit", "tv_annealed", "tv_pde", "max_rel_err_pde")}
        row.update(
            n=g["n"],
            N=g["N"],
            peak_exact=float(np.max(ex)),
            peak_circuit=float(np.max(g["rho_circuit"])),
            peak_annealed=float(np.max(g["rho_annealed"])),
            max_err_pde_over_peak=float(np.max(np.abs(np.asarray(g["rho_pde"]) - ex))) / max(g["rho_exact"]),
            max_err_pde_vs_continuum=float(
                np.max(np.abs(np.asarray(g["rho_pde"]) - np.asarray(g["rho_continuum"])))
                / np.asarray(g["rho_continuum"]).max()
            ),
            continuum_vs_exact=float(
                np.max(np.abs(ex - np.asarray(g["rho_continuum"]))) / np.asarray(g["rho_continuum"]).max()
            ),
            modes={k: _modes(g[f"rho_{k}"]) for k in ("exact", "circuit", "annealed")},
            annealed_inversions=g["annealed_inversions"],
            annealed_potential_evaluations=g["annealed_potential_evaluations"],
        )
        out[str(g["n"])] = row
    ev = fp["evolution"]
    t, tv = np.asarray(ev["times"]), np.asarray(ev["tv_to_stationary"])
    out["evolution"] = {
        "relaxation_time": ev["relaxation_time"],
        "t_final": float(t[-1]),
        "tv_final": float(tv[-1]),
        "t_tv_below_0.01": float(t[np.argmax(tv < 0.01)]) if np.any(tv < 0.01) else None,
    }
    out["agent_beta_1.5_tv_annealed"] = fp["agent_beta_1.5_tv_annealed"]
    return out


def complexity_study_data(summary: dict | None, problem: str = "paper") -> dict:
    """Per method of ``problem`` (quadrature aside): slope, its interval, queries and median errors; the
    measured gap between canonical QAE and Monte Carlo on their common query range; the ratios."""
    if not summary:
        return {}
    slopes = {}
    for m in summary["methods"].values():
        if m["problem"] != problem or m["method"] == "quadrature":
            continue
        slopes[m["method"]] = {
            "slope": m["slope"],
            "slope_ci": m["slope_ci"],
            "queries": [p["mean_oracle_queries"] for p in m["points"]],
            "median_error": [max(p["median_abs_error"], 1e-9) for p in m["points"]],
        }
    data: dict[str, Any] = {"problem": problem, "slopes": slopes, "ratios": summary.get("ratios")}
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
        data["gap"] = {"queries": qs, "canonical": np.exp(cq), "monte_carlo": np.exp(cm)}
    return data


def exponent_fit(ex: dict | None, series: str, reading: str = "all") -> dict | None:
    """The fitted exponent of ``series`` in data/scaling_exponents.json (reading "all" repeats or per-d
    "median"), or None when absent or without a finite interval."""
    e = {f["series"]: f for f in (ex or {}).get(reading, [])}.get(series)
    return e if e and math.isfinite(e["ci_low"]) else None


def ablation_means(rows: list[dict]) -> dict[str, dict[int, float]]:
    """Mean MSE vs the continuum rho* over seeds, per backend and n (data/qubit_ablation.csv)."""
    by: dict[str, dict[int, list]] = {}
    for r in rows:
        by.setdefault(r["backend"], {}).setdefault(int(r["n"]), []).append(float(r["mse_continuum"]))
    return {b: {n: float(np.mean(v)) for n, v in sorted(d.items())} for b, d in by.items()}


def scaling_data(time_rows: list[dict], exponents: dict | None, ablation_rows: list[dict]) -> dict:
    """Per timing series: every (d, seconds) and the per-d medians; the fitted exponents as stored; the
    ablation's mean MSE per backend and n."""
    series = {}
    for name in dict.fromkeys(r["series"] for r in time_rows):
        sel = [r for r in time_rows if r["series"] == name]
        d = np.array([float(r["d"]) for r in sel])
        t = np.array([float(r["seconds"]) for r in sel])
        dims = np.unique(d)
        series[name] = {
            "d": d,
            "seconds": t,
            "dims": dims,
            "median": [float(np.median(t[d == k])) for k in dims],
        }
    means = ablation_means(ablation_rows)
    return {
        "exponents": exponents,
        "series": series,
        "ablation": {b: {str(n): v for n, v in d.items()} for b, d in means.items()},
    }


def phase_data(phase: dict | None) -> dict:
    """Attractors of the 2-D drift: connected groups of grid local minima of V (ties across a symmetric
    axis are one), as (x1, x2) centroids."""
    if not phase:
        return {}
    axis = np.asarray(phase["axis"])
    V = np.asarray(phase["potential"])
    is_min = V <= ndimage.minimum_filter(V, size=3, mode="nearest")
    labels, k = ndimage.label(is_min, structure=np.ones((3, 3)))
    mins = [
        (float(axis[np.nonzero(labels == i)[1]].mean()), float(axis[np.nonzero(labels == i)[0]].mean()))
        for i in range(1, k + 1)
    ]
    return {"attractors": mins}
