"""The `planarmp` command (`main`: its arguments and subcommands)."""
from .main import entry, load_kernels, main

__all__ = ["entry", "main", "load_kernels"]
