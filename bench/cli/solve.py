"""`roverbench solve`: one solve of one problem by one solver, and its result."""
from roverbench.bench.cli.common import add_problem_args, print_result, problem_from_args


def add_arguments(parser):
    from roverbench.bench.grid.formulations import DEFAULT, FORMULATIONS
    from roverbench.bench.grid.gradients import GRADIENTS
    add_problem_args(parser)
    parser.add_argument("--solver", required=True, metavar="NAME",
                        help='solver name, e.g. sqp, "sa[t0=0.05]", nlopt:LD_MMA (see `roverbench solvers`)')
    parser.add_argument("--gradient", choices=GRADIENTS, default="exact",
                        help="exact adjoint gradient, or the paper's forward differences (counted)")
    parser.add_argument("--formulation", choices=FORMULATIONS, default=DEFAULT,
                        help="the paper's N waypoints, or any polyline (a planner answers only this; y is then the "
                             "path's vertices, x and y in turn)")
    parser.add_argument("--budget", type=int, help="function evaluations (default: the solver's, 500*N or 3000*N)")
    parser.add_argument("--solver-seed", type=int, default=0, help="seed of a stochastic solver")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args):
    from roverbench.bench.cell.solve import solve_one
    problem = problem_from_args(args, n=args.n)
    out = solve_one(problem, args.solver, seed=args.solver_seed, budget=args.budget, gradient=args.gradient,
                    formulation=args.formulation)
    evaluation = out.evaluation
    result = {"solver": out.solver_name, "status": out.status, "plugin_success": out.plugin_success,
              "message": out.message,
              "mission_time": evaluation.get("mission_time"),
              "straight_time": evaluation.get("straight_time", problem.straight_time),
              "improvement": evaluation.get("improvement"), "improvement_pct": evaluation.get("improvement_pct"),
              "bound_violation": evaluation.get("bound_violation"), "max_violation": evaluation.get("max_violation"),
              "max_slope_deg": evaluation.get("max_slope_deg"), "feasible": evaluation.get("feasible"),
              "stalled": evaluation.get("stalled"),
              "y": out.y, "nfev": out.nfev, "ngev": out.ngev, "nit": out.nit, "budget": out.budget,
              "wall_time": out.wall_time, "cpu_time": out.cpu_time, "reference_time": out.reference_time}
    if out.constraint_mode:
        result.update(ncev=out.ncev, ncgev=out.ncgev, constraint_mode=out.constraint_mode)
    print_result(result, args.json)
    return 0 if out.status != "error" else 1
