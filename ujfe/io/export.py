"""Model export: the whole model as JSON (schema in docs/model-json.md), the reduced M and K
as Matrix Market files (as the study exported its FE matrices), and the joint's dynamic
stiffness and Craig–Bampton superelement (format in docs/dynamics.md)."""
from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
import scipy.io
import scipy.sparse as sp
from numpy.typing import ArrayLike

from ujfe.analysis.condensation import CraigBampton
from ujfe.analysis.frf import checked_frequencies
from ujfe.analysis.model import Model
from ujfe.errors import InputError
from ujfe.fe.assembly import DOF_NAMES
from ujfe.io.files import write_atomically, write_set

SCHEMA_VERSION = 1


def model_dict(model: Model) -> dict:
    """The model as plain data: nodes, elements, sections, materials, pins, supports."""
    mesh, p = model.mesh, model.params
    return {
        "schema": "ujfe-model", "schema_version": SCHEMA_VERSION,
        "units": {"length": "m", "force": "N", "mass": "kg", "angle": "rad"},
        "beam": model.beam, "dof_order": list(DOF_NAMES),
        "free_dofs": model.free_dofs, "zero_modes": model.zero_mode_count,
        "nodes": [{"id": i, "x": x.tolist()} for i, x in enumerate(mesh.nodes)],
        "named_nodes": mesh.named,
        "elements": [{"id": e, "nodes": mesh.elements[e].tolist(), "part": str(mesh.part[e]),
                      "section": str(mesh.part[e]), "material": str(mesh.part[e]),
                      "orientation": mesh.frames[e, 1].tolist()}
                     for e in range(len(mesh.elements))],
        "sections": {name: {"shape": s.shape, "A": s.A, "Iy": s.Iy, "Iz": s.Iz, "J": s.J,
                            "kappa_y": s.kappa_y, "kappa_z": s.kappa_z}
                     for name, s in mesh.sections.items()},
        "materials": {name: {"E": m.E, "density": m.density, "poisson": m.poisson, "G": m.G}
                      for name, m in p.materials.items()},
        "pin_joints": [{"name": j.name, "yoke_node": j.yoke_node, "pin_node": j.pin_node,
                        "axis": j.axis.tolist()} for j in mesh.pin_joints],
        "supports": [{"node": s.node, "kind": s.kind, "stiffness": s.stiffness.tolist()}
                     for s in mesh.supports],
        "joint": p.angles(),
    }


def export_json(model: Model, path: Path) -> None:
    """The model dictionary as indented JSON at ``path``."""
    write_atomically(path, lambda tmp: tmp.write_text(json.dumps(model_dict(model), indent=1)))


def export_mtx(model: Model, directory: Path, stem: str) -> list[Path]:
    """``stem_M.mtx``, ``stem_K.mtx`` (reduced, free_dofs²) and ``stem_T.mtx`` (u = T q),
    written as one set (``write_set``)."""
    def writer(matrix: sp.spmatrix, name: str) -> Callable[[Path], None]:
        return lambda tmp: scipy.io.mmwrite(
            tmp, matrix, comment=f"ujfe {stem}: {name} (free DOF order = columns of T; nodal DOF "
                                 f"order ux uy uz rx ry rz, global frame, SI)",
            symmetry="symmetric" if name != "T" else "general")
    return write_set({directory / f"{stem}_{name}.mtx": writer(matrix, name)
                      for name, matrix in (("M", model.M_reduced), ("K", model.K_reduced),
                                           ("T", model.T))})


def _labels(labels: Iterable[str], n: int) -> list[str]:
    out = [str(x) for x in labels]
    if len(out) != n or len(set(out)) != n:
        raise InputError(f"labels: {n} distinct DOF labels (one per boundary DOF), got {len(out)}")
    return out


def export_dynamic_stiffness(out_dir: Path | str, freqs_hz: ArrayLike | None, D: np.ndarray,
                             labels: Iterable[str]) -> list[Path]:
    """Write D(Ω) as ``dynstiff.npz`` and ``dynstiff_KKKK.mtx`` (one per frequency), plus
    ``dynstiff_dofs.txt``; returns the paths. ``labels``: one per boundary DOF, in D's order
    (e.g. ``input_shaft_end.ux``). Format: docs/dynamics.md. D is written as complex128 (an
    extended-precision D from ``dynamic_stiffness(..., extended=True)`` is rounded)."""
    out = Path(out_dir)
    f = checked_frequencies(freqs_hz)
    D = np.asarray(D).astype(complex, copy=False)
    if D.ndim != 3 or D.shape[0] != len(f) or D.shape[1] != D.shape[2]:
        raise InputError(f"D: shape (n_freqs={len(f)}, n_boundary, n_boundary), got {D.shape}")
    names = _labels(labels, D.shape[1])
    earlier = _earlier_frequency_count(out / "dynstiff.npz")
    files = {out / "dynstiff.npz": lambda tmp: np.savez(tmp, freqs_hz=f, D=D,
                                                         dof_labels=np.array(names))}
    for k, fk in enumerate(f):
        files[out / f"dynstiff_{k:04d}.mtx"] = lambda tmp, a=D[k], fk=fk: scipy.io.mmwrite(
            tmp, a, symmetry="general", comment=(f"ujfe dynamic stiffness D at f = {fk:.17g} Hz; "
                                                 f"rows/cols: dynstiff_dofs.txt; SI, global frame"))
    files[out / "dynstiff_dofs.txt"] = lambda tmp: tmp.write_text("\n".join(names) + "\n")
    written = write_set(files)
    # an earlier run at more frequencies wrote more per-frequency files: remove those it
    # recorded (its npz's count), never anything else
    for k in range(len(f), earlier):
        stale = out / f"dynstiff_{k:04d}.mtx"
        if stale.is_file() and not stale.is_symlink():
            stale.unlink()
    return written


def _earlier_frequency_count(npz: Path) -> int:
    """How many frequencies an earlier ``dynstiff.npz`` at this place recorded (0: none)."""
    if not npz.is_file() or npz.is_symlink():
        return 0
    try:
        with np.load(npz) as data:
            return len(data["freqs_hz"])
    except (OSError, ValueError, KeyError):
        return 0


def export_superelement(out_dir: Path | str, cb: CraigBampton, labels: Iterable[str]) -> list[Path]:
    """Write a Craig–Bampton superelement as ``superelement.npz`` and
    ``superelement_{M,K,T}.mtx`` plus ``superelement_dofs.txt`` (boundary ``labels`` in
    ``cb.boundary`` order, then ``eta001`` …); returns the paths. Format: docs/dynamics.md."""
    out = Path(out_dir)
    n_b = len(cb.boundary)
    names = _labels(labels, n_b) + [f"eta{k + 1:03d}" for k in range(cb.K.shape[0] - n_b)]
    files = {out / "superelement.npz": lambda tmp: np.savez(
        tmp, M=cb.M, K=cb.K, T=cb.T, boundary=cb.boundary, interior=cb.interior,
        fixed_interface_hz=cb.fixed_interface_hz, dof_labels=np.array(names))}
    for name, a in (("M", cb.M), ("K", cb.K), ("T", cb.T)):
        files[out / f"superelement_{name}.mtx"] = lambda tmp, a=a, name=name: scipy.io.mmwrite(
            tmp, a, symmetry="general", comment=(f"ujfe Craig-Bampton superelement {name}; "
                                                 "coordinates: superelement_dofs.txt; SI, global frame"))
    files[out / "superelement_dofs.txt"] = lambda tmp: tmp.write_text("\n".join(names) + "\n")
    return write_set(files)
