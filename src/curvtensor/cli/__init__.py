"""The ``curvtensor`` command line.

Each sub-command is a module of this package defining ``register(subparsers)``, which adds its
parser and sets ``func`` (a callable taking the parsed arguments and returning an exit status).
Modules are discovered by name, so a new command is a new file here.

Bad input (`MeshError`, `ValueError`, a missing or unreadable file, a bad argument, a missing
optional package) prints one line to stderr and exits with status 2; ``--debug`` shows the
traceback instead. Every text shown on stderr passes through `curvtensor.errors.printable`
(escape sequences and control characters from files never reach the terminal).

Ctrl-C (SIGINT) and SIGTERM end a command the same way: `KeyboardInterrupt` unwinds it, so
temporary files are removed and workers stopped, and the exit status is 130 (SIGINT) or 143
(SIGTERM). numpy's floating-point warnings (overflow, invalid value) are not printed: what an
extreme input does to the results is reported by the commands themselves.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from ..errors import MeshError, printable


class UsageError(Exception):
    """A bad argument or input file detected by a command: one line on stderr, exit status 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, delivered as an interrupt so that it unwinds like Ctrl-C."""


def _terminate(signum, frame):
    raise Terminated()


class _Parser(argparse.ArgumentParser):
    """Argument errors as one line on stderr and exit status 2, like every other bad input
    (argparse's default prints the whole usage block first)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(
        prog="curvtensor",
        description="Principal curvatures and directions of polygon meshes (Taubin 1995).",
    )
    parser.add_argument("--version", action="version", version=f"curvtensor {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        print("curvtensor: error: a command is required (see curvtensor --help)", file=sys.stderr)
        return 2
    import signal

    import numpy as np

    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: signals stay as they are
        previous = None
    try:
        with np.errstate(all="ignore"):
            return int(args.func(args) or 0)
    except (MeshError, UsageError, ValueError, OSError, ImportError) as exc:
        if args.debug:
            raise
        print(f"curvtensor {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Terminated:
        print("curvtensor: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("curvtensor: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def entry() -> None:
    """The ``curvtensor`` program (the console script, ``python -m curvtensor``): `main`, then the
    end of the process without Python's teardown.

    Freeing the objects numba's compiler registers took 0.13-0.22 s of every run's end (measured:
    0.15-0.24 s from the last statement to the end of the process, 0.02 s with `os._exit`), more
    than reading a million-vertex PLY. So once the command is done and no other thread runs, the
    exit handlers are run (`atexit`), the output is flushed and the process ends with `os._exit`;
    with another thread alive (a worker pool, a scheduler's client), or where the exit handlers
    cannot be run, it ends the ordinary way. Files are closed (and renamed into place) by the
    commands themselves before `main` returns."""
    import atexit
    import os
    import threading

    code = main()
    run_handlers = getattr(atexit, "_run_exitfuncs", None)  # CPython's: what the teardown runs first
    if threading.active_count() > 1 or run_handlers is None:
        sys.exit(code)
    run_handlers()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be said
            pass
    os._exit(code)


def _one_line(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    if isinstance(exc, ImportError) and exc.name:  # an optional extra that is not installed
        text = f"this needs the package {exc.name!r}, which is not installed (pip install 'curvtensor[all]')"
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return printable(text, limit=2000)


if __name__ == "__main__":  # pragma: no cover
    entry()
