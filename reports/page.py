"""The offline index.html: warnings, findings, run metadata, notes, then every table and figure (relative links,
no fetch)."""
import html
import json

import numpy as np

from roverbench.reports.data.numbers import sig

STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1250px;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.85em;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .5em}
th{background:#f0f0f0;text-align:left}img{max-width:100%;border:1px solid #ddd}
.note{color:#8a4b00;background:#fff5e6;padding:.3em .6em;border-left:3px solid #e69500}
.caption{color:#444;font-size:.9em}pre{background:#f7f7f7;padding:.6em;overflow:auto;font-size:.8em}
nav a{margin-right:1em}
.warning{color:#fff;background:#b00020;padding:.5em .8em;font-weight:600}
#findings{background:#f3f7fb;border-left:4px solid #2b6cb0;padding:.2em 1em}#findings li{margin:.3em 0}
"""


def esc(value):
    """HTML-escaped text of any value."""
    return html.escape(str(value))


def meta_rows(meta):
    """Table rows for the scalar metadata; long or nested values go in <details> blocks below it."""
    rows, blocks = [], []
    for key, value in meta.items():
        if isinstance(value, (dict, list)):
            blocks.append(f"<details><summary>{esc(key)}</summary><pre>{esc(json.dumps(value, indent=1))}</pre>"
                          "</details>")
        elif isinstance(value, str) and "\n" in value:
            blocks.append(f"<details><summary>{esc(key)}</summary><pre>{esc(value)}</pre></details>")
        else:
            shown = sig(value, 4) if isinstance(value, float) else value
            rows.append(f"<tr><th>{esc(key)}</th><td>{esc(shown)}</td></tr>")
    return "".join(rows), "".join(blocks)


def store_summary(store):
    """Rows describing what the store holds."""
    runs = store.runs
    seeds = runs["terrain_seed"].dropna()
    facts = {"store": store.path, "cells": len(runs), "solvers": ", ".join(store.labels),
             "N values": ", ".join(str(n) for n in sorted(runs["n"].unique())),
             "terrains": runs["instance"].nunique(),
             "terrain seeds": ", ".join(str(int(s)) for s in np.unique(seeds)) if len(seeds) else "–",
             "statuses": ", ".join(f"{k}: {v}" for k, v in runs["status"].value_counts().sort_index().items()),
             "trace rows": len(store.traces), "iterate rows": len(store.iterates)}
    return "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in facts.items())


def section(artifact):
    """One artifact: title, caption, note, then the image (linking the SVG) or the table, and file links."""
    parts = [f'<h2 id="{esc(artifact.name)}">{esc(artifact.title)}</h2>']
    if artifact.caption:
        parts.append(f'<p class="caption">{esc(artifact.caption)}</p>')
    if artifact.note:
        parts.append(f'<p class="note">{esc(artifact.note)}</p>')
    png = [f for f in artifact.files if f.endswith(".png")]
    svg = [f for f in artifact.files if f.endswith(".svg")]
    if png:
        parts.append(f'<a href="{esc(svg[0] if svg else png[0])}"><img src="{esc(png[0])}" '
                     f'alt="{esc(artifact.title)}"></a>')
    parts.append(artifact.html)
    if artifact.files:
        parts.append("<p>files: " + " ".join(f'<a href="{esc(f)}">{esc(f)}</a>' for f in artifact.files) + "</p>")
    return "\n".join(parts)


def findings_block(warnings, lines):
    """The red warnings and the findings list shown first on the page."""
    red = "".join(f'<p class="warning">{esc(w)}</p>' for w in warnings)
    items = "".join(f"<li>{esc(line)}</li>" for line in lines)
    return red + (f'<section id="findings"><h2>Findings</h2><ul>{items}</ul></section>' if items else "")


def render(store, artifacts, notes, options, found):
    """The whole page as a string."""
    meta_table, meta_blocks = meta_rows(store.meta)
    title = store.meta.get("config_name") or store.meta.get("name") or store.path.name
    nav = " ".join(f'<a href="#{esc(a.name)}">{esc(a.name)}</a>' for a in artifacts)
    note_list = "".join(f"<li>{esc(n)}</li>" for n in notes)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>roverbench report: {esc(title)}</title>
<style>{STYLE}</style></head><body>
<h1>roverbench report: {esc(title)}</h1>
{findings_block(*found)}
<nav>{nav}</nav>
<h2 id="run">Run</h2>
<table>{store_summary(store)}{meta_table}</table>
{meta_blocks or '<p class="note">the store has no meta.json</p>'}
<details><summary>report options</summary><pre>{esc(json.dumps(options, indent=1))}</pre></details>
{f'<h2 id="notes">Notes</h2><ul>{note_list}</ul>' if note_list else ''}
{"".join(section(a) for a in artifacts)}
</body></html>
"""


def write_page(out, store, artifacts, options, found=((), ())):
    """Write index.html and report.json (the machine-readable list of artifacts, warnings and findings) into `out`;
    `found` is (warnings, findings)."""
    notes = list(store.notes) + [f"{a.name}: {a.note}" for a in artifacts if a.note]
    (out / "index.html").write_text(render(store, artifacts, notes, options, found), encoding="utf-8")
    manifest = {"store": str(store.path), "options": options, "warnings": list(found[0]),
                "findings": list(found[1]), "notes": notes,
                "artifacts": [{"name": a.name, "kind": a.kind, "title": a.title, "files": a.files, "note": a.note}
                              for a in artifacts]}
    (out / "report.json").write_text(json.dumps(manifest, indent=1))
    return "index.html"
