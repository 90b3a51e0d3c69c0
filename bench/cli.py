"""`roverbench` command line: one subcommand per module under `bench/commands/`."""
import argparse
import importlib
import os
import sys

from roverbench import __version__

COMMANDS = ["eval", "problems", "solvers", "solve", "run", "report", "compare", "reference", "check_plugin"]


class _DefaultsHelp(argparse.HelpFormatter):
    """Help that shows each option's default, unless it has none or its text already says it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False, [], argparse.SUPPRESS) or "default" in text or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def build_parser():
    parser = argparse.ArgumentParser(prog="roverbench", description=__doc__.split(":")[0])
    parser.add_argument("--version", action="version", version=f"roverbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"roverbench.bench.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"roverbench.bench.commands.{name}":
                raise
            continue
        module.register(sub)
    for action in sub._choices_actions:      # every subcommand: a description and its defaults in --help
        command = sub.choices[action.dest]
        command.formatter_class = _DefaultsHelp
        command.description = command.description or action.help
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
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


if __name__ == "__main__":
    sys.exit(main())
