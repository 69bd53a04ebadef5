"""The NISQ claim ("gate overhead partially offsets this advantage") on constructed sweep outputs."""

import pytest

from agent.reproduce.claims import Context, render
from agent.reproduce.claims_studies import complexity_specs
from agent.reproduce.io import write_json
from agent.reproduce.scales import SCALES


def _spec():
    return next(s for s in complexity_specs() if s.id == "nisq_gate_overhead_partially_offsets")


def _point(p2, ahead):
    def method(a):
        return {"best_error": 2e-3, "qae_ahead_from": a, "mc_overtakes_at": 5e3, "floor": 2e-3}

    return {"two_qubit_error": p2, "lambda_per_Q": 0.5, "pk_max_deviation": 0.05,
            "methods": {"iqae": method(None), "mlae": method(ahead), "mlae_noise_aware": method(None),
                        "canonical": method(100), "monte_carlo": {"best_error": 1e-4}}}


def _row(tmp_path, points, n=7):
    write_json(tmp_path / "noise" / "sweep.json",
               {"config": {"num_index_qubits": n, "trials": 8}, "points": points})
    spec = _spec()
    ctx = Context(tmp_path, [], SCALES["quick"], {}, {})
    return render(spec, spec.measure(ctx, spec), "qfpflow reproduce")


@pytest.mark.parametrize("ahead, verdict", [(400, "holds"), (None, "does not hold")])
def test_verdict_follows_the_simulated_estimators_at_1e_3(tmp_path, ahead, verdict):
    """Canonical QAE (a labelled approximation) is ahead in both inputs: only the simulated estimators
    decide."""
    row = _row(tmp_path, [_point(1e-4, 400), _point(1e-3, ahead)])
    assert row.verdict == verdict
    assert "p2 = 0.001" in row.ours and "mlae best" in row.ours and "canonical" not in row.ours


def test_cannot_be_measured_without_the_papers_size_or_error(tmp_path):
    assert _row(tmp_path, [_point(1e-3, 400)], n=5).verdict == "cannot be measured"
    assert _row(tmp_path, [_point(1e-4, 400)]).verdict == "cannot be measured"
    spec = _spec()
    empty = render(spec, spec.measure(Context(tmp_path / "none", [], SCALES["quick"], {}, {}), spec), "x")
    assert empty.verdict == "cannot be measured" and "missing" in empty.why
