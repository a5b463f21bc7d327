"""``python -m ujfe drive``: the turning-drive analysis from the command line.

Two forms: ``drive CASE`` (k and J from the FE case; chart PNG + CSV, band table, time
response and loads over a revolution into ``--out``) and the script form ``drive --J J --k K
--beta DEG --bands --format json`` (one JSON object: omega_n [rad/s] and bands).
"""
from __future__ import annotations

import argparse
import json
import math

import numpy as np

from ujfe.cli.common import out_directory
from ujfe.drive.chain import JointChain
from ujfe.drive.fe import drive_from_case
from ujfe.drive.floquet import unstable_bands
from ujfe.drive.model import Drive, bend_angle, positive
from ujfe.drive.results import outputs
from ujfe.errors import InputError
from ujfe.io.files import write_set


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``drive`` subcommand to an argparse subparsers object."""
    p = subparsers.add_parser("drive", help="torsional dynamics and stability of a turning drive")
    p.add_argument("case", nargs="?", help="built-in case or TOML file (k, J from the FE model)")
    p.add_argument("--J", help="load inertia [kg m^2] (script form; with CASE: added to the FE)")
    p.add_argument("--k", help="shaft torsional stiffness [N m/rad] (script form)")
    p.add_argument("--beta", default="20", help="bend angle [deg], default 20")
    p.add_argument("--zeta", default="0", help="damping ratio c/(2 sqrt(kJ)), default 0")
    p.add_argument("--bands", action="store_true", help="unstable bands (script form)")
    p.add_argument("--rmin", default="0.3", help="lowest r = Omega/omega_n, default 0.3")
    p.add_argument("--rmax", default="1.6", help="highest r, default 1.6")
    p.add_argument("--torque", default="1", help="transmitted torque T1 [N m] for loads, default 1")
    p.add_argument("--spacing", default="0.1", help="bearing spacing [m] for loads, default 0.1")
    p.add_argument("--r-response", default="0.5", help="r of the time response, default 0.5")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--out", help="output folder (CASE form)")
    return p


def run(args) -> int:
    """Run the ``drive`` subcommand; InputError for bad input (the CLI prints it, exit 2),
    every argument and the output folder checked before any work."""
    beta = bend_angle("beta", args.beta)
    zeta = positive("zeta", args.zeta, allow_zero=True)
    r_min, r_max = positive("rmin", args.rmin), positive("rmax", args.rmax)
    if r_max <= r_min:
        raise InputError(f"rmax: a number > rmin ({r_min:g}), got {args.rmax}")
    if args.case is not None:
        out = out_directory(args.out or ".", "the drive's CSV tables and PNG figures")
        loads = (positive("r-response", args.r_response), positive("torque", args.torque),
                 positive("spacing", args.spacing))
    chain = JointChain.single(beta)
    if args.case is None:
        if args.J is None or args.k is None:
            raise InputError("drive: a CASE or both --J and --k, got neither")
        J, k = positive("J", args.J), positive("k", args.k)
        drive = Drive(J, k, chain, damping=2.0 * zeta * math.sqrt(k * J))
    else:
        drive = drive_from_case(args.case, math.degrees(beta),
                                0.0 if args.J is None else positive("J", args.J), zeta)
    bands = unstable_bands(chain, zeta, r_min, r_max)
    summary = {"omega_n": drive.omega_n, "bands": [b.to_dict() for b in bands]}
    if args.case is not None:
        summary["source"] = {key: (float(v) if isinstance(v, (float, np.floating)) else v)
                             for key, v in drive.source.items()}
        tables, figures = outputs(drive, chain, zeta, r_min, r_max, bands,
                                  math.degrees(beta), *loads)
        write_set({**{out / f"{name}.csv": lambda tmp, t=table: t.to_csv(
                          tmp, index=False, float_format="%.10g") for name, table in tables.items()},
                   **{out / f"{name}.png": lambda tmp, f=fig: f.savefig(tmp, format="png", dpi=120)
                      for name, fig in figures.items()}})
    if args.format == "json":
        print(json.dumps(summary))
    else:
        print(f"omega_n = {drive.omega_n:.6g} rad/s, beta = {math.degrees(beta):g} deg, zeta = {zeta:g}")
        for b in bands:
            where = f", {b.branch}" if b.branch else ""
            print(f"{b.kind:>10}  r {b.r_low:.6f} … {b.r_high:.6f}  (ends: {' / '.join(b.ends)}{where})")
    return 0
