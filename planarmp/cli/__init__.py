"""The `planarmp` command (`main`: its arguments and subcommands)."""
from .main import build_parser, entry, load_kernels, main

__all__ = ["build_parser", "entry", "main", "load_kernels"]
