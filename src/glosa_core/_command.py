"""What every ``glosa-core`` subcommand shares: one way to fail (outside the pure core).

A command never shows a traceback for a problem of its input. It raises
:class:`CliError` (or lets a :class:`~glosa_core.errors.GlosaError` or :class:`OSError`
through) with a message that names the file or the flag, and :func:`run_command`, the
single handler around every command, turns it into one line on stderr and an exit code:

=====================================================  =====  ================================
raised by the command                                  exit   stderr
=====================================================  =====  ================================
``GlosaError`` (``CliError``, ``DecodeError``, ...)    2      ``glosa-core CMD: message``
``OSError`` (a file that cannot be read or written)    2      ``glosa-core CMD: FILE: reason``
``KeyboardInterrupt`` (^C)                             130    ``glosa-core: interrupted``
``BrokenPipeError`` (the reader of stdout went away)   1      nothing
=====================================================  =====  ================================

Anything else is a bug in glosa_core and keeps its traceback.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Final, TextIO

from glosa_core.errors import GlosaError, InvalidInputError

__all__ = [
    "EXIT_BROKEN_PIPE",
    "EXIT_INTERRUPTED",
    "EXIT_USAGE",
    "CliError",
    "check_output_path",
    "describe",
    "naming",
    "one_line",
    "open_output",
    "reason",
    "run_command",
]

EXIT_USAGE: Final = 2  # unusable input or flag (argparse's own code for bad arguments)
EXIT_INTERRUPTED: Final = 130  # 128 + SIGINT, as a shell reports ^C
EXIT_BROKEN_PIPE: Final = 1


class CliError(GlosaError):
    """A command cannot run as asked; the message names the file or the flag.

    >>> str(CliError("--out /nonexistent/x.csv: No such file or directory"))
    '--out /nonexistent/x.csv: No such file or directory'
    """


def reason(exc: BaseException) -> str:
    """An exception as a short phrase: an OSError's ``strerror`` without the errno or the
    file name (the caller names the file), anything else as ``str``.

    >>> reason(FileNotFoundError(2, "No such file or directory", "x.csv"))
    'No such file or directory'
    >>> reason(ValueError("bad"))
    'bad'
    """
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc)


def one_line(text: str) -> str:
    """``text`` with line breaks as spaces: an error is one line on stderr.

    >>> one_line("a\\nb\\r\\nc")
    'a b c'
    """
    return " ".join(text.splitlines())


def describe(exc: GlosaError | OSError) -> str:
    """An error as the text of its line: an OSError as ``FILE: reason``.

    >>> describe(IsADirectoryError(21, "Is a directory", "out"))
    'out: Is a directory'
    """
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {reason(exc)}"
    return str(exc)


def run_command(prog: str, body: Callable[[], int], *, err: TextIO | None = None) -> int:
    """Run a command's ``body`` and return its exit code, or the code of what it raised.

    Parameters
    ----------
    prog : str
        The prefix of an error line, e.g. ``"glosa-core replay"``.
    body : callable
        The command; returns its own exit code on success.
    err : text stream, optional
        Where the error line goes (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> def bad() -> int:
    ...     raise CliError("--every-s must be > 0, got 0.0")
    >>> err = io.StringIO()
    >>> run_command("glosa-core demo", bad, err=err), err.getvalue()
    (2, 'glosa-core demo: --every-s must be > 0, got 0.0\\n')
    """
    stream = sys.stderr if err is None else err
    try:
        return body()
    except KeyboardInterrupt:
        stream.write("glosa-core: interrupted\n")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except (GlosaError, OSError) as exc:
        stream.write(f"{prog}: {one_line(describe(exc))}\n")
        return EXIT_USAGE


def _silence_stdout() -> None:
    """After a broken pipe, point stdout at the null device, so that the interpreter's
    final flush does not fail again (the recipe of Python's ``signal`` documentation)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return  # not a real file (a test's capture): nothing is flushed at exit
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


@contextmanager
def naming(names: Mapping[str, str]) -> Iterator[None]:
    """Inside the block, an :class:`~glosa_core.errors.InvalidInputError` about a
    parameter that the user set by another name (a flag, a CSV column) becomes a
    :class:`CliError` that uses that name; other errors pass unchanged.

    >>> from glosa_core.sim.gps import GpsNoise
    >>> with naming({"position_m": "--gps-noise-m"}):
    ...     GpsNoise(position_m=-1.0)
    Traceback (most recent call last):
    ...
    glosa_core._command.CliError: --gps-noise-m must be a finite number >= 0, got -1.0
    """
    try:
        yield
    except InvalidInputError as exc:
        name = names.get(exc.parameter)
        if name is None:
            raise
        raise CliError(f"{name} must be {exc.allowed}, got {exc.value!r}") from None


def open_output(path: str | os.PathLike[str], flag: str) -> TextIO:
    """Open (create or truncate) an output text file, UTF-8, before a run: a path that
    cannot be written fails first, with the flag named.

    Raises
    ------
    CliError
        The directory does not exist, the path is a directory, or it is not writable.
    """
    try:
        return open(path, "w", encoding="utf-8", newline="")  # the caller closes it
    except OSError as exc:
        raise CliError(f"{flag} {os.fspath(path)}: {reason(exc)}") from None


def check_output_path(path: str | os.PathLike[str], flag: str) -> None:
    """Refuse, before a long run, an output file that could not be written at its end:
    its directory must exist and be writable, and the path must not be a directory.
    Nothing is created or truncated.

    >>> check_output_path("/nonexistent-dir/out.json", "--json")
    Traceback (most recent call last):
    ...
    glosa_core._command.CliError: --json /nonexistent-dir/out.json: no directory /nonexistent-dir
    """
    target = Path(path)
    parent = target.parent
    if target.is_dir():
        raise CliError(f"{flag} {os.fspath(path)}: is a directory")
    if not parent.is_dir():
        raise CliError(f"{flag} {os.fspath(path)}: no directory {parent}")
    if not os.access(parent, os.W_OK):
        raise CliError(f"{flag} {os.fspath(path)}: directory {parent} is not writable")
