"""Command-line interface (the application layer's entry point): ``ridgedyn <command> ...``."""
from ridgedyn.cli.main import build_parser, main

__all__ = ["main", "build_parser"]
