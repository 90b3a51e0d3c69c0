"""The line that ties a table's numbers to what they were computed over: which terrains, which N, how many runs."""
from roverbench.reports.data.aggregate import instance_order

LISTED = 4      # terrains named before the line gives their count and the first and last only


def covered(runs, what="runs"):
    """'3 terrains (gaussian seed 0, gaussian seed 1, gaussian seed 2), N = 6, 21 runs of 7 solvers': the terrains
    (in report order), the N values and the rows (`what` they are) of a table's runs."""
    if runs.empty:
        return f"no {what}"
    order = instance_order(runs)
    names = runs.drop_duplicates("instance").set_index("instance").loc[order, "instance_label"].tolist()
    shown = ", ".join(names) if len(names) <= LISTED else f"{names[0]} … {names[-1]}"
    ns = sorted(int(n) for n in runs["n"].unique())
    labels = runs["label"].nunique() if "label" in runs else 0
    return (f"{len(names)} terrain{'s' if len(names) != 1 else ''} ({shown}), N = {', '.join(map(str, ns))}, "
            f"{len(runs)} {what}" + (f" of {labels} solver{'s' if labels != 1 else ''}" if labels else ""))
