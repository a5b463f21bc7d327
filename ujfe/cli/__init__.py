"""``python -m ujfe``: modal analysis, the case table, model export, FRFs, the joint's D(ω).

Bad input of any kind ends in one line on stderr naming the argument or field and what is
allowed, exit code 2, and nothing written. The commands live in ``modal`` (cases, modal,
export, shapes, sweep, grid), ``dynamics`` (frf, superelement, dynstiff) and ``drive``
(the turning drive); ``common`` holds what they share.
"""
from __future__ import annotations

import argparse
import signal
import sys
import warnings

import numpy as np

from ujfe.cli import drive, dynamics, modal
from ujfe.cli.common import OneLineParser
from ujfe.errors import InputError

__all__ = ["OneLineParser", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="python -m ujfe", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    modal.add_parsers(sub)
    dynamics.add_parsers(sub)
    drive.add_parser(sub).set_defaults(run=drive.run)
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
