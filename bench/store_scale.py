"""How the harness's client side scales with the store: a grid of cheap real cells (about 10^5 by default), then
the time and peak memory of a rerun with nothing to do, `roverbench report` and `roverbench compare` on it.

    .venv/bin/python -m roverbench.bench.store_scale [--out results/store_scale] [--terrains 1283]

The grid: gaussian terrains 0..T-1 x N 3..15 x 6 deterministic solvers at a budget of 20 N (a few ms per cell);
a store that exists is resumed, so a killed build goes on. Each measured command runs as its own process, as a
user runs it; its peak memory is the process's maximum resident set. Prints a Markdown table.
"""
import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SOLVERS = ["sqp", "quasi-newton", "active-set", "L-BFGS-B", "Nelder-Mead", "nlopt:LD_MMA"]   # the cheapest per cell
NS = list(range(3, 16))
TARGETS = {"rerun with nothing to do": 2.0, "report": 60.0, "compare": 10.0}     # s on 2 cores
MEMORY_TARGET = 2 * 1024 ** 3                                                    # bytes, the client's peak


def config_text(terrains):
    """The grid: `terrains` gaussian maps x N 3..15 x SOLVERS, budget 20 N, no reference."""
    return (f'name = "store_scale"\nn = {NS}\nsolvers = {SOLVERS}\nbudget = "20*N"\nreference = false\n'
            f'[[problems]]\nsource = "gaussian"\nseed = {list(range(terrains))}\n').replace("'", '"')


# Runs a command and prints the largest resident set of its process tree (one process's, in KiB): measured in a
# process of its own, so that the store's build, run by this one, does not count.
PEAK = ("import resource, subprocess, sys; code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode; "
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss); sys.exit(code)")


def timed(command):
    """(seconds, peak resident bytes of one process of it) of a command; raises if it fails."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", PEAK, *command], capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode not in (0, 1):       # compare exits 1 on a finding; a store compared with itself has none
        raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    return seconds, int(done.stdout.split()[-1]) * 1024     # ru_maxrss is in KiB on Linux


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m roverbench.bench.store_scale", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="results/store_scale", help="the store (resumed when it exists)")
    parser.add_argument("--terrains", type=int, default=1283, help="gaussian maps (x 13 N x 6 solvers cells)")
    args = parser.parse_args(argv)
    roverbench = str(Path(sys.executable).parent / "roverbench")
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / "store_scale.toml"
        config.write_text(config_text(args.terrains))
        build = time.perf_counter()
        subprocess.run([roverbench, "run", str(config), "--out", args.out], check=True, stdout=subprocess.DEVNULL)
        print(f"{args.terrains * len(NS) * len(SOLVERS)} cells stored in {args.out} "
              f"({time.perf_counter() - build:.0f} s, resumed if it existed)", file=sys.stderr)
        rows = [("rerun with nothing to do", [roverbench, "run", str(config), "--out", args.out]),
                ("report", [roverbench, "report", args.out, "--out", str(Path(tmp) / "report")]),
                ("compare", [roverbench, "compare", args.out, args.out])]
        print("| command | seconds | target | peak memory | target |\n| --- | --- | --- | --- | --- |")
        for name, command in rows:
            seconds, peak = timed(command)
            print(f"| {name} | {seconds:.1f} | ≤ {TARGETS[name]:g} | {peak / 1024 ** 3:.2f} GiB | "
                  f"≤ {MEMORY_TARGET / 1024 ** 3:g} GiB |")


if __name__ == "__main__":
    main()
