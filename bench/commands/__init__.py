"""Subcommands of `roverbench`; each module defines add_arguments(parser), cheap to import (heavy imports run
inside the handler), and the parser's handler as its `func` default; bench/cli.py lists their names and help."""
