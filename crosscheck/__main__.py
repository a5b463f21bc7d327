"""``python -m crosscheck {all,list,GROUP}``: run check groups and write the report."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

# One BLAS thread unless the caller chose otherwise, set before numpy loads: on this 2-core
# machine threaded OpenBLAS made the small dense eigen-solves 3–6× slower under load, and the
# thread count changes the round-off of the lowest modes by up to 5e-8 — above the baseline's
# 1e-9 — so the baseline is made and checked with the same single thread.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

from crosscheck.group import GroupOptions
from crosscheck.report import (DEFAULT_BASELINE, DEFAULT_OUT, GROUPS, compare_with_baseline,
                               load_baseline, progress, run_group, update_baseline, write_report)
from ujfe.cli import OneLineParser
from ujfe.errors import InputError


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="python -m crosscheck",
                           description="Cross-checks of ujfe against exudyn, Pinocchio and closed forms.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    sub.add_parser("list", help="the groups and their checks")
    for name, (_, description) in {"all": ((), "every group"), **GROUPS}.items():
        p = sub.add_parser(name, help=description)
        p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                       help="report folder (default reports/latest)")
        p.add_argument("--baseline", type=Path, default=DEFAULT_BASELINE,
                       help="baseline folder (default reports/baseline)")
        p.add_argument("--update-baseline", action="store_true",
                       help="accept this run's native quantities as the new baseline")
        p.add_argument("--verbose", action="store_true", help="progress lines even when not a terminal")
        p.add_argument("--quick", action="store_true", help="reduced sampling (for tests)")
        p.add_argument("--alpha", type=float, nargs="+", metavar="DEG",
                       help="kinematics: shaft angles [deg] (default 0 20 27 33 40 60)")
        p.add_argument("--case", nargs="+", metavar="NAME", help="modal: cases (default case1 … case4)")
    return parser


def list_groups() -> None:
    import importlib
    for name, (modules, description) in GROUPS.items():
        print(f"{name}: {description}")
        for module_name in modules:
            try:
                checks = getattr(importlib.import_module(module_name), "CHECKS", [])
            except Exception as error:
                print(f"  (cannot import {module_name}: {type(error).__name__}: {error})")
                continue
            for pattern, what in checks:
                print(f"  {pattern:<44} {what}")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "list":
        list_groups()
        return 0
    names = list(GROUPS) if args.command == "all" else [args.command]
    options = GroupOptions(quick=args.quick, alpha_deg=tuple(args.alpha) if args.alpha else None,
                           cases=tuple(args.case) if args.case else None)
    show = args.verbose or sys.stderr.isatty()
    try:
        validate(options)
        baseline = None if args.update_baseline else load_baseline(args.baseline)
        runs = []
        for index, name in enumerate(names, start=1):
            runs.append(run_group(name, options))
            if show:
                progress(runs[-1], index, len(names))
    except InputError as error:
        sys.stderr.write(f"{error}\n")
        return 2
    if args.update_baseline:
        path = update_baseline(args.baseline, runs)
        baseline = load_baseline(args.baseline)
        if show:
            sys.stderr.write(f"baseline updated: {path}\n")
    regression_checks, regressions = compare_with_baseline(runs, baseline,
                                                           complete=options == GroupOptions())
    summary = write_report(args.out, runs, regression_checks, regressions)
    if show:
        verdict = "PASS" if summary["passed"] else "FAIL"
        sys.stderr.write(f"{verdict}: report in {args.out}/summary.md\n")
    return 0 if summary["passed"] else 1


def validate(options: GroupOptions) -> None:
    """Reject bad options before any group runs (so nothing is written)."""
    from ujfe.cases import builtin_cases
    from ujfe.kinematics import alpha_from_degrees

    for alpha in options.alpha_deg or ():
        alpha_from_degrees(alpha)
    for case in options.cases or ():
        if case not in builtin_cases():
            raise InputError(f"case: one of {', '.join(builtin_cases())}, got {case!r}")


if __name__ == "__main__":
    sys.exit(main())
