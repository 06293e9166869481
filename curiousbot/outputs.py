"""Output files, written safely: the folder checked up front, every file written atomically.

Every file a `curiousbot` command writes goes through this module:

- `check_output_dir(out_dir, names)` runs before the work starts. It creates the folder,
  proves it can be written (a probe file is created and removed: permission bits say
  nothing for root or on a read-only mount) and that no output name is taken by a folder
  or another non-file. A bad `--out` then fails in a moment, before minutes of
  simulation, and before any output has been touched.
- `atomic_open(path)` (and `write_text`, `write_bytes`) writes to a temporary file in the
  target's folder, flushes and fsyncs it, gives it its final mode and renames it over the
  target: a reader sees the old file or the new one, never half of one, and a failure
  leaves the old file as it was.
- Modes: a file that already exists keeps its mode; a new file gets `NEW_FILE_MODE`
  (0644) less what the process umask removes, like a file `open()` creates.

Failures are `OutputError`s naming the path and, for the folder check, the option that
gave it (`--out`).
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any, Literal

from curiousbot.errors import OutputError

NEW_FILE_MODE = 0o644
_TEMP_SUFFIX = ".tmp"
_MAX_PREFIX_CHARS = 96  # keeps the temporary name within NAME_MAX for long target names


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _umask()


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _final_mode(path: Path) -> int:
    """The mode the file at `path` will have: its current one, or the new-file mode."""
    try:
        current = path.stat()
    except OSError:
        return NEW_FILE_MODE & ~_UMASK
    if stat.S_ISREG(current.st_mode):
        return stat.S_IMODE(current.st_mode)
    return NEW_FILE_MODE & ~_UMASK


def _fsync_dir(folder: Path) -> None:
    """Make the rename durable (best effort: not every file system allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_open(
    path: str | Path, mode: Literal["w", "wb"] = "w", *, encoding: str = "utf-8"
) -> Iterator[IO[Any]]:
    """A file handle whose content replaces `path` atomically when the block ends.

    Text mode (`"w"`) writes `encoding`; binary mode (`"wb"`) suits writers that take a
    file object (`PIL.Image.save(handle, format="PNG")`, `numpy.save(handle, array)`).
    If the block raises, the temporary file is removed and `path` is left untouched.
    An `OSError` (no space, permission, a folder in the way) becomes an `OutputError`.
    """
    path = Path(path)
    final_mode = _final_mode(path)
    try:
        fd, temp_name = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.name[:_MAX_PREFIX_CHARS]}.", suffix=_TEMP_SUFFIX
        )
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({_reason(exc)})") from None
    temp = Path(temp_name)
    try:
        if mode == "wb":
            handle: IO[Any] = os.fdopen(fd, "wb")
        else:
            handle = os.fdopen(fd, "w", encoding=encoding, newline="")
        with handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
            os.fchmod(handle.fileno(), final_mode)
        if path.is_dir():
            raise OutputError(f"{path}: is a folder, not a file; remove it or write elsewhere")
        os.replace(temp, path)
    except BaseException as exc:
        temp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise OutputError(f"{path}: cannot write ({_reason(exc)})") from None
        raise
    _fsync_dir(path.parent)


def write_text(path: str | Path, text: str, *, encoding: str = "utf-8") -> Path:
    """Write `text` to `path` atomically (see `atomic_open`); returns the path."""
    with atomic_open(path, "w", encoding=encoding) as handle:
        handle.write(text)
    return Path(path)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write `data` to `path` atomically (see `atomic_open`); returns the path."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)
    return Path(path)


def make_dir(path: str | Path) -> Path:
    """Create the folder `path` (and its parents) if missing; `OutputError` naming it and
    why (a full disk, a file in the way) instead of an `OSError`."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create the folder ({_reason(exc)})") from None
    return folder


def check_output_dir(
    out_dir: str | Path, names: Iterable[str] = (), *, option: str = "output folder"
) -> Path:
    """Make sure `out_dir` can take the files `names`, before any work starts.

    Creates the folder (and its parents) when missing. Raises `OutputError` naming
    `option` (the CLI passes `--out`) and the path when the folder cannot be created or
    written, when it is a file, or when one of `names` is a folder or another non-file.
    Existing files are not touched.
    """
    out_dir = Path(out_dir)
    where = f"{option} {out_dir}"
    try:
        if out_dir.exists() and not out_dir.is_dir():
            raise OutputError(
                f"{where}: is a file, not a folder; give a folder (it is created if missing)"
            )
        out_dir.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise OutputError(
            f"{where}: cannot create the folder: part of the path is a file, not a folder"
        ) from None
    except OSError as exc:
        raise OutputError(f"{where}: cannot create the folder ({_reason(exc)})") from None
    try:
        fd, probe = tempfile.mkstemp(dir=out_dir, prefix=".curiousbot-probe-", suffix=_TEMP_SUFFIX)
    except OSError as exc:
        raise OutputError(f"{where}: cannot write in this folder ({_reason(exc)})") from None
    os.close(fd)
    Path(probe).unlink(missing_ok=True)
    for name in names:
        target = out_dir / name
        try:
            if target.is_dir():
                raise OutputError(
                    f"{where}: {target} is a folder, not a file; remove it or choose another"
                    f" {option}"
                )
            if target.exists() and not target.is_file():
                raise OutputError(f"{where}: {target} exists and is not a regular file")
        except OSError as exc:
            raise OutputError(f"{where}: cannot check {target} ({_reason(exc)})") from None
    return out_dir
