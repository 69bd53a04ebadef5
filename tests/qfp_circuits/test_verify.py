"""`qfpflow verify`'s checks as tests, and proof that they can fail."""

import numpy as np

import qfp_circuits.verify as verify
from qfp_circuits import FPProblem


def test_all_checks_pass_on_the_default_sweep():
    rows = verify.run_checks(quick=True)
    failed = [r for r in rows if not r.passed]
    assert not failed, verify.format_table(failed)
    names = {r.name.split()[0] for r in rows}
    assert {"unitarity", "state_preparation", "good_amplitude", "eigenphases", "qae_distribution",
            "success_probability", "partition_function"} <= names


def test_checks_fail_when_the_closed_form_is_wrong(monkeypatch):
    monkeypatch.setattr(verify, "qae_outcome_distribution", lambda a, m: np.roll(np.ones(2 ** m) / 2 ** m, 1))
    rows = verify.run_checks([("harmonic", FPProblem("0.5*x**2", 0.5, (-4, 4), 3))], eval_qubits=(3,))
    assert any(not r.passed and r.name.startswith("qae_distribution") for r in rows)


def test_checks_fail_for_a_grover_operator_without_its_sign(monkeypatch):
    from qfp_circuits.circuits import grover

    orig = grover.good_state_reflection
    monkeypatch.setattr(grover, "good_state_reflection", lambda n, negate=True: orig(n, negate=False))
    rows = verify.run_checks([("harmonic", FPProblem("0.5*x**2", 0.5, (-4, 4), 3))], eval_qubits=(3,))
    failed = {r.name.split()[0] for r in rows if not r.passed}
    assert {"eigenphases", "qae_distribution"} <= failed
