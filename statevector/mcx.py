"""Multi-controlled X, phase and RZ gates without ancillas, in pieces of polynomial (not 2^k) size.

The decomposer (:mod:`statevector.decompose`) expands a k-control X or phase gate through this
module. Every construction is **exact** (no global phase is dropped), so it may sit inside a
controlled block. The building blocks:

* relative-phase Toffolis: ``rccx`` (3 CX, Margolus; Maslov 2016, Quantum Inf. Comput.) and ``rc3x``
  (6 CX, Maslov 2016), each a Toffoli times a diagonal;
* a relative-phase k-control X (its permutation part an exact mcx, times a diagonal) that borrows
  idle qubits in any state ("dirty ancillas"): the V-chain of Barenco et al. 1995, Lemma 7.2, with
  ``rccx`` for every Toffoli, when k - 2 qubits are idle; Lemma 7.3 (split the controls in two,
  four smaller mcx's that borrow each other's qubits) when at least one is;
* ``C^k(RZ(theta))`` as ``R(C1) C^k2(RZ(-theta/2))[C2] R(C1)^-1 C^k2(RZ(theta/2))[C2]`` with the
  controls split ``C = C1 + C2`` (Barenco et al. 1995, Lemma 7.9, recursive): ``X RZ(-a) X =
  RZ(a)``, and the relative phases of ``R`` cancel because everything between ``R`` and ``R^-1`` is
  diagonal. ``R`` borrows ``C2``, the inner rotation borrows ``C1``: no ancilla is needed;
* the phase ``e^{i phi}`` on the all-ones state of m qubits (a ``C^(m-1)(P(phi))``) as
  ``C^(m-1)(RZ(phi))`` on the last qubit times the phase ``phi/2`` on the first m - 1 (since
  ``P(phi) = e^{i phi/2} RZ(phi)``), recursively, or as a dense diagonal (``2^m - 2`` CX) where that
  is cheaper;
* ``mcx = H . C^k(Z) . H`` and ``C^k(diag(a, b)) = C^k(RZ(beta - alpha)) . [phase (alpha + beta)/2 on the
  controls]``.

At every level the split (or the dense diagonal) is chosen by its CX count, computed by a dynamic
programme over (controls, idle qubits); :func:`mcx_cx_count` and :func:`mcphase_cx_count` report the
totals (mcx with k = 3..10 controls: 14, 30, 54, 86, 130, 190, 266, 362 CX, against ``2^(k+1) - 2``
for the dense construction). The number of CX grows as O(k^2) (the phase recursion), not 2^k.
"""

from __future__ import annotations

import cmath
import math
from functools import cache

import numpy as np

from .gates import ControlledGate, DiagonalGate, StandardGate

__all__ = ["mcx_gates", "mcphase_gates", "mcrz_gates", "controlled_diagonal_gates", "relative_mcx_gates",
           "mcx_cx_count", "mcphase_cx_count", "relative_mcx_cx_count"]

_INF = math.inf
_X, _H = StandardGate("x"), StandardGate("h")
_T, _TDG = StandardGate("t"), StandardGate("tdg")
_CX = ControlledGate.of(_X, 1)
#: Beyond this many qubits a dense diagonal is never the cheaper route (and would allocate 2^m).
_MAX_DENSE = 12


def _check_controls(k, least: int = 1) -> int:
    if isinstance(k, bool) or not isinstance(k, int) or k < least:
        raise ValueError(f"the number of controls must be an integer >= {least}, got {k!r}")
    return k


def _inverse(leaves):
    return [(g.inverse(), qs) for g, qs in reversed(leaves)]


def _rccx(a: int, b: int, t: int):
    """Toffoli (a, b -> t) up to a diagonal: 3 CX (the Margolus gate)."""
    return [(_H, (t,)), (_T, (t,)), (_CX, (b, t)), (_TDG, (t,)), (_CX, (a, t)), (_T, (t,)),
            (_CX, (b, t)), (_TDG, (t,)), (_H, (t,))]


def _rc3x(a: int, b: int, c: int, t: int):
    """3-control X (a, b, c -> t) up to a diagonal: 6 CX (Maslov 2016)."""
    return ([(_H, (t,)), (_T, (t,)), (_CX, (c, t)), (_TDG, (t,)), (_H, (t,)), (_CX, (a, t)),
             (_T, (t,)), (_CX, (b, t)), (_TDG, (t,)), (_CX, (a, t)), (_T, (t,)), (_CX, (b, t)),
             (_TDG, (t,)), (_H, (t,)), (_T, (t,)), (_CX, (c, t)), (_TDG, (t,)), (_H, (t,))])


# ---- plans: (CX count, choice), memoised on (controls, idle qubits that may be borrowed) -------------

@cache
def _relative_plan(k: int, d: int):
    """Relative-phase k-control X with d borrowable qubits."""
    if k <= 3:
        return (0, 1, 3, 6)[k], None
    best = (12 * (k - 2), "vchain") if d >= k - 2 else (_INF, None)
    if d >= 1:  # Barenco Lemma 7.3: C1 -> borrowed a, (C2, a) -> target, twice
        for k1 in range(2, k):
            k2 = k - k1
            cost = 2 * _relative_plan(k1, k2 + d)[0] + 2 * _relative_plan(k2 + 1, k1 + d - 1)[0]
            if cost < best[0]:
                best = (cost, k1)
    return best


@cache
def _rz_plan(k: int, d: int):
    """Exact C^k(RZ(theta)) with d borrowable qubits: the size k1 of the part C1 that R controls."""
    if k == 0:
        return 0, None
    best = (_INF, None)
    for k1 in range(1, k + 1):
        k2 = k - k1
        cost = 2 * _relative_plan(k1, k2 + d)[0] + 2 * _rz_plan(k2, k1 + d)[0]
        if cost < best[0]:
            best = (cost, k1)
    return best


@cache
def _phase_plan(m: int, d: int):
    """Exact phase on the all-ones state of m qubits, d borrowable: "p", "dense" or "split"."""
    if m == 1:
        return 0, "p"
    best = ((1 << m) - 2, "dense") if m <= _MAX_DENSE else (_INF, None)
    cost = _rz_plan(m - 1, d)[0] + _phase_plan(m - 1, d + 1)[0]
    if cost < best[0]:
        best = (cost, "split")
    return best


# ---- builders: lists of (gate, qubits) ---------------------------------------------------------------

def _relative_mcx(ctrls: tuple, t: int, idle: tuple):
    """A k-control X up to a diagonal (on every qubit it touches, borrowed ones included)."""
    k = len(ctrls)
    if k == 1:
        return [(_CX, (ctrls[0], t))]
    if k == 2:
        return _rccx(ctrls[0], ctrls[1], t)
    if k == 3:
        return _rc3x(ctrls[0], ctrls[1], ctrls[2], t)
    _, choice = _relative_plan(k, len(idle))
    if choice == "vchain":  # Barenco et al. 1995, Lemma 7.2 with borrowed a_0 .. a_(k-3)
        a, c = idle[:k - 2], ctrls
        ladder = [_rccx(c[j + 2], a[j], a[j + 1]) for j in reversed(range(k - 3))]
        ladder = ladder + [_rccx(c[0], c[1], a[0])] + ladder[::-1]
        top = _rccx(c[k - 1], a[k - 3], t)
        return [leaf for part in [top, *ladder, top, *ladder] for leaf in part]
    k1 = choice
    a, rest = idle[0], idle[1:]
    c1, c2 = ctrls[:k1], ctrls[k1:]
    first = _relative_mcx(c1, a, c2 + (t,) + rest)
    second = _relative_mcx(c2 + (a,), t, c1 + rest)
    return first + second + first + second


def _mcrz(ctrls: tuple, t: int, theta: float, idle: tuple):
    if math.remainder(theta, 4 * math.pi) == 0:  # RZ(4 pi n) = I (but RZ(2 pi) = -I)
        return []
    if not ctrls:
        return [(StandardGate("rz", (theta,)), (t,))]
    k1 = _rz_plan(len(ctrls), len(idle))[1]
    c1, c2 = ctrls[:k1], ctrls[k1:]
    r = _relative_mcx(c1, t, c2 + idle)
    return (r + _mcrz(c2, t, -theta / 2, c1 + idle) + _inverse(r)
            + _mcrz(c2, t, theta / 2, c1 + idle))


def _phase(qubits: tuple, phi: float, idle: tuple):
    """e^{i phi} on the all-ones state of ``qubits``."""
    if math.remainder(phi, 2 * math.pi) == 0:
        return []
    m = len(qubits)
    choice = _phase_plan(m, len(idle))[1]
    if choice == "p":
        return [(StandardGate("p", (phi,)), qubits)]
    if choice == "dense":
        if m == 2:
            return [(ControlledGate.of(StandardGate("p", (phi,)), 1), qubits)]
        diag = np.ones(1 << m, dtype=complex)
        diag[-1] = cmath.exp(1j * phi)
        return [(DiagonalGate(diag), qubits)]
    head, last = qubits[:-1], qubits[-1]
    return _mcrz(head, last, phi, idle) + _phase(head, phi / 2, idle + (last,))


# ---- public: gates on local qubits 0 .. k (controls 0 .. k-1, target k) -------------------------------

def mcx_gates(num_ctrl_qubits: int):
    """An X on qubit k controlled by qubits 0..k-1 (all ones), exactly, as ``[(gate, qubits)]``."""
    k = _check_controls(num_ctrl_qubits)
    if k == 1:
        return [(_CX, (0, 1))]
    return [(_H, (k,))] + _phase(tuple(range(k + 1)), math.pi, ()) + [(_H, (k,))]


def mcphase_gates(theta: float, num_ctrl_qubits: int):
    """``P(theta)`` on qubit k controlled by qubits 0..k-1, exactly."""
    k = _check_controls(num_ctrl_qubits, least=0)
    return _phase(tuple(range(k + 1)), float(theta), ())


def mcrz_gates(theta: float, num_ctrl_qubits: int):
    """``RZ(theta)`` on qubit k controlled by qubits 0..k-1, exactly (no phase on the controls)."""
    k = _check_controls(num_ctrl_qubits, least=0)
    return _mcrz(tuple(range(k)), k, float(theta), ())


def controlled_diagonal_gates(a: complex, b: complex, num_ctrl_qubits: int):
    """``diag(a, b)`` (|a| = |b| = 1) on qubit k controlled by qubits 0..k-1, exactly: through
    ``diag(a, b) = e^{i (alpha + beta)/2} RZ(beta - alpha)``, or one dense diagonal where cheaper."""
    k = _check_controls(num_ctrl_qubits)
    if not (abs(abs(a) - 1) <= 1e-10 and abs(abs(b) - 1) <= 1e-10):
        raise ValueError(f"diag(a, b) must have entries of modulus 1, got a={a!r}, b={b!r}")
    alpha, beta = cmath.phase(a), cmath.phase(b)
    ctrls = tuple(range(k))
    tail = 0 if math.remainder((alpha + beta) / 2, 2 * math.pi) == 0 else _phase_plan(k, 1)[0]
    dense = (1 << (k + 1)) - 2
    if k + 1 <= _MAX_DENSE and dense <= _rz_plan(k, 0)[0] + tail:
        diag = np.ones(1 << (k + 1), dtype=complex)
        full = (1 << k) - 1
        diag[full], diag[full | (1 << k)] = a, b
        return [(DiagonalGate(diag), ctrls + (k,))]
    return _mcrz(ctrls, k, beta - alpha, ()) + _phase(ctrls, (alpha + beta) / 2, (k,))


def relative_mcx_gates(num_ctrl_qubits: int, num_idle: int):
    """An X on qubit k controlled by qubits 0..k-1 up to a diagonal, borrowing qubits k+1 ..
    k+num_idle in any state (restored). ``num_idle`` >= 1 is needed from k = 4 controls on."""
    k = _check_controls(num_ctrl_qubits)
    if isinstance(num_idle, bool) or not isinstance(num_idle, int) or num_idle < 0:
        raise ValueError(f"num_idle must be a non-negative integer, got {num_idle!r}")
    if k >= 4 and num_idle == 0:
        raise ValueError(f"a relative-phase mcx with {k} controls needs at least 1 idle qubit, got 0")
    return _relative_mcx(tuple(range(k)), k, tuple(range(k + 1, k + 1 + num_idle)))


def relative_mcx_cx_count(num_ctrl_qubits: int, num_idle: int) -> int:
    """CX in :func:`relative_mcx_gates` (the plan's count)."""
    return int(_relative_plan(_check_controls(num_ctrl_qubits), num_idle)[0])


def mcx_cx_count(num_ctrl_qubits: int) -> int:
    """CX in :func:`mcx_gates` once fully decomposed (the plan's count)."""
    k = _check_controls(num_ctrl_qubits)
    return 1 if k == 1 else int(_phase_plan(k + 1, 0)[0])


def mcphase_cx_count(num_ctrl_qubits: int) -> int:
    """CX in :func:`mcphase_gates` once fully decomposed (the plan's count)."""
    return int(_phase_plan(_check_controls(num_ctrl_qubits, least=0) + 1, 0)[0])
