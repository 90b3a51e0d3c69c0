"""`roverbench check-plugin NAME`: the public conformance suite (roverbench.testing) on one solver plugin."""


def add_arguments(parser):
    parser.description = ("Solve small seeded problems through the harness and check counting, budgets (10 and 3000 "
                          "evaluations), bounds, determinism, finite points and status honesty. Exit 1 when a check "
                          "fails.")
    parser.add_argument("solver", metavar="NAME", help="solver name, as `roverbench solvers` lists it")
    parser.set_defaults(func=run)


def run(args):
    from roverbench.testing import run_checks
    results = run_checks(args.solver)
    width = max(len(r.name) for r in results)
    for r in results:
        print(f"{'ok  ' if r.passed else 'FAIL'}  {r.name:<{width}}  {r.detail}")
    failed = sum(not r.passed for r in results)
    print(f"{args.solver}: {len(results) - failed} of {len(results)} checks passed")
    return 1 if failed else 0
