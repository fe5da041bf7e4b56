"""``suspension-regen``: the command line, one module per command group (``simulate``, ``run``,
``recordings``, ``paper``, ``studies``), each holding its parsers and handlers, over the shared
``arguments``; ``main`` gathers them.
"""

from suspension_regen.cli.main import build_parser, console_main, main

__all__ = ["build_parser", "console_main", "main"]
