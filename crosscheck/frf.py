"""Group ``frf``: FRFs, the joint's dynamic stiffness and its Craig–Bampton superelement.

Gates (REFERENCE.md §4 rows):

* modal superposition against the direct sparse solve, every mode kept, same (Rayleigh)
  damping: within ``MODAL_VS_DIRECT`` relative;
* the two shafts coupled through the joint's exact dynamic stiffness D(ω) reproduce the full
  model's FRFs within ``COUPLED_TOLERANCE`` relative;
* the shafts plus the Craig–Bampton superelement reproduce the full model's frequencies below
  200 Hz within 0.1 % with the smallest N of fixed-interface modes that achieves it (reported);
* FRF peak frequencies at the driving shaft's second node (X, Y, Z, 1 % modal damping) match
  the exudyn eigenfrequencies of the modal cross-check (Richardson-extrapolated) within 0.1 %.

Relative FRF errors are norm-wise per DOF pair: max over frequency of |H − H_ref| divided by
max over frequency of |H_ref| — pointwise ratios are meaningless at anti-resonances, where
|H_ref| passes through (nearly) zero.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd
import scipy.sparse.linalg as spla
from matplotlib.figure import Figure
from scipy.signal import find_peaks

import ujfe
from crosscheck.group import GroupOptions, GroupResult
from crosscheck.records import error_row, gate
from ujfe import dynamics
from ujfe.modal import eigen_solve
from ujfe.substructure import DIRECTIONS, node_coordinates, split_joint

GROUP = "frf"
CASES = ("case1", "seed1")
BAND_HZ = 200.0
FREQUENCIES = np.linspace(1.0, BAND_HZ, 400)      # Hz; f = 0 is singular with mechanisms
MODAL_VS_DIRECT = 1e-6
COUPLED_TOLERANCE = 1e-8
CB_TOLERANCE = 1e-3
PEAK_TOLERANCE = 1e-3
PEAK_GRID = np.linspace(0.5, BAND_HZ, 40001)      # Hz, 5 mHz steps, refined by a parabola
MAX_CB_MODES = 200
CHECKS = [
    ("frf.CASE.modal_vs_direct.DD", "modal superposition vs direct solve, node 2 of the driving shaft"),
    ("frf.CASE.dynamic_stiffness.DD", "shafts + D(ω) vs the full model"),
    ("frf.CASE.craig_bampton", "shafts + Craig–Bampton: frequencies < 200 Hz within 0.1 %, N reported"),
    ("frf.case1.peak.D.K", "FRF peak vs exudyn eigenfrequency (modal cross-check), 0.1 %"),
]


def norm_error(H: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Per DOF pair: max_f |H − H_ref| / max_f |H_ref| (see the module docstring)."""
    return np.abs(H - reference).max(axis=0) / np.abs(reference).max(axis=0)


def rayleigh(model: ujfe.Model) -> tuple[float, float]:
    """(a, b) giving 1 % damping at the first elastic mode and at 200 Hz."""
    first = model.modal(model.zero_mode_count + 1).frequencies_hz[-1]
    return dynamics.rayleigh_coefficients(first, BAND_HZ)


def driving_node_coordinates(model: ujfe.Model) -> np.ndarray:
    """Reduced coordinates of ux, uy, uz at the driving shaft's second node."""
    return node_coordinates(model, model.mesh.named["driving_shaft_node2"])[:3]


def modal_vs_direct(case: str, result: GroupResult) -> dict:
    model = ujfe.load_case(case)
    a, b = rayleigh(model)
    modes = model.modal()
    omega = np.sqrt(np.clip(modes.omega2, 0.0, None)) * ~modes.is_zero
    # Rayleigh damping is classical: mode r has ζ_r = a / 2ω_r + b ω_r / 2 (the zero modes'
    # mass-proportional term has no ratio: their term stays −φφ/Ω² with a·iΩ added below)
    zeta = np.divide(a, 2 * omega, out=np.zeros_like(omega), where=omega > 0) + b * omega / 2
    dofs = driving_node_coordinates(model)
    H_modal = _modal_with_rigid_damping(omega, modes.vectors, dofs, zeta, a)
    C = dynamics.rayleigh_damping(model.M_reduced, model.K_reduced, a, b)
    H_direct = dynamics.frf_direct(model.M_reduced, model.K_reduced, C, dofs, dofs, FREQUENCIES)
    errors = norm_error(H_modal, H_direct)
    for i, d in enumerate("xyz"):
        result.checks.append(gate(
            f"{GROUP}.{case}.modal_vs_direct.{d}{d}", GROUP, "receptance, norm-wise relative",
            "direct sparse solve", float(errors[i, i]), 0.0, MODAL_VS_DIRECT, "abs",
            f"all {len(omega)} modes, Rayleigh a = {a:.4g} 1/s, b = {b:.4g} s, 1–200 Hz"))
    return {"model": model, "rayleigh": (a, b), "dofs": dofs, "H": H_direct}


def _modal_with_rigid_damping(omega, vectors, dofs, zeta, a) -> np.ndarray:
    """Modal sum with Rayleigh damping, the zero modes getting their −Ω² + i a Ω term."""
    W = 2 * np.pi * FREQUENCIES[:, None]
    den = omega**2 - W**2 + 2j * zeta * omega * W + 1j * a * W * (omega == 0)
    phi = vectors[dofs]
    return np.einsum("ir,jr,fr->fij", phi, phi, 1.0 / den)


def coupled_through_dynamic_stiffness(case: str, base: dict, result: GroupResult) -> None:
    model, dofs = base["model"], base["dofs"]
    split = split_joint(model)
    M_j, K_j, C_j = split.joint_matrices(base["rayleigh"])
    M_s, K_s, C_s = split.shaft_matrices(base["rayleigh"])
    D = dynamics.dynamic_stiffness(M_j, K_j, C_j, np.arange(12), FREQUENCIES)
    position = {c: k for k, c in enumerate(split.shafts)}
    shaft_dofs = [position[c] for c in dofs]
    H = dynamics.frf_coupled(M_s, K_s, C_s, np.arange(12), D, shaft_dofs, shaft_dofs, FREQUENCIES)
    errors = norm_error(H, base["H"])
    for i, d in enumerate("xyz"):
        result.checks.append(gate(
            f"{GROUP}.{case}.dynamic_stiffness.{d}{d}", GROUP, "receptance, norm-wise relative",
            "full model, direct solve", float(errors[i, i]), 0.0, COUPLED_TOLERANCE, "abs",
            f"shafts ({len(split.shafts)} coordinates) + D(ω) 12×12 of the joint "
            f"({len(split.joint) - 12} interior coordinates)"))


def craig_bampton_modes(case: str, base: dict, result: GroupResult) -> None:
    model = base["model"]
    full = model.modal()
    target = full.frequencies_hz[~full.is_zero]
    target = target[target < BAND_HZ]
    split = split_joint(model)
    M_j, K_j, _ = split.joint_matrices()
    M_s, K_s, _ = split.shaft_matrices()
    worst, n_modes = np.inf, 0
    for n_modes in range(0, MAX_CB_MODES + 1, 5):
        cb = dynamics.craig_bampton(M_j, K_j, np.arange(12), n_modes)
        M, K = dynamics.couple_superelement(M_s, K_s, np.arange(12), cb)
        omega2 = eigen_solve(K, M, model.zero_mode_count + len(target) + 4)[0]
        f = np.sqrt(np.clip(omega2[model.zero_mode_count:], 0, None)) / (2 * np.pi)
        worst = float(np.max(np.abs(f[:len(target)] - target) / target))
        if worst <= CB_TOLERANCE:
            break
    result.checks.append(gate(
        f"{GROUP}.{case}.craig_bampton", GROUP, "max relative frequency error below 200 Hz",
        "full model", worst, 0.0, CB_TOLERANCE, "abs",
        f"N = {n_modes} fixed-interface modes (searched in steps of 5 up to {MAX_CB_MODES}); "
        f"{len(target)} elastic modes below {BAND_HZ:g} Hz"))
    result.native[f"{GROUP}.{case}.craig_bampton_modes"] = float(n_modes)


@lru_cache(maxsize=None)
def exudyn_reference_hz(case: str, n_modes: int) -> np.ndarray:
    """exudyn's Richardson-extrapolated elastic frequencies [Hz] of the modal cross-check."""
    from crosscheck import modal

    levels = [modal.ujfe_modes(case, level, n_modes + modal.SPARE_MODES) for level in modal.LEVELS]
    for level in levels:
        modal.add_exudyn_modes(level)
    tracked = modal.track_modes(levels, n_modes)
    return np.array([modal.extrapolate(row) for row in tracked.exudyn])


def node_at(model: ujfe.Model, point: np.ndarray) -> int:
    """The node of ``model`` at ``point`` [m] (a node of a coarser mesh of the same joint)."""
    distance = np.linalg.norm(model.mesh.nodes - point, axis=1)
    node = int(np.argmin(distance))
    if distance[node] > 1e-9 * np.ptp(model.mesh.nodes):
        raise ValueError(f"no node at {point} in the refined mesh")
    return node


def frf_peaks(model: ujfe.Model, node: int) -> dict[str, np.ndarray]:
    """Resonance peaks [Hz] of the drive-point receptance H_dd at ``node``, d = x, y, z, 1 %
    modal damping: the peaks of its quadrature part −Im H (a drive-point receptance's
    imaginary part is negative at every resonance), located on ``PEAK_GRID`` and refined by a
    parabola in log(−Im H). Quadrature picking, standard in modal testing, because the
    magnitude peaks are pulled off the natural frequency by the other modes' (mostly real)
    background: by up to 1.0e-3 here, against 5.5e-5 for the quadrature peaks (case1, 8×)."""
    modes = model.modal()
    omega = np.sqrt(np.clip(modes.omega2, 0.0, None)) * ~modes.is_zero
    index = [6 * node + DIRECTIONS[d] for d in "xyz"]
    H = dynamics.frf_modal(omega, modes.shapes.reshape(6 * len(model.mesh.nodes), -1),
                           index, index, PEAK_GRID)
    peaks = {}
    step = PEAK_GRID[1] - PEAK_GRID[0]
    for k, d in enumerate("xyz"):
        level = np.log(np.clip(-H[:, k, k].imag, np.finfo(float).tiny, None))
        found = find_peaks(level, prominence=0.05)[0]          # 0.05 neper ≈ 0.4 dB
        found = found[(found > 0) & (found < len(PEAK_GRID) - 1)]
        left, centre, right = level[found - 1], level[found], level[found + 1]
        shift = 0.5 * (left - right) / (left - 2 * centre + right)
        peaks[d] = PEAK_GRID[found] + shift * step
    return peaks


def peak_rows(case: str, result: GroupResult) -> None:
    """Peaks on the finest mesh of the modal cross-check, the one its exudyn values converge
    from (on the study's mesh the 95 and 109 Hz modes are still 1.3e-3 and 2.9e-3 high), at
    the point of the study's mesh's second driving-shaft node, 0.2 m from the clamp."""
    from crosscheck.modal import LEVELS

    study_mesh = ujfe.load_case(case).mesh
    point = study_mesh.nodes[study_mesh.named["driving_shaft_node2"]]
    model = ujfe.load_case(case, refine=LEVELS[-1])
    node = node_at(model, point)
    peaks = frf_peaks(model, node)
    reference = exudyn_reference_hz(case, 20)
    rows = []
    for d, found in peaks.items():
        for k, f in enumerate(found[found < reference.max() * (1 + PEAK_TOLERANCE)], start=1):
            nearest = reference[np.argmin(np.abs(reference - f))]
            check = gate(f"{GROUP}.{case}.peak.{d}.{k}", GROUP, "FRF peak frequency [Hz]",
                         "exudyn eigenfrequency (extrapolated)", f, nearest, PEAK_TOLERANCE,
                         detail=f"|H_{d}{d}| at node 2 of the driving shaft, 1 % modal "
                                f"damping, {LEVELS[-1]}× mesh")
            result.checks.append(check)
            result.native[check.id] = float(f)
            rows.append({"direction": d, "peak": k, "frf_peak_hz": f, "exudyn_hz": nearest,
                         "rel_diff": check.error})
    result.tables[f"frf_{case}_peaks"] = pd.DataFrame(rows)
    result.figures[f"frf_{case}"] = frf_figure(model, node, reference)


def frf_figure(model: ujfe.Model, node: int, reference: np.ndarray) -> Figure:
    """|H_xx|, |H_yy|, |H_zz| at ``node`` (the study's Figures 4.7–4.9)."""
    modes = model.modal()
    omega = np.sqrt(np.clip(modes.omega2, 0.0, None)) * ~modes.is_zero
    freqs = np.linspace(0.5, BAND_HZ, 4000)
    figure = Figure(figsize=(9, 7))
    for k, d in enumerate("xyz"):
        i = 6 * node + DIRECTIONS[d]
        H = dynamics.frf_modal(omega, modes.shapes.reshape(6 * len(model.mesh.nodes), -1),
                               [i], [i], freqs)[:, 0, 0]
        ax = figure.add_subplot(3, 1, k + 1)
        ax.semilogy(freqs, np.abs(H), color="tab:blue", label="ujfe, 1 % modal damping")
        for f in reference[reference <= BAND_HZ]:
            ax.axvline(f, color="tab:orange", lw=0.6, alpha=0.6)
        ax.set_xlim(0.0, BAND_HZ)
        ax.set_ylabel(f"|H_{d}{d}| [m/N]")
        ax.grid(True, which="both", alpha=0.3)
    figure.axes[0].set_title("Drive-point receptance 0.2 m from the clamp (node 2 of the study's "
                             "mesh); orange: exudyn eigenfrequencies")
    figure.axes[-1].set_xlabel("frequency [Hz]")
    figure.axes[0].legend(loc="upper right")
    return figure


def run(options: GroupOptions) -> GroupResult:
    result = GroupResult()
    for case in CASES[:1] if options.quick else CASES:
        base = modal_vs_direct(case, result)
        coupled_through_dynamic_stiffness(case, base, result)
        craig_bampton_modes(case, base, result)
    try:
        peak_rows("case1", result)
    except Exception as failure:                      # exudyn failing: reported, not passed
        result.checks.append(error_row(f"{GROUP}.case1.peaks", GROUP, "FRF peak frequency [Hz]",
                                       "exudyn", f"{type(failure).__name__}: {failure}",
                                       PEAK_TOLERANCE))
    return result
