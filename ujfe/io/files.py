"""Writing files so that a reader never sees a half-written one, and checking output paths
before any work so that bad ones are refused with nothing written."""
from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

from ujfe.errors import InputError
from ujfe.validate import writable_folder


def check_file_target(target: Path, field: str = "out") -> None:
    """InputError unless ``target`` is absent or a regular file, in a folder that exists or can
    be made and is writable: a symlink, FIFO, device or folder is never replaced."""
    if not str(target):
        raise InputError(f"{field}: a file path, got ''")
    try:
        mode = os.lstat(target).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as error:
        raise InputError(f"{field}: a writable file path, got {str(target)!r} ({error.strerror})") from None
    if mode is not None and not stat.S_ISREG(mode):
        raise InputError(f"{field}: a regular file path (not a symlink, folder, FIFO or device), "
                         f"got {str(target)!r}")
    writable_folder(target.parent, field, str(target))


def write_atomically(target: Path, write: Callable[[Path], object]) -> None:
    """Call ``write(tmp_path)`` then rename onto ``target``: no half-written file is left.

    ``target`` must be absent or a regular file (``check_file_target``); an OSError is an
    InputError naming ``target``, never the temporary file."""
    write_set({target: write})


def write_set(files: Mapping[Path, Callable[[Path], object]]) -> list[Path]:
    """Write several files as one set: each ``write(tmp_path)`` to a temporary file beside its
    target, and only once every one has been written are they renamed onto their targets. An
    error or an interrupt while writing leaves every target as it was and no temporary file.
    Targets must be absent or regular files (``check_file_target``), all checked before the
    first write; an OSError is an InputError naming the target, never the temporary file.
    Returns the targets in order."""
    for target in files:
        check_file_target(target)
    temporary: dict[Path, Path] = {}
    current = next(iter(files), Path())
    try:
        for current, write in files.items():
            temporary[current] = _temporary_beside(current)
            write(temporary[current])
        for current, tmp in temporary.items():
            os.replace(tmp, current)
    except OSError as error:
        _remove(temporary.values())
        raise InputError(f"out: a writable path, got {str(current)!r} "
                         f"({error.strerror or error})") from None
    except BaseException:
        _remove(temporary.values())
        raise
    return list(files)


def _temporary_beside(target: Path) -> Path:
    """An empty temporary file in ``target``'s folder (made if need be), ordinary modes."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)          # mkstemp makes 0600; give the file ordinary modes
    return Path(tmp)


def _remove(paths: Iterable[Path]) -> None:
    for path in paths:
        path.unlink(missing_ok=True)
