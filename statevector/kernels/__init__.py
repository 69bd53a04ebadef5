"""The kernels: in-place updates of a state tensor, none of which builds a 2^n x 2^n matrix.

The state of n qubits is a C-ordered complex128 vector ``psi`` of length 2^n, viewed as a tensor of
shape ``(2,) * n`` in which axis ``n - 1 - q`` carries qubit q (little-endian, as in Qiskit).

Every kernel takes an optional control set: it first cuts the control-satisfied slice (a strided view,
no copy) and touches only that. Kernels:

* :func:`apply_1q` - a 2x2 matrix on one qubit. X is a slice swap (runs of up to ``SWAP_RUN_MAX``
  amplitudes below the target moved as single elements) and diagonal matrices are a slice scaling
  (Cirq's and PennyLane's habit); any other matrix goes, in cache-sized blocks, through the cheapest of
  three exact forms (chosen by measurement at each target position, see ``benchmarks/README.md``):

  - target qubit ``q <= KRON_MAX_QUBIT`` (real U) or ``KRON_MAX_QUBIT_COMPLEX`` (complex U; the
    contiguous run below the target is short): each row of
    ``2^(q+1)`` amplitudes, seen as ``2^(q+2)`` reals, times the real ``kron(U, I)`` matrix (one BLAS
    call per block instead of strided element-wise passes);
  - a real matrix (H, RY, ...) on a higher target: ``U @ x`` on the float view ``(.., 2, 2^(q+1))``;
  - a complex matrix: from ``TRANSPOSED_MIN_QUBITS`` qubits and for a run of ``TRANSPOSED_MIN_INNER``
    to ``TRANSPOSED_MAX_INNER`` amplitudes below the target, one GEMM per block transposed to
    ``(2, .., run)``; otherwise ``U @ x`` on ``(.., 2, 2^q)`` once ``2^q >= MATMUL_MIN_INNER``, else
    element-wise passes over the two halves (H: ``(a + b, a - b) / sqrt 2``).

  The BLAS forms need the target to lie below every control (the usual case); otherwise element-wise.
* :func:`apply_diagonal` - a diagonal on k qubits by broadcasting;
* :func:`apply_swap` - exchange of two slices;
* :func:`apply_ucry` - the uniformly controlled RY in one blocked, vectorised pass;
* :func:`apply_matrix` - a k-qubit matrix (the fused gates of :mod:`statevector.fusion`), block by
  block: each block of the state is gathered into a ``(2^k, rest)`` scratch array, multiplied by the
  matrix (one small BLAS call, kept in cache) and scattered back, so no full-size temporary exists;
* :func:`apply_dense` - a k-qubit matrix by ``tensordot`` on the reshaped tensor (the reference);
* :func:`row_norms`, :func:`gather_rows`, :func:`combine_rows` - the state as rows ``psi[i, r]`` over
  a register (i its index, r the other qubits'): each row's norm, a copy of some rows, and the rows
  rebuilt as combinations of a few (the eigen route of :mod:`statevector.simulate`).

Speed: ``psi`` is reshaped not to ``(2,) * n`` but to the few axes that the gate's qubits cut it into
(at most two per qubit), so numpy's inner loops run over long contiguous stretches; those layouts and
the block index lists are cached per ``(n, qubits, controls, ctrl_state)``, and the block temporaries
are per-thread scratch buffers, so a gate on a small state costs a few numpy calls.

The kernels live in this package's modules by concern (``layout``: the shared reshapes, blocks and
scratch buffers; ``onequbit``: 1-qubit, diagonal and swap; ``ucry``; ``dense``: the blocked k-qubit
matrix and the ``tensordot`` reference; ``compiled``: their numba loops; ``program``: the numba loops
of a lowered circuit, :mod:`statevector.compiled_circuit`); the package is their one
public entry point. Which kernel a gate takes is :mod:`statevector.apply_gate`.
"""

from __future__ import annotations

from .dense import apply_dense, apply_matrix, combine_rows, gather_rows, row_norms
from .layout import control_slice
from .onequbit import apply_1q, apply_diagonal, apply_swap
from .ucry import apply_ucry

__all__ = ["control_slice", "apply_1q", "apply_diagonal", "apply_swap", "apply_ucry", "apply_matrix",
           "apply_dense", "row_norms", "gather_rows", "combine_rows"]
