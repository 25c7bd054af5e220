"""The ``landing-opt`` command line: one module per group of subcommands, each paired
with the study of the same name in :mod:`moo.studies`; :mod:`.main` builds the parser."""

from moo.cli.app import build_parser, main

__all__ = ["build_parser", "main"]
