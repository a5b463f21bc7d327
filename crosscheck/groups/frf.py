"""Group ``frf``: FRFs, the joint's dynamic stiffness and its Craig–Bampton superelement.

Gates (REFERENCE.md §4 rows):

* modal superposition (ujfe's ``frf_modal``, ζ_r of the Rayleigh damping; the zero modes'
  a-term added here) against the direct sparse solve, every mode kept, same (Rayleigh)
  damping: within ``MODAL_VS_DIRECT`` relative;
* the two shafts coupled through the joint's exact dynamic stiffness D(ω) (in extended
  precision) reproduce the full model's FRFs within ``COUPLED_SAFETY`` times that full
  model's own rounding error, measured per row;
* damped modes with Rayleigh damping from exudyn's linearised system against
  ``state_space_modes``, the Rayleigh formula and the fit's target ζ, and ζ from exudyn
  free-decay integrations (``damped_mode_rows``, ``decay_rows``);
* the shafts plus the Craig–Bampton superelement reproduce the full model's frequencies below
  200 Hz within 0.1 % with the smallest N of fixed-interface modes that achieves it (the true
  minimum: bisection over every N, confirmed at N and N − 1; reported);
* FRF peak frequencies at the driving shaft's second node (X, Y, Z, 1 % modal damping) match
  the exudyn eigenfrequencies of the modal cross-check (Richardson-extrapolated) within 0.1 %,
  peaks and modes paired one to one, and every mode with a significant drive-point
  participation shows up as a peak (``peak_rows``).

The FRF sweeps (``frequency_grid``) are 400 equally spaced points over 1–200 Hz plus every
natural frequency of the model below 200 Hz: at 1 % damping a resonance is 0.08 Hz wide at
4.14 Hz, far narrower than the 0.5 Hz spacing, and the FRF errors peak there.

Relative FRF errors are norm-wise per DOF pair: max over frequency of |H − H_ref| divided by
max over frequency of |H_ref| — pointwise ratios are meaningless at anti-resonances, where
|H_ref| passes through (nearly) zero.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment, minimize_scalar
from scipy.signal import find_peaks

import ujfe
from crosscheck.compare.flexible import LEVELS, SPARE_MODES, solved_levels, track_modes
from crosscheck.compare.modes import DEGENERATE_GAP, degenerate_groups, extrapolate
from crosscheck.core.group import GroupOptions, GroupResult, with_units
from crosscheck.core.records import error_row, gate
from crosscheck.core.registry import Group
from ujfe.analysis import condensation, damping, frf, statespace
from ujfe.analysis.frf import DIRECTIONS
from ujfe.analysis.modal import eigen_solve
from ujfe.analysis.substructure import node_coordinates, split_joint

NAME = "frf"
CASES = ("case1", "seed1")
BAND_HZ = 200.0
UNIFORM_HZ = np.linspace(1.0, BAND_HZ, 400)      # Hz; f = 0 is singular with mechanisms
MODAL_VS_DIRECT = 1e-6
# the coupled FRF against the double full model: that reference is itself off the system it
# stands for by the rounding of its assembled matrices (``floor``, measured per row); the
# coupled path's own error, against the parts summed in extended precision, was ≤ 0.5 of it
# (seed1 yy 4.2e-11 of 8.7e-11; case1 3.2e-10 of 8.4e-9)
COUPLED_SAFETY = 4.0
CB_TOLERANCE = 1e-3
PEAK_TOLERANCE = 1e-3
PEAK_GRID = np.linspace(0.5, BAND_HZ, 40001)      # Hz, 5 mHz steps, refined by a parabola
PARTICIPATION_FRACTION = 1e-3  # drive-point |φ|², relative to the band's largest (any of x, y, z)
DAMPED_CONFIGS = (("case1", "case1", {}),                      # (row label, case, changes)
                  ("case1_alpha20", "case1", {"alpha_deg": 20.0}))
DAMPED_MODES = 8               # elastic modes of the damped comparison (case1: 4.1–109 Hz)
DAMPED_ZETA = 0.02             # Rayleigh ζ at the first and the last of them
DAMPED_MESH_TOLERANCE = 1e-3   # extrapolated exudyn vs ujfe: the modal group's mesh tolerance
DAMPED_UJFE_LEVEL = 2          # ujfe's mesh there (h⁴ in bending: ~1e-4 off at 95 Hz)
PEAK_MODES = (0, 2, 4, 6)      # first member of each of the four pairs: 4.1, 29, 38, 95 Hz
PEAK_WINDOW = 1.5              # search ±1.5 half-power bandwidths about the damped frequency
DECAY_LEVEL = 2                # mesh of the free-decay integrations (exudyn, 448 coordinates)
DECAY_MODES = (0, 2, 6)        # elastic modes 1, 3, 7: ζ set by a, by both, by b
DECAY_STEPS_PER_PERIOD = 100
DECAY_PERIODS = 6
DECAY_AMPLITUDE = 1e-4         # m or rad, largest coordinate of the initial shape
ROUNDOFF_SAFETY = 10.0         # factor on an ε·condition round-off estimate
CHECKS = [
    ("frf.CASE.modal_vs_direct.DD", "modal superposition vs direct solve, node 2 of the driving shaft"),
    ("frf.CASE.dynamic_stiffness.DD", "shafts + D(ω) vs the full model"),
    ("frf.CASE.craig_bampton", "shafts + Craig–Bampton: frequencies < 200 Hz within 0.1 %, N reported"),
    ("frf.case1.peak.D.K", "FRF peak vs exudyn eigenfrequency (modal cross-check), 0.1 %, "
                           "peaks and modes paired one to one"),
    ("frf.CONFIG.damped.modeNN.hz|zeta", "damped frequency and ζ, Rayleigh 2 %: exudyn's "
                                         "linearised system (extrapolated) vs state_space_modes"),
    ("frf.CONFIG.damped.modeNN.model", "exudyn's ζ vs a/2ω + bω/2 at its own ω, same mesh"),
    ("frf.CONFIG.damped.modeNN.target", "exudyn's ζ at the two fitted modes vs the Rayleigh "
                                        "fit's target 2 %"),
    ("frf.CONFIG.damped_peak.D.modeNN.hz|height", "drive-point receptance peaks with Rayleigh "
                                                 "damping: exudyn (extrapolated) vs ujfe"),
    ("frf.CONFIG.decay.modeNN.model|ujfe", "ζ from an exudyn free-decay integration vs the "
                                           "Rayleigh formula and vs ujfe"),
    ("frf.case1.peak.D.count", "every significantly participating exudyn mode (group) below "
                               "200 Hz shows up as a peak"),
]


def norm_error(H: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Per DOF pair: max_f |H − H_ref| / max_f |H_ref| (see the module docstring)."""
    return np.abs(H - reference).max(axis=0) / np.abs(reference).max(axis=0)


def rayleigh(model: ujfe.Model) -> tuple[float, float]:
    """(a, b) giving 1 % damping at the first elastic mode and at 200 Hz."""
    first = model.modal(model.zero_mode_count + 1).frequencies_hz[-1]
    return damping.rayleigh_coefficients(first, BAND_HZ)


def driving_node_coordinates(model: ujfe.Model) -> np.ndarray:
    """Reduced coordinates of ux, uy, uz at the driving shaft's second node."""
    return node_coordinates(model, model.mesh.named["driving_shaft_node2"])[:3]


def frequency_grid(modes) -> np.ndarray:
    """``UNIFORM_HZ`` merged with every (non-zero) natural frequency below ``BAND_HZ`` [Hz] of
    ``modes`` (a model's ``ModalResult``, every mode), sorted and unique."""
    f = modes.frequencies_hz
    return np.unique(np.concatenate([UNIFORM_HZ, f[(f > 0.0) & (f < BAND_HZ)]]))


def modal_vs_direct(case: str, result: GroupResult) -> dict:
    model = ujfe.load_case(case)
    a, b = rayleigh(model)
    modes = model.modal()
    omega = modes.omega
    freqs = frequency_grid(modes)
    # Rayleigh damping is classical: mode r has ζ_r = a / 2ω_r + b ω_r / 2 (the zero modes'
    # mass-proportional term has no ratio: their term stays −φφ/Ω² with a·iΩ added below)
    zeta = np.divide(a, 2 * omega, out=np.zeros_like(omega), where=omega > 0) + b * omega / 2
    dofs = driving_node_coordinates(model)
    H_modal = modal_with_rigid_damping(omega, modes.vectors, dofs, zeta, a, freqs)
    C = damping.rayleigh_damping(model.M_reduced, model.K_reduced, a, b)
    H_direct = frf.frf_direct(model.M_reduced, model.K_reduced, C, dofs, dofs, freqs)
    errors = norm_error(H_modal, H_direct)
    n_res = len(freqs) - len(UNIFORM_HZ)
    result.checks += drive_point_rows(
        f"{case}.modal_vs_direct", "direct sparse solve", errors, MODAL_VS_DIRECT,
        lambda i: f"tolerance: round-off of the modal path (eigenvector accuracy of the "
                  f"ill-conditioned case1 matrices: measured 2e-7 – 6e-7, docs/dynamics.md "
                  f"Accuracy); all {len(omega)} modes, Rayleigh a = {a:.4g} 1/s, b = {b:.4g} s, "
                  f"{len(UNIFORM_HZ)} points over 1–200 Hz + the {n_res} natural frequencies "
                  f"below 200 Hz")
    return {"model": model, "modes": modes, "rayleigh": (a, b), "dofs": dofs, "H": H_direct,
            "freqs": freqs}


def drive_point_rows(name: str, reference: str, errors: np.ndarray, tolerance,
                     detail) -> list:
    """One gate per drive-point receptance H_xx, H_yy, H_zz: the diagonal of ``errors``
    (norm-wise relative), ``tolerance`` one for all or one per row, ``detail(i)`` the row's
    detail."""
    tolerance = np.broadcast_to(np.asarray(tolerance, float), (3,))
    return [gate(f"{NAME}.{name}.{d}{d}", NAME, "receptance, norm-wise relative", reference,
                 float(errors[i, i]), 0.0, float(tolerance[i]), "abs", detail(i))
            for i, d in enumerate("xyz")]


def modal_with_rigid_damping(omega, vectors, dofs, zeta, a, freqs) -> np.ndarray:
    """Modal sum with Rayleigh damping: the elastic modes by ujfe's ``frf_modal`` (ζ_r given),
    the zero modes here with their −Ω² + i a Ω term (``frf_modal`` leaves them undamped)."""
    elastic = omega > 0
    H = frf.frf_modal(omega[elastic], vectors[:, elastic], dofs, dofs, freqs, zeta[elastic])
    W = 2 * np.pi * freqs[:, None]
    phi = vectors[dofs][:, ~elastic]
    return H + np.einsum("ir,jr,fr->fij", phi, phi, 1.0 / (-W**2 + 1j * a * W))


def coupled_through_dynamic_stiffness(case: str, base: dict, result: GroupResult) -> None:
    """Shafts + the joint's D(ω), in extended precision (``extended=True``), against the full
    model's direct solve. The detail also gives the error against the full model with its
    parts summed in extended precision (the system the coupling solves, unrounded) and how far
    the double-precision full model itself is from that: at case1's 4.14 Hz resonance the
    rounding of its assembled interface entries alone moves its FRF by ~8e-9 of the gate's
    1e-8, the floor of this comparison (docs/dynamics.md, "Accuracy"); the gate is
    ``COUPLED_SAFETY`` times that floor, row by row."""
    model, dofs, freqs = base["model"], base["dofs"], base["freqs"]
    a, b = base["rayleigh"]
    split = split_joint(model)
    M_j, K_j, C_j = split.joint_matrices((a, b))
    M_s, K_s, C_s = split.shaft_matrices((a, b))
    D = condensation.dynamic_stiffness(M_j, K_j, C_j, np.arange(12), freqs, extended=True)
    position = {c: k for k, c in enumerate(split.shafts)}
    shaft_dofs = [position[c] for c in dofs]
    H = condensation.frf_coupled(M_s, K_s, C_s, np.arange(12), D, shaft_dofs, shaft_dofs, freqs)
    errors = norm_error(H, base["H"])
    # the full model with its two parts summed without rounding (Rayleigh C part by part)
    ld = np.longdouble
    M_x, K_x, C_x = (P_j.astype(ld) + P_s.astype(ld) for P_j, P_s in (
        (split.M_joint, split.M_shafts), (split.K_joint, split.K_shafts),
        (damping.rayleigh_damping(split.M_joint, split.K_joint, a, b),
         damping.rayleigh_damping(split.M_shafts, split.K_shafts, a, b))))
    H_exact = frf.frf_direct(M_x, K_x, C_x, dofs, dofs, freqs)
    against_exact = norm_error(H, H_exact)
    floor = norm_error(base["H"], H_exact)
    tolerance = COUPLED_SAFETY * np.diag(floor)
    result.checks += drive_point_rows(
        f"{case}.dynamic_stiffness", "full model, direct solve", errors, tolerance,
        lambda i: f"tolerance: round-off, {COUPLED_SAFETY:g} × the double full model's own "
                  f"rounding error ({floor[i, i]:.1e}: its FRF against its parts summed in "
                  f"extended precision, i.e. the first-order effect of its assembled matrices' "
                  f"rounding through this receptance's conditioning); shafts "
                  f"({len(split.shafts)} coordinates) + D(ω) 12×12 of the joint "
                  f"({len(split.joint) - 12} interior coordinates), D in extended precision; "
                  f"{against_exact[i, i]:.1e} against the parts summed in extended precision")


def craig_bampton_modes(case: str, base: dict, result: GroupResult) -> None:
    """The smallest N of fixed-interface modes with every elastic frequency below 200 Hz
    within ``CB_TOLERANCE``. Found by bisection over N on truncations of the superelement with
    every interior mode (the first N of its modes are the N-mode superelement): the coupled
    model is a Rayleigh–Ritz projection of the full one onto subspaces nested in N, so each of
    its frequencies only falls towards the full model's as N grows and the error is monotone
    in N. The answer is then confirmed with ``condensation.craig_bampton`` itself at N and N − 1
    (and N moved, one at a time, should they disagree), so the reported N is the true minimum
    and both reported errors are those of the function's own superelements."""
    model, full = base["model"], base["modes"]
    target = full.frequencies_hz[~full.is_zero]
    target = target[target < BAND_HZ]
    split = split_joint(model)
    M_j, K_j, _ = split.joint_matrices()
    M_s, K_s, _ = split.shaft_matrices()
    n_interior = len(split.joint) - 12

    def error(cb: condensation.CraigBampton) -> float:
        M, K = condensation.couple_superelement(M_s, K_s, np.arange(12), cb)
        omega2 = eigen_solve(K, M, model.zero_mode_count + len(target) + 4)[0]
        f = np.sqrt(np.clip(omega2[model.zero_mode_count:], 0, None)) / (2 * np.pi)
        return float(np.max(np.abs(f[:len(target)] - target) / target))

    def own(n: int) -> float:
        return error(condensation.craig_bampton(M_j, K_j, np.arange(12), n)) if n >= 0 else np.inf

    every = condensation.craig_bampton(M_j, K_j, np.arange(12), n_interior)

    def truncated(n: int) -> float:
        m = 12 + n
        return error(replace(every, M=every.M[:m, :m], K=every.K[:m, :m], T=every.T[:, :m],
                             fixed_interface_hz=every.fixed_interface_hz[:n]))

    failing, passing = -1, n_interior          # N = −1 stands for "fails"
    if truncated(n_interior) <= CB_TOLERANCE:
        while passing - failing > 1:
            middle = (failing + passing) // 2
            if truncated(middle) <= CB_TOLERANCE:
                passing = middle
            else:
                failing = middle
    n_modes = passing
    worst, previous = own(n_modes), own(n_modes - 1)
    while worst > CB_TOLERANCE and n_modes < n_interior:
        n_modes, previous, worst = n_modes + 1, worst, own(n_modes + 1)
    while previous <= CB_TOLERANCE:
        n_modes, worst, previous = n_modes - 1, previous, own(n_modes - 2)
    below = f"; N − 1 = {n_modes - 1}: {previous:.2e}" if n_modes else ""
    result.checks.append(gate(
        f"{NAME}.{case}.craig_bampton", NAME, "max relative frequency error below 200 Hz",
        "full model", worst, 0.0, CB_TOLERANCE, "abs",
        f"tolerance: the 0.1 % truncation target of the superelement (a modelling choice, "
        f"not an error estimate); N = {n_modes} fixed-interface modes, the smallest that "
        f"passes (bisection over N, "
        f"confirmed at N and N − 1){below}; {len(target)} elastic modes below {BAND_HZ:g} Hz"))
    result.native[f"{NAME}.{case}.craig_bampton_modes"] = float(n_modes)


def exudyn_reference_hz(case: str, n_modes: int) -> np.ndarray:
    """exudyn's Richardson-extrapolated elastic frequencies [Hz] of the modal cross-check."""
    levels = solved_levels(case, LEVELS, n_modes + SPARE_MODES)
    tracked = track_modes(list(levels), n_modes)
    return np.array([extrapolate(row) for row in tracked.exudyn])


def node_at(model: ujfe.Model, point: np.ndarray) -> int:
    """The node of ``model`` at ``point`` [m] (a node of a coarser mesh of the same joint)."""
    distance = np.linalg.norm(model.mesh.nodes - point, axis=1)
    node = int(np.argmin(distance))
    if distance[node] > 1e-9 * np.ptp(model.mesh.nodes):
        raise ValueError(f"no node at {point} in the refined mesh")
    return node


def frf_peaks(model: ujfe.Model, node: int, modes=None) -> dict[str, np.ndarray]:
    """Resonance peaks [Hz] of the drive-point receptance H_dd at ``node``, d = x, y, z, 1 %
    modal damping: the peaks of its quadrature part −Im H (a drive-point receptance's
    imaginary part is negative at every resonance), located on ``PEAK_GRID`` and refined by a
    parabola in log(−Im H). Quadrature picking, standard in modal testing, because the
    magnitude peaks are pulled off the natural frequency by the other modes' (mostly real)
    background: by up to 1.0e-3 here, against 5.5e-5 for the quadrature peaks (case1, 8×).
    ``modes``: ``model.modal()`` (every mode), solved here when None."""
    modes = model.modal() if modes is None else modes
    omega = modes.omega
    index = [6 * node + DIRECTIONS[d] for d in "xyz"]
    H = frf.frf_modal(omega, modes.shapes.reshape(6 * len(model.mesh.nodes), -1),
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


def mode_groups(reference_hz: np.ndarray, shapes: np.ndarray) -> list[dict]:
    """The exudyn modes as groups of (near-)degenerate modes, each group one expected peak.

    ``reference_hz`` the exudyn frequencies, ``shapes`` (3, m) the drive-point translations
    x, y, z of the matching (finest-level) ujfe modes, M-normalised. A group is consecutive
    modes within ``DEGENERATE_GAP`` (1e-3, relative) of each other — in practice the
    shafts' Y/Z bending pairs (4.14494/4.14492 Hz, …), a thousand times closer than the 2 %
    half-power bandwidth at 1 % damping, so they resonate as one peak. Within a degenerate
    pair the solver may return any rotation of the two shapes, mixing Y and Z: each mode then
    participates in both directions, yet the pair gives one peak in Y and one in Z. So the
    participation of a group in direction d is Σ_group |φ_d|² — invariant under rotations
    within the group's eigenspace — and each group is matched to at most one peak per
    direction. Returns per group: ``members`` (indices), ``hz`` (the members' frequencies)
    and ``participation`` (3,) = Σ |φ_d|²."""
    return [{"members": g, "hz": reference_hz[g], "participation": (shapes[:, g] ** 2).sum(axis=1)}
            for g in degenerate_groups(reference_hz, DEGENERATE_GAP)]


def match_peaks(found: np.ndarray, groups: list[dict]) -> dict[int, int]:
    """One-to-one pairing of peaks with mode groups (``linear_sum_assignment`` on the
    relative distance |Δf| / f to the group's nearest member): peak index → group index.
    With more peaks than groups the surplus peaks stay unpaired."""
    if not len(found) or not groups:
        return {}
    cost = np.array([[np.min(np.abs(f - g["hz"]) / g["hz"]) for g in groups] for f in found])
    rows, cols = linear_sum_assignment(cost)
    return dict(zip(rows.tolist(), cols.tolist()))


def peak_rows(case: str, result: GroupResult) -> None:
    """Peaks on the finest mesh of the modal cross-check, the one its exudyn values converge
    from (on the study's mesh the 95 and 109 Hz modes are still 1.3e-3 and 2.9e-3 high), at
    the point of the study's mesh's second driving-shaft node, 0.2 m from the clamp.

    Per direction d the peaks below 200 Hz are paired one to one with the exudyn mode groups
    below 200 Hz (``mode_groups``, ``match_peaks``): each paired peak is a row gated at 0.1 %
    against its group's nearest exudyn frequency; a peak left unpaired (more peaks than
    groups) is a failing row. The count row ``peak.d.count`` (absolute, tolerance 0) asks that
    every group whose drive-point participation Σ|φ_d|² exceeds ``PARTICIPATION_FRACTION``
    (1e-3) of the largest below 200 Hz — over every group and all three directions, so that a
    direction no mode of the band moves (X here) expects no peak — has a peak paired with it
    within 0.1 %. The fraction is a heuristic (what a quadrature peak needs is |φ|²/ω²
    against its neighbours'); in case1 the group participations fall into ≥ 4.5e-3 of the
    largest (the 4.14 Hz pair, in Y and in Z) and ≤ 1e-25 (X, every group), so any fraction
    in between gives the same set. The exudyn modes are those of the modal cross-check,
    tracked to the finest level's ujfe modes, whose shapes give φ."""
    study_mesh = ujfe.load_case(case).mesh
    point = study_mesh.nodes[study_mesh.named["driving_shaft_node2"]]
    model = ujfe.load_case(case, refine=LEVELS[-1])
    node = node_at(model, point)
    modes = model.modal()
    peaks = frf_peaks(model, node, modes)
    n_reference = 20
    reference = exudyn_reference_hz(case, n_reference)
    if reference.max() < BAND_HZ:
        raise ValueError(f"the {n_reference} exudyn modes end at {reference.max():.4g} Hz, "
                         f"below {BAND_HZ:g} Hz: not every mode of the band is tracked")
    shapes = modes.shapes[node, :3][:, ~modes.is_zero][:, :n_reference]
    groups = [g for g in mode_groups(reference, shapes) if g["hz"].min() < BAND_HZ]
    detail = (f"tolerance: mesh convergence (exudyn's h², extrapolated 2x/4x/8x, the modal "
              f"cross-check's 0.1 %); H_dd at node 2 of the driving shaft, 1 % modal damping, "
              f"{LEVELS[-1]}× mesh; "
              "peaks paired one to one with the exudyn mode groups below 200 Hz")
    largest = max((float(g["participation"].max()) for g in groups), default=0.0)
    rows = []
    for d, found in peaks.items():
        i = DIRECTIONS[d]
        found = found[found < BAND_HZ]
        pairing = match_peaks(found, groups)
        for k, f in enumerate(found, start=1):
            row_id = f"{NAME}.{case}.peak.{d}.{k}"
            if k - 1 not in pairing:
                result.checks.append(gate(
                    row_id, NAME, "FRF peak frequency [Hz]",
                    "exudyn eigenfrequency (extrapolated)", f, np.nan, PEAK_TOLERANCE,
                    detail=f"{detail}: a peak no exudyn mode group is left for", error=np.inf))
                rows.append({"direction": d, "peak": k, "frf_peak_hz": f, "exudyn_hz": np.nan,
                             "group_modes": "", "rel_diff": np.inf})
                continue
            group = groups[pairing[k - 1]]
            nearest = group["hz"][np.argmin(np.abs(group["hz"] - f))]
            modes_text = "+".join(str(m + 1) for m in group["members"])
            check = gate(row_id, NAME, "FRF peak frequency [Hz]",
                         "exudyn eigenfrequency (extrapolated)", f, nearest, PEAK_TOLERANCE,
                         detail=f"{detail}: elastic mode(s) {modes_text}")
            result.checks.append(check)
            result.native[check.id] = float(f)
            rows.append({"direction": d, "peak": k, "frf_peak_hz": f, "exudyn_hz": nearest,
                         "group_modes": modes_text, "rel_diff": check.error})
        share = np.array([g["participation"][i] for g in groups])
        significant = np.flatnonzero(share > PARTICIPATION_FRACTION * largest) \
            if largest > 0 else np.zeros(0, int)
        # a group is shown by the peak paired with it, if that peak is within the tolerance
        shown = {g for p, g in pairing.items()
                 if np.min(np.abs(found[p] - groups[g]["hz"]) / groups[g]["hz"]) <= PEAK_TOLERANCE}
        missing = [g for g in significant if g not in shown]
        names = ", ".join(f"{groups[g]['hz'].mean():.5g}" for g in missing)
        result.checks.append(gate(
            f"{NAME}.{case}.peak.{d}.count", NAME,
            "significant exudyn mode groups below 200 Hz shown as a peak",
            "exudyn modes with drive-point participation", len(significant) - len(missing),
            len(significant), 0.0, "abs",
            f"tolerance: exact count; Σ|φ_{d}|² of a group above {PARTICIPATION_FRACTION:g} "
            f"of the largest (x, y, z); "
            f"{len(found)} peaks, {len(groups)} mode groups below {BAND_HZ:g} Hz"
            + (f"; missing: {names} Hz" if missing else "")))
    result.tables[f"frf_{case}_peaks"] = with_units(pd.DataFrame(rows),
                                                   rel_diff="frf peak / exudyn − 1 [-]")
    table = frf.drive_point_frf(model, node, list("xyz"), np.linspace(0.5, BAND_HZ, 4000))
    result.figures[f"frf_{case}"] = frf.frf_figure(
        table, "Drive-point receptance 0.2 m from the clamp (node 2 of the study's mesh), "
               "1 % modal damping", reference[reference <= BAND_HZ], "exudyn eigenfrequencies")


def damped_rayleigh(model: ujfe.Model) -> tuple[float, float]:
    """(a, b) giving ``DAMPED_ZETA`` at the first and the last of the ``DAMPED_MODES`` lowest
    elastic modes (between them ζ dips to ~0.9 %)."""
    f = model.modal(model.zero_mode_count + DAMPED_MODES).frequencies_hz[model.zero_mode_count:]
    return damping.rayleigh_coefficients(f[0], f[-1], DAMPED_ZETA)


def resonance_peak(receptance, hz: float, zeta: float) -> tuple[float, float]:
    """(frequency [Hz], |H|) of the maximum of |receptance(f)| within ±``PEAK_WINDOW`` half-
    power bandwidths (2ζf) of the damped natural frequency ``hz`` (bounded Brent search)."""
    half = PEAK_WINDOW * zeta * hz
    found = minimize_scalar(lambda f: -abs(receptance(f)), bounds=(hz - half, hz + half),
                            method="bounded", options={"xatol": 1e-10 * hz})
    return float(found.x), float(-found.fun)


def exudyn_damped_levels(case: str, changes: dict, a: float, b: float,
                         floor: float) -> list[dict]:
    """exudyn's damped elastic modes of ``case`` on each of ``LEVELS``: its linearised M, K on
    the constraint null space, C = a M + b K formed from them, the ``DAMPED_MODES`` lowest
    pairs (Im λ > 0, |λ| > ``floor`` [rad/s]) with their eigenvalue condition numbers
    (``changes``: parameter overrides as ujfe.load_case, e.g. ``alpha_deg``); and
    the drive-point receptance peaks (``PEAK_MODES``, y and z, at the study mesh's node 2 of
    the driving shaft) of the same damped system, solved with the constraints as Lagrange
    multipliers (``exudyn_dynamics.receptance``)."""
    from crosscheck.engines import exudyn_beams, exudyn_dynamics

    study = ujfe.load_case(case, **changes).mesh
    point = study.nodes[study.named["driving_shaft_node2"]]
    levels = []
    for level in LEVELS:
        model = ujfe.load_case(case, refine=level, **changes)
        system = exudyn_beams.rebuild(model.mesh, model.params)
        lin = exudyn_dynamics.linearized(system)
        C = damping.rayleigh_damping(lin.M, lin.K, a, b)
        # two roots per mechanism (λ ≈ 0 and −a), two per elastic mode, and a few to spare
        lam, X = exudyn_dynamics.damped_modes(lin.M, lin.K, C, 4 * 2 + 2 * DAMPED_MODES + 4)
        keep = (lam.imag > 0) & (np.abs(lam) > floor)
        lam, X = lam[keep][:DAMPED_MODES], X[:, keep][:, :DAMPED_MODES]
        kappa = [exudyn_dynamics.eigenvalue_condition(lin.M, lin.K, C, lam[r], X[:, r])
                 for r in range(len(lam))]
        full = exudyn_dynamics.constrained(system)
        C_full = damping.rayleigh_damping(full.M, full.K, a, b)
        start = full.starts[node_at(model, point)]
        peaks = {}
        for r in PEAK_MODES:
            for d in "yz":
                dof = np.array([start + DIRECTIONS[d]])
                def h(f, full=full, C_full=C_full, dof=dof):
                    return exudyn_dynamics.receptance(full, C_full, dof, f)[0]
                peaks[r, d] = resonance_peak(h, abs(lam[r].imag) / (2 * np.pi),
                                             -lam[r].real / abs(lam[r]))
        levels.append({"level": level, "lam": lam, "kappa": np.array(kappa), "size": len(lin.M),
                       "system": (lin.M, lin.K, C) if level == DECAY_LEVEL else None,
                       "peaks": peaks})
    return levels


def damped_mode_rows(label: str, case: str, changes: dict, result: GroupResult) -> None:
    """Rows ``frf.<label>.…`` for ``case`` with parameter ``changes`` (``DAMPED_CONFIGS``).
    Damped modes with Rayleigh damping, exudyn's linearised system against ujfe's state-space
    solution (``state_space_modes``, QZ on the 2N pencil of ujfe's own matrices).

    * ``damped.modeNN.hz`` / ``.zeta``: exudyn's damped frequency |Im λ|/2π and ζ = −Re λ/|λ|
      on ``LEVELS``, Richardson-extrapolated (``extrapolate``), against ujfe's on the
      ``DAMPED_UJFE_LEVEL`` mesh (on the study's mesh ujfe's 95 Hz pair is still 2.4e-3 high).
      Tolerance: mesh convergence, the modal cross-check's ``DAMPED_MESH_TOLERANCE`` on
      the extrapolated frequency; ζ inherits it, |d ln ζ / d ln ω| = |bω/2 − a/2ω| / ζ ≤ 1
      between the two fitted modes.
    * ``damped.modeNN.model``: on the finest level, exudyn's ζ against the Rayleigh formula
      a/(2ω) + bω/2 with exudyn's own ω = |λ| — the damping model alone, no mesh error.
      Tolerance: round-off, ``ROUNDOFF_SAFETY`` · ε · κ(λ) / ζ with κ the eigenvalue's condition
      number (``exudyn_dynamics.eigenvalue_condition``) per row: a relative error ε κ in λ is
      one of ε κ / ζ in Re λ.
    * ``damped.modeNN.target`` (elastic modes 1 and ``DAMPED_MODES``, where a and b were
      fitted): exudyn's extrapolated ζ against ``DAMPED_ZETA`` itself, so that a wrong fit
      (``rayleigh_coefficients``), which both sides would share, shows. Tolerance as ``.zeta``."""
    model = ujfe.load_case(case, refine=DAMPED_UJFE_LEVEL, **changes)
    a, b = damped_rayleigh(model)
    C = damping.rayleigh_damping(model.M_reduced, model.K_reduced, a, b)
    native = statespace.state_space_modes(model.M_reduced, model.K_reduced, C,
                                          model.zero_mode_count)
    elastic = slice(model.zero_mode_count, model.zero_mode_count + DAMPED_MODES)
    ujfe_hz, ujfe_zeta = native.damped_hz[elastic], native.zeta[elastic]
    floor = 0.5 * 2 * np.pi * ujfe_hz[0]
    levels = exudyn_damped_levels(case, changes, a, b, floor)
    finest = levels[-1]
    eps = np.finfo(float).eps
    sizes = "/".join(str(lv["size"]) for lv in levels)
    setting = (f"Rayleigh a = {a:.4g} 1/s, b = {b:.4g} s ({DAMPED_ZETA:.0%} at elastic modes 1 "
               f"and {DAMPED_MODES})")
    for r in range(DAMPED_MODES):
        lam = np.array([lv["lam"][r] for lv in levels])
        hz, zeta = np.abs(lam.imag) / (2 * np.pi), -lam.real / np.abs(lam)
        for quantity, values, expected in (("hz", hz, ujfe_hz[r]), ("zeta", zeta, ujfe_zeta[r])):
            row = gate(f"{NAME}.{label}.damped.mode{r + 1:02d}.{quantity}", NAME,
                       "damped frequency [Hz]" if quantity == "hz" else "damping ratio ζ",
                       "exudyn linearised system, C = aM + bK (extrapolated)",
                       extrapolate(values), expected, DAMPED_MESH_TOLERANCE,
                       detail=f"tolerance: mesh convergence (exudyn's h², extrapolated from "
                              f"{'/'.join(f'{lv}x' for lv in LEVELS)}; the modal cross-check's "
                              f"frequency tolerance); ujfe on {DAMPED_UJFE_LEVEL}x; levels "
                              + ", ".join(f"{v:.6g}" for v in values) + f"; {setting}")
            result.checks.append(row)
        if r in (0, DAMPED_MODES - 1):        # where a and b were fitted: ζ is the target
            result.checks.append(gate(
                f"{NAME}.{label}.damped.mode{r + 1:02d}.target", NAME, "damping ratio ζ",
                f"the Rayleigh fit's target ({DAMPED_ZETA:g} at elastic modes 1 and "
                f"{DAMPED_MODES})", extrapolate(zeta), DAMPED_ZETA, DAMPED_MESH_TOLERANCE,
                detail=f"exudyn's ζ = −Re λ/|λ| (extrapolated) of its own C = aM + bK with "
                       f"ujfe's rayleigh_coefficients; tolerance: mesh convergence, "
                       f"|d ln ζ / d ln ω| ≤ 1 times the frequency tolerance (a and b are "
                       f"fitted at ujfe's {DAMPED_UJFE_LEVEL}x frequencies); {setting}"))
        result.native[f"{NAME}.{label}.damped.mode{r + 1:02d}.zeta"] = float(ujfe_zeta[r])
        result.native[f"{NAME}.{label}.damped.mode{r + 1:02d}.hz"] = float(ujfe_hz[r])
        lam_f = finest["lam"][r]
        omega = abs(lam_f)
        formula = a / (2 * omega) + b * omega / 2
        z = -lam_f.real / omega
        tolerance = ROUNDOFF_SAFETY * eps * finest["kappa"][r] / z
        result.checks.append(gate(
            f"{NAME}.{label}.damped.mode{r + 1:02d}.model", NAME, "damping ratio ζ",
            "Rayleigh formula a/(2ω) + bω/2 at exudyn's ω (same mesh)", z, formula, tolerance,
            detail=f"tolerance: round-off, {ROUNDOFF_SAFETY:g} · ε · κ(λ) / ζ with κ = "
                   f"{finest['kappa'][r]:.2e}; {finest['level']}x mesh, {finest['size']} "
                   f"null-space coordinates (levels {sizes}); shift-invert Arnoldi; {setting}"))
    decay_rows(label, levels, (a, b), model.zero_mode_count, ujfe_zeta, setting, result)
    damped_peak_rows(label, case, changes, model, C, levels, ujfe_hz, ujfe_zeta, setting, result)


def damped_peak_rows(label: str, case: str, changes: dict, model: ujfe.Model, C,
                     levels: list[dict], ujfe_hz: np.ndarray, ujfe_zeta: np.ndarray,
                     setting: str, result: GroupResult) -> None:
    """Drive-point receptance peaks H_yy, H_zz at node 2 of the driving shaft (the study's
    mesh) with the Rayleigh damping of ``damped_mode_rows``, one per mode pair of
    ``PEAK_MODES``: frequency and height |H| of exudyn's (``exudyn_damped_levels``,
    extrapolated) against ujfe's (``frf_direct`` on ``model``), both located by
    ``resonance_peak``. Tolerance: mesh convergence, ``DAMPED_MESH_TOLERANCE`` for both (the
    height |H_peak| ≈ φ_d²/(2ζω²) converges with ω, ζ and the drive-point shape; measured
    within 1.6e-4 extrapolated)."""
    study = ujfe.load_case(case, **changes).mesh
    node = node_at(model, study.nodes[study.named["driving_shaft_node2"]])
    coordinates = node_coordinates(model, node)
    levels_text = "/".join(f"{lv['level']}x" for lv in levels)
    for r in PEAK_MODES:
        for d in "yz":
            q = coordinates[DIRECTIONS[d]:DIRECTIONS[d] + 1]
            def h(f, q=q):
                return frf.frf_direct(model.M_reduced, model.K_reduced, C, q, q,
                                      np.array([f]))[0, 0, 0]
            native = resonance_peak(h, ujfe_hz[r], ujfe_zeta[r])
            per_level = np.array([lv["peaks"][r, d] for lv in levels])
            for k, (quantity, unit, tolerance) in enumerate((
                    ("hz", "peak frequency [Hz]", DAMPED_MESH_TOLERANCE),
                    ("height", f"peak |H_{d}{d}| [m/N]", DAMPED_MESH_TOLERANCE))):
                row = gate(
                    f"{NAME}.{label}.damped_peak.{d}.mode{r + 1:02d}.{quantity}", NAME, unit,
                    "exudyn linearised system, C = aM + bK (extrapolated)",
                    extrapolate(per_level[:, k]), native[k], tolerance,
                    detail=f"tolerance: mesh convergence (exudyn's h², extrapolated from "
                           f"{levels_text}); ujfe frf_direct on {DAMPED_UJFE_LEVEL}x; levels "
                           + ", ".join(f"{v:.6g}" for v in per_level[:, k])
                           + f"; node 2 of the driving shaft; {setting}")
                result.checks.append(row)
                result.native[row.id] = float(native[k])


def decay_rows(label: str, levels: list[dict], rayleigh: tuple[float, float], n_zero: int,
               ujfe_zeta: np.ndarray, setting: str, result: GroupResult) -> None:
    """ζ from the free decay of exudyn's linearised system on the ``DECAY_LEVEL`` mesh,
    integrated by exudyn (``exudyn_dynamics.free_decay``, trapezoidal rule,
    ``DECAY_STEPS_PER_PERIOD`` steps per period, ``DECAY_PERIODS`` periods) from rest in one
    of its undamped mode shapes, the modal coordinate η = φᵀ M x fitted by
    ``log_decrement``, for the modes ``DECAY_MODES``.

    * ``decay.modeNN.model``: against a/(2ω) + bω/2 at exudyn's own ω (same mesh). Tolerance:
      integrator error, twice the trapezoidal rule's leading error (ωh)²/6 in ζ (it maps
      λ ↦ (2/h) atanh(λh/2) = λ + λ³h²/12 + …; measured −(ωh)²/6 within 0.5 % at 50, 100 and
      200 steps per period on modes 1, 3, 5).
    * ``decay.modeNN.ujfe``: against ujfe's state-space ζ. Tolerance: that integrator term
      plus exudyn's mesh error at this level, estimated from its own damped eigenvalues on
      this level and the one below (Richardson: |ζ_h − ζ_2h| / 3 for its h² error, relative),
      times 2."""
    from crosscheck.engines import exudyn_dynamics

    a, b = rayleigh
    level = next(lv for lv in levels if lv["level"] == DECAY_LEVEL)
    coarser = next(lv for lv in levels if lv["level"] == DECAY_LEVEL // 2)
    M, K, C = level["system"]
    omega2, Phi = sla.eigh(K, M)
    for r in DECAY_MODES:
        omega = np.sqrt(omega2[n_zero + r])
        phi = Phi[:, n_zero + r]
        period = 2 * np.pi / omega
        step = period / DECAY_STEPS_PER_PERIOD
        t, X = exudyn_dynamics.free_decay(M, K, C, DECAY_AMPLITUDE * phi / np.abs(phi).max(),
                                          step, DECAY_PERIODS * period)
        zeta, _ = exudyn_dynamics.log_decrement(t, X @ (M @ phi))
        integrator = 2 * (omega * step)**2 / 6
        formula = a / (2 * omega) + b * omega / 2
        lam_h, lam_2h = level["lam"][r], coarser["lam"][r]
        zeta_h, zeta_2h = -lam_h.real / abs(lam_h), -lam_2h.real / abs(lam_2h)
        mesh = 2 * abs(zeta_h - zeta_2h) / (3 * zeta_h)          # relative, like the row
        mode = f"mode{r + 1:02d}"
        text = (f"{DECAY_LEVEL}x mesh, exudyn ω/2π = {omega / (2 * np.pi):.5g} Hz, "
                f"{DECAY_STEPS_PER_PERIOD} steps per period, {DECAY_PERIODS} periods; {setting}")
        result.checks.append(gate(
            f"{NAME}.{label}.decay.{mode}.model", NAME, "damping ratio ζ (free decay)",
            "Rayleigh formula a/(2ω) + bω/2 at exudyn's ω (same mesh)", zeta, formula,
            integrator, detail=f"tolerance: integrator error, 2 (ωh)²/6; {text}"))
        result.checks.append(gate(
            f"{NAME}.{label}.decay.{mode}.ujfe", NAME, "damping ratio ζ (free decay)",
            "ujfe state_space_modes", zeta, ujfe_zeta[r], integrator + mesh,
            detail=f"tolerance: integrator error {integrator:.1e} + mesh convergence "
                   f"{mesh:.1e} (2 |ζ_{DECAY_LEVEL}x − ζ_{DECAY_LEVEL // 2}x| / 3ζ of exudyn's "
                   f"damped eigenvalues); {text}"))


def run(options: GroupOptions) -> GroupResult:
    result = GroupResult()
    for case in CASES[:1] if options.quick else CASES:
        base = modal_vs_direct(case, result)
        coupled_through_dynamic_stiffness(case, base, result)
        craig_bampton_modes(case, base, result)
    for label, case, changes in DAMPED_CONFIGS[:1] if options.quick else DAMPED_CONFIGS:
        try:
            damped_mode_rows(label, case, changes, result)
        except Exception as failure:                  # exudyn failing: reported, not passed
            result.checks.append(error_row(f"{NAME}.{label}.damped", NAME, "damped modes",
                                           "exudyn", f"{type(failure).__name__}: {failure}",
                                           DAMPED_MESH_TOLERANCE))
    try:
        peak_rows("case1", result)
    except Exception as failure:                      # exudyn failing: reported, not passed
        result.checks.append(error_row(f"{NAME}.case1.peaks", NAME, "FRF peak frequency [Hz]",
                                       "exudyn", f"{type(failure).__name__}: {failure}",
                                       PEAK_TOLERANCE))
    return result


GROUP = Group(NAME, "damping, FRFs, dynamic stiffness and superelement", run,
              checks=tuple(CHECKS), order=40, cost=36)
