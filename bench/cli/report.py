"""`roverbench report STORE [STORE ...] [--against archive:NAME]`: figures, tables and index.html from one results
store or several."""
import sys
from pathlib import Path

CHECKED = {"--paths-n": "paths_n", "--iterations-n": "iterations_n", "--iterations-solver": "iterations_solver",
           "--terrain-seed": "terrain_seed"}   # flags checked against the store (given: error; default: warning)


def add_arguments(p):
    """The `report` subcommand's arguments."""
    p.description = __doc__.split(": ", 1)[1]
    p.add_argument("stores", nargs="+", metavar="STORE",
                   help="results store (runs/, traces/, iterates/, meta.json), or archive:NAME; several are joined "
                        "by problem key, each solver labelled with its store where names clash")
    p.add_argument("--against", action="append", default=[], metavar="STORE",
                   help="a store to compare against (archive:NAME or a directory), repeatable: only the problems the "
                        "reported stores ran count")
    p.add_argument("--archive", type=Path, metavar="DIR",
                   help="the results archive that archive:NAME names a store of (default results/archive)")
    p.add_argument("--all-cells", action="store_true",
                   help="also cover the stored cells that are not in the config of their store's last run")
    p.add_argument("--out", type=Path, metavar="REPORT_DIR", help="output directory (default STORE/report of the "
                   "first store)")
    p.add_argument("--paths-n", type=int, help="N of fig2_paths, table2, convergence, best-known check (default 6)")
    p.add_argument("--iterations-n", type=int, help="N of fig3_iterations (default 10)")
    p.add_argument("--iterations-solver", help="solver whose iterates fig3 draws (default quasi-newton)")
    p.add_argument("--terrain-seed", type=int, help="terrain of fig2/fig3 (default: the lowest seed)")
    p.add_argument("--tau", type=float, default=1e-3, help="Moré–Wild tolerance of success and the profiles")
    p.add_argument("--reach-rtol", type=float, default=1e-3,
                   help="relative excess within which a solver counts as having reached the best-known optimum")
    p.add_argument("--grad-cost", type=float, metavar="G",
                   help="for rows of an older store without a charged count: value evaluations charged per exact "
                        "gradient on top of its value (default: meta.json's grad_cost, measured by the run; else 1)")
    p.add_argument("--leave-one-out", action="store_true",
                   help="judge each solver against the best path of the other solvers and the reference, never "
                        "against its own runs")
    p.set_defaults(func=handler)


def options_of(args):
    """The report Options of the parsed flags (defaults where a flag is absent); bad values raise ValueError."""
    from roverbench.reports import Options
    for flag in ("--paths-n", "--iterations-n"):
        value = getattr(args, CHECKED[flag])
        if value is not None and value < 1:
            raise ValueError(f"{flag} must be >= 1, got {value}")
    if not 0 < args.tau < 1:
        raise ValueError(f"--tau must be in (0, 1), got {args.tau}")
    if args.reach_rtol < 0:
        raise ValueError(f"--reach-rtol must be >= 0, got {args.reach_rtol}")
    if args.grad_cost is not None and not args.grad_cost >= 0:
        raise ValueError(f"--grad-cost must be >= 0, got {args.grad_cost}")
    given = {field: getattr(args, field) for field in CHECKED.values() if getattr(args, field) is not None}
    return Options(**given, tau=args.tau, reach_rtol=args.reach_rtol, grad_cost=args.grad_cost,
                   leave_one_out=args.leave_one_out, every_cell=args.all_cells)


def handler(args):
    """Build the report and print where it is. An option the store does not match is an error when given (exit 2)
    and a printed warning when it is the default."""
    from roverbench.bench.results.archive import DEFAULT_DIR
    from roverbench.reports import build_report
    from roverbench.reports.data.sources import resolve
    from roverbench.reports.data.store import load_stores
    from roverbench.reports.options_check import mismatches
    options = options_of(args)
    archive = args.archive or DEFAULT_DIR
    found = [resolve(spec, archive) for spec in args.stores]
    found += [resolve(spec, archive, against=True) for spec in args.against]
    store = load_stores(found, options.every_cell)
    for line in store.warnings:
        print(f"roverbench: warning: {line}", file=sys.stderr)
    for flag, message in mismatches(store, options):
        if getattr(args, CHECKED[flag]) is not None:
            raise ValueError(f"{flag}: {message}")
        print(f"roverbench: warning: {message}", file=sys.stderr)
    artifacts = build_report(store, args.out, options)
    out = args.out or store.path / "report"
    for a in artifacts:
        print(f"{a.name:24s} {a.note if a.skipped else ', '.join(a.files)}")
    print(f"report: {out / 'index.html'}")
    return 0
