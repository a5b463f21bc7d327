"""Check group ``campaign``: a randomised cross-engine campaign over the joint's design space.

``N`` geometries (default ``DEFAULT_N`` = 8, option ``--n``) are drawn from a seeded generator
(``--seed``, default ``SEED``) over the ``DESIGN`` ranges — rectangular yokes of any aspect,
hollow shafts, inclined joints at any input angle, free or elastic output bearings — each a
valid ``JointParameters`` (a draw that breaks a rule is drawn again, the count reported).
Each is rebuilt in exudyn from its mesh's topology and its parameters
(``crosscheck.engines.exudyn_beams.rebuild``) on the mesh levels ``LEVELS`` and gated like the
modal group (``crosscheck.compare.flexible``): both engines' zero-mode counts against the
mobility of the topology, the first ``N_MODES`` elastic frequencies (Richardson-extrapolated,
0.1 %) and the MAC (>= 0.99). Ids ``campaign.geomNNN.*``.

The geometries are independent tasks: with ``--scheduler tcp://host:port`` they run on that
Dask cluster (``ujfe.analysis.cluster``), at any size; otherwise one after another in the
group's own process (inside ``crosscheck all`` the groups already run concurrently). The
report lists the worst configurations with their parameters and each one's case file, ready
to be saved and rerun (``python -m crosscheck modal`` takes built-in names; ``python -m ujfe``
takes the file).
"""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from crosscheck.compare.flexible import (
    SPARE_MODES,
    add_exudyn_modes,
    exudyn_available,
    mechanism_row,
    mode_rows,
    reason,
    track_modes,
    ujfe_modes,
)
from crosscheck.core.group import GroupOptions, GroupResult
from crosscheck.core.records import Check, error_ratio, error_row
from crosscheck.core.registry import Group, Option
from ujfe.analysis.cluster import check_scheduler, dask_client, map_tasks
from ujfe.errors import InputError
from ujfe.joint.cases import case_text
from ujfe.joint.parameters import JointParameters
from ujfe.validate import integer

NAME = "campaign"
DEFAULT_N = 8
MAX_N = 100_000
SEED = 20261212
LEVELS = (1, 2, 4)          # the modal group's quick ladder: 10 modes resolve on it
N_MODES = 10
WORST_LISTED = 5
#: (low, high) of each drawn field, uniform; lengths in m, angles in deg. Wide but
#: joint-like: a yoke root clears half the pin, the pin spans the shafts (resampled if not).
DESIGN = {
    "input_shaft_length": (0.4, 1.2), "output_shaft_length": (0.4, 1.2),
    "cross_pin_length": (0.03, 0.08), "yoke_offset": (0.015, 0.05),
    "input_shaft_diameter": (0.008, 0.02), "output_shaft_diameter": (0.008, 0.02),
    "cross_pin_diameter": (0.003, 0.01), "yoke_width": (0.005, 0.025),
    "yoke_height": (0.005, 0.025), "alpha_deg": (0.0, 30.0), "psi_deg": (0.0, 90.0),
}
BORE_FRACTION = (0.0, 0.7)                 # of the diameter, each shaft; half the draws solid
SPRINGS = (1e3, 1e6)                       # N/m; rotational springs 1e-3 of them [N m/rad]
SHAFT_ELEMENT = 0.05                       # m: the shafts' element length on level 1
JOINT_ELEMENTS = (3, 4)                    # per yoke branch, per pin, on level 1
CHECKS = (
    ("campaign.geomNNN.mechanism_count.ujfe / .exudyn",
     "each engine's zero modes = the mobility of the topology, every level"),
    ("campaign.geomNNN.exudyn.modeNN", "first 10 elastic frequencies, Richardson from 1x/2x/4x, 0.1 %"),
    ("campaign.geomNNN.exudyn.modeNN.mac", "MAC (degenerate: subspace) >= 0.99 on the 4x mesh"),
)


def draw(n: int, seed: int = SEED) -> tuple[list[JointParameters], int]:
    """``n`` valid random geometries (``DESIGN``) and the number of draws it took."""
    rng = np.random.default_rng(seed)
    found, draws = [], 0
    while len(found) < n:
        draws += 1
        values = {k: float(rng.uniform(*bounds)) for k, bounds in DESIGN.items()}
        for shaft in ("input_shaft", "output_shaft"):
            solid = rng.random() < 0.5
            values[f"{shaft}_bore"] = 0.0 if solid else float(
                rng.uniform(*BORE_FRACTION) * values[f"{shaft}_diameter"])
        elastic = rng.random() < 0.5
        k = float(np.exp(rng.uniform(*np.log(SPRINGS))))
        values.update(output_end="elastic" if elastic else "free",
                      bearing_stiffness=(k, k, k, 1e-3 * k, 1e-3 * k, 1e-3 * k) if elastic
                      else (0.0,) * 6)
        values.update(
            input_shaft_elements=max(2, math.ceil(values["input_shaft_length"] / SHAFT_ELEMENT)),
            output_shaft_elements=max(2, math.ceil(values["output_shaft_length"] / SHAFT_ELEMENT)),
            yoke_branch_elements=JOINT_ELEMENTS[0], cross_pin_elements=JOINT_ELEMENTS[1])
        try:
            found.append(JointParameters(**values))
        except InputError:
            continue
    return found, draws


def geometry_rows(task: tuple[int, JointParameters]) -> dict:
    """Everything of one geometry (a Dask task): its gate rows, summary row and native
    values; an exudyn failure becomes error rows naming the reason."""
    index, params = task
    label = f"geom{index:03d}"
    started = time.perf_counter()
    changes = {name: getattr(params, name) for name in params.__dataclass_fields__}
    levels = [ujfe_modes("case1", level, N_MODES + SPARE_MODES, **changes) for level in LEVELS]
    native = {f"{NAME}.{label}.ujfe.{LEVELS[-1]}x.mode{k:02d}": float(f)
              for k, f in enumerate(levels[-1].ujfe_f[:N_MODES], start=1)}
    checks: list[Check] = [mechanism_row(NAME, label, levels, "ujfe")]
    missing = exudyn_available()
    try:
        if missing:
            raise RuntimeError(missing)
        for modes in levels:
            add_exudyn_modes(modes)
        rows, table, _ = mode_rows(NAME, label, track_modes(levels, N_MODES), levels)
        checks += [mechanism_row(NAME, label, levels, "exudyn")] + rows
        worst_diff = float(table["rel_diff"].abs().max())
    except Exception as failure:  # an engine failing is reported, never passed
        checks.append(error_row(f"{NAME}.{label}.exudyn.modes", NAME,
                                "natural frequencies [Hz], Richardson-extrapolated", "exudyn",
                                reason(failure), 1e-3))
        worst_diff = math.nan
    worst = max(checks, key=error_ratio)
    summary = {"geometry": label, **{k: v for k, v in changes.items() if k != "materials"},
               "worst_id": worst.id, "worst_error_over_tolerance": error_ratio(worst),
               "max_abs_rel_diff": worst_diff, "seconds": time.perf_counter() - started}
    return {"checks": checks, "summary": summary, "native": native,
            "toml": case_text(params, name=f"campaign-{label}",
                              description=f"campaign seed geometry {label}")}


def run_geometries(tasks: list[tuple[int, JointParameters]], scheduler: str | None) -> list:
    """``geometry_rows`` of every task, on the Dask cluster at ``scheduler`` or here."""
    if scheduler is None:
        return [("ok", geometry_rows(task)) for task in tasks]
    with dask_client(scheduler=scheduler) as client:
        return map_tasks(client, geometry_rows, tasks)


def run(options: GroupOptions) -> GroupResult:
    """The campaign of the options ``campaign_n`` (default ``DEFAULT_N``), ``campaign_seed``
    and ``scheduler``."""
    n = (options.get("campaign_n") or (DEFAULT_N,))[0]
    seed = (options.get("campaign_seed") or (SEED,))[0]
    scheduler = (options.get("scheduler") or (None,))[0]
    geometries, draws = draw(n, seed)
    outcome = run_geometries(list(enumerate(geometries)), scheduler)
    result = GroupResult()
    summaries, worst = [], []
    for index, (status, value) in enumerate(outcome):
        if status != "ok":
            result.checks.append(error_row(f"{NAME}.geom{index:03d}.task", NAME, "campaign task",
                                           "dask", value))
            continue
        result.checks += value["checks"]
        result.native.update(value["native"])
        summaries.append(value["summary"])
        worst.append((value["summary"]["worst_error_over_tolerance"], value["toml"],
                      value["summary"]["geometry"]))
    if summaries:
        table = pd.DataFrame(summaries).sort_values("worst_error_over_tolerance",
                                                     ascending=False, kind="stable")
        result.tables["campaign_geometries"] = table.reset_index(drop=True)
    result.notes.append(
        f"{n} geometries drawn with seed {seed} in {draws} draws (a draw breaking a rule of "
        f"the parameters is drawn again); levels {', '.join(f'{v}x' for v in LEVELS)}, "
        f"{N_MODES} elastic modes each.")
    for ratio, text, label in sorted(worst, key=lambda w: -w[0])[:WORST_LISTED]:
        result.notes.append(f"{label}, worst error / tolerance {ratio:.3g}; its case file:\n\n"
                            f"```toml\n{text}```")
    return result


def check_n(values: tuple) -> None:
    """InputError unless the count is an integer in [1, ``MAX_N``]."""
    for value in values:
        if integer("n", value) > MAX_N:
            raise InputError(f"n: an integer in [1, {MAX_N}], got {value}")


def check_schedulers(values: tuple) -> None:
    """InputError unless each address is one ``ujfe.analysis.cluster`` accepts."""
    for value in values:
        check_scheduler(value)


GROUP = Group(NAME, "randomised geometries (rectangular yokes, hollow shafts, inclined joints, "
                    "elastic bearings): ujfe vs exudyn", run, checks=CHECKS, order=60, cost=26,
              options=(Option("n", "campaign_n", f"random geometries (default {DEFAULT_N})",
                              "N", int, check_n),
                       Option("seed", "campaign_seed", f"seed of the draw (default {SEED})",
                              "SEED", int),
                       Option("scheduler", "scheduler", "run the geometries on this Dask "
                              "scheduler", "tcp://HOST:PORT", str, check_schedulers)))
