"""report.md: header (scale, machine, date, commit, command), the claims table, the verdict rules, the
readings taken where the paper is ambiguous (pulled from the docstrings of the code that runs), the
figures and the stage timings."""

from __future__ import annotations

import ast
import inspect
import time
from collections import Counter
from pathlib import Path

__all__ = ["ambiguity_readings", "write_report"]

FIGURES = {
    "landscape": "Fig. landscape: eq. (reward) along x1 (formula plot, as the paper's).",
    "learning": "Fig. learning: smoothed env return (window 25, +-1 s.d. over seeds), global-optimum rate, "
    "final-80 mean +- s.d.; one row per env start.",
    "exploration": "Fig. exploration: env return vs per-step bonus (QuantFPFlow), policy entropy per agent, "
    "state visitation (visitation.csv, if written).",
    "fp_distributions": "Fig. fp_distributions: V(x); rho* exact / circuit QAE / Algorithm 1 / FP PDE "
    "at n = 7 "
    "and 9; FP evolution from uniform (log time).",
    "complexity": "Fig. complexity: error vs oracle queries (complexity study), per-step reward in the "
    "first 100 "
    "episodes, entropy vs update steps.",
    "scaling": "Fig. scaling: wall time vs d with fitted exponents (95 % CI); rho* MSE vs index qubits.",
    "phase": "Fig. phase: drift -grad V coloured by |drift|, 2-D stationary density with contours.",
    "mode_collapse": "Fig. mode_collapse: visitation vs rho* (beta = 1.5, 60 bins), KL over training, "
    "coverage.",
}


def _section(doc: str, start: str, stop: str | None = None) -> str:
    i = doc.find(start)
    if i < 0:
        return ""
    j = doc.find(stop, i) if stop else -1
    return doc[i + len(start) : j if j >= 0 else None].strip()


def _config_field_docs() -> list[str]:
    """The docstrings of QuantFPFlowConfig's own fields (after action_dim): our readings."""
    from agent.quantfpflow import config

    tree = ast.parse(inspect.getsource(config))
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "QuantFPFlowConfig")
    out, ours, body = [], False, cls.body
    for a, b in zip(body, body[1:]):
        if isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name):
            name = a.target.id
            if ours and isinstance(b, ast.Expr) and isinstance(b.value, ast.Constant):
                out.append(f"`{name}`: " + " ".join(str(b.value.value).split()))
            if name == "action_dim":
                ours = True
    return out


def ambiguity_readings() -> dict[str, str]:
    """Where the paper is ambiguous, the reading the code takes (from the modules' own docstrings)."""
    from agent.common import env
    from agent.quantfpflow import agent as quantfpflow
    from agent.quantfpflow import config
    from qfp_circuits.physics import problem

    fields = "\n".join(f"- {line}" for line in _config_field_docs())
    return {
        "agent/config.py (temperatures)": " ".join(_section(config.__doc__, "Temperatures:").split()),
        "agent/config.py (fields the paper leaves open)": fields,
        "agent/env.py": _section(
            env.__doc__,
            "Readings of what the paper leaves open (each is a constructor option; defaults are ours):",
        ),
        "agent/quantfpflow.py": _section(
            quantfpflow.__doc__, "Readings of what the paper leaves open:", "The step loop"
        ),
        "qfp_circuits/problem.py": " ".join(problem.__doc__.split("\n\n")[1].split())
        + f" Domain: {problem.PAPER_DOMAIN} (our choice: the paper does not state the range [a, b] "
        "of Algorithm 1).",
    }


def _cell(s: str) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def write_report(out, rows, scale, meta: dict) -> Path:
    from agent.reproduce.claims import __doc__ as rules_doc

    out = Path(out)
    m = meta.get("machine", {})
    counts = Counter(r.verdict for r in rows)
    lines = [
        "# QuantFPFlow: reproduction report",
        "",
        f"- **Scale:** `{scale.name}`: QuantFPFlow {scale.qfp_seeds} seeds x {scale.episodes} episodes "
        f"per backend ({', '.join(scale.backends)}) and the paper's equations on `circuit`; "
        f"Random {scale.random_seeds} x {scale.episodes}; SAC and DDPG {scale.sb3_seeds} x "
        f"{scale.sb3_episodes}; starts {', '.join(scale.starts)}; "
        f"200 steps per episode. The paper: 400 episodes of 200 steps.",
        f"- **Machine:** {m.get('cpu', '?')}, {m.get('cores', '?')} cores, Python {m.get('python', '?')} "
        f"({m.get('platform', '?')}); jobs {meta.get('jobs')}",
        f"- **Date:** {time.strftime('%Y-%m-%d %H:%M:%S %Z')} (this output directory first started "
        f"{meta.get('first_started')})",
        f"- **Git commit:** {meta.get('git_commit')}",
        f"- **Command:** `{meta.get('command')}`",
        f"- **Wall time of this invocation:** "
        f"{meta.get('seconds_this_invocation', meta.get('seconds_this_invocation_before_outputs', '?'))} s "
        "(stages skipped on a re-run take no time; per-stage seconds below)",
        "- **Invocations into this directory:** "
        + ("; ".join(f"{i['started']}: {i['seconds']} s" for i in meta.get("invocations", [])) or "this one"),
        f"- **Verdicts:** {counts.get('holds', 0)} hold, {counts.get('does not hold', 0)} do not hold, "
        f"{counts.get('cannot be measured', 0)} cannot be measured (of {len(rows)} claims)",
        "",
        "## Claims",
        "",
        "| id | where | claim | paper | ours | verdict | why | file |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            "| "
            + " | ".join(
                _cell(x)
                for x in (r.id, r.where, r.claim, r.paper, r.ours, f"**{r.verdict}**", r.why, f"`{r.file}`")
            )
            + " |"
        )
    lines += [
        "",
        f"Every row's number comes from the file named, written by `{meta.get('command')}` "
        "(stage `train` for runs/, `fp`, `phase`, `complexity`, `ablation`, `scaling` for the others).",
        "",
        "## Verdict rules",
        "",
        _section(rules_doc, "Verdicts are one of ``VERDICTS``. Rules (stated again in report.md):").replace(
            "``", "`"
        ),
        "",
        "## Readings taken where the paper is ambiguous",
        "",
    ]
    for where, text in ambiguity_readings().items():
        lines += [f"### {where}", "", text, ""]
    lines += ["## Figures", ""]
    for name, text in FIGURES.items():
        mark = "" if (out / f"{name}.png").exists() else " (missing)"
        lines.append(f"- `{name}.png`{mark}: {text} Data: `data/fig_{name}.json`.")
    lines += ["", "## Stages (seconds)", ""]
    for name, st in meta.get("stages", {}).items():
        extra = ""
        if name == "train" and st.get("runs"):
            extra = "; " + ", ".join(f"{k} {v}" for k, v in st["runs"].items())
        lines.append(f"- {name}: {st.get('seconds')}{extra}")
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
