"""Monte Carlo trajectories: noisy shots on statevectors, for circuits too large for a density matrix.

Each shot follows one trajectory: after every instruction with an error, one term of the error is
drawn with its probability (Aer's mixture semantics), and each general (Kraus) operation of that term
draws branch k with probability ``||K_k psi||^2`` and renormalises. Shots share work: all shots start
as one group on one statevector, and at an error the group splits only into the branches that some of
its shots drew (a multinomial over the group's shots), so with weak noise most shots ride together on
the no-error branch and the circuit is simulated once per *distinct* trajectory, not once per shot.
The largest branch continues in place; the others wait on a stack (depth first), each with its own
copy of the state. At the end each group samples its measured bits, and readout errors of the model
act on the sampled bits (a local readout error on all of its qubits jointly, the all-qubit one on each
other measured qubit).

Every qubit of the circuit is measured at the end unless ``qubits`` names the measured ones. Sampled
outcomes are integers with ``qubits[0]`` as the least significant bit (Qiskit's bit order).

To give a Sampler noisy shots: ``trajectory_samples(circuit, noise_model, shots, seed, qubits)``
returns one outcome per shot (in a random order), ``trajectory_counts`` the counts keyed by bit string.
"""

from __future__ import annotations

import numpy as np

from ..apply import apply_1q, apply_dense
from ..limits import check_shots
from ..memory import available_bytes
from ..peaks import check_trajectories
from ..rng import as_generator
from ..simulate import apply_operation
from ..state import marginal_probabilities
from .model import NoiseModel, noisy_steps

__all__ = ["trajectory_samples", "trajectory_counts", "apply_readout", "raw_trajectory_samples",
           "trajectory_branch_copies"]


def _apply_matrix(psi, n, mat, qubits) -> None:
    if len(qubits) == 1:
        apply_1q(psi, n, mat, qubits[0])
    else:
        apply_dense(psi, n, mat, qubits)


def _check(circuit, noise_model, shots, qubits):
    check_shots(shots)
    if noise_model is not None and not isinstance(noise_model, NoiseModel):
        raise ValueError(f"noise_model must be a NoiseModel or None, got {noise_model!r}")
    n = circuit.num_qubits
    if qubits is None:
        return list(range(n))
    qubits = [int(q) for q in qubits]
    if not qubits or len(set(qubits)) != len(qubits) or any(not 0 <= q < n for q in qubits):
        raise ValueError(f"qubits {qubits} must be distinct qubits of 0..{n - 1}")
    return qubits


def _split(rng, shots: int, probs) -> list[tuple[int, int]]:
    """``[(branch, shots), ...]`` drawn by a multinomial, the largest first."""
    p = np.asarray(probs, dtype=float)
    counts = rng.multinomial(shots, p / p.sum())
    out = [(int(k), int(c)) for k, c in enumerate(counts) if c]
    out.sort(key=lambda kc: -kc[1])
    return out


def trajectory_branch_copies(steps) -> int:
    """States the branch stack may hold: per noisy step, one per error term beyond the first and one
    per Kraus operator of the term's non-unitary operations."""
    total = 0
    for step in steps:
        if step.error is not None:
            terms = step.error.terms
            total += len(terms) - 1 + max((sum(len(o.kraus) for o in ops if not o.is_unitary)
                                           for _, ops in terms), default=0)
    return total


def raw_trajectory_samples(circuit, noise_model, shots: int, rng, qubits) -> tuple[np.ndarray, int]:
    """The true outcome of every shot (before readout errors) and how many distinct trajectories
    were simulated to get them (1 for a noiseless circuit, at most ``shots``); ``rng`` a Generator."""
    steps = noisy_steps(circuit, noise_model)
    n = circuit.num_qubits
    check_trajectories(n, int(shots), trajectory_branch_copies(steps))
    max_states = max(2, (available_bytes() or 0) // (2 * 16 << n))
    psi = np.zeros(1 << n, dtype=complex)
    psi[0] = 1.0
    stack = [(psi, 0, (), shots)]  # (state, next step, pending (op, qubits) of a drawn term, shots)
    chunks, trajectories = [], 0

    def push(state, pc, pending, m):
        if len(stack) + 2 > max_states:
            raise MemoryError(f"trajectories of {n} qubits would hold more than {max_states} statevectors of "
                              f"{16 << n:,} bytes at once; use fewer shots or a smaller circuit")
        stack.append((state, pc, pending, m))

    while stack:
        psi, pc, pending, m = stack.pop()
        trajectories += 1
        while True:
            if pending:
                (op, qs), pending = pending[0], pending[1:]
                if op.is_unitary:
                    _apply_matrix(psi, n, op.kraus[0], qs)
                    continue
                cands = []
                for k in op.kraus:
                    c = psi.copy()
                    _apply_matrix(c, n, k, qs)
                    cands.append(c)
                norms = np.array([np.vdot(c, c).real for c in cands])
                branches = _split(rng, m, norms)
                for k, c in branches[1:]:
                    push(cands[k] / np.sqrt(norms[k]), pc, pending, c)
                k, m = branches[0]
                psi = cands[k]
                psi /= np.sqrt(norms[k])
                continue
            if pc == len(steps):
                break
            step = steps[pc]
            pc += 1
            apply_operation(psi, n, step.operation, step.qubits)
            if step.error is None:
                continue
            terms = [tuple((o, tuple(step.qubits[q] for q in o.qubits)) for o in ops)
                     for _, ops in step.error.terms]
            branches = _split(rng, m, step.error.probabilities)
            for k, c in branches[1:]:
                push(psi.copy(), pc, terms[k], c)
            k, m = branches[0]
            pending = terms[k]
        probs = marginal_probabilities(psi.real ** 2 + psi.imag ** 2, n, qubits)
        counts = rng.multinomial(m, probs / probs.sum())
        chunks.append(np.repeat(np.arange(counts.size), counts))
    return rng.permutation(np.concatenate(chunks)), trajectories


def apply_readout(outcomes: np.ndarray, noise_model: NoiseModel | None, qubits, seed=None) -> np.ndarray:
    """The recorded outcomes: each shot's true bits (``qubits[0]`` the lowest) through the model's
    readout errors, drawn per shot."""
    rng = as_generator(seed)
    out = np.array(outcomes, dtype=np.int64)
    if noise_model is None:
        return out
    qubits = list(qubits)
    for rqubits, err in noise_model.readout_errors(qubits):
        pos = [qubits.index(q) for q in rqubits]
        true = np.zeros(out.size, dtype=np.int64)
        for j, b in enumerate(pos):
            true |= ((out >> b) & 1) << j
        cum = np.cumsum(err.probabilities, axis=1)
        rec = np.minimum((rng.random(out.size)[:, None] >= cum[true]).sum(axis=1), cum.shape[1] - 1)
        for j, b in enumerate(pos):
            out = (out & ~(1 << b)) | (((rec >> j) & 1) << b)
    return out


def trajectory_samples(circuit, noise_model: NoiseModel | None = None, shots: int = 1024, seed=None,
                       qubits=None) -> np.ndarray:
    """One recorded outcome per shot (int, ``qubits[0]`` the least significant bit), seeded."""
    qubits = _check(circuit, noise_model, shots, qubits)
    rng = as_generator(seed)
    raw, _ = raw_trajectory_samples(circuit, noise_model, int(shots), rng, qubits)
    return apply_readout(raw, noise_model, qubits, rng)


def trajectory_counts(circuit, noise_model: NoiseModel | None = None, shots: int = 1024, seed=None,
                      qubits=None) -> dict[str, int]:
    """Counts of the recorded outcomes keyed by bit strings (highest of ``qubits`` leftmost)."""
    qubits = _check(circuit, noise_model, shots, qubits)
    samples = trajectory_samples(circuit, noise_model, shots, seed, qubits)
    k = len(qubits)
    values, counts = np.unique(samples, return_counts=True)
    return {format(int(v), f"0{k}b"): int(c) for v, c in zip(values, counts)}
