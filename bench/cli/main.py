"""`roverbench` command line: one subcommand per module under `bench/cli/`, imported only when it is used."""
import argparse
import importlib
import os
import sys
import time

from roverbench import __version__

COMMANDS = {        # subcommand -> its one-line help; bench/cli/<name>.py adds its arguments when it is used
    "eval": "mission time of a path given by its waypoints",
    "problems": "list terrain sources and vehicle models with their parameters",
    "solvers": "list the solver plugins (built-in and entry points)",
    "solve": "run one solver on one problem",
    "run": "run a benchmark grid (TOML config) into a results store",
    "report": "write the figures, tables and index.html of a results store",
    "compare": "compare two results stores and fail on regressions",
    "archive": "keep stores in a results archive to report against (add, list, report)",
    "reference": "continuous global reference (grid shortest path + polish)",
    "check-plugin": "run the plugin conformance checks on one solver",
    "show": "show stored cells: a cell's problem, solver, result and traceback",
    "cluster-spec": "print what a cluster recipe (SLURM, Kubernetes) would submit, without submitting",
}


class _DefaultsHelp(argparse.HelpFormatter):
    """Help that shows each option's default, unless it has none or its text already says it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False, [], argparse.SUPPRESS) or "default" in text or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


class _Subcommand(argparse.ArgumentParser):
    """A subcommand's parser that imports its module and adds its arguments on first use (parsing or help)."""

    module = None       # the bench/commands module that adds the arguments, until it is loaded

    def _load(self):
        if self.module is not None:
            module, self.module = self.module, None
            importlib.import_module(f"roverbench.bench.cli.{module}").add_arguments(self)

    def parse_known_args(self, args=None, namespace=None):
        self._load()
        return super().parse_known_args(args, namespace)

    def format_help(self):
        self._load()
        return super().format_help()


def build_parser():
    parser = argparse.ArgumentParser(prog="roverbench", description=__doc__.split(":")[0])
    parser.add_argument("--version", action="version", version=f"roverbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Subcommand)
    for name, text in COMMANDS.items():   # a description (the module may set a longer one) and defaults in --help
        command = sub.add_parser(name, help=text, description=text, formatter_class=_DefaultsHelp)
        command.module = name.replace("-", "_")
    return parser


def main(argv=None):
    started = time.monotonic()          # before any heavy import: `run` times the whole command from here
    parser = build_parser()
    args = parser.parse_args(argv)
    args.started = started
    try:
        return args.func(args) or 0
    except (ValueError, FileNotFoundError) as exc:
        print(f"roverbench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("roverbench: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:     # output piped into `head`: end quietly, as a Unix tool does
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def entry():
    """The console script: main(), then an immediate exit once the output is flushed. Every file is closed by
    then; the interpreter's teardown (numba, scipy, pyarrow: ~0.25 s) has nothing left to save."""
    code = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            pass
    os._exit(code)


if __name__ == "__main__":
    entry()
