"""Counts against Qiskit Aer (test-only reference) on seeded random OpenQASM 2 programs with
mid-circuit measurement, reset and ``if`` conditions: each program is loaded by our parser and by
``qiskit.qasm2.loads``, sampled by our :class:`Sampler` and by Aer, and the two count distributions
must pass a two-sample chi-square test (tolerance from the shot count)."""

import numpy as np
import pytest

from statevector import Sampler, qasm2

from .counts_stats import assert_same_distribution, homogeneity_pvalue

qiskit_qasm2 = pytest.importorskip("qiskit.qasm2")
aer = pytest.importorskip("qiskit_aer")

SHOTS = 2000
#: Aer simulates mid-circuit measurement shot by shot (~0.2 ms a shot here): fewer shots on its side;
#: the two-sample test takes unequal sample sizes.
AER_SHOTS = 1000
GATES1 = ["h", "x", "s", "t", "sx"]
GATES1P = ["rx", "ry", "rz", "u1"]
GATES2 = ["cx", "cz", "cy"]


def random_program(rng: np.random.Generator, n: int, length: int) -> str:
    lines = ["OPENQASM 2.0;", 'include "qelib1.inc";', f"qreg q[{n}];", f"creg c[{n}];", "creg f[1];"]
    for _ in range(length):
        r = rng.random()
        q = int(rng.integers(n))
        if r < 0.15:
            lines.append(f"measure q[{q}] -> c[{int(rng.integers(n))}];")
        elif r < 0.22:
            lines.append(f"measure q[{q}] -> f[0];")
        elif r < 0.32:
            lines.append(f"reset q[{q}];")
        else:
            if rng.random() < 0.6 or n < 2:
                g = GATES1[int(rng.integers(len(GATES1)))] if rng.random() < 0.5 else None
                op = f"{g} q[{q}];" if g else \
                    f"{GATES1P[int(rng.integers(len(GATES1P)))]}({rng.uniform(-3, 3):.6f}) q[{q}];"
            else:
                a, b = (int(v) for v in rng.choice(n, 2, replace=False))
                op = f"{GATES2[int(rng.integers(len(GATES2)))]} q[{a}],q[{b}];"
            if r > 0.8:
                reg, size = ("f", 1) if rng.random() < 0.5 else ("c", n)
                op = f"if({reg}=={int(rng.integers(1 << size))}) {op}"
            lines.append(op)
    lines.append("measure q -> c;")
    return "\n".join(lines) + "\n"


def aer_counts(text: str, shots: int, seed: int) -> dict:
    sim = aer.AerSimulator(method="statevector", seed_simulator=seed)
    qc = qiskit_qasm2.loads(text, custom_instructions=qiskit_qasm2.LEGACY_CUSTOM_INSTRUCTIONS)
    raw = sim.run(qc, shots=shots).result().get_counts()
    return {k.replace(" ", ""): v for k, v in raw.items()}  # "f c" -> "fc": registers, last leftmost


def our_counts(text: str, shots: int, seed: int) -> dict:
    return Sampler(seed=seed).run([qasm2.loads(text)], shots=shots).result()[0].join_data().get_counts()


@pytest.mark.slow
@pytest.mark.parametrize("block", range(4))
def test_random_mid_circuit_programs_agree_with_aer(block):
    """120 programs (4 blocks of 30), 2..5 qubits, ~25 operations each."""
    pvalues = []
    for k in range(30):
        seed = 1000 * block + k
        rng = np.random.default_rng(seed)
        text = random_program(rng, int(rng.integers(2, 6)), int(rng.integers(15, 35)))
        ours, theirs = our_counts(text, SHOTS, seed), aer_counts(text, AER_SHOTS, seed)
        assert sum(ours.values()) == SHOTS
        assert_same_distribution(ours, theirs, alpha=1e-4, what=f"program seed {seed}\n{text}")
        pvalues.append(homogeneity_pvalue(ours, theirs))
    # under the null the p-values are (about) uniform: not all of them pile up near 0
    assert np.median(pvalues) > 0.05


def test_the_two_sample_test_detects_a_wrong_distribution():
    """The same check fails for a sampler that is off by a little (the test has power)."""
    text = "OPENQASM 2.0;\ninclude \"qelib1.inc\";\nqreg q[1];\ncreg c[1];\nry(1.0) q[0];\nmeasure q -> c;\n"
    wrong = text.replace("ry(1.0)", "ry(1.15)")
    assert homogeneity_pvalue(our_counts(wrong, SHOTS, 1), aer_counts(text, SHOTS, 1)) < 1e-4
    assert homogeneity_pvalue(our_counts(text, SHOTS, 1), aer_counts(text, SHOTS, 1)) > 1e-4
