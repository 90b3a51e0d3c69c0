"""Subcommands of `roverbench`; each module defines register(subparsers)."""
