"""Tests for qfp_circuits/expr.py: the safe potential parser."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qfp_circuits.physics.expr import Potential, parse_potential, validate_expression
from qfp_circuits.physics.problem import PAPER_POTENTIAL


def test_paper_potential_matches_numpy():
    x = np.linspace(-3, 3, 101)
    expected = 0.5 * (x**2 - 2) ** 2 + 0.3 * np.sin(3 * x)
    pot = parse_potential(PAPER_POTENTIAL)
    np.testing.assert_allclose(pot(x), expected, rtol=0, atol=1e-14)
    assert pot.text == PAPER_POTENTIAL and pot.dim == 1


@pytest.mark.parametrize(
    ("text", "token"),
    [
        ("__import__('os')", "__import__"),
        ("x.real", "x.real"),
        ("foo(x)", "foo"),
        ("lambda: 1", "lambda: 1"),
        ("'a'", "'a'"),
        ("[x for x in (1, 2)]", "[x for x in (1, 2)]"),
        ("sin(x, out=x)", "out=x"),
        ("y + 1", "y"),
        ("x if x else 1", "x if x else 1"),
        ("x % 2", "x % 2"),
        ("where(x, 1, 2)", "where"),
        ("np.sin(x)", "np.sin"),
        ("x[0:1]", "x[0:1]"),
        ("True + x", "True"),
    ],
)
def test_rejects_unsafe_or_unknown(text, token):
    with pytest.raises(ValueError, match="allowed") as info:
        parse_potential(text)
    assert repr(token).strip("'\"") in str(info.value) or token in str(info.value)


def test_error_gives_column():
    with pytest.raises(ValueError, match="'foo' at column 5"):
        validate_expression("x + foo(x)")
    with pytest.raises(ValueError, match="syntax error .* column"):
        validate_expression("(x + 1")
    assert validate_expression("x**2") is None


def test_wrong_arity():
    with pytest.raises(ValueError, match="minimum takes 2"):
        parse_potential("minimum(x)")


@pytest.mark.parametrize("recursion_limit", [1_000, 20_000])
def test_deep_nesting_is_refused_whatever_the_recursion_limit(recursion_limit):
    """Python's AST construction stops at a depth set by the recursion limit (which a library imported
    earlier in the process may have raised): below it the parse fails ("nested too deeply to parse"),
    above it our own depth limit refuses the tree; either way a ValueError naming the nesting and the
    limit, never a RecursionError."""
    import sys

    before = sys.getrecursionlimit()
    sys.setrecursionlimit(recursion_limit)
    try:
        with pytest.raises(ValueError, match=r"nested (too deeply to parse|deeper than 200 levels)"):
            parse_potential("-" * 5_000 + "x")
    finally:
        sys.setrecursionlimit(before)


def test_constants_and_functions():
    x = np.array([0.1, 0.5, 0.9])
    pot = parse_potential(
        "pi*e + -x + +x + minimum(x, 0.5) + maximum(x, 0.5) + log1p(x) + arccos(x) + abs(-x)")
    expected = np.pi * np.e + np.minimum(x, 0.5) + np.maximum(x, 0.5) + np.log1p(x) + np.arccos(x) + x
    np.testing.assert_allclose(pot(x), expected, atol=1e-14)


def test_constant_broadcasts_to_input_shape():
    assert parse_potential("2.5")(np.zeros(4)).tolist() == [2.5] * 4
    assert parse_potential("2.5", dim=2)(np.zeros((3, 2))).shape == (3,)


def test_multidimensional_coordinates():
    pts = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    pot = parse_potential("x1 + 10*x[1] + 100*x3")
    assert pot.dim == 3
    np.testing.assert_allclose(pot(pts), [321.0, 654.0])
    assert parse_potential("x[0]", dim=1)(np.array([7.0])).tolist() == [7.0]
    with pytest.raises(ValueError, match="ambiguous"):
        parse_potential("x", dim=2)
    with pytest.raises(ValueError, match="ambiguous"):
        parse_potential("x + x2")
    with pytest.raises(ValueError, match="out of range"):
        parse_potential("x3", dim=2)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        pot(np.zeros((2, 2)))


def test_potential_is_frozen_value():
    pot = Potential("x**2")
    assert pot == Potential("x**2") and hash(pot) == hash(Potential("x**2"))
    with pytest.raises(AttributeError):
        pot.text = "x"


_LEAVES = st.sampled_from([("x", lambda x: x), ("1.5", lambda x: 1.5), ("pi", lambda x: np.pi)])


def _compose(f, fn):
    return lambda x: fn(f(x))


def _extend(children):
    binary = st.tuples(st.sampled_from(["+", "-", "*"]), children, children).map(
        lambda t: (f"({t[1][0]} {t[0]} {t[2][0]})",
                   {"+": lambda f, g: lambda x: f(x) + g(x), "-": lambda f, g: lambda x: f(x) - g(x),
                    "*": lambda f, g: lambda x: f(x) * g(x)}[t[0]](t[1][1], t[2][1])))
    unary = st.tuples(st.sampled_from(["sin", "cos", "tanh", "-"]), children).map(
        lambda t: (f"{t[0]}({t[1][0]})",
                   _compose(t[1][1], np.negative if t[0] == "-" else getattr(np, t[0]))))
    return binary | unary


@settings(max_examples=60, deadline=None)
@given(st.recursive(_LEAVES, _extend, max_leaves=8))
def test_random_expressions_match_numpy(pair):
    text, fn = pair
    x = np.linspace(-2, 2, 17)
    expected = np.broadcast_to(fn(x), x.shape)
    np.testing.assert_allclose(parse_potential(text)(x), expected, rtol=1e-12, atol=1e-12)


def test_numpy_float_semantics_no_python_exceptions():
    out = parse_potential("1/x + 2**10000")(np.array([0.0, 1.0]))
    assert np.isinf(out).all()  # reported later by FPProblem, never a ZeroDivisionError/OverflowError
