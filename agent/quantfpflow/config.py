"""QuantFPFlowConfig: every hyperparameter of the paper's appendix table (tab:hyperparams) plus our knobs.

One frozen dataclass is the CLI, the logged config (``config.json``) and the documentation: the
defaults are the paper's values, each field's docstring names the paper's symbol. Fields after
``action_dim`` are ours: the paper leaves them open (the readings are in each docstring).

The density backends' knobs are not fields here: each backend owns a small frozen config next to it
(``qfp_circuits.backends``: ``QAEBackendConfig`` for circuit/analytic, ``AnnealedBackendConfig``,
``ExactBackendConfig``), held in ``backends`` (a ``BackendConfigs``). ``to_dict`` / ``from_dict`` and
``config.json`` keep the flat form, every knob a top-level key under its old name
(``eval_qubits``, ``shots``, ``grover_iterations``, ``annealing_steps``), so run directories written
before the split load and resume unchanged; :meth:`QuantFPFlowConfig.replace` takes flat names too.

Temperatures: the paper has two. The density the bonus uses is ``QAE(V_FP, beta)`` (Algorithm 2,
alg:training), so rho* = exp(-beta V_FP) / Z with beta = 1.5; D = 0.3 is the target of the FP
consistency update (eq. fp_consistency), sigma^2 -> D. The paper never reconciles 1/beta = 0.67
with D = 0.3; we use each where the paper writes it.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Any

from agent.common.env import START_NAMES
from qfp_circuits import paper
from qfp_circuits.backends import BackendConfig, BackendConfigs

MAX_EPISODES = 10**6
"""At most 10^6 training episodes per seed (the paper trains 400)."""

VARIANTS = ("paper", "corrected")
FP_POTENTIALS = ("double_well", "negative_reward", "critic")
BACKEND_NAMES = ("circuit", "analytic", "annealed", "exact")
BONUS_AT = ("current", "next")


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclasses.dataclass(frozen=True)
class QuantFPFlowConfig:
    """Hyperparameters of QuantFPFlow (Algorithm 2) and of the run; defaults are the paper's."""

    # ------------------------------------------------------------------ the paper's appendix table
    alpha: float = 0.5
    """alpha: exploration coefficient of the bonus alpha log(1/rho*(s)), eq. (bonus); 0 turns it off."""
    beta: float = paper.BETA
    """beta: FP inverse temperature of QAE(V_FP, beta), Algorithm 2: rho* = exp(-beta V_FP) / Z."""
    D: float = paper.D
    """D: diffusion coefficient, target of the FP consistency update sigma^2 -> D, eq. (fp_consistency)."""
    actor_lr: float = 5e-3
    """eta_a: actor learning rate (mu and log sigma), eq. (actor_grad) and eq. (fp_consistency)."""
    critic_lr: float = 1e-2
    """eta_c: critic learning rate of the TD update phi += eta_c delta s, Algorithm 2."""
    gamma: float = 0.99
    """gamma: discount factor in delta = r_aug + gamma phi^T s' - phi^T s, Algorithm 2."""
    momentum: float = 0.9
    """beta_m: momentum m_{t+1} = beta_m m_t + (1 - beta_m) grad, Section "FP-Actor-Critic Update"."""
    ent_coef: float = 0.15
    """Entropy coefficient (table; the paper never says where it enters): unused unless
    ``sigma_entropy_bonus`` (corrected variant only)."""
    index_qubits: int = paper.NUM_INDEX_QUBITS
    """n: QAE (index) qubits, a grid of 2^n points on ``fp_domain`` (Algorithm 1, line 1)."""
    refresh_every: int = 10
    """QAE cache refresh: rho* is re-estimated every this many environment steps (Algorithm 2)."""
    episodes: int = paper.EPISODES
    """T: training episodes (Section "Baselines": all agents train for 400 episodes)."""
    horizon: int = paper.HORIZON
    """H: episode horizon; our step loop truncates at H steps, as gymnasium's TimeLimit does."""
    state_dim: int = 4
    """d: state dimension of MultimodalRewardEnv."""
    action_dim: int = 2
    """m: action dimension of MultimodalRewardEnv."""

    # ------------------------------------------------------------------ ours
    backend: str = "circuit"
    """Density backend (qfp_circuits.backends): circuit, analytic, annealed or exact."""
    backends: BackendConfigs = BackendConfigs()
    """The knobs of every density backend, one config per backend (``backend_config`` is the one of
    ``backend``); Algorithm 1's grover_iterations and annealing_steps of the paper's table are there."""
    variant: str = "corrected"
    """"paper": eqs. (actor_grad) and (fp_consistency) as written; "corrected": REINFORCE with a TD
    baseline and log sigma descending (sigma^2 - D)/sigma, so sigma^2 -> D (see agent.quantfpflow).
    The default is "corrected" because "paper" does not train: its sigma update overflows sigma at
    global step ~230 on every seed (measured; tests/agent/test_quantfpflow.py)."""
    fp_potential: str = "double_well"
    """V_FP of the bonus and the drift f_FP = -V_FP'. "double_well" (default) is the only concrete V
    the paper gives, V(x) = 0.5 (x^2 - 2)^2 + 0.3 sin(3x) of Sec. 5.4, whose two wells "correspond to
    the two reward modes"; "negative_reward": V(x_1) = -r(x_1, 0, ..., 0), shifted to min 0;
    "critic": V(x_1) = -phi^T (x_1, 0, ..., 0), the Limitations' "approximated via the critic"."""
    fp_domain: tuple[float, float] = paper.DOMAIN
    """[a, b] of the 1-D grid along x_1 (not stated in the paper; qfp_circuits.PAPER_DOMAIN)."""
    init_log_sigma: float = 0.0
    """log sigma at initialisation (not stated; 0 as SB3's log_std_init), the same in every action dim."""
    start: str = "origin"
    """Env start state: "origin" (on the barrier) or "deceptive" (in the local optimum's basin)."""
    bonus_at: str = "current"
    """State whose x_1 the bonus looks up: "current" s (Algorithm 2 writes rho*(s)) or "next" s'."""
    sigma_entropy_bonus: bool = False
    """Corrected variant only: add ent_coef * d H / d log sigma (= ent_coef) to the log sigma ascent;
    the fixed point moves to sigma = (c + sqrt(c^2 + 4 D)) / 2 instead of sqrt(D)."""
    policy_bias: bool = False
    """Ours, off by default (the paper's policy has none): mean = s^T mu / ||s|| + b with a learned
    b in R^m (the gradient of a constant feature). Without it the mean is odd in s, mean(-s) =
    -mean(s), so the policy cannot prefer the global optimum at x_1 = +1.5 over the local one at
    x_1 = -1.5: whatever holds it in one well holds it in the mirror well."""

    def __post_init__(self) -> None:
        for name in ("index_qubits", "refresh_every", "episodes", "horizon", "state_dim", "action_dim"):
            value = getattr(self, name)
            if not _is_int(value):
                raise ValueError(f"{name} must be an int, but is {value!r}")
            object.__setattr__(self, name, int(value))
        for name in ("alpha", "beta", "D", "actor_lr", "critic_lr", "gamma", "momentum", "ent_coef",
                     "init_log_sigma"):
            value = getattr(self, name)
            if not (_is_real(value) and math.isfinite(value)):
                raise ValueError(f"{name} must be a finite number, but is {value!r}")
            object.__setattr__(self, name, float(value))
        positive = ("beta", "D", "actor_lr", "critic_lr")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, but is {getattr(self, name)!r}")
        for name in ("alpha", "ent_coef"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, but is {getattr(self, name)!r}")
        if not 0 <= self.gamma <= 1:
            raise ValueError(f"gamma must be in [0, 1], but is {self.gamma!r}")
        if not 0 <= self.momentum < 1:
            raise ValueError(f"momentum must be in [0, 1), but is {self.momentum!r}")
        ranges = {"index_qubits": (1, 20), "refresh_every": (1, None), "episodes": (1, MAX_EPISODES),
                  "horizon": (1, None), "state_dim": (1, None), "action_dim": (1, None)}
        for name, (low, high) in ranges.items():
            value = getattr(self, name)
            if value < low:
                raise ValueError(f"{name} must be an int >= {low}, but is {value!r}")
            if high is not None and value > high:
                raise ValueError(f"{name} must be an int <= {high:,}, but is {value!r}")
        if self.action_dim > self.state_dim:
            raise ValueError(f"action_dim must be <= state_dim (action_map 'first'), but action_dim="
                             f"{self.action_dim} and state_dim={self.state_dim}")
        for name, allowed in (("backend", BACKEND_NAMES), ("variant", VARIANTS),
                              ("fp_potential", FP_POTENTIALS), ("start", START_NAMES),
                              ("bonus_at", BONUS_AT)):
            value = getattr(self, name)
            if value not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, but is {value!r}")
        for name in ("sigma_entropy_bonus", "policy_bias"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be a bool, but is {getattr(self, name)!r}")
        domain = self.fp_domain
        if not (isinstance(domain, (tuple, list)) and len(domain) == 2 and all(_is_real(v) for v in domain)
                and all(math.isfinite(v) for v in domain) and domain[0] < domain[1]):
            raise ValueError(f"fp_domain must be a pair (a, b) of finite numbers with a < b, "
                             f"but is {domain!r}")
        object.__setattr__(self, "fp_domain", (float(domain[0]), float(domain[1])))
        if not isinstance(self.backends, BackendConfigs):
            raise ValueError(f"backends must be a BackendConfigs, but is {self.backends!r}")

    @property
    def backend_config(self) -> BackendConfig:
        """The config of the selected ``backend`` (from ``backends``)."""
        return self.backends.for_backend(self.backend)

    def backend_knobs(self) -> dict[str, Any]:
        """Constructor arguments of ``qfp_circuits.backends.make_backend(self.backend, ...)``."""
        return self.backend_config.knobs()

    def make_backend(self):
        """The density backend this config selects, with its knobs."""
        return self.backend_config.make(self.backend)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able flat dict (fp_domain as a list, every backend knob a top-level key, in the order
        config.json has always had); ``from_dict(to_dict())`` gives an equal config."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "backends"}
        d.update(self.backends.to_flat())
        d["fp_domain"] = list(self.fp_domain)
        return {**{k: d.pop(k) for k in _FLAT_ORDER if k in d}, **d}

    @classmethod
    def flat_names(cls) -> list[str]:
        """The keys of ``to_dict``: the fields and every backend knob."""
        return list(cls().to_dict())

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> QuantFPFlowConfig:
        """Inverse of ``to_dict``; missing keys take their defaults, unknown keys raise ValueError."""
        names = cls.flat_names()
        unknown = sorted(set(d) - set(names))
        if unknown:
            raise ValueError(f"unknown QuantFPFlowConfig keys {unknown}; allowed: {sorted(names)}")
        knobs = set(BackendConfigs().to_flat())
        return cls(**{k: v for k, v in d.items() if k not in knobs},
                   backends=BackendConfigs.from_flat({k: v for k, v in d.items() if k in knobs}))

    def replace(self, **changes) -> QuantFPFlowConfig:
        """A copy with ``changes`` given by flat names (fields or backend knobs, as in ``to_dict``)."""
        return self.from_dict({**self.to_dict(), **changes})


_FLAT_ORDER = ("alpha", "beta", "D", "actor_lr", "critic_lr", "gamma", "momentum", "ent_coef", "index_qubits",
               "refresh_every", "grover_iterations", "annealing_steps", "episodes", "horizon", "state_dim",
               "action_dim", "backend", "eval_qubits", "shots")
"""The first keys of ``to_dict``, in the order of the config.json files written before the split (the
keys after them keep the field order)."""
