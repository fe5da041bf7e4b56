"""Fast DDS's shared-memory files under ``/dev/shm`` that killed processes leave behind: found
and removed when no live process holds them.
"""

from __future__ import annotations

import os
from pathlib import Path

SHARED_MEMORY = Path("/dev/shm")


def remove_stale_shared_memory(directory: Path = SHARED_MEMORY) -> list[str]:
    """Remove the Fast DDS shared-memory files whose owner died (a killed node leaves them).

    Every segment ``fastrtps_*`` has a lock file ``*_el`` its live owners hold; one that
    can be locked has none left, so the segment, its lock and its port mutex go. A
    segment with no lock file at all (a port the survivors opened to reach the dead
    node) has no listener either and goes too. Returns the names removed.
    """
    import fcntl

    removed: list[str] = []
    if not directory.is_dir():
        return removed
    for lock in sorted(directory.glob("fastrtps_*_el")):
        try:
            handle = os.open(lock, os.O_RDWR)
        except OSError:
            continue
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(handle)
            continue
        base = lock.name.removesuffix("_el")
        for name in (base, f"sem.{base}_mutex", lock.name):
            try:
                (directory / name).unlink()
                removed.append(name)
            except FileNotFoundError:
                pass
        os.close(handle)
    for segment in sorted(directory.glob("fastrtps_*")):
        if segment.name.endswith("_el") or (directory / f"{segment.name}_el").exists():
            continue
        for path in (segment, directory / f"sem.{segment.name}_mutex"):
            try:
                path.unlink()
                removed.append(path.name)
            except FileNotFoundError:
                pass
    return removed
