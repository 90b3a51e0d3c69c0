"""`roverbench reference`: the continuous global reference t_ref of a terrain, its path and error estimate."""
import time

from roverbench.bench.commands.common import add_problem_args, print_result, problem_from_args
from roverbench.problems.reference import reference, reference_seeded_optimum


def register(sub):
    parser = sub.add_parser("reference", help="continuous global reference (grid shortest path + polish)")
    add_problem_args(parser, n_required=False)
    parser.add_argument("--no-cache", action="store_true", help="recompute, ignoring the reference cache")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args):
    problem = problem_from_args(args, n=args.n or 1)
    if problem.zones:
        raise ValueError("the continuous reference does not handle keep-out zones yet (its graph would cross "
                         "them); run it without --zones")
    clock = time.perf_counter()
    ref = reference(problem, cache=not args.no_cache)
    result = {"t_ref": ref.t_ref, "error_estimate": ref.error_estimate,
              "straight_time": problem.straight_time,
              "improvement_pct": 100.0 * (problem.straight_time - ref.t_ref) / problem.straight_time,
              "exact": ref.details["exact"], "x_monotone": ref.details["x_monotone"],
              "graph_time_16": ref.details["graph_time"]["16"], "graph_time_32": ref.details["graph_time"]["32"],
              "compute_seconds": ref.details["total_seconds"], "seconds": time.perf_counter() - clock}
    if args.n:
        y, t = reference_seeded_optimum(problem, ref, cache=not args.no_cache)
        result.update({"n": problem.n, "seeded_mission_time": t, "seeded_y": [round(v, 3) for v in y]})
    if args.json:
        result["details"] = ref.details
    result["path"] = [[round(float(x), 2), round(float(y), 2)] for x, y in ref.path_xy]
    print_result(result, args.json)
    return 0
