"""Build the whole report of one store: every figure and table, then the page."""
from dataclasses import asdict
from pathlib import Path

from . import convergence, ecdf, profiles
from .artifact import Options
from .fig_paths import fig2, fig3
from .fig_vs_n import fig4, fig5, fig_gap
from .page import write_page
from .store import load_store
from .style import solver_colors
from .tables import best_known_check, status_table, table2

TABLES = (table2, best_known_check, status_table)
FIGURES = (fig2, fig3, fig4, fig5, fig_gap, convergence.figure, profiles.figure, profiles.data_figure,
           ecdf.figure)
EXTENSIONS = ("png", "svg", "csv", "md")


def remove_stale(out, artifact):
    """Delete files a previous report wrote for an artifact that this one skips."""
    for ext in EXTENSIONS:
        (out / f"{artifact.name}.{ext}").unlink(missing_ok=True)


def build_report(store_dir, out_dir=None, options=None):
    """Read the store at `store_dir` and write the report to `out_dir` (default store_dir/report); returns artifacts."""
    options = options or Options()
    store = load_store(store_dir)
    out = Path(out_dir) if out_dir else Path(store_dir) / "report"
    out.mkdir(parents=True, exist_ok=True)
    colors = solver_colors(store.labels)
    artifacts = [make(store, options, out) for make in TABLES]
    artifacts += [make(store, options, colors, out) for make in FIGURES]
    for artifact in artifacts:
        if artifact.skipped:
            remove_stale(out, artifact)
    write_page(out, store, artifacts, asdict(options))
    return artifacts
