"""Generalised symmetric eigen-solution K φ = ω² M φ of the reduced (constrained) system.

Dense LAPACK (``scipy.linalg.eigh``) up to ``DENSE_LIMIT`` coordinates, sparse shift-invert
Lanczos (``scipy.sparse.linalg.eigsh``) above it. The shift is ``SHIFT`` = −1 rad²/s²: just
below the spectrum, so K − σM stays non-singular even with zero-frequency modes and the
eigenvalues nearest σ are the lowest ones.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

DENSE_LIMIT = 1500
SHIFT = -1.0


def eigen_solve(K: sp.spmatrix, M: sp.spmatrix, n_modes: int | None = None,
                method: str = "auto") -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` (all when None) eigenpairs, ascending: ω² [rad²/s²] and
    M-normalised vectors (n, n_modes). ``method``: "auto", "dense" or "sparse"."""
    n = K.shape[0]
    k = n if n_modes is None else min(int(n_modes), n)
    if method == "auto":
        method = "dense" if n <= DENSE_LIMIT or k >= n - 1 else "sparse"
    if method == "dense":
        subset = None if k == n else (0, k - 1)
        w2, vectors = sla.eigh(K.toarray(), M.toarray(), subset_by_index=subset)
    elif method == "sparse":
        w2, vectors = spla.eigsh(K.tocsc(), k, M.tocsc(), sigma=SHIFT, which="LM")
        order = np.argsort(w2)
        w2, vectors = w2[order], vectors[:, order]
        vectors = vectors / np.sqrt(np.einsum("ij,ij->j", vectors, M @ vectors))
    else:
        raise ValueError(f"method: one of auto, dense, sparse, got {method!r}")
    return w2, vectors


def frequencies_hz(omega2: np.ndarray, is_zero: np.ndarray) -> np.ndarray:
    """Natural frequencies [Hz]; zero modes are reported as exactly 0."""
    return np.where(is_zero, 0.0, np.sqrt(np.clip(omega2, 0.0, None)) / (2.0 * np.pi))
