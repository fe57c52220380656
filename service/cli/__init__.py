"""The ``celtic`` command line (``python -m service.cli``): serve, info, render, evolve."""

from service.cli.main import main

__all__ = ["main"]
