"""Outputs written whole or not at all: staged beside their destination, then moved into place.

A run killed half-way leaves no partial output and never replaces an existing one.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["new_directory", "new_file"]


@contextmanager
def new_directory(destination: Path) -> Iterator[Path]:
    """A staging directory beside ``destination``, renamed to it when the block ends without error.

    ``destination`` must not exist, or be an empty directory (which is replaced); on an error the
    staging directory is removed and ``destination`` is left as it was.
    """
    destination.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{destination.name}.", dir=destination.parent))
    try:
        yield staging
        if destination.is_dir() and not any(destination.iterdir()):
            destination.rmdir()
        os.replace(staging, destination)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


@contextmanager
def new_file(destination: Path, suffix: str = "") -> Iterator[Path]:
    """A staging file beside ``destination``, linked to it when the block ends without error.

    Linking fails if ``destination`` appeared meanwhile, so an existing file is never replaced.
    """
    destination.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(
        prefix=f".{destination.name}.", suffix=suffix, dir=destination.parent
    )
    os.close(handle)
    staging = Path(name)
    try:
        yield staging
        os.link(staging, destination)
    finally:
        staging.unlink()
