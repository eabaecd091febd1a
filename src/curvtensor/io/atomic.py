"""The one atomic writer: every file curvtensor writes appears complete or not at all.

`atomic_path` yields a temporary path in the target's folder; the caller writes there, and the
temporary is renamed onto the target (`os.replace`, atomic within one file system) only when the
block succeeds. When the block raises — an error, Ctrl-C (`KeyboardInterrupt`), or SIGTERM, which
the command line turns into `KeyboardInterrupt` too — the temporary is deleted and the previous
target, if any, is left untouched.

The temporary is named ``.<stem>.<8 random characters><suffix>``: hidden, with the target's
extension (writers that choose the format by extension see the right one), and never longer
than the file system allows for one name (``NAME_MAX``, 255 bytes on the usual ones): the stem is
shortened as much as needed, so a target whose own name is 254 bytes long can still be written.

Errors name the target, never the temporary: an `OSError` about the temporary (or about no file
at all, as ``ENOSPC`` from a write) gets ``filename`` set to the target, and the temporary's name
in any other error's message is replaced by the target's.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

__all__ = ["atomic_path", "write_text_atomic", "temporary_name", "temporaries_of"]

_RANDOM = 8  # characters of randomness in a temporary name


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):  # no pathconf (Windows) or no such limit
        return 255


def temporary_name(target, *, name_max: int = 255) -> str:
    """The hidden temporary name `atomic_path` uses for ``target`` (before its random part).

    Parameters
    ----------
    target : str or Path
        The file to be written.
    name_max : int
        The file system's longest name, in bytes of the encoded name.

    Returns
    -------
    str
        ``.<stem>.XXXXXXXX<suffix>`` with ``XXXXXXXX`` standing for the random characters,
        its stem cut (at a character boundary) so that the encoded name has at most
        ``name_max`` bytes. A suffix longer than leaves room is dropped.
    """
    path = Path(target)
    suffix = path.suffix
    fixed = len(os.fsencode("." + "." + "X" * _RANDOM))
    if fixed + len(os.fsencode(suffix)) > name_max:
        suffix = ""
    stem = path.name[: len(path.name) - len(suffix)] if suffix else path.name
    room = name_max - fixed - len(os.fsencode(suffix))
    while len(os.fsencode(stem)) > room:
        stem = stem[: max(0, min(len(stem) - 1, room))]
    return f".{stem}.{'X' * _RANDOM}{suffix}"


def temporaries_of(target) -> list[Path]:
    """The temporary files `atomic_path` may have left beside ``target`` when its process was
    killed (SIGKILL cannot be caught): the files named by `temporary_name` with 8 hexadecimal
    characters for the random part. Only the process that writes ``target`` should remove them."""
    import glob

    path = Path(target)
    head, tail = temporary_name(path, name_max=_name_max(path.parent)).split("X" * _RANDOM, 1)
    pattern = glob.escape(str(path.parent / head)) + "[0-9a-f]" * _RANDOM + glob.escape(tail)
    return [Path(p) for p in glob.glob(pattern)]


def _create_temporary(path: Path, created: list) -> Path:
    """Create the temporary and append it to ``created`` before anything else can happen: an
    interrupt (SIGTERM, Ctrl-C) arriving just after the file was made, before the caller could
    know its name, deletes it here instead of leaving it behind."""
    template = temporary_name(path, name_max=_name_max(path.parent))
    head, tail = template.split("X" * _RANDOM, 1)
    for _ in range(100):
        tmp = path.parent / f"{head}{secrets.token_hex(_RANDOM // 2)}{tail}"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o600)
            created.append(tmp)
            os.close(fd)
        except FileExistsError:
            continue
        except BaseException:
            if not created:  # interrupted right after os.open made it (a random name: ours)
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
            raise
        return tmp
    raise FileExistsError(17, "cannot create a unique temporary file", str(path))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _name_the_target(exc: BaseException, tmp: Path | None, path: Path) -> None:
    """Make ``exc`` speak of ``path`` where it speaks of the temporary ``tmp`` (in place)."""
    if isinstance(exc, OSError) and exc.strerror is not None:  # OSError(errno, strerror[, filename])
        if exc.filename is None or (tmp is not None and str(exc.filename) == str(tmp)):
            exc.filename = str(path)
        if tmp is not None and exc.filename2 is not None and str(exc.filename2) == str(tmp):
            exc.filename2 = str(path)
        return
    if tmp is None or not exc.args:  # any other error: its message, with the temporary's name replaced
        return
    names = {str(tmp): str(path), tmp.name: path.name}
    args = list(exc.args)
    changed = False
    for i, arg in enumerate(args):
        if isinstance(arg, str):
            new = arg
            for old, repl in names.items():  # the full path first, then the bare name
                new = new.replace(old, repl)
            changed |= new != arg
            args[i] = new
    if changed:
        exc.args = tuple(args)


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or Path
        The target. Its folder is created if needed.

    Yields
    ------
    Path
        A new, empty file in the target's folder, named by `temporary_name` (same extension).

    Raises
    ------
    OSError
        Whatever creating, writing or renaming raises, with ``filename`` the target.

    Notes
    -----
    The finished file gets the mode a plain ``open()`` would give (``0666 & ~umask``), or the
    mode of the file it replaces. Whatever the block raises (``BaseException``, so also
    `KeyboardInterrupt` and `SystemExit`) deletes the temporary and propagates.
    """
    path = Path(path)
    created: list[Path] = []
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = _create_temporary(path, created)
        yield tmp
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp = created[0] if created else tmp  # known even when interrupted before the assignment
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        _name_the_target(exc, tmp, path)
        raise


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through `atomic_path`: the old file, if any, stays
    whole until the new one is complete. Returns ``path`` as a Path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
