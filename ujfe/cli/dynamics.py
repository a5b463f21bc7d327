"""``python -m ujfe`` frf, superelement and dynstiff: receptances and the joint's reduced
and dynamic stiffness for other shaft models.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import ujfe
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
from ujfe.analysis.substructure import split_joint
from ujfe.cli.common import (
    add_model_options,
    check_out_file,
    emit,
    model_from_args,
    out_directory,
)
from ujfe.errors import InputError
from ujfe.io.export import export_dynamic_stiffness, export_superelement
from ujfe.io.files import write_atomically
from ujfe.joint.cases import case_name
from ujfe.validate import number

# Rayleigh damping C = a M + b K: a 1e6 /s or b 1 s is far past critical at every mode these
# models resolve; beyond, the damped dynamic matrices lose every digit of K and M
MAX_RAYLEIGH = (1e6, 1.0)


def cmd_frf(args) -> None:
    """Drive-point receptances at one node: CSV to stdout or --out, or a PNG plot at --out."""
    if args.format == "png" and args.out is None:
        raise InputError("out: a file path for the plot, required with --format png, got none")
    check_out_file(args.out)
    freqs = frequency_grid(args.fmin, args.fmax, args.points)
    number("damping", args.damping, low_open=False, high=MAX_DAMPING, high_open=False,
           what=" (modal damping ratio, 0.01 = 1 %)")
    model = model_from_args(args)
    args.node = _node_id(model, args.node)
    table = drive_point_frf(model, args.node, args.dof.split(","), freqs, args.damping)
    if args.format == "csv":
        emit(table.to_csv(index=False), args.out)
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
    out = out_directory(args.out, "superelement.npz and superelement_*.mtx")
    split = split_joint(model_from_args(args), args.joint)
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
    out = out_directory(args.out, "dynstiff.npz and dynstiff_*.mtx")
    checked_frequencies(args.freq, "freq")
    if args.rayleigh is not None and not (0.0 <= args.rayleigh[0] <= MAX_RAYLEIGH[0]
                                          and 0.0 <= args.rayleigh[1] <= MAX_RAYLEIGH[1]):
        a, b = args.rayleigh
        raise InputError(f"rayleigh: a in [0, {MAX_RAYLEIGH[0]:g}] [1/s] and b in "
                         f"[0, {MAX_RAYLEIGH[1]:g}] [s], got {a!r} {b!r}")
    split = split_joint(model_from_args(args), args.joint)
    M, K, C = split.joint_matrices(None if args.rayleigh is None else tuple(args.rayleigh))
    D = dynamic_stiffness(M, K, C, np.arange(len(split.interface)), args.freq)
    for path in export_dynamic_stiffness(out, args.freq, D, split.labels):
        print(path)


def _add_joint_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--joint", default="joint", metavar="NAME",
                        help="the joint to split off (default joint; a drive line's joint1, joint2, …)")


def add_parsers(sub) -> None:
    """The commands of this module: frf, superelement, dynstiff."""
    p = sub.add_parser("frf", help="drive-point receptances at one node (modal superposition)")
    add_model_options(p)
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
    add_model_options(p)
    _add_joint_option(p)
    p.add_argument("--modes", type=int, required=True, metavar="N",
                   help="fixed-interface modes kept (0: Guyan)")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the files")
    p.set_defaults(run=cmd_superelement)

    p = sub.add_parser("dynstiff", help="dynamic stiffness D(ω) of the joint, 12×12 complex")
    add_model_options(p)
    _add_joint_option(p)
    p.add_argument("--freq", type=float, nargs="+", required=True, metavar="F",
                   help="excitation frequencies [Hz]")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the files")
    p.add_argument("--rayleigh", type=float, nargs=2, default=None, metavar=("A", "B"),
                   help="Rayleigh damping C = A M + B K, A [1/s], B [s] (default undamped)")
    p.set_defaults(run=cmd_dynstiff)
