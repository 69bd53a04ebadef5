"""statevector.limits: shots, power exponents and gate counts are bounded where they enter, before any
work, with the value and the allowed range in the message."""

import time

import numpy as np
import pytest

from statevector import QuantumCircuit, Sampler, Statevector
from statevector.decompose import count_ops_transpiled, decompose, transpile
from statevector.gates import PowerGate, StandardGate
from statevector.limits import (
    MAX_GATE_APPLICATIONS,
    MAX_POWER_EXPONENT,
    MAX_SHOTS,
    check_exponent,
    check_gate_count,
    check_shots,
)


def _one_qubit():
    qc = QuantumCircuit(1)
    qc.h(0)
    return qc


@pytest.mark.parametrize("bad", [0, -1, MAX_SHOTS + 1, 10**400, 1.0, True, "5", None])
def test_shots_outside_1_to_2_53_are_refused(bad):
    with pytest.raises(ValueError, match=r"shots must be a positive integer, got .* \(allowed: 1\.\.2\^53"):
        check_shots(bad)


def test_shots_at_the_limits_are_kept_as_given():
    assert check_shots(1) == 1 and check_shots(MAX_SHOTS) == MAX_SHOTS
    assert check_shots(np.int64(7)) == 7 and type(check_shots(np.int64(7))) is int


def test_every_sampler_checks_shots_with_the_same_rule():
    sv = Statevector.from_label("+")
    for call in (lambda s: sv.sample_counts(s, seed=1), lambda s: sv.sample_memory(s, seed=1),
                 lambda s: Sampler(seed=1).run([_measured()], shots=s)):
        with pytest.raises(ValueError, match="allowed: 1..2"):
            call(MAX_SHOTS + 1)
    # at the limit the counts are drawn in O(outcomes), not per shot
    counts = sv.sample_counts(MAX_SHOTS, seed=1)
    assert sum(counts.values()) == MAX_SHOTS and abs(counts["0"] / MAX_SHOTS - 0.5) < 1e-6


def _measured():
    qc = QuantumCircuit(1, 1)
    qc.h(0)
    qc.measure(0, 0)
    return qc


@pytest.mark.parametrize("bad", [-1, MAX_POWER_EXPONENT + 1, 10**400, 2.0, False])
def test_power_exponents_outside_0_to_2_32_are_refused_at_once(bad):
    start = time.perf_counter()
    for build in (lambda: PowerGate(StandardGate("h"), bad), lambda: _one_qubit().power(bad),
                  lambda: _one_qubit().repeat(bad), lambda: _one_qubit().to_gate().power(bad)):
        with pytest.raises(ValueError, match="power exponent must be a non-negative integer, got"):
            build()
    assert time.perf_counter() - start < 0.5
    if isinstance(bad, int) and bad >= 0:
        with pytest.raises(ValueError, match=r"allowed: 0\.\.2\^32 = 4,294,967,296"):
            check_exponent(bad)


def test_a_power_at_the_limit_is_counted_but_not_built():
    power = _one_qubit().power(MAX_POWER_EXPONENT)
    assert count_ops_transpiled(power) == {"u": MAX_POWER_EXPONENT}  # counted without expanding
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"would build or apply 4,294,967,296 gates; at most 100,000,000"):
        transpile(power)
    with pytest.raises(ValueError, match="expanding"):
        decompose(power)
    controlled = QuantumCircuit(2)
    controlled.append(power.to_gate().control(1), [0, 1])
    with pytest.raises(ValueError, match="expanding a controlled"):
        decompose(controlled, reps=2)
    assert time.perf_counter() - start < 1.0


def test_a_walk_past_the_gate_limit_is_refused_before_its_first_gate():
    wide = QuantumCircuit(12)
    wide.h(range(12))  # 12 gates on 12 qubits: over POWER_DENSE_MAX_QUBITS, so walked gate by gate
    reps = MAX_GATE_APPLICATIONS // 12 + 1
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"walking .* gate by gate would build or apply"):
        Statevector(wide.power(reps))
    assert time.perf_counter() - start < 1.0
    check_gate_count(MAX_GATE_APPLICATIONS, "at the limit")  # allowed
    ok = Statevector(wide.power(2))  # H twice is the identity
    assert np.isclose(abs(ok.data[0]), 1.0)


def test_decompose_stops_when_nothing_is_left_to_expand():
    qc = QuantumCircuit(2)
    qc.h(0)
    qc.append(_one_qubit().power(3).to_gate(), [1])
    start = time.perf_counter()
    out = decompose(qc, reps=10**12)
    assert time.perf_counter() - start < 1.0
    assert decompose(qc, reps=10) == out and out.count_ops() == {"h": 4}  # H, then (H^3) unrolled
