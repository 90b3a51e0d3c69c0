"""Runs whose wall time is far above their processor time: the clock ran while the run waited for a core or
compiled code, so their times are not the solver's. Listed so that no speed verdict rests on them unseen."""
import numpy as np
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.numbers import sig
from roverbench.reports.table_io import to_html, write_table

NAME = "wall_vs_cpu"
WAIT_RATIO = 1.5     # wall time above this multiple of the processor time is waiting, not solving


def not_the_solvers(runs):
    """The runs whose wall time exceeds WAIT_RATIO times their processor time (both measured), worst first."""
    wall, cpu = runs["wall_time"], runs["cpu_time"]
    with np.errstate(invalid="ignore", divide="ignore"):
        flagged = runs[np.isfinite(wall) & np.isfinite(cpu) & (cpu > 0) & (wall > WAIT_RATIO * cpu)]
    return flagged.assign(ratio=flagged["wall_time"] / flagged["cpu_time"]).sort_values("ratio", ascending=False)


def artifacts(store, options, out):
    """The table of such runs, or nothing when the store has none."""
    flagged = not_the_solvers(store.runs)
    if flagged.empty:
        return []
    raw = pd.DataFrame({"solver": flagged["label"].astype(str), "key": flagged["key"],
                        "terrain": flagged["instance_label"], "n": flagged["n"], "seed": flagged["seed"],
                        "status": flagged["status"], "wall_time": flagged["wall_time"],
                        "cpu_time": flagged["cpu_time"], "ratio": flagged["ratio"]})
    shown = pd.DataFrame({"Solver": raw["solver"], "Terrain": raw["terrain"], "N": raw["n"], "Seed": raw["seed"],
                          "Status": raw["status"], "Wall time [s]": raw["wall_time"].map(lambda v: sig(v, 3)),
                          "Processor time [s]": raw["cpu_time"].map(lambda v: sig(v, 3)),
                          "Wall / processor": raw["ratio"].map(lambda v: f"{v:.1f}×")})
    return [Artifact(NAME, "table", f"Runs whose time is not the solver's ({len(raw)} of {len(store.runs)})",
                     f"Runs whose wall time is more than {WAIT_RATIO:g}× the processor time they used. A solve runs "
                     "on one core, so the difference is time spent waiting for a processor (another process held "
                     "it) or compiling code: their computation times and times to target overstate the solver's.",
                     write_table(raw, out, NAME, shown), html=to_html(shown),
                     scope=f"{len(raw)} listed of {covered(store.runs)}")]
