"""`roverbench eval`: the mission time (and gradient) of one path."""
from roverbench.bench.cli.common import add_problem_args, print_result, problem_from_args


def add_arguments(parser):
    add_problem_args(parser, n_required=False)
    parser.add_argument("--y", required=True, metavar="Y1,Y2,...", help="waypoint y values [m]")
    parser.add_argument("--grad", action="store_true", help="also print the exact gradient")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def parse_y(text):
    """Comma-separated floats; NaN and bad numbers are named."""
    import numpy as np

    from roverbench import problems
    try:
        y = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise problems.ProblemError(f"--y must be comma-separated numbers, got {text!r}") from None
    if not np.all(np.isfinite(y)):
        raise problems.ProblemError("--y contains NaN or inf")
    return y


def run(args):
    y = parse_y(args.y)
    problem = problem_from_args(args, n=y.size if args.n is None else args.n)
    result = problem.evaluate(y)
    result["n"] = problem.n
    if args.grad:
        result["gradient"] = problem.value_and_grad(y)[1]
    print_result(result, args.json)
    return 0
