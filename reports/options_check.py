"""Report options checked against the store: each one that does not match it, with what the report does instead."""
from roverbench.reports.data.aggregate import nearest_n


def listed(values):
    """'3, 6, 10'."""
    return ", ".join(str(v) for v in values)


def mismatches(store, options):
    """(flag, one-line message) for every option that names an N, solver or terrain seed the store lacks."""
    runs = store.runs
    ns = sorted(int(n) for n in runs["n"].unique())
    found = []
    if options.paths_n not in ns:
        found.append(("--paths-n", f"N = {options.paths_n} is not in the store (its N: {listed(ns)}); Table 2, the "
                      "paths, the convergence figure and the best-known check use "
                      f"N = {nearest_n(ns, options.paths_n)}"))
    if options.iterations_n not in ns:
        found.append(("--iterations-n", f"N = {options.iterations_n} is not in the store (its N: {listed(ns)}); "
                      "fig3 is skipped"))
    solvers = sorted(set(runs["solver"].str.split("[").str[0]) | set(store.labels))
    if options.iterations_solver not in solvers:
        found.append(("--iterations-solver", f"solver {options.iterations_solver!r} is not in the store (its "
                      f"solvers: {listed(solvers)}); fig3 is skipped"))
    seeds = sorted(int(s) for s in runs["terrain_seed"].dropna().unique())
    if options.terrain_seed is not None and options.terrain_seed not in seeds:
        found.append(("--terrain-seed", f"terrain seed {options.terrain_seed} is not in the store (its seeds: "
                      f"{listed(seeds) or 'none'}); fig2 and fig3 draw the first terrain"))
    return found
