"""Writing files safely: atomic replacement, per-process temporary names, file names
from user data, and text that is safe to print.

* :func:`atomic_write` writes through a temporary file in the destination folder
  (a name unique to this process and call) and renames it into place, so a reader
  never sees a half-written file and a failed write (a full disk) leaves neither the
  temporary file nor a truncated destination behind.
* :func:`safe_file_stem` turns user data (a model's name, a path the user typed) into
  one path component: no separators, no control characters, no ``..``.
* :func:`printable` escapes control characters, ANSI escape sequences and Unicode
  direction overrides, so a name from a model file cannot drive the terminal.
"""

from __future__ import annotations

import os
import re
import secrets
import unicodedata
from collections.abc import Callable
from pathlib import Path

__all__ = ["atomic_write", "printable", "safe_file_stem", "temporary_path"]

#: Characters escaped by :func:`printable`: C0 controls (but newline and tab), DEL,
#: C1 controls (``\x80``-``\x9f``, which include the 8-bit CSI), and the Unicode
#: bidirectional overrides and isolates that reorder what the terminal shows.
_UNPRINTABLE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def _escape(m: re.Match[str]) -> str:
    code = ord(m.group(0))
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def printable(text: str) -> str:
    """``text`` with every control character written as an escape (``\\x1b``): what a
    terminal shows is exactly the characters, never an instruction to it."""
    return _UNPRINTABLE.sub(_escape, text)


_STEM_BAD = re.compile(r"[\x00-\x1f\x7f-\x9f/\\:*?\"<>|]+")


def safe_file_stem(text: str, *, default: str = "model", max_length: int = 100) -> str:
    """One path component made from user data: separators, control characters and
    the characters Windows forbids become ``_``; leading dots are dropped (no hidden
    file, no ``..``); at most ``max_length`` characters; ``default`` if nothing is left.

    >>> safe_file_stem("../../etc/passwd")
    '_.._etc_passwd'
    """
    name = unicodedata.normalize("NFC", str(text))
    name = _STEM_BAD.sub("_", name)
    name = _UNPRINTABLE.sub("_", name).strip().lstrip(".").strip()
    name = name[:max_length].rstrip(". ")
    return name or default


def temporary_path(path: Path) -> Path:
    """A new, empty file next to ``path`` whose name is unique to this process and
    call (``.NAME.<pid>.<random>.partial``): two writers never share one. Created
    with the usual permissions (``0o666`` less the umask), as ``path`` would be."""
    for _ in range(100):
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.partial")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:  # pragma: no cover - 32 random bits collided
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(17, "no free temporary name", str(path))  # pragma: no cover


def atomic_write(path: str | os.PathLike[str], write: Callable[[Path], None]) -> None:
    """Write ``path`` atomically: ``write(tmp)`` fills a temporary file in the same
    folder, which is then renamed over ``path``.

    Raises
    ------
    OSError
        From creating, writing or renaming the temporary file (full disk, a folder
        where the file goes, no permission); the temporary file is removed and
        ``path`` is left as it was.
    """
    dest = Path(path)
    tmp = temporary_path(dest)
    try:
        write(tmp)
        if dest.is_dir():
            raise IsADirectoryError(21, "Is a directory", str(dest))
        os.replace(tmp, dest)
    finally:
        try:
            if tmp.is_file() or tmp.is_symlink():
                tmp.unlink()
        except OSError:  # pragma: no cover - the folder itself went away
            pass
