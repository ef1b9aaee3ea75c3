"""Process pools whose workers die with their parent, and that do not re-import the caller's script.

Every process pool in the package comes from :func:`process_pool`. Two things differ from a bare
:class:`concurrent.futures.ProcessPoolExecutor`:

- **A parent-death watch.** A worker of a parent killed with ``kill -9`` would otherwise live on: it holds
  both ends of its own call-queue pipe, so it never reads end-of-file, and it keeps the parent's
  stdout/stderr open (a caller waiting on them hangs). Each worker asks Linux to send it ``SIGKILL`` when
  its parent dies (``prctl(PR_SET_PDEATHSIG)``), and on every platform a daemon thread polls the parent's
  pid twice a second and exits the worker when it changes. The multiprocessing resource tracker exits by
  itself once the last worker holding its pipe has gone.
- **No re-import of ``__main__``.** Workers are spawned (a fresh interpreter: no forked threads, numba
  state or locks), and the spawn start method normally re-runs the caller's script in every worker, so a
  script that calls :func:`polydactyl.build_dataset` at module level without an
  ``if __name__ == "__main__":`` guard would start pools recursively. Only package functions are sent to
  the workers, so the script is not needed there: the pool hides it from the spawn while it starts its
  workers.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any

__all__ = ["process_pool"]

_POLL_S = 0.5
_PR_SET_PDEATHSIG = 1


def _exit_with_parent(parent: int) -> None:
    """Worker initializer: die when the process ``parent`` does."""
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - an exotic libc: the poll below remains
            pass
    if os.getppid() != parent:  # the parent died before the watch was set
        os._exit(1)

    def poll() -> None:
        while True:
            time.sleep(_POLL_S)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=poll, name="polydactyl-parent-watch", daemon=True).start()


@contextlib.contextmanager
def _main_hidden() -> Iterator[None]:
    """Hide ``__main__``'s file and spec from the spawn start method (see the module's docstring)."""
    main = sys.modules.get("__main__")
    if main is None:  # pragma: no cover
        yield
        return
    saved: dict[str, Any] = {k: main.__dict__[k] for k in ("__file__", "__spec__") if k in main.__dict__}
    main.__dict__.pop("__file__", None)
    main.__dict__["__spec__"] = None
    try:
        yield
    finally:
        main.__dict__.pop("__spec__", None)
        main.__dict__.update(saved)


class _Pool(ProcessPoolExecutor):
    """A spawn pool that starts all its workers at once, with ``__main__`` hidden."""

    def __init__(self, workers: int) -> None:
        import multiprocessing as mp

        super().__init__(max_workers=workers, mp_context=mp.get_context("spawn"),
                         initializer=_exit_with_parent, initargs=(os.getpid(),))
        spawn = getattr(self, "_spawn_process", None)  # CPython 3.9+; without it workers start lazily
        if spawn is not None:
            with _main_hidden():
                # start every worker now, not lazily at some later submit, so all of them start hidden
                for _ in range(workers):
                    spawn()


@contextlib.contextmanager
def process_pool(workers: int) -> Iterator[Any]:
    """A pool of ``workers`` spawned processes that exit with this one.

    A :class:`~concurrent.futures.ProcessPoolExecutor` (see the module's docstring), shut down, cancelling
    what is queued, when the block ends.
    """
    pool = _Pool(workers)
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
