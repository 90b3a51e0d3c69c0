"""Build the whole report of one store: findings, every table and figure, the class sections, then the page."""
from dataclasses import asdict
from pathlib import Path

from roverbench.reports.artifact import Options
from roverbench.reports.data.store import StoreTables, load_store
from roverbench.reports.data.targets import for_options
from roverbench.reports.page import write_page
from roverbench.reports.sections import (
    class_sections,
    convergence,
    formulations,
    left_out,
    model_error,
    overhead,
    scale,
    success_by_terrain,
    timing,
)
from roverbench.reports.sections.best_known import best_known_check
from roverbench.reports.sections.fig_gap import fig_gap
from roverbench.reports.sections.fig_paths import fig2, fig3
from roverbench.reports.sections.fig_vs_n import fig4, fig5
from roverbench.reports.sections.findings import findings
from roverbench.reports.sections.tables import status_table, table2
from roverbench.reports.sections.targets_table import targets_table
from roverbench.reports.style import solver_colors
from roverbench.reports.table_io import caption_markdown

TABLES = (table2, success_by_terrain.table, best_known_check, targets_table, status_table)
FIGURES = (fig2, fig3, fig4, fig5, fig_gap, convergence.figure)
# written only when the store has what they show
OPTIONAL = (*class_sections.NAMES, model_error.NAME, overhead.NAME, timing.NAME, scale.NAME, *left_out.NAMES,
            *formulations.NAMES)
EXTENSIONS = ("png", "svg", "csv", "md")


def remove_stale(out, name):
    """Delete the files a previous report wrote under `name`, which this one does not write."""
    for ext in EXTENSIONS:
        (out / f"{name}.{ext}").unlink(missing_ok=True)


def build_report(store_dir, out_dir=None, options=None):
    """Read the store at `store_dir` (or take loaded StoreTables: one store or several) and write the report to
    `out_dir` (default store_dir/report); returns the artifacts."""
    options = options or Options()
    loaded = store_dir if isinstance(store_dir, StoreTables) else load_store(store_dir, options.every_cell)
    store = for_options(loaded, options)
    out = Path(out_dir) if out_dir else store.path / "report"
    out.mkdir(parents=True, exist_ok=True)
    colors = solver_colors(store.labels)
    artifacts = left_out.artifacts(store, out) + [make(store, options, out) for make in TABLES]
    artifacts += class_sections.artifacts(store, options, colors, out) + model_error.artifacts(store, options, out)
    artifacts += [make(store, options, colors, out) for make in FIGURES]
    artifacts += formulations.figures(store, options, colors, out)     # profiles and ECDFs, a formulation apart
    artifacts += overhead.artifacts(store, options, colors, out) + timing.artifacts(store, options, out)
    artifacts += scale.artifacts(store, options, colors, out)
    written = {a.name for a in artifacts if not a.skipped}
    for name in [a.name for a in artifacts] + list(OPTIONAL):
        if name not in written:
            remove_stale(out, name)
    for artifact in artifacts:
        caption_markdown(out, artifact)
    write_page(out, store, artifacts, asdict(options), findings(store, options))
    return artifacts
