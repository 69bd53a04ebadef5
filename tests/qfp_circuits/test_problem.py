"""Tests for qfp_circuits/problem.py: FPProblem grid, partition function and validation."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from qfp_circuits.physics.expr import parse_potential
from qfp_circuits.physics.problem import PAPER_POTENTIAL, FPProblem


def paper_V(x):
    return 0.5 * (x**2 - 2) ** 2 + 0.3 * np.sin(3 * x)


def test_grid_convention_linspace_endpoints():
    P = FPProblem.paper()
    assert P.N == 128 and P.D == 0.3 and P.domain == (-3.0, 3.0)
    np.testing.assert_array_equal(P.axis, np.linspace(-3, 3, 128))
    assert P.h == pytest.approx(6 / 127, rel=1e-15)
    assert P.grid_points.shape == (128, 1)
    assert P.potential_text == PAPER_POTENTIAL


def test_Z_exact_matches_direct_sum():
    P = FPProblem.paper()
    x = np.linspace(-3, 3, 128)
    direct = (6 / 127) * float(np.sum(np.exp(-paper_V(x) / 0.3)))
    assert P.Z_exact == pytest.approx(direct, rel=1e-13)
    assert P.amplitude == pytest.approx(direct / (128 * math.exp(P.log_M) * P.h), rel=1e-13)
    assert P.p.max() == 1.0 and P.p.min() >= 0.0
    assert P.Z_from_amplitude(P.amplitude) == pytest.approx(P.Z_exact, rel=1e-13)  # eq:good_amplitude


def test_Z_N_converges_to_integral():
    exact, _ = quad(lambda x: math.exp(-paper_V(x) / 0.3), -3, 3, epsabs=1e-14, epsrel=1e-13, limit=200)
    errors = [abs(FPProblem(PAPER_POTENTIAL, 0.3, (-3, 3), n).Z_exact - exact) / exact for n in (3, 4, 5, 9)]
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[3] < 1e-12  # end points carry ~e^-82 weight, so the Riemann sum is spectrally accurate


def test_rho_exact_normalised_and_corollary1():
    P = FPProblem("x**2", 0.5, (-2, 2), 6)
    assert P.h * P.rho_exact.sum() == pytest.approx(1.0, rel=1e-13)
    np.testing.assert_allclose(P.rho_from_Z(P.Z_exact), P.rho_exact, rtol=1e-13)
    np.testing.assert_allclose(P.masses_exact, P.h * P.rho_exact, rtol=1e-13)
    with pytest.raises(ValueError, match="Z_hat .* got -1"):
        P.rho_from_Z(-1.0)
    with pytest.raises(ValueError, match="a_hat .* got 1.5"):
        P.Z_from_amplitude(1.5)


def test_log_domain_no_overflow():
    P = FPProblem("100*(x**2-1)**2 - 100", 1e-3, (-2, 2), 8)
    x = np.linspace(-2, 2, 256)
    assert P.log_M == pytest.approx(np.max(-(100 * (x**2 - 1) ** 2 - 100) / 1e-3), rel=1e-12)
    assert P.log_M > 9.9e4  # exp(log_M) would overflow float64
    assert P.p.max() == 1.0 and np.isfinite(P.p).all()
    assert np.isfinite(P.log_Z_exact)
    assert np.isfinite(P.rho_exact).all()
    assert P.h * P.rho_exact.sum() == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(OverflowError, match="log-domain"):
        _ = P.Z_exact
    Q = FPProblem("100*(x**2-1)**2 + 100", 1e-3, (-2, 2), 8)
    assert Q.p.max() == 1.0 and np.isfinite(Q.log_Z_exact)
    with pytest.raises(OverflowError, match="underflows"):
        _ = Q.Z_exact


def test_from_beta():
    P = FPProblem.from_beta("x**2", 4.0, (-1, 1), 3)
    assert P.D == 0.25
    with pytest.raises(ValueError, match="beta .* got 0"):
        FPProblem.from_beta("x**2", 0, (-1, 1), 3)


def test_little_endian_grid_order():
    P = FPProblem("x1 + 10*x2", 1.0, (0, 3), 2, dim=2)
    assert P.N == 16
    np.testing.assert_array_equal(P.grid_points[1], [1.0, 0.0])  # i = i_0 + 4 i_1
    np.testing.assert_array_equal(P.grid_points[4], [0.0, 1.0])
    np.testing.assert_array_equal(P.values, P.grid_points[:, 0] + 10 * P.grid_points[:, 1])
    assert P.Z_exact == pytest.approx(np.exp(-P.values).sum(), rel=1e-13)  # h = 1


def test_callable_potential_and_potential_redim():
    P = FPProblem(lambda x: x**2, 1.0, (0, 1), 3)
    np.testing.assert_allclose(P.values, np.linspace(0, 1, 8) ** 2)
    Q = FPProblem(lambda pts: pts.sum(axis=1), 1.0, (0, 1), 2, dim=2)
    assert Q.values.shape == (16,)
    R = FPProblem(parse_potential("x1**2"), 1.0, (0, 1), 2, dim=2)  # a 1-D Potential is re-parsed for dim=2
    np.testing.assert_allclose(R.values, R.grid_points[:, 0] ** 2)
    with pytest.raises(ValueError, match="ambiguous"):
        FPProblem(FPProblem.paper().potential, 1.0, (0, 1), 2, dim=2)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"D": 0.0}, "D must be .* got 0.0"),
        ({"D": -1.0}, "D must be .* got -1.0"),
        ({"D": math.inf}, "D must be .* got inf"),
        ({"domain": (1.0, 1.0)}, r"a < b, got \(1.0, 1.0\)"),
        ({"domain": (0.0, math.nan)}, "domain must be finite"),
        ({"num_index_qubits": 0}, "num_index_qubits .* got 0"),
        ({"num_index_qubits": 2.5}, "num_index_qubits .* got 2.5"),
        ({"dim": 0}, "dim must be .* got 0"),
        ({"num_index_qubits": 31}, r"2\*\*31 points .* at most N = 2\*\*30"),
        ({"potential": "log(x)"}, r"potential is -inf at grid point x=\[0.0\]"),
        ({"potential": "sqrt(x - 0.5)"}, r"potential is nan at grid point x=\[0.0\]"),
        ({"potential": lambda x: x[:2]}, r"must return shape \(8,\)"),
        ({"potential": 3}, "callable or an expression"),
    ],
)
def test_bad_inputs_name_the_value(kwargs, match):
    args = {"potential": "x**2", "D": 1.0, "domain": (0.0, 1.0), "num_index_qubits": 3}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        FPProblem(**args)


def test_frozen_and_arrays_read_only():
    P = FPProblem.paper()
    with pytest.raises(AttributeError):
        P.D = 1.0
    with pytest.raises(ValueError):
        P.p[0] = 0.5
