"""Bezier evaluation, derivatives and fit (Eq. 12-18) against references written here."""
import math

import numpy as np
import pytest

from quadctl import _core as c


def ref_bernstein_curve(W, u):
    """Plain numpy Eq. 12: sum_i C(n,i) (1-u)^(n-i) u^i W_i."""
    W = np.asarray(W, float)
    n = W.shape[0] - 1
    return sum(math.comb(n, i) * (1 - u) ** (n - i) * u**i * W[i] for i in range(n + 1))


def paper_power_matrix(n):
    """The lower-triangular matrix of Eq. 16-18 (power basis coefficients of the Bernstein basis)."""
    M = np.zeros((n + 1, n + 1))
    for k in range(n + 1):
        for i in range(k + 1):
            M[k, i] = math.comb(n, k) * math.comb(k, i) * (-1) ** (k - i)
    return M


def test_paper_matrix_matches_printed_eq16():
    printed = np.array([[1, 0, 0, 0, 0, 0, 0], [-6, 6, 0, 0, 0, 0, 0], [15, -30, 15, 0, 0, 0, 0],
                        [-20, 60, -60, 20, 0, 0, 0], [15, -60, 90, -60, 15, 0, 0],
                        [-6, 30, -60, 60, -30, 6, 0], [1, -6, 15, -20, 15, -6, 1]])
    np.testing.assert_array_equal(paper_power_matrix(6), printed)


@pytest.mark.parametrize("n,m", [(0, 1), (1, 2), (3, 3), (6, 3), (9, 2), (15, 4)])
def test_evaluate_matches_numpy_bernstein_and_power_form(rng, n, m):
    W = rng.normal(size=(n + 1, m))
    M = paper_power_matrix(n)
    for u in np.r_[0.0, 1.0, rng.uniform(0, 1, 20)]:
        got = c.bezier_evaluate(W, u, 0)
        np.testing.assert_allclose(got, ref_bernstein_curve(W, u), rtol=1e-12, atol=1e-12)
        power = (u ** np.arange(n + 1)) @ M @ W  # Eq. 16
        np.testing.assert_allclose(got, power, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("n", [2, 4, 6, 10])
def test_derivatives_match_finite_differences(rng, n):
    W = rng.normal(size=(n + 1, 3))
    h = 1e-5
    for u in rng.uniform(0.01, 0.99, 15):
        for order in (1, 2, 3):
            lo = c.bezier_evaluate(W, u - h, order - 1)
            hi = c.bezier_evaluate(W, u + h, order - 1)
            fd = (hi - lo) / (2 * h)
            got = c.bezier_evaluate(W, u, order)
            scale = max(1.0, np.abs(got).max())
            np.testing.assert_allclose(got, fd, atol=1e-5 * scale * n**order)


def test_derivative_weights_eq14_17_18(rng):
    W = rng.normal(size=(7, 3))
    W1 = c.bezier_derivative_weights(W)
    np.testing.assert_allclose(W1, 6 * (W[1:] - W[:-1]))  # Eq. 17's W'_i
    W2 = c.bezier_derivative_weights(W1)
    np.testing.assert_allclose(W2, 5 * (W1[1:] - W1[:-1]))  # Eq. 18's W''_i
    for u in rng.uniform(0, 1, 10):
        np.testing.assert_allclose(c.bezier_evaluate(W1, u), c.bezier_evaluate(W, u, 1), atol=1e-12)
        np.testing.assert_allclose(c.bezier_evaluate(W2, u), c.bezier_evaluate(W, u, 2), atol=1e-11)
        # Eq. 17 in the paper's matrix form.
        np.testing.assert_allclose((u ** np.arange(6)) @ paper_power_matrix(5) @ W1,
                                   c.bezier_evaluate(W, u, 1), atol=1e-10)


def test_binomial_is_exact_and_finite_up_to_overflow():
    for n, i in [(6, 3), (64, 32), (200, 7), (1029, 514), (2000, 1), (2000, 2000), (5000, 60)]:
        assert c.binomial(n, i) == pytest.approx(float(math.comb(n, i)), rel=1e-12)
    assert c.binomial(6, 7) == 0.0 and c.binomial(6, -1) == 0.0
    assert c.bernstein(3, 1, 0.25) == pytest.approx(3 * 0.75**2 * 0.25)


def test_derivative_beyond_degree_is_zero():
    W = np.arange(8.0).reshape(4, 2)
    np.testing.assert_array_equal(c.bezier_evaluate(W, 0.3, 4), [0.0, 0.0])


@pytest.mark.parametrize("n,N", [(3, 4), (6, 7), (6, 12), (4, 30)])
def test_fit_equals_paper_formula_eq15(rng, n, N):
    u = np.sort(rng.uniform(0, 1, N))
    u[0], u[-1] = 0.0, 1.0
    P = rng.normal(size=(N, 3))
    W = c.bezier_fit(n, u, P)
    # The paper's Eq. 15 with explicit inverses: W = M^-1 (T^T T)^-1 T^T P.
    T = u[:, None] ** np.arange(n + 1)[None, :]
    M = paper_power_matrix(n)
    W_paper = np.linalg.inv(M) @ np.linalg.inv(T.T @ T) @ T.T @ P
    # The normal equations lose about cond(T)^2 * eps of accuracy, so compare relative to |W|.
    np.testing.assert_allclose(W, W_paper, rtol=0, atol=1e-6 * np.abs(W_paper).max())
    # And it is the least-squares solution: the residual is orthogonal to the basis.
    A = np.array([[math.comb(n, j) * (1 - ui) ** (n - j) * ui**j for j in range(n + 1)] for ui in u])
    np.testing.assert_allclose(A.T @ (A @ W - P), 0, atol=1e-9)
    if N == n + 1:  # square: interpolation
        for ui, Pi in zip(u, P):
            np.testing.assert_allclose(c.bezier_evaluate(W, ui), Pi, atol=1e-9)


def test_fit_is_better_conditioned_than_normal_equations():
    """Degree 20 on 60 points: the QR fit recovers the weights; the printed formula loses digits."""
    n, N = 20, 60
    rng = np.random.default_rng(3)
    u = np.linspace(0, 1, N)
    W_true = rng.normal(size=(n + 1, 2))
    P = np.array([ref_bernstein_curve(W_true, ui) for ui in u])
    W = c.bezier_fit(n, u, P)
    err_qr = np.abs(W - W_true).max()
    T = u[:, None] ** np.arange(n + 1)[None, :]
    with np.errstate(all="ignore"):
        W_paper = np.linalg.inv(paper_power_matrix(n)) @ np.linalg.inv(T.T @ T) @ T.T @ P
    err_paper = np.abs(W_paper - W_true).max()
    assert err_qr < 1e-4
    assert err_qr < err_paper


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: c.bezier_fit(6, np.linspace(0, 1, 6), np.zeros((6, 3))), "at least 7 points"),
        (lambda: c.bezier_fit(3, [0, 0, 0.5, 0.5, 1], np.zeros((5, 2))), "do not determine"),
        (lambda: c.bezier_fit(2, [0, 0.5, 1.5], np.zeros((3, 2))), r"in \[0, 1\]"),
        (lambda: c.bezier_fit(2, [0, float("nan"), 1], np.zeros((3, 2))), "finite"),
        (lambda: c.bezier_fit(2, [0, 0.5, 1], [[0, 0], [float("nan"), 0], [1, 1]]), "NaN"),
        (lambda: c.bezier_fit(2, [0, 0.5, 1], np.zeros((4, 2))), "got 4 points"),
        (lambda: c.bezier_fit(-1, [0, 1], np.zeros((2, 2))), "degree"),
        (lambda: c.bezier_evaluate(np.eye(3), float("nan")), "finite"),
        (lambda: c.bezier_evaluate(np.eye(3), 1.2), r"\[0, 1\]"),
        (lambda: c.bezier_evaluate(np.eye(3), 0.5, -1), "order"),
        (lambda: c.bezier_evaluate(np.zeros((66, 1)), 0.5), "exceeds the maximum"),
        (lambda: c.bezier_evaluate([[0.0, 1.0], [float("nan"), 0.0]], 0.5), "weights W"),
        (lambda: c.bezier_evaluate([0.0, float("inf"), 1.0], 0.2, 1), "weights W"),
        (lambda: c.bezier_evaluate_many([0.0, -float("inf")], [0.1, 0.2]), "weights W"),
        (lambda: c.bernstein(3, 1, float("nan")), "parameter u"),
        (lambda: c.bernstein(3, 1, float("inf")), "parameter u"),
        (lambda: c.bernstein(3, 1, 2.0), r"parameter u .*\[0, 1\]"),
        (lambda: c.bernstein(3, 1, -0.1), r"parameter u .*\[0, 1\]"),
        (lambda: c.binomial(2000, 1000), r"C\(2000, 1000\) overflows"),
        (lambda: c.binomial(1030, 515), "overflows"),
        (lambda: c.bernstein(2000, 1000, 0.5), "overflows"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
