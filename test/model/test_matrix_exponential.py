"""The compiled matrix exponential against scipy's, over every Pade degree it chooses and the
scaling and squaring beyond them; its plain-loop product and solve against numpy's."""

import numpy as np
import pytest
import scipy.linalg

from suspension_regen.model.matrix_exponential import _solve, expm, product

NORMS = [1e-3, 0.1, 0.5, 1.5, 4.0, 40.0, 400.0]
"""1-norms on either side of each degree's bound (3, 5, 7, 9, 13) and far beyond, squared back."""


@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("size", [2, 4, 7])
def test_expm_equals_scipy_across_degrees_and_squarings(norm, size):
    generator = np.random.default_rng(size * 1000 + int(norm * 10))
    matrix = generator.standard_normal((size, size))
    matrix *= norm / np.abs(matrix).sum(axis=0).max()
    expected = scipy.linalg.expm(matrix)
    error = np.linalg.norm(expm(matrix) - expected) / np.linalg.norm(expected)
    assert (
        error < 1e-11
    )  # measured at most 2e-13; a wrong degree or coefficient gives 1e-8 and more


def test_expm_of_a_plant_like_stiff_matrix():
    """A quarter car's state matrix over one millisecond: stiff tyre, soft spring, damped."""
    body, wheel, spring, tyre, damping = 320.0, 45.0, 2.2e4, 2.0e5, 1.2e3
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-spring / body, -damping / body, spring / body, damping / body],
            [0.0, 0.0, 0.0, 1.0],
            [spring / wheel, damping / wheel, -(spring + tyre) / wheel, -damping / wheel],
        ]
    )
    for dt in (1e-4, 1e-3, 1e-2):
        expected = scipy.linalg.expm(a * dt)
        assert np.allclose(expm(a * dt), expected, rtol=1e-12, atol=1e-15)


def test_expm_of_zero_is_the_identity_and_of_a_diagonal_its_exponentials():
    assert np.array_equal(expm(np.zeros((3, 3))), np.eye(3))
    diagonal = np.diag([-3.0, 0.5, 2.0])
    assert np.allclose(expm(diagonal), np.diag(np.exp([-3.0, 0.5, 2.0])), rtol=1e-14)


def test_the_plain_loop_product_and_solve_equal_numpys():
    generator = np.random.default_rng(7)
    a, b = generator.standard_normal((5, 5)), generator.standard_normal((5, 3))
    assert np.allclose(product(a, b), a @ b, rtol=1e-13, atol=1e-14)
    well_posed = a + 5.0 * np.eye(5)
    assert np.allclose(_solve(well_posed, b), np.linalg.solve(well_posed, b), rtol=1e-12)
