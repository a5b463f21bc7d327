"""Parameter grids: the modes of a case over any case-file fields, as Dask tasks.

``--set yoke_width=0.01:0.03:21`` varies one ``JointParameters`` field over COUNT equally
spaced values from START to STOP (both included); several ``--set`` make the full product,
with the input angles ψ and inclinations α as two more axes. Every grid point is one task
(``point_modes``) that receives the point's parameters themselves, not a file name, so a
remote worker needs nothing but ujfe installed. A point whose parameters break a rule
(``InputError``) is reported as ``invalid`` with the rule's message, a task that fails as
``error`` with its exception, and the rest go on. Results are those of the serial call to
the last bit: each worker runs one BLAS thread (``ujfe.analysis.cluster``).

Units: lengths m, angles deg, frequencies Hz; the fields and their units are those of
``docs/cases.md``.
"""
from __future__ import annotations

import itertools
import math
from contextlib import nullcontext
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from ujfe.analysis.cluster import dask_client, map_tasks
from ujfe.analysis.model import Model
from ujfe.errors import InputError
from ujfe.joint.parameters import PARAMETER_NAMES, JointParameters
from ujfe.validate import integer

if TYPE_CHECKING:
    from distributed import Client
    from matplotlib.figure import Figure

SET_FORMAT = "FIELD=START:STOP:COUNT"
MAX_POINTS = 100_000       # grid points of one run; beyond: a typo, not a study
NUMBER_FIELDS = tuple(name for name in PARAMETER_NAMES
                      if name not in ("materials", "input_end", "output_end", "bearing_stiffness"))


def parse_set(text: str) -> tuple[str, np.ndarray]:
    """(field, values) of one ``FIELD=START:STOP:COUNT``; COUNT values, START and STOP
    included; integer fields (element counts) take integer values."""
    field, _, spec = str(text).partition("=")
    if field not in NUMBER_FIELDS:
        raise InputError(f"set: {SET_FORMAT} with FIELD one of {', '.join(NUMBER_FIELDS)}, "
                         f"got {text!r}")
    parts = spec.split(":")
    try:
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
    except (ValueError, IndexError):
        raise InputError(f"set: {SET_FORMAT}, START and STOP numbers, COUNT an integer, "
                         f"got {text!r}") from None
    if len(parts) != 3 or not (math.isfinite(start) and math.isfinite(stop)) or count < 1 \
            or (count == 1 and start != stop):
        raise InputError(f"set: {SET_FORMAT}, finite START and STOP, COUNT >= 1 "
                         f"(1 only when START = STOP), got {text!r}")
    values = np.linspace(start, stop, count)
    if field.endswith("_elements"):
        values = np.round(values).astype(int)
    return field, values


def grid_points(base: JointParameters, sets: list[tuple[str, np.ndarray]],
                alpha_deg: ArrayLike | None = None, psi_deg: ArrayLike | None = None) -> list[dict]:
    """Every combination of the set values (and of ``alpha_deg``, ``psi_deg`` lists), as dicts
    of the fields that differ from ``base``; at most ``MAX_POINTS``."""
    axes = list(sets)
    for name, values in (("alpha_deg", alpha_deg), ("psi_deg", psi_deg)):
        if values is not None:
            axes.append((name, np.atleast_1d(np.asarray(values, dtype=float))))
    names = [name for name, _ in axes]
    if len(set(names)) != len(names):
        raise InputError(f"set: each field once, got {', '.join(names)}")
    size = math.prod(len(values) for _, values in axes)
    if size > MAX_POINTS:
        raise InputError(f"set: at most {MAX_POINTS} grid points, got {size}")
    return [dict(zip(names, (v.item() for v in combination)))
            for combination in itertools.product(*(values for _, values in axes))]


def point_modes(task: tuple[JointParameters, int, str]) -> dict:
    """One grid point's task: the zero-mode count and the first ``n_modes`` elastic
    frequencies [Hz] of the model of ``params`` (a Dask task: a module-level function of
    picklable arguments)."""
    params, n_modes, beam = task
    model = Model(params, beam=beam)
    result = model.modal(model.zero_mode_count + n_modes)
    elastic = result.frequencies_hz[~result.is_zero]
    return {"zero_modes": result.zero_modes,
            **{f"f{k:02d}_hz": float(f) for k, f in enumerate(elastic[:n_modes], start=1)}}


def modal_grid(base: JointParameters, points: list[dict], n_modes: int = 10,
                   beam: str = "timoshenko", client: Client | None = None, workers: int | None = None,
                   scheduler: str | None = None, progress: bool | None = None) -> pd.DataFrame:
    """The grid table: one row per point — its fields, ``status`` (ok, invalid, error),
    ``message``, ``zero_modes`` and ``f01_hz`` … — solved on ``client`` (else a local
    cluster of ``workers``, or the cluster at ``scheduler``)."""
    n_modes = integer("modes", n_modes)
    rows, tasks, where = [], [], []
    for point in points:
        try:
            params = replace(base, **point)
        except InputError as error:
            rows.append({**point, "status": "invalid", "message": str(error)})
            continue
        rows.append({**point, "status": "ok", "message": ""})
        tasks.append((params, n_modes, beam))
        where.append(len(rows) - 1)
    if tasks:
        with dask_client(workers, scheduler) if client is None else nullcontext(client) as on:
            outcome = map_tasks(on, point_modes, tasks, progress=progress)
        for row, (status, value) in zip(where, outcome):
            if status == "ok":
                rows[row].update(value)
            else:
                rows[row].update(status="error", message=value)
    return pd.DataFrame(rows)


def serial_grid(base: JointParameters, points: list[dict], n_modes: int = 10,
                beam: str = "timoshenko") -> pd.DataFrame:
    """The same table computed in this process, point by point (the reference the Dask run
    is tested against, and the benchmark's baseline)."""
    rows = []
    for point in points:
        try:
            rows.append({**point, "status": "ok", "message": "",
                         **point_modes((replace(base, **point), n_modes, beam))})
        except InputError as error:
            rows.append({**point, "status": "invalid", "message": str(error)})
    return pd.DataFrame(rows)


def field_label(field: str) -> str:
    """An axis label with the field's unit (docs/cases.md): deg, element counts, else m."""
    unit = "deg" if field.endswith("_deg") else "-" if field.endswith("_elements") else "m"
    return f"{field} [{unit}]"


def grid_figure(table: pd.DataFrame, fields: list[str]) -> Figure:
    """One varied field: every elastic frequency against it (log scale); two or more: the
    first elastic frequency over the first two fields, averaged over any others (the CSV has
    every point). A matplotlib ``Figure``."""
    from matplotlib.figure import Figure

    ok = table[table["status"] == "ok"]
    modes = sorted(c for c in table.columns if c.startswith("f") and c.endswith("_hz"))
    figure = Figure(figsize=(7.5, 5.0), layout="constrained")
    ax = figure.add_subplot()
    if len(fields) == 1:
        x = ok[fields[0]]
        for column in modes:
            ax.semilogy(x, ok[column], ".-", lw=0.8, label=column[:-3])
        ax.set_xlabel(field_label(fields[0]))
        ax.set_ylabel("elastic natural frequency [Hz]")
        ax.legend(fontsize=7, ncol=2)
        what = f"elastic natural frequencies against {fields[0]}"
    else:
        first = ok.groupby(fields[:2])[modes[0]].mean().unstack()
        mesh = ax.pcolormesh(first.columns, first.index, first.to_numpy(), shading="nearest")
        figure.colorbar(mesh, ax=ax, label="first elastic frequency [Hz]")
        ax.set_xlabel(field_label(fields[1]))
        ax.set_ylabel(field_label(fields[0]))
        what = f"first elastic frequency over {fields[0]} and {fields[1]}" + (
            f" (mean over {', '.join(fields[2:])})" if len(fields) > 2 else "")
    ax.set_title(f"{what}: {len(ok)} of {len(table)} grid points solved")
    return figure
