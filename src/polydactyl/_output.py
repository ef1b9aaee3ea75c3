"""Output files that are never half written: checked before any work, written beside and renamed.

Every figure, animation and JSON file polydactyl writes goes through :func:`atomic_output`: the bytes go to
a hidden temporary file in the target's own folder (``.polydactyl-tmp-<pid>-...``), which replaces the
target only once complete (``os.replace`` is atomic on POSIX and Windows). A killed run therefore leaves
either the old file or the new one, never an empty or truncated one. A run killed with SIGKILL cannot
remove its temporary file; the next write into the same folder removes temporary files whose process is
gone (:func:`sweep_stale`). The CLI turns SIGTERM into a normal exit so that its clean-up runs.

:func:`check_output` is called by the CLI on every output option *before* computing anything, so that an
unsupported format, a missing folder or an unwritable one is refused at once, naming the option and the fix.
Missing folders are not created: a typo must not silently make ``/nonexistent/``.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .errors import InvalidInputError

__all__ = ["ANIMATION_FORMATS", "FIGURE_FORMATS", "HTML_FORMATS", "atomic_output", "check_output",
           "check_output_dir", "save_animation", "save_figure", "short_name", "sweep_stale"]

#: Formats matplotlib's Agg, SVG, PDF and PS backends write without extra software.
FIGURE_FORMATS = ("png", "svg", "pdf", "jpg", "jpeg", "eps", "ps", "tif", "tiff", "webp", "svgz")
#: Animation formats: GIF by Pillow (always there); MP4 needs ffmpeg on the PATH.
ANIMATION_FORMATS = ("gif", "mp4")
HTML_FORMATS = ("html", "htm")

_TMP_PREFIX = ".polydactyl-tmp-"
_TMP_RE = re.compile(r"^\.polydactyl-tmp-(\d+)-")


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def sweep_stale(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove polydactyl temporary files in ``folder`` left by processes that no longer run.

    Returns the removed paths. Files of live processes (another polydactyl writing now) are kept.
    """
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = _TMP_RE.match(e.name)
        if m and not _pid_alive(int(m.group(1))):
            with contextlib.suppress(OSError):
                os.unlink(e.path)
                removed.append(Path(e.path))
    return removed


def check_output(path: str | os.PathLike[str], formats: tuple[str, ...] | None = None,
                 option: str = "the output") -> Path:
    """Refuse an output path that cannot be written, before any work is done.

    Parameters
    ----------
    path : path-like
        The file to write.
    formats : tuple of str, optional
        Allowed extensions (lower case, no dot); None allows any.
    option : str
        How the user named it (``--plot``), for the message.

    Returns
    -------
    Path

    Raises
    ------
    InvalidInputError
        Unsupported extension, a folder that does not exist or is not writable, or a path that is a folder.
    """
    p = Path(path)
    if str(path) == "":
        raise InvalidInputError(f"{option}: empty file name")
    if p.is_dir():
        raise InvalidInputError(f"{option} {str(path)!r} is a folder; give a file name inside it")
    if formats is not None:
        ext = p.suffix.lower().lstrip(".")
        if ext not in formats:
            got = "." + ext if ext else "(no extension)"
            raise InvalidInputError(f"{option} {str(path)!r}: unsupported format {got}; use one of "
                                    + ", ".join("." + f for f in formats))
    _check_parent(p, f"{option} {str(path)!r}: the folder",
                  "does not exist; create it first (polydactyl does not create folders for output files)",
                  "is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise InvalidInputError(f"{option} {str(path)!r} exists and is not writable")
    return p


def check_output_dir(path: str | os.PathLike[str], option: str = "the output folder") -> Path:
    """Refuse an output folder that cannot be made or written (its parent must exist), before any work."""
    p = Path(path)
    if str(path) == "":
        raise InvalidInputError(f"{option}: empty folder name")
    if p.exists() and not p.is_dir():
        raise InvalidInputError(f"{option} {str(path)!r} exists and is a file, not a folder; give a folder")
    if p.is_dir():
        if not os.access(p, os.W_OK | os.X_OK):
            raise InvalidInputError(f"{option} {str(path)!r} is not writable")
        return p
    _check_parent(p, f"{option} {str(path)!r}: its parent", "does not exist; create it first",
                  "is not writable (cannot create the folder)")
    return p


def _check_parent(p: Path, what: str, missing: str, unwritable: str) -> None:
    """The folder ``p`` would be written into must exist and be writable."""
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidInputError(f"{what} {str(parent)!r} {missing}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{what} {str(parent)!r} {unwritable}")


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str], *, nonempty: bool = True) -> Iterator[str]:
    """Context manager: yield a temporary path beside ``path``; on success rename it over ``path``.

    On any exception (or KeyboardInterrupt / SystemExit) the temporary file is removed and ``path`` is left
    as it was. The temporary file keeps the target's extension, so writers that choose a format by it work.
    With ``nonempty`` an empty result is an error (a writer that silently wrote nothing).
    """
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    sweep_stale(folder)
    fd, tmp = tempfile.mkstemp(prefix=f"{_TMP_PREFIX}{os.getpid()}-", suffix=p.suffix, dir=folder)
    os.close(fd)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        yield tmp
        if nonempty and os.path.getsize(tmp) == 0:
            raise OSError(f"writing {p} produced an empty file")
        os.replace(tmp, p)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 110, *, close: bool = True) -> None:
    """Write a matplotlib figure atomically (format from the extension) and close it."""
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in FIGURE_FORMATS:
        raise InvalidInputError(f"cannot write a figure to {str(path)!r}: use one of "
                                + ", ".join("." + f for f in FIGURE_FORMATS))
    try:
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format=ext)
    finally:
        if close:
            import matplotlib.pyplot as plt

            plt.close(fig)


def save_animation(anim: Any, path: str | os.PathLike[str], fps: int) -> None:
    """Write a matplotlib animation atomically: ``.gif`` (Pillow) or ``.mp4`` (ffmpeg on the PATH)."""
    from matplotlib.animation import FFMpegWriter, PillowWriter

    ext = Path(path).suffix.lower().lstrip(".")
    if ext == "mp4":
        if not FFMpegWriter.isAvailable():
            raise InvalidInputError("writing .mp4 needs ffmpeg on the PATH; use a .gif instead")
        writer: Any = FFMpegWriter(fps=fps)
    elif ext == "gif":
        writer = PillowWriter(fps=fps)
    else:
        raise InvalidInputError(f"cannot write an animation to {str(path)!r}: use .gif (or .mp4 with ffmpeg)")
    with atomic_output(path) as tmp:
        anim.save(tmp, writer=writer)


def short_name(name: str, width: int = 40) -> str:
    """An object's name for a figure or page title: a long path keeps its file name (it hid the values)."""
    if len(name) <= width:
        return name
    base = os.path.basename(name)
    return base if len(base) <= width else "..." + base[-(width - 3):]
