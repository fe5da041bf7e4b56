"""``python -m suspension_regen.cli``: the command line, as the console script runs it."""

from suspension_regen.cli.main import console_main

console_main()
