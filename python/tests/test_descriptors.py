"""hks and wks against their formulas evaluated with numpy, and bad inputs."""

import numpy as np
import pytest

import tofu_shapes as ts
from conftest import torus, uv_sphere


@pytest.fixture(scope="module")
def basis():
    V, F = torus(20, 10)
    return ts.laplace_beltrami(V, F, 30)


def test_hks_formula(basis):
    evals, evecs, mass = basis
    times = np.array([0.001, 0.01, 0.1])
    area = mass.sum()
    lam = np.where(evals <= 1e-9 * np.abs(evals).max(), 0.0, evals)
    ref = np.stack([(np.exp(-lam * area * t) * evecs ** 2).sum(axis=1) * area for t in times], axis=1)
    got = ts.hks(evals, evecs, mass, times)
    assert got.shape == (len(mass), 3) and got.dtype == np.float64
    np.testing.assert_allclose(got, ref, rtol=1e-12)
    ref_as_is = np.stack([(np.exp(-lam * t) * evecs ** 2).sum(axis=1) for t in times], axis=1)
    np.testing.assert_allclose(ts.hks(evals, evecs, mass, times, unit_area=False), ref_as_is, rtol=1e-12)
    # One number is one time.
    np.testing.assert_array_equal(ts.hks(evals, evecs, mass, 0.01), got[:, 1:2])


def test_hks_is_scale_invariant_on_unit_area():
    V, F = uv_sphere(8, 12)
    # k = 9: whole eigenspaces of the sphere (1 + 3 + 5), whose sums of squares do not depend on
    # the basis chosen inside them.
    a = ts.laplace_beltrami(V, F, 9)
    b = ts.laplace_beltrami(3 * V, F, 9)
    np.testing.assert_allclose(ts.hks(*a, [0.05]), ts.hks(*b, [0.05]), rtol=1e-8)


def test_wks_formula(basis):
    evals, evecs, _ = basis
    e = 16
    nz = evals > 1e-9 * np.abs(evals).max()
    log_l = np.log(evals[nz])
    energies = np.linspace(log_l[0], log_l[-1], e)
    sigma = 7.0 * (log_l[-1] - log_l[0]) / e
    w = np.exp(-(energies[:, None] - log_l[None, :]) ** 2 / (2 * sigma ** 2))
    w /= w.sum(axis=1, keepdims=True)
    ref = (evecs[:, nz] ** 2) @ w.T
    got = ts.wks(evals, evecs, e)
    np.testing.assert_allclose(got, ref, rtol=1e-11)
    assert ts.wks(evals, evecs, e, sigma_factor=3.0).shape == (len(evecs), e)


def test_bad_inputs(basis):
    evals, evecs, mass = basis
    n, k = evecs.shape
    cases = [
        (lambda: ts.hks(evals[:-1], evecs, mass, [0.1]), rf"evecs has {k} columns but evals has {k - 1} values"),
        (lambda: ts.hks(evals, evecs, mass[:-1], [0.1]), rf"mass has {n - 1} values but evecs has {n} rows"),
        (lambda: ts.hks(evals[::-1], evecs, mass, [0.1]), r"evals must be ascending"),
        (lambda: ts.hks(evals, evecs, -mass, [0.1]), r"mass\[0\] = -[0-9.e-]+ is not positive and finite"),
        (lambda: ts.hks(evals, np.where(evecs > 0.5, np.nan, evecs), mass, [0.1]), r"evecs\[\d+, \d+\] is NaN, not a finite number"),
        (lambda: ts.hks(evals, evecs, mass, [0.1, -1.0]), r"hks: time 1 is -1, times must be positive and finite"),
        (lambda: ts.hks(evals, evecs, mass, [np.nan]), r"times\[0\] is NaN, not a finite number"),
        (lambda: ts.hks(evals, evecs, mass, []), r"hks: no times given"),
        (lambda: ts.hks(evals, evecs, mass, [[0.1]]), r"times: expected a number or an array of shape \(T,\)"),
        (lambda: ts.hks(evals, evecs.ravel(), mass, [0.1]), r"evecs: expected a 2-d array"),
        (lambda: ts.hks([], np.zeros((n, 0)), mass, [0.1]), r"the basis is empty"),
        (lambda: ts.wks(evals, evecs, 0), r"wks: n_energies must be >= 1"),
        (lambda: ts.wks(evals, evecs, -3), r"n_energies must be >= 0, got -3"),
        (lambda: ts.wks(evals, evecs, 10, sigma_factor=0.0), r"sigma_factor must be positive and finite"),
        (lambda: ts.wks(np.zeros(k), evecs, 10), r"no nonzero eigenvalue"),
        (lambda: ts.wks(evals.astype(complex), evecs, 10), r"evals: dtype complex128 is not a real number type"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
