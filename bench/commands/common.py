"""Shared CLI pieces: choosing a problem (--terrain FILE | --problem NAME) and printing results."""
import json
import math

import numpy as np

from roverbench import problems


def add_problem_args(parser, n_required=True):
    """--terrain FILE.npz | --problem NAME [--seed S] [--param KEY=VALUE ...], --start-y, --goal-y, --n."""
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--terrain", metavar="FILE.npz", help="terrain file with arrays x, y, z")
    where.add_argument("--problem", metavar="NAME", help="registered terrain source (see `roverbench problems`)")
    parser.add_argument("--seed", type=int, help="terrain seed (sources that take one)")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                        help="terrain source parameter, repeatable")
    parser.add_argument("--start-y", type=float, help="start y [m] (default: the middle of the map)")
    parser.add_argument("--goal-y", type=float, help="goal y [m] (default: the middle of the map)")
    parser.add_argument("--zones", metavar="FILE.json",
                        help='keep-out zones: a JSON list of {"circle": [cx, cy, r]} / {"polygon": [[x, y], ...]}')
    parser.add_argument("--n", type=int, required=n_required, help="number of waypoints N")


def parse_value(text):
    """A CLI value: JSON when it parses (numbers, true, lists), else the raw string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def problem_from_args(args, n):
    """Build the Problem the arguments name."""
    params = {}
    for item in args.param:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise problems.ProblemError(f"--param expects KEY=VALUE, got {item!r}")
        params[key] = parse_value(value)
    if args.seed is not None:
        params["seed"] = args.seed
    ends = {"start_y": args.start_y, "goal_y": args.goal_y, "zones": read_zones(args.zones)}
    if args.terrain:
        if params:
            raise problems.ProblemError("--seed/--param apply to --problem sources, not to --terrain files")
        return problems.from_file(args.terrain, n=n, **ends)
    return problems.make(args.problem, n=n, **params, **ends)


def read_zones(path):
    """The zone list of a --zones JSON file (None without one); a file that is not such JSON is named."""
    if path is None:
        return None
    try:
        with open(path) as handle:
            return json.load(handle)
    except OSError as exc:
        raise problems.ProblemError(f"--zones {path}: cannot be read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise problems.ProblemError(f"--zones {path}: not JSON ({exc.msg} at line {exc.lineno})") from None


def to_jsonable(value):
    """Plain JSON data: numpy scalars and arrays as Python values, NaN and inf as null, other objects as text."""
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def print_result(result, as_json):
    """One JSON object, or aligned `key: value` lines."""
    result = to_jsonable(result)
    if as_json:
        print(json.dumps(result, allow_nan=False))
        return
    width = max(map(len, result))
    for key, value in result.items():
        if isinstance(value, float):
            value = f"{value:.6g}"
        elif isinstance(value, list):
            value = ", ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in value)
        print(f"{key:<{width}}  {value}")
