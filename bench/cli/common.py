"""Shared CLI pieces: choosing a problem (--terrain FILE | --problem NAME) and printing results."""
import json
import math


def add_problem_args(parser, n_required=True):
    """--terrain FILE.npz | --problem NAME [--seed S] [--param KEY=VALUE ...], --vehicle KEY=VALUE ..., --start-y,
    --goal-y, --zones, --n."""
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--terrain", metavar="FILE", help="terrain file: .npz with arrays x, y, z, or a GeoTIFF "
                       "DEM .tif (--param crop=x0,y0,x1,y1, --param vscale=V)")
    parser.add_argument("--assume-metres", action="store_true",
                        help="a GeoTIFF without a CRS has cells in metres (else it is refused)")
    where.add_argument("--problem", metavar="NAME", help="registered terrain source (see `roverbench problems`)")
    parser.add_argument("--seed", type=int, help="terrain seed (sources that take one)")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                        help="terrain source parameter, repeatable")
    parser.add_argument("--vehicle", action="append", default=[], metavar="KEY=VALUE",
                        help="vehicle model (model=seed|exact|slope-limited) or parameter, repeatable "
                             "(see `roverbench problems`)")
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


def key_values(items, flag):
    """{KEY: value} of repeated `flag KEY=VALUE` arguments (values as parse_value reads them)."""
    from roverbench.problems import ProblemError
    pairs = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ProblemError(f"{flag} expects KEY=VALUE, got {item!r}")
        pairs[key] = parse_value(value)
    return pairs


def problem_from_args(args, n):
    """Build the Problem the arguments name."""
    from roverbench import problems
    params = key_values(args.param, "--param")
    if args.seed is not None:
        params["seed"] = args.seed
    pose = {"start_y": args.start_y, "goal_y": args.goal_y, "zones": read_zones(args.zones),
            "vehicle": key_values(args.vehicle, "--vehicle") or None}
    if args.terrain:
        if args.seed is not None:
            raise problems.ProblemError("--seed applies to --problem sources, not to --terrain files")
        if args.assume_metres:
            params["assume_metres"] = True
        return problems.from_file(args.terrain, n=n, **params, **pose)
    return problems.make(args.problem, n=n, **params, **pose)


def read_zones(path):
    """The zone list of a --zones JSON file (None without one); a file that is not such JSON is named."""
    if path is None:
        return None
    from roverbench.problems import ProblemError
    try:
        with open(path) as handle:
            return json.load(handle)
    except OSError as exc:
        raise ProblemError(f"--zones {path}: cannot be read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise ProblemError(f"--zones {path}: not JSON ({exc.msg} at line {exc.lineno})") from None


def to_jsonable(value):
    """Plain JSON data: numpy scalars and arrays as Python values, NaN and inf as null, other objects as text."""
    import numpy as np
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
