"""The discretised Fokker--Planck problem: potential, diffusion, grid and the exact targets.

Grid convention (Algorithm 1, alg:qae, line 1): each dimension uses ``linspace(a, b, 2**n)``, end
points included, so the spacing is ``h = (b - a) / (N1 - 1)`` with ``N1 = 2**n`` and the grid has
``N = N1**dim`` points.  The discrete partition function of thm:complexity is the inclusive
Riemann sum ``Z_N = h^d * sum_i exp(-V(x_i)/D)``.

Ordering: flat index ``i = sum_k i_k * N1**k``; dimension 0 is the least significant, matching
little-endian index registers (qubits ``0..n-1`` encode dimension 0, ``n..2n-1`` dimension 1, ...).

Everything is computed in the log domain: ``log_weights = -V/D``, ``log_M = max(log_weights)``,
``p = exp(log_weights - log_M)`` (eq:oracle, all in [0, 1] with max exactly 1).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from qfp_circuits.paper import DOMAIN as PAPER_DOMAIN
from qfp_circuits.paper import NUM_INDEX_QUBITS as PAPER_NUM_INDEX_QUBITS
from qfp_circuits.paper import POTENTIAL as PAPER_POTENTIAL
from qfp_circuits.paper import D as PAPER_D
from qfp_circuits.physics.expr import Potential, parse_potential
from statevector.memory import check_allocation, format_count

__all__ = [
    "FPProblem", "PAPER_D", "PAPER_DOMAIN", "PAPER_NUM_INDEX_QUBITS", "PAPER_POTENTIAL", "MAX_GRID_POINTS",
    "grid_peak_bytes", "exp_or_none",
]

MAX_GRID_POINTS = 2**30
#: Peak bytes per grid point of building a problem, measured (tests/qfp_circuits/test_problem_memory.py):
#: the stored axis/points/values/log-weights/p arrays with the grid's index and mask temporaries take
#: ``48 + 8 d``; while V runs, the index and point arrays (``16 d``) and V's live temporaries (8 bytes
#: each, :attr:`Potential.live_arrays`) are alive. A callable that is not an expression is assumed to
#: hold at most :data:`CALLABLE_LIVE_ARRAYS` arrays of the grid's size at once. Besides, a fixed
#: :data:`GRID_FIXED_BYTES` (Python objects, the allocator's first pages).
GRID_BUILD_BYTES = 48
CALLABLE_LIVE_ARRAYS = 4
GRID_FIXED_BYTES = 1 << 20


def grid_peak_bytes(num_points: int, dim: int, live_arrays: int) -> int:
    """Peak bytes of building a grid of ``num_points`` points in ``dim`` dimensions whose potential
    holds ``live_arrays`` arrays of the grid's size at once (the measured model above)."""
    return num_points * max(GRID_BUILD_BYTES + 8 * dim, 8 * (2 * dim + live_arrays)) + GRID_FIXED_BYTES


@dataclass(frozen=True)
class FPProblem:
    """Boltzmann target ``rho*(x) = exp(-V(x)/D) / Z`` (eq:stationary) on a uniform box grid.

    ``potential`` is a callable or an expression string (see :mod:`qfp_circuits.physics.expr`).  A callable
    receives the 1-D axis values, shape ``(N,)``, when ``dim == 1`` and the grid points, shape
    ``(N, dim)``, otherwise; it must return shape ``(N,)``.
    """

    potential: Callable[[np.ndarray], np.ndarray] | str
    """V, a callable or an expression string; stored as a callable (a Potential if text was given)."""
    D: float
    """Diffusion coefficient D > 0 (eq:sde)."""
    domain: tuple[float, float]
    """Box [a, b], the same in every dimension."""
    num_index_qubits: int
    """n: qubits per dimension, N1 = 2**n grid points per dimension."""
    dim: int = 1
    """d: number of dimensions."""

    def __post_init__(self):
        self._validate_scalars()
        potential = self.potential
        if isinstance(potential, str):
            potential = parse_potential(potential, dim=self.dim)
        elif isinstance(potential, Potential) and potential.dim != self.dim:
            potential = parse_potential(potential.text, dim=self.dim)
        elif not callable(potential):
            raise ValueError(f"potential must be a callable or an expression string, got {potential!r}")
        object.__setattr__(self, "potential", potential)
        object.__setattr__(self, "domain", (float(self.domain[0]), float(self.domain[1])))
        object.__setattr__(self, "D", float(self.D))
        n, dim = self.num_index_qubits, self.dim
        live = potential.live_arrays if isinstance(potential, Potential) else CALLABLE_LIVE_ARRAYS
        check_allocation(grid_peak_bytes(2 ** (n * dim), dim, live),
                         f"a grid of N = 2**{n * dim} points (num_index_qubits={n}, dim={dim})")
        self._build_grid()

    @classmethod
    def from_beta(cls, potential, beta: float, domain: tuple[float, float], num_index_qubits: int,
                  dim: int = 1) -> FPProblem:
        """Build from the inverse temperature ``beta = 1/D``."""
        if isinstance(beta, bool) or not isinstance(beta, numbers.Real) or not (
                math.isfinite(beta) and beta > 0):
            raise ValueError(f"beta must be a finite number > 0, got {beta!r}")
        return cls(potential, 1.0 / beta, domain, num_index_qubits, dim)

    @classmethod
    def paper(cls, num_index_qubits: int = PAPER_NUM_INDEX_QUBITS) -> FPProblem:
        """The paper's 1-D problem: PAPER_POTENTIAL, D = 0.3, domain (-3, 3) (ours), n = 7."""
        return cls(PAPER_POTENTIAL, PAPER_D, PAPER_DOMAIN, num_index_qubits)

    def _validate_scalars(self) -> None:
        D, domain, n, dim = self.D, self.domain, self.num_index_qubits, self.dim
        if isinstance(D, bool) or not isinstance(D, numbers.Real) or not (math.isfinite(D) and D > 0):
            raise ValueError(f"D must be a finite number > 0, got {D!r}")
        try:
            a, b = (float(v) for v in domain)
        except (TypeError, ValueError):
            raise ValueError(f"domain must be a pair (a, b) of numbers, got {domain!r}") from None
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ValueError(f"domain must be finite, got {domain!r}")
        if not a < b:
            raise ValueError(f"domain (a, b) needs a < b, got {domain!r}")
        if not math.isfinite(b - a):
            raise ValueError(f"domain {domain!r}: b - a = {b} - ({a}) overflows float64; the width of the "
                             f"box must be at most {np.finfo(float).max:.6g}")
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
            raise ValueError(f"num_index_qubits must be an int >= 1, got {n!r}")
        if isinstance(dim, bool) or not isinstance(dim, numbers.Integral) or dim < 1:
            raise ValueError(f"dim must be an int >= 1, got {dim!r}")
        n, dim = int(n), int(dim)
        object.__setattr__(self, "num_index_qubits", n)
        object.__setattr__(self, "dim", dim)
        exponent = n * dim
        if exponent > 30:
            raise ValueError(
                f"grid of N = 2**{format_count(exponent)} points (num_index_qubits={format_count(n)}, "
                f"dim={format_count(dim)}) refused: at most N = 2**30 points are supported"
            )

    def _build_grid(self) -> None:
        n1 = 2**self.num_index_qubits
        a, b = self.domain
        axis = np.linspace(a, b, n1)
        h = (b - a) / (n1 - 1)
        if not h > 0 or not np.all(np.diff(axis) > 0):
            n = self.num_index_qubits
            raise ValueError(
                f"domain ({a!r}, {b!r}) is too narrow for 2**{n} grid points: the spacing "
                f"h = (b - a) / (2**{n} - 1) = {h!r} does not separate them in float64; "
                "widen the domain or use fewer index qubits")
        # column k varies with stride N1**k: dimension 0 is the least significant (little-endian)
        idx = np.indices((n1,) * self.dim).reshape(self.dim, -1)[::-1].T
        points = axis[idx]
        with np.errstate(all="ignore"):
            raw = self.potential(axis if self.dim == 1 else points)
        values = np.asarray(raw, dtype=float)
        if values.shape != (len(points),):
            raise ValueError(f"potential must return shape ({len(points)},), got {values.shape}")
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"potential is {values[i]} at grid point x={points[i].tolist()} "
                             f"(flat index {i}); V must be finite on the whole grid")
        log_weights = -values / self.D
        bad = np.flatnonzero(~np.isfinite(log_weights))
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"-V/D overflows at grid point x={points[i].tolist()} (V={values[i]}, D={self.D})")
        log_M = float(log_weights.max())
        p = np.exp(log_weights - log_M)
        log_Z = self.dim * math.log(h) + log_M + math.log(float(p.sum()))
        for name, value in dict(axis=axis, grid_points=points, values=values, log_weights=log_weights,
                                p=p).items():
            value.flags.writeable = False
            object.__setattr__(self, "_" + name, value)
        object.__setattr__(self, "_h", h)
        object.__setattr__(self, "_log_M", log_M)
        object.__setattr__(self, "_log_Z", log_Z)

    # --- grid -----------------------------------------------------------------------------
    @property
    def axis(self) -> np.ndarray:
        """1-D grid ``linspace(a, b, 2**n)``."""
        return self._axis

    @property
    def grid_points(self) -> np.ndarray:
        """Grid points, shape ``(N, dim)``, in little-endian flat order."""
        return self._grid_points

    @property
    def h(self) -> float:
        """Spacing ``(b - a) / (2**n - 1)``."""
        return self._h

    @property
    def N(self) -> int:
        """Number of grid points ``2**(n * dim)``."""
        return len(self._values)

    @property
    def potential_text(self) -> str | None:
        """The expression text if the potential was given as text, else None."""
        return getattr(self.potential, "text", None)

    # --- oracle quantities (eq:oracle) ------------------------------------------------------
    @property
    def values(self) -> np.ndarray:
        """V on the grid, shape ``(N,)``."""
        return self._values

    @property
    def log_weights(self) -> np.ndarray:
        """``-V/D`` on the grid."""
        return self._log_weights

    @property
    def log_M(self) -> float:
        """``log M = max_i(-V_i/D)``."""
        return self._log_M

    @property
    def p(self) -> np.ndarray:
        """``p_i = exp(-V_i/D) / M`` in [0, 1], max exactly 1 (eq:oracle)."""
        return self._p

    @property
    def amplitude(self) -> float:
        """``a = sin^2(theta) = mean(p)`` (eq:good_amplitude)."""
        return float(self._p.mean())

    # --- exact targets ------------------------------------------------------------------------
    @property
    def log_Z_exact(self) -> float:
        """``log Z_N``, with ``Z_N = h^d sum_i exp(-V_i/D)`` (thm:complexity)."""
        return self._log_Z

    @property
    def Z_exact(self) -> float:
        """``Z_N = h^d M sum(p)``; OverflowError if it over- or underflows float64 (use log_Z_exact)."""
        return _exp_or_raise(self._log_Z, "Z_N")

    @property
    def rho_exact(self) -> np.ndarray:
        """Density ``exp(-V_i/D) / Z_N`` on the grid (eq:stationary), so ``h^d sum(rho) = 1``."""
        return self._p / (self._h**self.dim * self._p.sum())

    @property
    def masses_exact(self) -> np.ndarray:
        """Probability masses ``h^d rho_i`` (sum 1)."""
        return self._p / self._p.sum()

    def rho_from_Z(self, Z_hat: float) -> np.ndarray:
        """Corollary 1 (cor:rhostar): ``rho_i = exp(-V_i/D) / Z_hat``, evaluated in the log domain."""
        if not (isinstance(Z_hat, (int, float, np.floating)) and math.isfinite(Z_hat) and Z_hat > 0):
            raise ValueError(f"Z_hat must be a finite number > 0, got {Z_hat!r}")
        return self._p * math.exp(self._log_M - math.log(Z_hat))  # p keeps full relative precision

    def log_Z_from_amplitude(self, a_hat: float) -> float:
        """``log(N M h^d a_hat)`` (eq:good_amplitude); ``-inf`` for ``a_hat == 0``."""
        if not (isinstance(a_hat, (int, float, np.floating)) and 0.0 <= a_hat <= 1.0):
            raise ValueError(f"a_hat must be a number in [0, 1], got {a_hat!r}")
        if a_hat == 0:
            return -math.inf
        return math.log(self.N) + self._log_M + self.dim * math.log(self._h) + math.log(a_hat)

    def Z_from_amplitude(self, a_hat: float) -> float:
        """``Z_N = N M h^d a_hat`` (eq:good_amplitude); OverflowError if it over- or underflows float64."""
        return _exp_or_raise(self.log_Z_from_amplitude(a_hat), "Z")


def exp_or_none(log_value: float, name: str = "Z") -> tuple[float | None, str | None]:
    """``(exp(log_value), None)`` when that is a float64, else ``(None, reason)``: quantities that
    overflow float live in the log domain, and their linear value is reported only when it exists."""
    if math.isnan(log_value):
        return None, f"log {name} is nan"
    if log_value == -math.inf:
        return 0.0, None
    use = f"use the log-domain value log_{name}"
    try:
        value = math.exp(log_value)
    except OverflowError:
        return None, f"{name} = exp({log_value:.6g}) overflows float64; {use}"
    if value == 0.0:
        return None, f"{name} = exp({log_value:.6g}) underflows float64 to 0; {use}"
    return value, None


def _exp_or_raise(log_value: float, name: str) -> float:
    value, why = exp_or_none(log_value, name)
    if why is not None:
        raise OverflowError(why)
    return value
