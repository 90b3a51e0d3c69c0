"""`roverbench check-plugin NAME`: the public conformance suite (roverbench.testing) on one solver plugin, and
its time per evaluation at a realistic size."""
import sys


def add_arguments(parser):
    parser.description = ("Solve small seeded problems through the harness and check counting, budgets (10 and 3000 "
                          "evaluations), bounds, determinism, finite points and status honesty. Exit 1 when a check "
                          "fails.")
    parser.add_argument("solver", metavar="NAME", help="solver name, as `roverbench solvers` lists it")
    parser.add_argument("--n", type=int, help="waypoints of the timing solve (default: the config's largest N, "
                                               "else 10)")
    parser.add_argument("--config", help="a grid config: its largest N, M, budget rule and timeout for the timing")
    parser.set_defaults(func=run)


def run(args):
    from roverbench.testing import run_checks
    results = run_checks(args.solver)
    width = max(len(r.name) for r in results)
    for r in results:
        print(f"{'ok  ' if r.passed else 'FAIL'}  {r.name:<{width}}  {r.detail}")
    failed = sum(not r.passed for r in results)
    print(f"{args.solver}: {len(results) - failed} of {len(results)} checks passed")
    timing = _timing(args)
    print(f"timing at N = {timing.n}, M = {timing.m}: {1e3 * timing.per_evaluation:.3g} ms per charged evaluation "
          f"({timing.charged:g} in {timing.seconds:.3g} s); a whole budget of {timing.budget} takes about "
          f"{timing.projected:.3g} s")
    if timing.too_slow:
        print(f"warning: {args.solver} would pass the {timing.timeout:g} s cell timeout at N = {timing.n} "
              f"(about {timing.projected:.3g} s): its cells would be timeouts", file=sys.stderr)
    return 1 if failed else 0


def _timing(args):
    """The timing solve's size and budget: --n, else the config's largest N; the config's largest M, budget rule and
    timeout when one is given."""
    from roverbench import solvers
    from roverbench.testing import time_plugin

    if args.n is not None and args.n < 1:
        raise ValueError(f"--n must be >= 1, got {args.n}")
    if args.config is None:
        return time_plugin(args.solver, args.n or 10)
    from roverbench.bench.grid import config as config_lib

    config = config_lib.load(args.config)
    n = args.n or max(max(axis.n) for axis in config.problems)
    plugin, _ = solvers.resolve(args.solver)
    budget = max(rule.evals(plugin, n) for rule in config.budgets)
    return time_plugin(args.solver, n, max(config.m), budget, config.timeout)
