"""`roverbench report DIR [--out REPORT_DIR]`: figures, tables and index.html from a results store."""
from pathlib import Path


def register(subparsers):
    """Add the `report` subcommand."""
    p = subparsers.add_parser("report", help="write the figures, tables and index.html of a results store",
                              description=__doc__.split(": ", 1)[1])
    p.add_argument("store", type=Path, metavar="DIR", help="results store (runs/, traces/, iterates/, meta.json)")
    p.add_argument("--out", type=Path, metavar="REPORT_DIR", help="output directory (default DIR/report)")
    p.add_argument("--paths-n", type=int, default=6, help="N of fig2_paths, table2, convergence, best-known check")
    p.add_argument("--iterations-n", type=int, default=10, help="N of fig3_iterations")
    p.add_argument("--iterations-solver", default="quasi-newton", help="solver whose iterates fig3 draws")
    p.add_argument("--terrain-seed", type=int, help="terrain of fig2/fig3 (default: the lowest seed)")
    p.add_argument("--tau", type=float, default=1e-3, help="Moré–Wild tolerance of the performance profiles")
    p.add_argument("--reach-rtol", type=float, default=1e-3,
                   help="relative excess within which a scheme counts as having reached the best-known optimum")
    p.add_argument("--grad-cost", type=float, metavar="G",
                   help="value evaluations charged per exact gradient evaluation on top of its value "
                        "(default: meta.json's grad_cost, measured by the run; else 1)")
    p.set_defaults(func=handler)


def handler(args):
    """Build the report and print where it is; bad input raises (the CLI exits 2)."""
    from roverbench.reports import Options, build_report
    for flag, value in (("--paths-n", args.paths_n), ("--iterations-n", args.iterations_n)):
        if value < 1:
            raise ValueError(f"{flag} must be >= 1, got {value}")
    if not 0 < args.tau < 1:
        raise ValueError(f"--tau must be in (0, 1), got {args.tau}")
    if args.reach_rtol < 0:
        raise ValueError(f"--reach-rtol must be >= 0, got {args.reach_rtol}")
    if args.grad_cost is not None and not args.grad_cost >= 0:
        raise ValueError(f"--grad-cost must be >= 0, got {args.grad_cost}")
    options = Options(paths_n=args.paths_n, iterations_n=args.iterations_n, iterations_solver=args.iterations_solver,
                      terrain_seed=args.terrain_seed, tau=args.tau, reach_rtol=args.reach_rtol,
                      grad_cost=args.grad_cost)
    artifacts = build_report(args.store, args.out, options)
    out = args.out or args.store / "report"
    for a in artifacts:
        print(f"{a.name:24s} {a.note if a.skipped else ', '.join(a.files)}")
    print(f"report: {out / 'index.html'}")
    return 0
