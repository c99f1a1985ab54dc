"""Thin file helpers around the readers: the only place glosa_core opens a file.

The core (``glosa_core.readers``) takes text or parsed trees and never does I/O; these
functions read a file, bounded in size, and hand its bytes to the readers.
"""

from __future__ import annotations

import os
from typing import Final

from glosa_core._check import check_int
from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.mapdata import MapData
from glosa_core.readers import (
    DEFAULT_MAX_INPUT_BYTES,
    DecodedMessage,
    MessageForm,
    read_map_csv,
    read_message,
)

__all__ = ["read_map_csv_file", "read_message_file"]

_CHUNK_BYTES: Final = 1 << 20  # 1 MiB read at a time


def _read_bounded(path: str | os.PathLike[str], max_bytes: int) -> bytes:
    # An int would be opened as a file descriptor, bytes as a path in another encoding.
    if not isinstance(path, str | os.PathLike):
        raise InvalidInputError("path", "a str or os.PathLike file name", type(path).__name__)
    check_int("max_bytes", max_bytes, 1, 1 << 40)
    # Read in chunks: read(max_bytes + 1) would allocate the whole bound (256 MiB for the
    # CSV helper) whatever the file's size.
    chunks: list[bytes] = []
    size = 0
    with open(path, "rb") as handle:
        while size <= max_bytes:
            chunk = handle.read(min(_CHUNK_BYTES, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    if size > max_bytes:
        raise DecodeError("(document)", f"at most {max_bytes} bytes", f"more, in {path}")
    return b"".join(chunks)


def read_message_file(
    path: str | os.PathLike[str],
    *,
    form: MessageForm | None = None,
    edition: J2735Edition = DEFAULT_EDITION,
    max_bytes: int = DEFAULT_MAX_INPUT_BYTES,
) -> DecodedMessage:
    """Read a decoded MAP or SPaT message from a file (see ``readers.read_message``).

    Parameters
    ----------
    path : str or os.PathLike
        The file (XER, ODE JSON or JER); at most ``max_bytes`` are read.
    form, edition
        As for :func:`glosa_core.readers.read_message`.
    max_bytes : int
        Largest file read, bytes; a longer file raises DecodeError without being read whole.

    Raises
    ------
    DecodeError
        The message is malformed or too large.
    InvalidInputError
        An argument has the wrong type or is out of its domain (``path`` not a str or
        os.PathLike, ``max_bytes`` not in 1..2^40).
    OSError
        The file cannot be opened.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = pathlib.Path(tmp, "spat.json")
    ...     _ = p.write_text('{"messageId": 19, "value": {"intersections": [{"id": {"id": 1},'
    ...         ' "revision": 0, "status": "0000", "states": [{"signalGroup": 2,'
    ...         ' "state-time-speed": [{"eventState": "dark"}]}]}]}}')
    ...     read_message_file(p).form
    <MessageForm.PYCRATE_JER: 'pycrate-jer'>
    """
    data = _read_bounded(path, max_bytes)
    return read_message(data, form=form, edition=edition, max_bytes=max_bytes)


def read_map_csv_file(
    path: str | os.PathLike[str],
    *,
    edition: J2735Edition = DEFAULT_EDITION,
    max_bytes: int = 64 * DEFAULT_MAX_INPUT_BYTES,
) -> list[MapData]:
    """The MAPs of a multi-MAP CSV file (``MAP,<ms offset>,<json>`` a line, UTF-8).

    See :func:`glosa_core.readers.read_map_csv`; ``max_bytes`` bounds the file (256 MiB).
    Raises as :func:`read_message_file` does.

    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = pathlib.Path(tmp, "maps.csv")
    ...     _ = p.write_text("")
    ...     read_map_csv_file(p)
    []
    """
    data = _read_bounded(path, max_bytes)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DecodeError("(document)", "UTF-8 text", str(exc)) from None
    return read_map_csv(text, edition=edition)
