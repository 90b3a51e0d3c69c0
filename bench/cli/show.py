"""`roverbench show STORE --cell KEY | --failed`: stored cells in full, with the traceback of a failed one."""

FIELDS = ("problem", "problem_params", "n", "m", "solver", "solver_params", "solver_version", "seed", "gradient",
          "budget", "status", "message", "mission_time", "nfev", "ngev", "charged", "wall_time")
FAILED_STATUSES = ("error", "timeout", "infeasible")


def add_arguments(parser):
    parser.description = "Print stored cells in full: the problem, the solver and its options, the result, and the "\
                         "traceback of a cell whose plugin raised."
    parser.add_argument("store", metavar="STORE_DIR")
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--cell", metavar="KEY", help="one cell by its key (a unique prefix is enough)")
    which.add_argument("--failed", action="store_true", help="every cell whose status is error, timeout or infeasible")
    parser.set_defaults(func=handle)


def handle(args):
    from roverbench.bench.results.contract import StoreError, read_table

    table = read_table(args.store, "runs")
    if not table.num_rows:
        raise StoreError(f"{args.store}: no stored cells (not a roverbench store?)")
    runs = table.to_pandas()
    if args.failed:
        chosen = runs[runs["status"].isin(FAILED_STATUSES)]
    else:
        chosen = runs[runs["key"].str.startswith(args.cell)]
        if len(chosen) != 1:
            found = "no cell" if chosen.empty else f"{len(chosen)} cells"
            raise StoreError(f"{args.store}: {found} with a key starting {args.cell!r}")
    for _, row in chosen.iterrows():
        print(describe(row))
    if args.failed:
        print(f"{len(chosen)} failed cell(s) of {len(runs)}")
    return 0


def describe(row):
    """A cell as readable lines: its key, the fields that say what ran and how it ended, then its traceback."""
    lines = [f"cell {row['key']}"] + [f"  {field}: {row[field]}" for field in FIELDS if field in row]
    trace = row.get("traceback")
    if isinstance(trace, str) and trace:
        lines += ["  traceback:"] + [f"    {line}" for line in trace.rstrip().splitlines()]
    return "\n".join(lines)
