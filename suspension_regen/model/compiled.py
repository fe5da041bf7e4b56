"""How the model's kernels are compiled: ``@kernel`` is numba's ``njit`` with its on-disk cache,
stamped with every model source file rather than the kernel's own.

numba keys a cached kernel on its own source file alone, yet links the kernels it calls into
it: after an edit of (or an upgrade to) ``generator.py``, the cached ``simulate`` loop in
``chain.py`` would go on running the old generator. Here every kernel's cache entry carries one
stamp of all the model's source files (their sizes and modification times), so a change to any
of them recompiles every kernel, and nothing stale is ever loaded. Where the cache lives is
numba's choice as usual: ``NUMBA_CACHE_DIR`` if set, else the package's ``__pycache__`` if
writable, else the user's cache directory.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

from numba import njit
from numba.core import caching

MODEL_DIRECTORY = Path(__file__).resolve().parent


def _model_stamp() -> str:
    digest = hashlib.sha256()
    for path in sorted(MODEL_DIRECTORY.glob("*.py")):
        status = path.stat()
        digest.update(f"{path.name}:{status.st_size}:{status.st_mtime_ns};".encode())
    return digest.hexdigest()


MODEL_STAMP = _model_stamp()


class _WholeModelStamp:
    """The source stamp of a kernel in the model package: the whole package's."""

    _py_file: str

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        if Path(py_file).resolve().parent != MODEL_DIRECTORY:
            return None
        return super().from_function(py_func, py_file)  # type: ignore[misc]

    def get_source_stamp(self) -> str:
        return MODEL_STAMP


class _UserProvided(_WholeModelStamp, caching.UserProvidedCacheLocator):
    pass


class _InTree(_WholeModelStamp, caching.InTreeCacheLocator):
    pass


class _UserWide(_WholeModelStamp, caching.UserWideCacheLocator):
    pass


_LOCATORS = (_UserProvided, _InTree, _UserWide)
if _UserProvided not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes[:0] = list(_LOCATORS)


Function = TypeVar("Function", bound=Callable[..., Any])


def kernel(function: Function) -> Function:
    """``function`` compiled by numba (nopython), cached on disk under the model's stamp, and
    releasing the GIL while it runs (a threaded Dask worker's other threads, or a node's, go on
    meanwhile); typed as the function it compiles."""
    return cast(Function, njit(cache=True, nogil=True)(function))
