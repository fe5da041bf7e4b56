"""The matrix exponential, compiled, for the plant's steps that change phase inside them.

Scaling and squaring with Pade approximants of degree 3 to 13 (Higham, "The scaling and squaring
method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26, 2005): the degree is
the lowest whose backward error bound holds for the matrix's 1-norm, and a matrix too large for
degree 13 is halved until it fits, then squared back. Agrees with ``scipy.linalg.expm`` to a few
units of rounding (its products and solve are plain loops, which numba compiles in a fraction of
the time its BLAS and LAPACK bindings take); a plant step calls it from compiled code, where
scipy cannot be called.
"""

from __future__ import annotations

import math

import numpy as np

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel

_THETA = (1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1, 2.097847961257068)
_LOW_DEGREE_COEFFICIENTS = (
    (120.0, 60.0, 12.0, 1.0),
    (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0),
    (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0),
    (
        17643225600.0,
        8821612800.0,
        2075673600.0,
        302702400.0,
        30270240.0,
        2162160.0,
        110880.0,
        3960.0,
        90.0,
        1.0,
    ),
)
_LOW_DEGREES = np.zeros((4, 10))
for _row, _coefficients in enumerate(_LOW_DEGREE_COEFFICIENTS):
    _LOW_DEGREES[_row, : len(_coefficients)] = _coefficients
_THETA_13 = 5.371920351148152
_B13 = (
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
)


@kernel
def _one_norm(matrix: FloatArray) -> float:
    norm = 0.0
    for column in range(matrix.shape[1]):
        total = 0.0
        for row in range(matrix.shape[0]):
            total += abs(matrix[row, column])
        norm = max(norm, total)
    return norm


@kernel
def product(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a b`` by plain loops (numba's ``@`` goes through BLAS and is slow to compile)."""
    rows, inner, columns = a.shape[0], a.shape[1], b.shape[1]
    out = np.zeros((rows, columns))
    for row in range(rows):
        for k in range(inner):
            left = a[row, k]
            for column in range(columns):
                out[row, column] += left * b[k, column]
    return out


@kernel
def _solve(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a^-1 b`` by Gaussian elimination with partial pivoting (small matrices; numba's
    ``np.linalg.solve`` takes many seconds to compile)."""
    n, columns = a.shape[0], b.shape[1]
    lu = a.copy()
    x = b.copy()
    for k in range(n):
        pivot = k
        for row in range(k + 1, n):
            if abs(lu[row, k]) > abs(lu[pivot, k]):
                pivot = row
        if pivot != k:
            for column in range(n):
                lu[k, column], lu[pivot, column] = lu[pivot, column], lu[k, column]
            for column in range(columns):
                x[k, column], x[pivot, column] = x[pivot, column], x[k, column]
        for row in range(k + 1, n):
            factor = lu[row, k] / lu[k, k]
            for column in range(k + 1, n):
                lu[row, column] -= factor * lu[k, column]
            for column in range(columns):
                x[row, column] -= factor * x[k, column]
    for k in range(n - 1, -1, -1):
        for column in range(columns):
            total = x[k, column]
            for inner in range(k + 1, n):
                total -= lu[k, inner] * x[inner, column]
            x[k, column] = total / lu[k, k]
    return x


@kernel
def _pade_solve(u: FloatArray, v: FloatArray) -> FloatArray:
    """``(V - U)^-1 (V + U)``, the Pade approximant from its odd and even parts."""
    return _solve(v - u, v + u)


@kernel
def _low_degree(matrix: FloatArray, degree: int) -> FloatArray:
    n = matrix.shape[0]
    square = product(matrix, matrix)
    power = np.eye(n)
    odd = np.zeros((n, n))
    even = np.zeros((n, n))
    for index in range(degree + 2):
        even_coefficient = _LOW_DEGREES[degree, 2 * index]
        odd_coefficient = _LOW_DEGREES[degree, 2 * index + 1]
        for row in range(n):
            for column in range(n):
                even[row, column] += even_coefficient * power[row, column]
                odd[row, column] += odd_coefficient * power[row, column]
        power = product(power, square)
    return _pade_solve(product(matrix, odd), even)


@kernel
def expm(matrix: FloatArray) -> FloatArray:
    """``exp(matrix)`` of a square float64 matrix."""
    norm = _one_norm(matrix)
    for degree in range(4):
        if norm <= _THETA[degree]:
            return _low_degree(np.ascontiguousarray(matrix), degree)
    squarings = max(0, math.ceil(math.log2(norm / _THETA_13))) if norm > 0.0 else 0
    n = matrix.shape[0]
    scale = 2.0**squarings
    a = np.empty((n, n))
    for row in range(n):
        for column in range(n):
            a[row, column] = matrix[row, column] / scale
    b = _B13
    a2 = product(a, a)
    a4 = product(a2, a2)
    a6 = product(a2, a4)
    u_high = np.empty((n, n))
    u_low = np.empty((n, n))
    v_high = np.empty((n, n))
    v_low = np.empty((n, n))
    for row in range(n):
        for column in range(n):
            one = 1.0 if row == column else 0.0
            x2, x4, x6 = a2[row, column], a4[row, column], a6[row, column]
            u_high[row, column] = b[13] * x6 + b[11] * x4 + b[9] * x2
            u_low[row, column] = b[7] * x6 + b[5] * x4 + b[3] * x2 + b[1] * one
            v_high[row, column] = b[12] * x6 + b[10] * x4 + b[8] * x2
            v_low[row, column] = b[6] * x6 + b[4] * x4 + b[2] * x2 + b[0] * one
    u = product(a, product(a6, u_high) + u_low)
    v = product(a6, v_high) + v_low
    result = _pade_solve(u, v)
    for _ in range(squarings):
        result = product(result, result)
    return result
