"""Sparse direct factorisation of the reduced (free-DOF) stiffness, reused for every solve.

Two backends, chosen by measurement (docs/fe.md):

- ``"cholmod"``: a supernodal sparse Cholesky (SuiteSparse CHOLMOD with METIS ordering)
  through the ``cholespy`` wheel. K is symmetric positive definite once supported, so this is
  the natural factorisation; it is several times faster than SuperLU on shell matrices.
- ``"superlu"``: scipy's SuperLU with the symmetric-mode minimum-degree ordering on A + Aᵀ and
  no off-diagonal pivoting, always available (the fallback when ``cholespy`` is missing).

``"auto"`` picks CHOLMOD when importable.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError

BACKENDS = ("auto", "cholmod", "superlu")


def cholmod_available() -> bool:
    try:
        import cholespy  # noqa: F401
    except ImportError:
        return False
    return True


@contextlib.contextmanager
def _quiet_c_stdout():
    """Swallow text that C libraries print on file descriptor 1 (CHOLMOD's warnings).

    The condition they report is raised as a SolverError instead; a user should see that,
    not a library's internal file name.
    """
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no usable stdout: nothing to protect
        yield
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


class NotPositiveDefinite(Exception):
    """The backend found the matrix singular or indefinite."""


class Factorization:
    """A factorised symmetric positive definite matrix A (N x N).

    ``solve(rhs)`` takes (N,) or (N, k) and returns A⁻¹ rhs of the same shape.
    """

    def __init__(self, matrix: sp.spmatrix, backend: str = "auto"):
        if backend not in BACKENDS:
            raise ValueError(f"unknown sparse solver backend {backend!r}; use one of {BACKENDS}")
        if backend == "auto":
            backend = "cholmod" if cholmod_available() else "superlu"
        self.backend = backend
        self.size = matrix.shape[0]
        csc = sp.csc_matrix(matrix)
        csc.sort_indices()
        if backend == "cholmod":
            self._factor = self._cholmod(csc)
        else:
            self._factor = self._superlu(csc)

    @staticmethod
    def _cholmod(csc):
        try:
            import cholespy
        except ImportError:
            raise SolverError(
                "the 'cholmod' solver needs the cholespy package (pip install cholespy); "
                "solver='superlu' works without it"
            ) from None

        with _quiet_c_stdout():
            try:
                return cholespy.CholeskySolverD(
                    csc.shape[0],
                    csc.indptr.astype(np.int32),
                    csc.indices.astype(np.int32),
                    np.ascontiguousarray(csc.data, dtype=np.float64),
                    cholespy.MatrixType.CSC,
                )
            except ValueError as error:
                raise NotPositiveDefinite(str(error)) from None

    @staticmethod
    def _superlu(csc):
        try:
            return spla.splu(
                csc,
                permc_spec="MMD_AT_PLUS_A",
                diag_pivot_thresh=0.0,
                options={"SymmetricMode": True},
            )
        except RuntimeError as error:  # "Factor is exactly singular"
            raise NotPositiveDefinite(str(error)) from None

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        rhs = np.ascontiguousarray(rhs, dtype=np.float64)
        if rhs.shape[0] != self.size:
            raise ValueError(f"right-hand side has {rhs.shape[0]} rows, expected {self.size}")
        if rhs.size == 0:
            return rhs.copy()
        if self.backend == "cholmod":
            out = np.empty_like(rhs)
            self._factor.solve(rhs, out)
            return out
        return self._factor.solve(rhs)


def smallest_eigenvalue_estimate(matrix, factor: Factorization, iterations: int = 2, seed: int = 0):
    """Inverse iteration for the least λ of A v = λ diag(A) v: (λ estimate, its vector).

    Scaling by the diagonal makes the estimate blind to units and to stiff-versus-soft
    regions. The Rayleigh quotient never falls below the true least λ, and one iteration
    already amplifies a near-null direction by 1/λ, so a mechanism shows at once.
    """
    diagonal = np.abs(matrix.diagonal())
    rng = np.random.default_rng(seed)
    vector = rng.standard_normal(factor.size)
    for _ in range(iterations):
        vector = factor.solve(diagonal * vector)
        norm = np.sqrt(vector @ (diagonal * vector))
        if not np.isfinite(norm) or norm == 0.0:
            return 0.0, vector
        vector /= norm
    return float(vector @ (matrix @ vector)), vector


def raise_if_singular(matrix, factor: Factorization, labels, relative_tolerance: float = 1e-12):
    """SolverError naming the DOFs of a near-null mode of ``matrix``, if it has one.

    ``labels[i]`` names free DOF i (e.g. 'node 3 DOF w'); ``relative_tolerance`` bounds the
    least diagonally scaled eigenvalue (1 would be a perfectly conditioned matrix).
    """
    if matrix.shape[0] == 0:
        return
    value, vector = smallest_eigenvalue_estimate(matrix, factor)
    if np.isfinite(value) and value > relative_tolerance:
        return
    raise SolverError(_mechanism_message(vector, labels))


def _mechanism_message(vector, labels) -> str:
    vector = np.nan_to_num(np.asarray(vector, dtype=float))
    magnitude = np.abs(vector)
    if magnitude.max() == 0.0:
        return "the stiffness matrix is singular: some DOFs are unrestrained"
    order = np.argsort(-magnitude, kind="stable")
    involved = order[magnitude[order] > 0.1 * magnitude.max()]
    shown = ", ".join(labels[i] for i in involved[:5])
    more = f" and {len(involved) - 5} more" if len(involved) > 5 else ""
    return (
        f"{labels[involved[0]]} is unrestrained (mechanism: a zero-stiffness motion of "
        f"{shown}{more}); fix more DOFs"
    )
