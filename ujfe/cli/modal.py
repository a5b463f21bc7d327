"""``python -m ujfe`` cases, modal, export, shapes, sweep and grid: natural frequencies,
mode shapes and the model's files.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ujfe.analysis import plots
from ujfe.analysis.cluster import check_workers
from ujfe.analysis.grid import grid_figure, grid_points, modal_grid, parse_set
from ujfe.analysis.sweep import cases_table, frequency_matrix, frequency_sweep, psi_range, sweep_figure
from ujfe.cli.common import (
    add_model_options,
    check_out_file,
    emit,
    model_from_args,
    out_directory,
)
from ujfe.errors import InputError
from ujfe.fe.element import BEAM_THEORIES
from ujfe.io.export import export_json, export_mtx
from ujfe.io.files import write_atomically, write_set
from ujfe.io.vtk import checked_mode, vtu_writer, xdmf_writer
from ujfe.joint.cases import case_name

DEFAULT_VTU_MODES = 20


def cmd_cases(args) -> None:
    check_out_file(args.out)
    table = cases_table(args.beam)
    print(table.to_string(float_format=lambda v: f"{v:.4f}", na_rep=""))
    if args.out:
        write_atomically(Path(args.out), lambda tmp: table.to_csv(tmp))


def cmd_modal(args) -> None:
    check_out_file(args.out)
    model = model_from_args(args)
    result = model.modal(args.modes)
    if args.format == "json":
        data = {"case": case_name(args.case), "beam": model.beam,
                **model.params.angles(),
                **result.to_dict()}
        emit(json.dumps(data, indent=1) + "\n", args.out)
    elif args.format == "csv":
        emit(result.table.to_csv(index=False), args.out)
    else:
        header = (f"{case_name(args.case)}: {model.free_dofs} free DOF, {result.zero_modes} "
                  f"zero-frequency modes, beam {model.beam}; class from kinetic and strain "
                  f"energy (mean_joint: share in the yokes and the cross; all shares: "
                  f"--format csv or json)\n")
        table = result.table
        table = table[["mode", "frequency_hz", "kind", "class", "mean_joint", "dominant"]
                      + [c for c in table.columns if c.startswith("share_")]]
        emit(header + table.to_string(index=False, float_format=lambda v: f"{v:.6g}")
              + "\n", args.out)


def cmd_export(args) -> None:
    out = out_directory(args.out, "the exported files")
    model = model_from_args(args)
    stem = case_name(args.case)
    if args.format != "vtu" and (args.modes is not None or args.animate is not None):
        raise InputError(f"modes, animate: only with --format vtu, got --format {args.format}")
    if args.format == "json":
        export_json(model, out / f"{stem}.json")
        print(out / f"{stem}.json")
    elif args.format == "vtu":
        result = model.modal(DEFAULT_VTU_MODES if args.modes is None else args.modes)
        # checked before anything is written: one line and no files for a bad --animate
        mode = checked_mode(result, int(np.argmax(~result.is_zero)) + 1 if args.animate is None
                            else args.animate)
        for path in write_set({out / f"{stem}.vtu": vtu_writer(model, result),
                               out / f"{stem}_mode{mode:03d}.xdmf": xdmf_writer(model, result, mode)}):
            print(path)
    else:
        for path in export_mtx(model, out, stem):
            print(path)


def _mode_numbers(text: str) -> list[int]:
    """``--modes`` of ``shapes``: comma-separated 1-based mode numbers, e.g. 1,3,17."""
    try:
        numbers = [int(t) for t in text.split(",")]
    except ValueError:
        numbers = []
    if not numbers or min(numbers) < 1:
        raise InputError(f"modes: comma-separated mode numbers >= 1 (as in the modal table), "
                         f"got {text!r}")
    return numbers


def cmd_shapes(args) -> None:
    """Mode-shape figure DIR/CASE_modes.png and, with --gif K, DIR/CASE_modeKKK.gif."""
    out = out_directory(args.out, "the mode-shape PNG and GIF")
    numbers = _mode_numbers(args.modes)
    model = model_from_args(args)
    result = model.modal(max(numbers + ([args.gif] if args.gif else [])))
    if args.gif is not None:
        checked_mode(result, args.gif, "gif")
    stem = case_name(args.case)
    figure = plots.mode_shape_figure(model, result, [n - 1 for n in numbers], args.fraction)
    files = {out / f"{stem}_modes.png": lambda tmp: figure.savefig(tmp, format="png", dpi=110)}
    if args.gif is not None:
        animation = plots.mode_animation(model, result, args.gif - 1, args.fraction)
        files[out / f"{stem}_mode{args.gif:03d}.gif"] = lambda tmp: animation.save(
            tmp, writer="pillow", fps=12)
    for path in write_set(files):
        print(path)


def cmd_sweep(args) -> None:
    """Frequencies against ψ: DIR/sweep.csv and DIR/sweep.png with --out, else the table."""
    if args.out is not None:
        out_directory(args.out, "sweep.csv and sweep.png")
    table = frequency_sweep(args.case, psi_range(args.psi), args.alpha, args.modes, beam=args.beam)
    if args.out is None:
        counts = ", ".join(map(str, sorted(table["zero_modes"].unique())))
        print(f"{case_name(args.case)}: alpha {table['alpha_deg'].iloc[0]:g} deg, "
              f"{table['psi_deg'].nunique()} input angles, zero-frequency modes {counts}; "
              f"elastic frequencies [Hz], beam {args.beam}")
        print(frequency_matrix(table).to_string(float_format=lambda v: f"{v:.6g}"))
        return
    figure = sweep_figure(table)
    out = Path(args.out)
    for path in write_set({out / "sweep.csv": lambda tmp: table.to_csv(tmp, index=False),
                           out / "sweep.png": lambda tmp: figure.savefig(tmp, format="png", dpi=110)}):
        print(path)


def _add_sweep_parser(sub) -> None:
    p = sub.add_parser("sweep", help="natural frequencies against the input angle ψ at one α")
    p.add_argument("case", help="a TOML case file or a built-in name (case1 … case4, seed1 …)")
    p.add_argument("--beam", choices=BEAM_THEORIES, default="timoshenko")
    p.add_argument("--alpha", type=float, default=None, metavar="DEG",
                   help="shaft inclination α [deg], in [0, 90) (default: the case's, 0)")
    p.add_argument("--psi", default="0:180:5", metavar="START:STOP:STEP",
                   help="input angles ψ [deg], STOP included (default 0:180:5; "
                        "negative START as --psi=-90:90:5)")
    p.add_argument("--modes", type=int, default=10, help="elastic modes per angle (default 10)")
    p.add_argument("--out", metavar="DIR", help="write DIR/sweep.csv and DIR/sweep.png")
    p.set_defaults(run=cmd_sweep)


def cmd_grid(args) -> None:
    """Modes over a parameter grid, as Dask tasks: DIR/grid.parquet, grid.csv and grid.png."""
    out_directory(args.out, "grid.parquet, grid.csv and grid.png")
    base = model_from_args(args).params
    sets = [parse_set(text) for text in args.set]
    points = grid_points(base, sets, args.alpha_values, args.psi_values)
    table = modal_grid(base, points, args.modes, args.beam, workers=check_workers(args.workers)
                       if args.scheduler is None else None, scheduler=args.scheduler)
    figure = grid_figure(table, [name for name, _ in sets])
    out = Path(args.out)
    for path in write_set({out / "grid.parquet": lambda tmp: table.to_parquet(tmp, index=False),
                           out / "grid.csv": lambda tmp: table.to_csv(tmp, index=False),
                           out / "grid.png": lambda tmp: figure.savefig(tmp, format="png", dpi=110)}):
        print(path)
    counts = table["status"].value_counts()
    print(", ".join(f"{counts.get(s, 0)} {s}" for s in ("ok", "invalid", "error")))


def _add_grid_parser(sub) -> None:
    p = sub.add_parser("grid", help="modes over a grid of case-file fields, on Dask")
    p.add_argument("case", help="a TOML case file or a built-in name (case1 … case4, seed1 …)")
    p.add_argument("--beam", choices=BEAM_THEORIES, default="timoshenko")
    p.add_argument("--set", action="append", required=True, metavar="FIELD=START:STOP:COUNT",
                   help="vary a field over COUNT values from START to STOP (repeatable: the "
                        "grid is the product)")
    p.add_argument("--alpha", dest="alpha_values", type=float, nargs="+", metavar="DEG",
                   help="shaft inclinations α [deg], one more axis of the grid")
    p.add_argument("--psi", dest="psi_values", type=float, nargs="+", metavar="DEG",
                   help="input angles ψ [deg], one more axis of the grid")
    p.add_argument("--modes", type=int, default=10, help="elastic modes per point (default 10)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: the core count)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this dask.distributed scheduler instead of a local cluster")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the files")
    p.set_defaults(run=cmd_grid, alpha=None, psi=None, output_end=None)


def add_parsers(sub) -> None:
    """The commands of this module: cases, modal, export, shapes, sweep, grid."""
    p = sub.add_parser("cases", help="frequencies in 0–100 Hz of case1–case4 side by side")
    p.add_argument("--beam", choices=BEAM_THEORIES, default="timoshenko")
    p.add_argument("--out", help="also write the table as CSV to this file")
    p.set_defaults(run=cmd_cases)

    p = sub.add_parser("modal", help="natural frequencies and zero modes of one case")
    add_model_options(p)
    p.add_argument("--modes", type=int, default=None, help="number of lowest modes (default all)")
    p.add_argument("--format", choices=("table", "csv", "json"), default="table")
    p.add_argument("--out", help="write to this file instead of stdout")
    p.set_defaults(run=cmd_modal)

    p = sub.add_parser("export", help="the model as JSON, its reduced M and K as Matrix Market, "
                                      "or its mode shapes for ParaView (vtu)")
    add_model_options(p)
    p.add_argument("--format", choices=("json", "mtx", "vtu"), required=True)
    p.add_argument("--out", default=".", help="directory (default .)")
    p.add_argument("--modes", type=int, default=None, metavar="N",
                   help=f"vtu: the lowest N modes (default {DEFAULT_VTU_MODES})")
    p.add_argument("--animate", type=int, default=None, metavar="K",
                   help="vtu: mode number K (1-based, as in the modal table) animated in "
                        "CASE_modeKKK.xdmf (default: the first elastic mode)")
    p.set_defaults(run=cmd_export)
    p = sub.add_parser("shapes", help="mode-shape figure (PNG) and an animated mode (GIF)")
    add_model_options(p)
    p.add_argument("--modes", default="1,2,3,4,5,6", metavar="K,K,...",
                   help="mode numbers (1-based, as in the modal table; default 1,…,6)")
    p.add_argument("--gif", type=int, default=None, metavar="K",
                   help="also animate mode K (1-based) as CASE_modeKKK.gif")
    p.add_argument("--fraction", type=float, default=plots.DEFAULT_FRACTION, metavar="F",
                   help=f"largest drawn translation as a fraction of the model's size "
                        f"(default {plots.DEFAULT_FRACTION:g})")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the files")
    p.set_defaults(run=cmd_shapes)
    _add_sweep_parser(sub)
    _add_grid_parser(sub)
