"""`roverbench reference`: the continuous reference of a terrain: t_ref (a feasible path's time, an upper bound on
the optimum), the interval's lower end t_ref_lower, its path; `--check STORE`: the references a results store
proves wrong (a point feasible when read continuously, as the reference reads its own paths, below t_ref_lower;
exit code 1 when there is one)."""
import json
import time
from pathlib import Path

from roverbench.bench.cli.common import add_problem_args, print_result, problem_from_args


def add_arguments(parser):
    parser.description = ("The continuous reference of a problem's terrain: t_ref, the time of a feasible path (an "
                          "upper bound on the optimum), and t_ref_lower, the lower end of the interval the optimum "
                          "lies in; or with --check STORE the references a results store proves wrong.")
    add_problem_args(parser, n_required=False)
    parser._mutually_exclusive_groups[-1].required = False     # --check needs no problem (checked in run)
    parser.add_argument("--check", metavar="STORE", help="list the problems of a results store with a point "
                        "feasible when read continuously (grades at <= 1 m) below their t_ref_lower; exit code 1 "
                        "when there is one")
    parser.add_argument("--no-cache", action="store_true", help="recompute, ignoring the reference cache")
    parser.add_argument("--path", action="store_true", help="also print the reference path's vertices (x, y) [m]")
    parser.add_argument("--json", action="store_true", help="print one JSON object (everything, path included)")
    parser.set_defaults(func=run)


def run(args):
    if args.check:
        return check(args.check, args.json)
    from roverbench.problems.reference.compute import reference, reference_seeded_optimum

    if not (args.terrain or args.problem):
        raise ValueError("reference needs --terrain FILE, --problem NAME or --check STORE")
    problem = problem_from_args(args, n=args.n or 1)
    clock = time.perf_counter()
    ref = reference(problem, cache=not args.no_cache)
    details = ref.details
    result = {"t_ref": ref.t_ref, "t_ref_lower": ref.t_ref_lower, "error_estimate": ref.error_estimate,
              "converged": ref.converged,
              "straight_time": problem.straight_time,
              "improvement_pct": 100.0 * (problem.straight_time - ref.t_ref) / problem.straight_time,
              "model": problem.vehicle.MODEL, "exact": details["exact"], "method": details["method"],
              "x_monotone": details["x_monotone"],
              "connectivity": [level["connectivity"] for level in details["graph"]],
              "graph_time": [level["time"] for level in details["graph"]],
              "basin_times": [t for _, t in details["basins"]],
              "zones": len(problem.zones), "max_violation": details["max_violation"],
              "vertices": len(ref.path_xy), "compute_seconds": details["total_seconds"],
              "seconds": time.perf_counter() - clock}
    if args.n:
        y, t = reference_seeded_optimum(problem, ref, cache=not args.no_cache)
        result.update({"n": problem.n, "seeded_mission_time": t, "seeded_y": [round(v, 3) for v in y]})
    if args.json:
        result["details"] = {k: v for k, v in details.items() if k != "corridors"}
    if args.json or args.path:
        result["path"] = [[round(float(x), 2), round(float(y), 2)] for x, y in ref.path_xy]
    print_result(result, args.json)
    return 0


def check(store, as_json):
    """Print the store's violated references (per problem, and the rows flagged for sharing one); 1 if any."""
    from roverbench.bench.results.annotate import FLAG, violations
    from roverbench.bench.results.contract import read_table

    if not (Path(store) / "runs").is_dir():
        raise FileNotFoundError(f"results store {store}: not found (no runs/ directory)")
    runs = read_table(store, "runs").to_pandas()        # parts predating a column read it as nulls
    found = violations(runs)
    found, unlike = _like_with_like(found, runs)
    flagged = runs[runs[FLAG].fillna(False).astype(bool)]
    shared = sorted(set(flagged.problem_key) - set(found.problem_key) - set(unlike))
    if as_json:
        print_result({"violations": found.to_dict("records"), "flagged_problems": shared,
                      "feasible_at_samples_only": unlike}, True)
    elif found.empty and not shared:
        print(f"no violations: {runs.t_ref.notna().sum()} of {len(runs)} rows have a t_ref, none is beaten")
    else:
        for row in found.itertuples():
            print(f"{row.problem_key} ({row.problem}, N = {row.n}): t_ref_lower {row.t_ref_lower:.6g} s (t_ref "
                  f"{row.t_ref:.6g} s), but {row.solver} seed {row.seed} found {row.mission_time:.6g} s "
                  f"({100 * row.below:.4g} % below t_ref_lower)")
        for key in shared:
            print(f"{key}: shares a violated reference")
        print(f"{len(found)} problems with a feasible point below t_ref_lower, {len(shared)} more sharing their "
              "reference")
    for key in unlike:
        if not as_json:
            print(f"{key}: a point below t_ref_lower is feasible at its M samples only (steeper between them when "
                  "read at <= 1 m): not a like-with-like comparison, not a violation")
    return 1 if len(found) or shared else 0


def _like_with_like(found, runs):
    """The violations whose point stays feasible read continuously, as the reference reads its own paths, and the
    problem keys dropped for being feasible at the problem's M samples only. Rows whose problem cannot be rebuilt
    (no problem_params) are kept as they are."""
    if found.empty or "problem_params" not in runs:
        return found, []
    from roverbench import problems
    from roverbench.problems.reference.continuous import of_waypoints

    keep, unlike = [], []
    for row in found.itertuples():
        match = runs[(runs.problem_key == row.problem_key) & (runs.mission_time == row.mission_time)]
        params, m = match.problem_params.iloc[0], match.m.iloc[0]
        if not isinstance(params, str):
            keep.append(True)
            continue
        problem = problems.make(row.problem, n=int(row.n), m=int(m), **json.loads(params))
        reading = of_waypoints(problem, list(match.y.iloc[0]))
        keep.append(reading.feasible)
        if not reading.feasible:
            unlike.append(row.problem_key)
    return found[keep].reset_index(drop=True), unlike
