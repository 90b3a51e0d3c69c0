"""The timing side of an A/B: one interpreter of one revision's code, timing the cells it is sent.

Run as a script (`python ab_timer.py TREE`, TREE a directory holding that revision's `roverbench` package, or
"" for the installed one), so it imports nothing of roverbench before TREE is on sys.path: the A/B driver
(ab.py) starts one for the baseline revision and one for the candidate. Reads JSON lines on stdin: first the
cells to warm up, then one cell per line; answers one JSON line each. Needs only `roverbench.make` and solve_one.
"""
import json
import sys


def _solve_one():
    from roverbench.bench.cell.solve import solve_one

    return solve_one


def main():
    if sys.argv[1]:
        sys.path.insert(0, sys.argv[1])
    import roverbench

    solve_one, problems = _solve_one(), {}

    def problem(cell):
        key = (cell["problem"], cell["problem_params"], cell["m"], cell["n"])
        if key not in problems:
            problems[key] = roverbench.make(cell["problem"], n=cell["n"], m=cell["m"],
                                            **json.loads(cell["problem_params"]))
        return problems[key]

    def solve(cell):
        out = solve_one(problem(cell), cell["solver"], seed=cell["seed"], budget=cell["budget"],
                        gradient=cell["gradient"])
        return {"seconds": min(out.wall_time, out.cpu_time), "nfev": out.nfev,
                "mission_time": out.evaluation.get("mission_time")}

    for cell in json.loads(sys.stdin.readline()):      # warm-up: every kernel compiled before any timing
        solve(cell)
    print(json.dumps({"ready": roverbench.__file__}), flush=True)
    for line in sys.stdin:
        print(json.dumps(solve(json.loads(line))), flush=True)


if __name__ == "__main__":
    main()
