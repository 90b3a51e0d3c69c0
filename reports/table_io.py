"""Writing tables: raw CSV, the shown frame as Markdown, and as an escaped HTML table for the page."""
import html

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.csv as arrow_csv


def to_markdown(frame):
    """A GitHub-flavoured Markdown table of the frame's string values."""
    def cell(v):
        return "" if v is None or (isinstance(v, float) and np.isnan(v)) else str(v).replace("|", "\\|")
    lines = ["| " + " | ".join(cell(c) for c in frame.columns) + " |", "|" + "---|" * len(frame.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def to_html(frame):
    """An HTML table of the frame's values, escaped."""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in frame.columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape('' if pd.isna(v) else str(v))}</td>" for v in row) + "</tr>"
                   for row in frame.itertuples(index=False))
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def write_csv(frame, path):
    """The frame as CSV, its index left out: pyarrow's writer (a tenth of pandas' time on the runtime ECDF's
    10^6 rows), pandas' where a column holds values arrow cannot type."""
    try:
        table = pa.Table.from_pandas(frame, preserve_index=False)
    except (pa.ArrowInvalid, pa.ArrowTypeError, pa.ArrowNotImplementedError):
        frame.to_csv(path, index=False)
        return
    arrow_csv.write_csv(table, path, arrow_csv.WriteOptions(quoting_style="needed"))


def write_table(data, out, name, shown=None, markdown=True):
    """Write `name`.csv (raw numbers) and, unless markdown=False, `name`.md (the shown frame); returns the files."""
    write_csv(data, out / f"{name}.csv")
    files = [f"{name}.csv"]
    if markdown:
        (out / f"{name}.md").write_text(to_markdown(data if shown is None else shown))
        files.append(f"{name}.md")
    return files


def caption_markdown(out, artifact):
    """Put the artifact's title and scope line above each Markdown table it wrote and its caption below, so that
    the .md file read alone says what its numbers cover."""
    for name in artifact.files:
        if not name.endswith(".md"):
            continue
        path = out / name
        title = artifact.title if artifact.title.endswith((".", "?", ")")) else f"{artifact.title}."
        head = f"**{title}** {artifact.scope}." if artifact.scope else f"**{title}**"
        tail = f"\n{artifact.caption}\n" if artifact.caption else ""
        path.write_text(f"{head}\n\n{path.read_text()}{tail}")
