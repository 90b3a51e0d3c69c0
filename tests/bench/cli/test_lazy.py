"""The command line imports a subcommand's module, and the heavy libraries, only for the subcommand it runs."""
import subprocess
import sys

import pytest

from roverbench.bench.cli.main import COMMANDS, build_parser

HEAVY = ("pandas", "scipy", "numba", "cvxpy", "pyarrow", "matplotlib")
PROBE = """import sys
from roverbench.bench.cli import main as cli
try:
    cli.main(sys.argv[1:])
except SystemExit:
    pass
loaded = [m for m in sys.modules if m.split(".")[0] in HEAVY
          or (m.startswith("roverbench.bench.cli.") and m != "roverbench.bench.cli.main")]
print(" ".join(sorted({m if m.startswith("roverbench") else m.split(".")[0] for m in loaded})))
"""


def imported(*argv):
    """The heavy libraries and command modules a fresh interpreter has imported after `roverbench ARGV`."""
    code = f"HEAVY = {HEAVY!r}\n{PROBE}"
    done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, check=True)
    return set(done.stdout.splitlines()[-1].split())


@pytest.mark.parametrize("argv", [["--version"], ["--help"], []])
def test_version_and_help_import_no_subcommand(argv):
    assert imported(*argv) == set()


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_subcommands_help_imports_its_module_only(name):
    own = f"roverbench.bench.cli.{name.replace('-', '_')}"
    assert own in imported(name, "--help") <= {own, "roverbench.bench.cli.common"}


def test_listing_the_solvers_imports_neither_pandas_nor_cvxpy():
    assert not imported("solvers") & {"pandas", "cvxpy", "roverbench.bench.cli.compare"}


def test_every_listed_subcommand_loads_its_arguments_and_handler():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert list(sub.choices) == list(COMMANDS)
    for name, parser in sub.choices.items():
        assert parser.format_help().startswith(f"usage: roverbench {name}")
        assert callable(parser.get_default("func")), name
