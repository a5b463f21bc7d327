"""Straight-beam models built from ujfe's pure functions, for closed-form comparisons."""
from __future__ import annotations

import numpy as np

from ujfe.assembly import assemble, element_dofs
from ujfe.constraints import constraint_transformation, reduce
from ujfe.element import local_frames, local_matrices, to_global
from ujfe.modal import eigen_solve
from ujfe.sections import Section


def straight_beam_modes(section: Section, E: float, nu: float, rho: float, length: float,
                        n_elements: int, fixed: list[tuple[int, int]], beam: str,
                        direction=(1.0, 0.0, 0.0), orientation=(0.0, 1.0, 0.0),
                        n_modes: int | None = None, rotary_inertia: bool = True) -> np.ndarray:
    """ω² [rad²/s²] of a straight beam along ``direction``; ``fixed`` lists (node, dof) held,
    node -1 the last one."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    nodes = np.linspace(0.0, length, n_elements + 1)[:, None] * d
    elements = np.column_stack([np.arange(n_elements), np.arange(1, n_elements + 1)])
    ones = np.ones(n_elements)
    G = E / (2 * (1 + nu))
    k, m = local_matrices(length / n_elements * ones, E * ones, G * ones, rho * ones,
                          section.A * ones, section.Iy * ones, section.Iz * ones,
                          section.J * ones, section.kappa_y * ones, section.kappa_z * ones, beam,
                          rotary_inertia)
    frames = local_frames(nodes[:-1], nodes[1:], np.tile(orientation, (n_elements, 1)))
    dofs = element_dofs(elements)
    n_dofs = 6 * len(nodes)
    K = assemble(to_global(k, frames), dofs, n_dofs)
    M = assemble(to_global(m, frames), dofs, n_dofs)
    held = np.array([6 * (node % len(nodes)) + dof for node, dof in fixed], dtype=int)
    T = constraint_transformation(len(nodes), (), held)
    return eigen_solve(reduce(K, T), reduce(M, T), n_modes)[0]
