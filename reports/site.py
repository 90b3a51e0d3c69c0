"""The static results site of an archive: a leaderboard per problem class (success, median gap to f_L, charged
cost), one page per solver, and a link to each archived store's own report; offline HTML like the report."""
import re

import pandas as pd

from roverbench.reports.artifact import Options
from roverbench.reports.data.aggregate import converged, gap_to_bound
from roverbench.reports.data.classes import CLASSES
from roverbench.reports.data.numbers import percent, sig
from roverbench.reports.data.targets import for_options
from roverbench.reports.page import STYLE, esc

COLUMNS = ("Solver", "Runs", "Success [%]", "Gap to f_L, median [%]", "Charged evaluations, median")


def slug(label):
    """A file name for a solver label ('quasi-newton [suite]' -> 'quasi-newton-suite')."""
    return re.sub(r"[^A-Za-z0-9_.+-]+", "-", str(label)).strip("-") or "solver"


def scores(runs, tau):
    """Per label: runs, success rate (Moré–Wild within tau of f_L, a failed run a miss), median gap to f_L over the
    feasible runs and median charged evaluations; best first (success, then gap)."""
    table = runs.assign(_ok=converged(runs, tau).to_numpy(), _gap=gap_to_bound(runs).to_numpy())
    rows = [{"label": label, "runs": len(rows), "success": rows["_ok"].mean(), "gap": rows["_gap"].median(),
             "charged": rows["charged"].median()} for label, rows in table.groupby("label", observed=True)]
    frame = pd.DataFrame(rows, columns=["label", "runs", "success", "gap", "charged"])
    return frame.sort_values(["success", "gap"], ascending=[False, True], na_position="last", ignore_index=True)


def table_html(frame, first="Solver", link=True):
    """An HTML table of scores, each solver linking to its page when `link`."""
    head = "".join(f"<th>{esc(c)}</th>" for c in (first, *COLUMNS[1:]))
    body = []
    for r in frame.itertuples(index=False):
        name = f'<a href="solvers/{slug(r.label)}.html">{esc(r.label)}</a>' if link else esc(r.label)
        cells = [name, esc(r.runs), esc(percent(r.success)), esc(percent(r.gap)),
                 esc(sig(r.charged))]
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def page(title, body):
    return (f"<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{esc(title)}</title><style>{STYLE}</style>"
            f"</head><body><h1>{esc(title)}</h1>{body}</body></html>")


def stores_html(stores, reports, prefix=""):
    """The archived stores, each linking to its report."""
    items = [f'<li><a href="{prefix}{reports[s["name"]]}">{esc(s["name"])}</a>: {esc(s["cells"])} cells, run '
             f'{esc(str(s["meta"].get("started_at") or "–")[:19])}</li>' for s in stores if s["name"] in reports]
    return f"<ul>{''.join(items)}</ul>"


def build_site(store, out, reports, options=None):
    """Write index.html and solvers/*.html of the loaded StoreTables `store` under `out`; `reports` maps a store's
    name to its report's index.html relative to `out`. Returns the files written, relative to out."""
    options = options or Options()
    runs = for_options(store, options).runs
    sections = []
    for cls, title in CLASSES.items():
        at = runs[runs["problem_class"] == cls]
        if len(at):
            sections.append(f'<section id="class-{cls}"><h2>{esc(title)}</h2>'
                            f"{table_html(scores(at, options.tau))}</section>")
    intro = (f"<p class=\"caption\">Success: the final point is feasible and within τ = {options.tau:g} of f_L (the "
             "best any archived store found on the terrain and N) by the Moré–Wild test; a failed run is a miss. "
             "Gap to f_L: median over the feasible runs. Charged evaluations: values plus gradients at their "
             "declared cost.</p>")
    files = []
    out.mkdir(parents=True, exist_ok=True)
    (out / "index.html").write_text(page("Results archive", intro + "".join(sections) + "<h2>Stores</h2>"
                                         + stores_html(store.stores, reports)))
    files.append("index.html")
    (out / "solvers").mkdir(exist_ok=True)
    for label, rows in runs.groupby("label", observed=True):
        parts = []
        for cls, title in CLASSES.items():
            at = rows[rows["problem_class"] == cls]
            if len(at):
                by_n = pd.concat([scores(group, options.tau).assign(label=f"N = {n}")
                                  for n, group in at.groupby("n")], ignore_index=True)
                parts.append(f"<h2>{esc(title)}</h2>{table_html(by_n, 'N', link=False)}")
        held = [s for s in store.stores if s["name"] in set(rows["store"])]
        name = f"solvers/{slug(label)}.html"
        (out / name).write_text(page(str(label), '<p><a href="../index.html">all solvers</a></p>' + "".join(parts)
                                     + "<h2>Stores</h2>" + stores_html(held, reports, "../")))
        files.append(name)
    return files
