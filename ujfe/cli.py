"""``python -m ujfe``: modal analysis, the case table, model export, FRFs, the joint's D(ω).

Bad input of any kind ends in one line on stderr naming the argument or field and what is
allowed, exit code 2, and nothing written.
"""
from __future__ import annotations

import argparse
import json
import signal
import sys
import warnings
from pathlib import Path

import numpy as np

import ujfe
from ujfe.analysis import plots
from ujfe.analysis.cluster import check_workers
from ujfe.analysis.condensation import craig_bampton, dynamic_stiffness
from ujfe.analysis.damping import DEFAULT_ZETA
from ujfe.analysis.frf import (
    DEFAULT_FMAX_HZ,
    DEFAULT_POINTS,
    MAX_DAMPING,
    checked_frequencies,
    drive_point_frf,
    frequency_grid,
    frf_figure,
)
from ujfe.analysis.grid import grid_figure, grid_points, modal_grid, parse_set
from ujfe.analysis.substructure import split_joint
from ujfe.analysis.sweep import cases_table, frequency_matrix, frequency_sweep, psi_range, sweep_figure
from ujfe.drive import cli as drive_cli
from ujfe.errors import InputError
from ujfe.fe.element import BEAM_THEORIES
from ujfe.fe.mesh import SUPPORT_KINDS
from ujfe.io.export import export_dynamic_stiffness, export_json, export_mtx, export_superelement
from ujfe.io.files import check_file_target, write_atomically, write_set
from ujfe.io.vtk import checked_mode, export_vtu, export_xdmf_animation
from ujfe.joint.cases import case_name
from ujfe.validate import number, writable_folder

# Rayleigh damping C = a M + b K: a 1e6 /s or b 1 s is far past critical at every mode these
# models resolve; beyond, the damped dynamic matrices lose every digit of K and M
MAX_RAYLEIGH = (1e6, 1.0)

DEFAULT_VTU_MODES = 20


class OneLineParser(argparse.ArgumentParser):
    """argparse whose usage errors are one line and exit 2."""

    def error(self, message: str):
        sys.stderr.write(f"{self.prog}: {message}\n")
        raise SystemExit(2)


def _add_model_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="a TOML case file or a built-in name (case1 … case4, seed1 … seed4)")
    parser.add_argument("--beam", choices=BEAM_THEORIES, default="timoshenko",
                        help="beam theory (default timoshenko; euler-bernoulli is the study's)")
    parser.add_argument("--alpha", type=float, default=None, metavar="DEG",
                        help="shaft inclination α [deg], in [0, 90) (default: the case's, 0)")
    parser.add_argument("--psi", type=float, default=None, metavar="DEG",
                        help="input angle ψ [deg] (default: the case's, 0)")
    parser.add_argument("--output-end", choices=SUPPORT_KINDS, default=None,
                        help="support of the output shaft's end (default: the case's)")


def _model(args) -> ujfe.Model:
    changes = {k: v for k, v in (("alpha_deg", args.alpha), ("psi_deg", args.psi),
                                 ("output_end", args.output_end)) if v is not None}
    return ujfe.load_case(args.case, beam=args.beam, **changes)


def _file_out(out: str | None) -> None:
    """Refuse a bad ``--out`` file before any work (``check_file_target``)."""
    if out == "":                          # Path("") is ".", the working folder
        raise InputError("out: a file path, got ''")
    if out is not None:
        check_file_target(Path(out))


def _emit(text: str, out: str | None) -> None:
    if out is None:
        sys.stdout.write(text)
    else:
        write_atomically(Path(out), lambda tmp: tmp.write_text(text))


def cmd_cases(args) -> None:
    _file_out(args.out)
    table = cases_table(args.beam)
    print(table.to_string(float_format=lambda v: f"{v:.4f}", na_rep=""))
    if args.out:
        write_atomically(Path(args.out), lambda tmp: table.to_csv(tmp))


def cmd_modal(args) -> None:
    _file_out(args.out)
    model = _model(args)
    result = model.modal(args.modes)
    if args.format == "json":
        data = {"case": case_name(args.case), "beam": model.beam,
                **model.params.angles(),
                **result.to_dict()}
        _emit(json.dumps(data, indent=1) + "\n", args.out)
    elif args.format == "csv":
        _emit(result.table.to_csv(index=False), args.out)
    else:
        header = (f"{case_name(args.case)}: {model.free_dofs} free DOF, {result.zero_modes} "
                  f"zero-frequency modes, beam {model.beam}; class from kinetic and strain "
                  f"energy (mean_joint: share in the yokes and the cross; all shares: "
                  f"--format csv or json)\n")
        table = result.table
        table = table[["mode", "frequency_hz", "kind", "class", "mean_joint", "dominant"]
                      + [c for c in table.columns if c.startswith("share_")]]
        _emit(header + table.to_string(index=False, float_format=lambda v: f"{v:.6g}")
              + "\n", args.out)


def cmd_export(args) -> None:
    out = _out_directory(args.out, "the exported files")
    model = _model(args)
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
        print(export_vtu(model, result, out / f"{stem}.vtu"))
        print(export_xdmf_animation(model, result, mode, out / f"{stem}_mode{mode:03d}.xdmf"))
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
    out = _out_directory(args.out, "the mode-shape PNG and GIF")
    numbers = _mode_numbers(args.modes)
    model = _model(args)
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
        _out_directory(args.out, "sweep.csv and sweep.png")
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
    _out_directory(args.out, "grid.parquet, grid.csv and grid.png")
    base = _model(args).params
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


def _out_directory(out: str, files: str) -> Path:
    """``--out`` of a command writing several files: an existing writable directory or a
    new path that can be made; refused before any work."""
    path = Path(out)
    if not out or (path.exists() and not path.is_dir()):
        raise InputError(f"out: a directory for {files}, got {out!r}")
    writable_folder(path, "out", out)
    return path


def cmd_frf(args) -> None:
    """Drive-point receptances at one node: CSV to stdout or --out, or a PNG plot at --out."""
    if args.format == "png" and args.out is None:
        raise InputError("out: a file path for the plot, required with --format png, got none")
    _file_out(args.out)
    freqs = frequency_grid(args.fmin, args.fmax, args.points)
    number("damping", args.damping, low_open=False, high=MAX_DAMPING, high_open=False,
           what=" (modal damping ratio, 0.01 = 1 %)")
    model = _model(args)
    args.node = _node_id(model, args.node)
    table = drive_point_frf(model, args.node, args.dof.split(","), freqs, args.damping)
    if args.format == "csv":
        _emit(table.to_csv(index=False), args.out)
        return
    figure = frf_figure(table, f"{case_name(args.case)}: drive-point receptance at node "
                               f"{args.node}, {100 * args.damping:g} % modal damping")
    write_atomically(Path(args.out), lambda tmp: figure.savefig(tmp, format="png", dpi=110))


def _node_id(model: ujfe.Model, text: str) -> int:
    """``--node``: a 0-based node id (checked by the command) or a name of ``mesh.named``."""
    if text.lstrip("-").isdigit():
        return int(text)
    named = model.mesh.named
    if text not in named:
        raise InputError(f"node: a 0-based node id in [0, {len(model.mesh.nodes) - 1}] or a named "
                         f"node ({', '.join(sorted(named))}), got {text!r}")
    return named[text]


def cmd_superelement(args) -> None:
    """Craig–Bampton superelement of the joint onto its 12 interface DOF, exported to DIR."""
    out = _out_directory(args.out, "superelement.npz and superelement_*.mtx")
    split = split_joint(_model(args), args.joint)
    M, K, _ = split.joint_matrices()
    cb = craig_bampton(M, K, np.arange(len(split.interface)), args.modes)
    paths = export_superelement(out, cb, split.labels)
    lowest = (f"lowest fixed-interface frequency {cb.fixed_interface_hz[0]:.6g} Hz" if args.modes
              else "no fixed-interface modes (Guyan reduction)")
    print(f"{case_name(args.case)}: Craig-Bampton superelement of the joint, N = {args.modes}, "
          f"{len(cb.boundary)} interface + {args.modes} modal = {cb.K.shape[0]} coordinates "
          f"(joint {len(split.joint)}, {len(cb.interior)} interior), {lowest}")
    for path in paths:
        print(path)


def cmd_dynstiff(args) -> None:
    """Exact dynamic stiffness D(ω) of the joint at the given frequencies, exported to DIR."""
    out = _out_directory(args.out, "dynstiff.npz and dynstiff_*.mtx")
    checked_frequencies(args.freq, "freq")
    if args.rayleigh is not None and not (0.0 <= args.rayleigh[0] <= MAX_RAYLEIGH[0]
                                          and 0.0 <= args.rayleigh[1] <= MAX_RAYLEIGH[1]):
        a, b = args.rayleigh
        raise InputError(f"rayleigh: a in [0, {MAX_RAYLEIGH[0]:g}] [1/s] and b in "
                         f"[0, {MAX_RAYLEIGH[1]:g}] [s], got {a!r} {b!r}")
    split = split_joint(_model(args), args.joint)
    M, K, C = split.joint_matrices(None if args.rayleigh is None else tuple(args.rayleigh))
    D = dynamic_stiffness(M, K, C, np.arange(len(split.interface)), args.freq)
    for path in export_dynamic_stiffness(out, args.freq, D, split.labels):
        print(path)


def _add_joint_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--joint", default="joint", metavar="NAME",
                        help="the joint to split off (default joint; a drive line's joint1, joint2, …)")


def _add_dynamics_parsers(sub) -> None:
    p = sub.add_parser("frf", help="drive-point receptances at one node (modal superposition)")
    _add_model_options(p)
    p.add_argument("--node", required=True, metavar="N",
                   help="0-based node id (as in `export --format json`), or a named node such "
                        "as cross_centre or driving_shaft_node2")
    p.add_argument("--dof", required=True, metavar="x,y,z",
                   help="comma-separated translations (global frame), e.g. x,y,z")
    p.add_argument("--fmin", type=float, default=0.0, metavar="HZ",
                   help="lowest frequency [Hz] (default 0)")
    p.add_argument("--fmax", type=float, default=DEFAULT_FMAX_HZ, metavar="HZ",
                   help=f"highest frequency [Hz] (default {DEFAULT_FMAX_HZ:g})")
    p.add_argument("--points", type=int, default=DEFAULT_POINTS,
                   help=f"frequencies from fmin to fmax (default {DEFAULT_POINTS})")
    p.add_argument("--damping", type=float, default=DEFAULT_ZETA, metavar="ZETA",
                   help=f"modal damping ratio of every elastic mode (default {DEFAULT_ZETA:g})")
    p.add_argument("--format", choices=("csv", "png"), default="csv")
    p.add_argument("--out", metavar="PATH", help="write to this file (csv: else stdout)")
    p.set_defaults(run=cmd_frf)

    p = sub.add_parser("superelement", help="Craig–Bampton superelement of the joint")
    _add_model_options(p)
    _add_joint_option(p)
    p.add_argument("--modes", type=int, required=True, metavar="N",
                   help="fixed-interface modes kept (0: Guyan)")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the files")
    p.set_defaults(run=cmd_superelement)

    p = sub.add_parser("dynstiff", help="dynamic stiffness D(ω) of the joint, 12×12 complex")
    _add_model_options(p)
    _add_joint_option(p)
    p.add_argument("--freq", type=float, nargs="+", required=True, metavar="F",
                   help="excitation frequencies [Hz]")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the files")
    p.add_argument("--rayleigh", type=float, nargs=2, default=None, metavar=("A", "B"),
                   help="Rayleigh damping C = A M + B K, A [1/s], B [s] (default undamped)")
    p.set_defaults(run=cmd_dynstiff)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="python -m ujfe", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    p = sub.add_parser("cases", help="frequencies in 0–100 Hz of case1–case4 side by side")
    p.add_argument("--beam", choices=BEAM_THEORIES, default="timoshenko")
    p.add_argument("--out", help="also write the table as CSV to this file")
    p.set_defaults(run=cmd_cases)

    p = sub.add_parser("modal", help="natural frequencies and zero modes of one case")
    _add_model_options(p)
    p.add_argument("--modes", type=int, default=None, help="number of lowest modes (default all)")
    p.add_argument("--format", choices=("table", "csv", "json"), default="table")
    p.add_argument("--out", help="write to this file instead of stdout")
    p.set_defaults(run=cmd_modal)

    p = sub.add_parser("export", help="the model as JSON, its reduced M and K as Matrix Market, "
                                      "or its mode shapes for ParaView (vtu)")
    _add_model_options(p)
    p.add_argument("--format", choices=("json", "mtx", "vtu"), required=True)
    p.add_argument("--out", default=".", help="directory (default .)")
    p.add_argument("--modes", type=int, default=None, metavar="N",
                   help=f"vtu: the lowest N modes (default {DEFAULT_VTU_MODES})")
    p.add_argument("--animate", type=int, default=None, metavar="K",
                   help="vtu: mode number K (1-based, as in the modal table) animated in "
                        "CASE_modeKKK.xdmf (default: the first elastic mode)")
    p.set_defaults(run=cmd_export)
    p = sub.add_parser("shapes", help="mode-shape figure (PNG) and an animated mode (GIF)")
    _add_model_options(p)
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
    _add_dynamics_parsers(sub)
    drive_cli.add_parser(sub).set_defaults(run=drive_cli.run)
    return parser


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    return f"warning: {message}\n"


def _terminate(signum, frame) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def main(argv: list[str] | None = None) -> int:
    warnings.formatwarning = _one_line_warning
    args = build_parser().parse_args(argv)
    # SIGTERM stops the command like Ctrl-C: one line, exit 128 + signal, every output file
    # written whole or not at all (write_atomically removes its temporary file)
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        args.run(args)
    except KeyboardInterrupt as stop:
        name = str(stop) or "SIGINT"
        sys.stderr.write(f"interrupted by {name}: stopped, no partial file left\n")
        return 128 + signal.Signals[name].value
    except InputError as error:
        sys.stderr.write(f"{error}\n")
        return 2
    except OSError as error:                 # an output path that cannot be written
        sys.stderr.write(f"out: a writable path, got {error.filename!r} ({error.strerror})\n")
        return 2
    except np.linalg.LinAlgError as error:   # parameters valid one by one, singular together
        sys.stderr.write(f"model: parameters whose matrices are numerically singular "
                         f"(extreme values?), {error}\n")
        return 2
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0
