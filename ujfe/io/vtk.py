"""Mode shapes for ParaView: a VTU file of the mesh with every mode, and an XDMF time series
that animates one mode (written with meshio).

- ``CASE.vtu``: the nodes as points [m] (global frame), the elements as line cells with
  cell data ``component`` (an integer code); point data ``modeKKK_displacement`` [m] and
  ``modeKKK_rotation`` [rad] (K the 1-based mode number, M-normalised shapes: per unit modal
  coordinate, kg^½ m); field data ``frequencies_hz``, ``class_codes``, and one entry per
  code, ``component:<name>`` and ``class:<name>``, holding its integer code.
- ``CASE_modeKKK.xdmf`` (XML, one file): the same mesh, then point data ``displacement`` and
  ``rotation`` = shape · sin(2π f t) at ``frames`` times t over one period [s]; a zero mode
  has no period, its time is the phase in cycles [-].

meshio 5.3 writes no FieldData to VTU files (it reads it), so the field data is put into the
XML after meshio has written it.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import meshio
import numpy as np

from ujfe.analysis.energy import CLASSES
from ujfe.analysis.modal import ModalResult
from ujfe.analysis.model import Model
from ujfe.errors import InputError
from ujfe.io.files import write_atomically

ANIMATION_FRAMES = 24


def component_codes(model: Model) -> tuple[list[str], np.ndarray]:
    """Component names in mesh order and each element's code (n_el,) into them."""
    names = list(dict.fromkeys(str(p) for p in model.mesh.part))
    return names, np.array([names.index(str(p)) for p in model.mesh.part])


def modes_mesh(model: Model, result: ModalResult) -> tuple[meshio.Mesh, dict[str, np.ndarray]]:
    """The meshio Mesh of the model with every mode of ``result`` as point data, and the
    field data (module docstring)."""
    names, codes = component_codes(model)
    shapes = result.shapes
    point_data = {}
    for k in range(shapes.shape[2]):
        point_data[f"mode{k + 1:03d}_displacement"] = shapes[:, :3, k]
        point_data[f"mode{k + 1:03d}_rotation"] = shapes[:, 3:, k]
    fields = {"frequencies_hz": result.frequencies_hz,
              "class_codes": np.array([CLASSES.index(c) for c in result.classes]),
              **{f"component:{n}": np.array([i]) for i, n in enumerate(names)},
              **{f"class:{c}": np.array([i]) for i, c in enumerate(CLASSES)}}
    mesh = meshio.Mesh(model.mesh.nodes, [("line", model.mesh.elements)],
                       point_data=point_data, cell_data={"component": [codes]})
    return mesh, fields


def add_field_data(path: Path, fields: dict[str, np.ndarray]) -> None:
    """Insert a FieldData block (ASCII arrays) before the Piece of the VTU file at ``path``."""
    tree = ET.parse(path)
    grid = tree.getroot().find("UnstructuredGrid")
    block = ET.Element("FieldData")
    for name, values in fields.items():
        values = np.asarray(values)
        integer = np.issubdtype(values.dtype, np.integer)
        array = ET.SubElement(block, "DataArray", type="Int64" if integer else "Float64",
                              Name=name, NumberOfTuples=str(values.size), format="ascii")
        array.text = " ".join(str(int(v)) if integer else repr(float(v)) for v in values)
    grid.insert(0, block)
    tree.write(path, xml_declaration=True, encoding="utf-8")


def vtu_writer(model: Model, result: ModalResult) -> Callable[[Path], None]:
    """The writer (``path -> None``) of the VTU file of the module docstring, for
    ``write_atomically`` or, with the animation, ``write_set``."""
    mesh, fields = modes_mesh(model, result)

    def write(tmp: Path) -> None:
        mesh.write(tmp, file_format="vtu")
        add_field_data(tmp, fields)
    return write


def export_vtu(model: Model, result: ModalResult, path: Path) -> Path:
    """Write the VTU file of the module docstring at ``path``, atomically."""
    write_atomically(path, vtu_writer(model, result))
    return path


def animation_times(frequency_hz: float, frames: int = ANIMATION_FRAMES) -> np.ndarray:
    """(frames,) times over one period [s], or phases in cycles [-] for a zero mode."""
    phase = np.arange(frames) / frames
    return phase / frequency_hz if frequency_hz > 0 else phase


def checked_mode(result: ModalResult, mode: int | np.integer, field: str = "animate") -> int:
    """``mode`` if it is a 1-based mode number of ``result``, else InputError on ``field``."""
    n = result.vectors.shape[1]
    if not (isinstance(mode, (int, np.integer)) and 1 <= mode <= n):
        raise InputError(f"{field}: a mode number in [1, {n}] (the modes solved), got {mode!r}")
    return int(mode)


def xdmf_writer(model: Model, result: ModalResult, mode: int,
                frames: int = ANIMATION_FRAMES) -> Callable[[Path], None]:
    """The writer (``path -> None``) of the XDMF time series of mode ``mode`` (1-based, as in
    the modal table); InputError for a mode ``result`` does not have."""
    checked_mode(result, mode)
    shape = result.shapes[:, :, mode - 1]
    f = float(result.frequencies_hz[mode - 1])
    _, codes = component_codes(model)

    def write(tmp: Path) -> None:
        with meshio.xdmf.TimeSeriesWriter(tmp, data_format="XML") as writer:
            writer.write_points_cells(model.mesh.nodes, [("line", model.mesh.elements)])
            for k, t in enumerate(animation_times(f, frames)):
                amplitude = np.sin(2 * np.pi * k / frames)
                writer.write_data(t, point_data={"displacement": amplitude * shape[:, :3],
                                                 "rotation": amplitude * shape[:, 3:]},
                                  cell_data={"component": [codes]})
    return write


def export_xdmf_animation(model: Model, result: ModalResult, mode: int, path: Path,
                          frames: int = ANIMATION_FRAMES) -> Path:
    """Write the XDMF time series of mode ``mode`` (1-based, as in the modal table) at
    ``path``, atomically; InputError for a mode ``result`` does not have."""
    write_atomically(path, xdmf_writer(model, result, mode, frames))
    return path
