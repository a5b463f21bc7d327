"""Vectorised assembly of global sparse matrices from batched element matrices.

Global DOF numbering: node i owns DOFs 6i … 6i+5 in the order ``ux uy uz rx ry rz`` (global
frame). Element DOFs are derived from the connectivity, never typed per component.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ujfe.element import local_matrices, to_global
from ujfe.geometry import Mesh

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")


def element_dofs(elements: np.ndarray) -> np.ndarray:
    """(n_el, 12) global DOF indices of each element (both nodes, 6 each)."""
    return (6 * elements[:, :, None] + np.arange(6)).reshape(len(elements), 12)


def assemble(matrices: np.ndarray, dofs: np.ndarray, n_dofs: int) -> sp.csr_matrix:
    """Sum the (n_el, k, k) element matrices into an n_dofs² CSR matrix (COO → CSR)."""
    k = dofs.shape[1]
    rows = np.repeat(dofs, k, axis=1).ravel()
    cols = np.tile(dofs, (1, k)).ravel()
    return sp.coo_matrix((matrices.ravel(), (rows, cols)), shape=(n_dofs, n_dofs)).tocsr()


def element_matrices(mesh: Mesh, beam: str) -> tuple[np.ndarray, np.ndarray]:
    """Global-frame stiffness and mass of every element, each (n_el, 12, 12)."""
    p = mesh.props
    k_local, m_local = local_matrices(mesh.lengths, p.E, p.G, p.rho, p.A, p.Iy, p.Iz, p.J,
                                      p.kappa_y, p.kappa_z, beam=beam)
    return to_global(k_local, mesh.frames), to_global(m_local, mesh.frames)


def support_springs(mesh: Mesh) -> sp.csr_matrix:
    """Diagonal stiffness of the elastic supports (springs to ground, global axes)."""
    n_dofs = 6 * len(mesh.nodes)
    elastic = [s for s in mesh.supports if s.kind == "elastic"]
    dofs = np.array([6 * s.node + np.arange(6) for s in elastic], dtype=int).ravel()
    values = np.array([s.stiffness for s in elastic], dtype=float).ravel()
    return sp.coo_matrix((values, (dofs, dofs)), shape=(n_dofs, n_dofs)).tocsr()


def global_matrices(mesh: Mesh, beam: str) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Unconstrained global K (with elastic supports) and M, CSR, 6·n_nodes square."""
    k_el, m_el = element_matrices(mesh, beam)
    dofs = element_dofs(mesh.elements)
    n_dofs = 6 * len(mesh.nodes)
    return assemble(k_el, dofs, n_dofs) + support_springs(mesh), assemble(m_el, dofs, n_dofs)
