"""What the ``python -m ujfe`` commands share: the one-line parser, the case options and
the ``--out`` checks, made before any work.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import ujfe
from ujfe.errors import InputError
from ujfe.fe.element import BEAM_THEORIES
from ujfe.fe.mesh import SUPPORT_KINDS
from ujfe.io.files import check_file_target, write_atomically
from ujfe.validate import writable_folder


class OneLineParser(argparse.ArgumentParser):
    """argparse whose usage errors are one line and exit 2."""

    def error(self, message: str):
        sys.stderr.write(f"{self.prog}: {message}\n")
        raise SystemExit(2)


def add_model_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="a TOML case file or a built-in name (case1 … case4, seed1 … seed4)")
    parser.add_argument("--beam", choices=BEAM_THEORIES, default="timoshenko",
                        help="beam theory (default timoshenko; euler-bernoulli is the study's)")
    parser.add_argument("--alpha", type=float, default=None, metavar="DEG",
                        help="shaft inclination α [deg], in [0, 90) (default: the case's, 0)")
    parser.add_argument("--psi", type=float, default=None, metavar="DEG",
                        help="input angle ψ [deg] (default: the case's, 0)")
    parser.add_argument("--output-end", choices=SUPPORT_KINDS, default=None,
                        help="support of the output shaft's end (default: the case's)")


def model_from_args(args) -> ujfe.Model:
    changes = {k: v for k, v in (("alpha_deg", args.alpha), ("psi_deg", args.psi),
                                 ("output_end", args.output_end)) if v is not None}
    return ujfe.load_case(args.case, beam=args.beam, **changes)


def check_out_file(out: str | None) -> None:
    """Refuse a bad ``--out`` file before any work (``check_file_target``)."""
    if out == "":                          # Path("") is ".", the working folder
        raise InputError("out: a file path, got ''")
    if out is not None:
        check_file_target(Path(out))


def emit(text: str, out: str | None) -> None:
    if out is None:
        sys.stdout.write(text)
    else:
        write_atomically(Path(out), lambda tmp: tmp.write_text(text))


def out_directory(out: str, files: str) -> Path:
    """``--out`` of a command writing several files: an existing writable directory or a
    new path that can be made; refused before any work."""
    path = Path(out)
    if not out or (path.exists() and not path.is_dir()):
        raise InputError(f"out: a directory for {files}, got {out!r}")
    writable_folder(path, "out", out)
    return path
