"""Safe output files: written to a temporary file, then renamed into place.

Every file the package writes for a user (plots, reports, JSON) goes through
:func:`atomic_write_bytes` or :func:`atomic_write_text`, so that

* a reader (or a crash) never sees a half-written file: the data goes to a
  temporary file in the same directory, is flushed to disk, and only then
  renamed over the target (``os.replace`` is atomic within one file system);
* an existing file is never overwritten unless asked (``force=True``, the
  CLI's ``--force``).  Messages name ``force=True``; the CLI says ``--force``;
* only regular files are written: an empty name, a directory, a FIFO, a device
  or a socket is refused, with or without ``force`` and whoever runs it (root
  could otherwise replace a device node); a symbolic link is written through
  (with ``force``): the file it points to is replaced, atomically, and the link
  stays a link.

A writer that produces bytes in memory (``fig.savefig(io.BytesIO())``, a
rendered report) hands them over in one call::

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    atomic_write_bytes(path, buffer.getvalue(), force=args.force)

The names of the built-in examples (the package's data files) are listed here too, below every layer that
names them in a message (the spec files, the model readers' hints).
"""

from __future__ import annotations

import os
import stat
import tempfile
from importlib import resources
from pathlib import Path

from ._errors import OutputError, SpecError

__all__ = ["atomic_write_bytes", "atomic_write_text", "example_names", "output_path_problem", "read_bounded",
           "MAX_INPUT_BYTES"]

#: Largest input file read (a spec file is a few kB; ``/dev/zero`` would never end).
MAX_INPUT_BYTES = 1 << 20

_SPECIAL = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
            (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def _shown(path: Path) -> str:
    text = str(path)
    return text if text.isprintable() else repr(text)


def _new_file_mode() -> int:
    # mkstemp creates 0600 files; a plot or report should get the usual 0666 & ~umask.
    # os.umask can only be read by setting it, so set it back at once.
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _kind_of(mode: int) -> str | None:
    for test, kind in _SPECIAL:
        if test(mode):
            return kind
    return None


def output_path_problem(path) -> str | None:
    """Why ``path`` cannot be an output file whatever ``force`` says, or None.

    Refused: an empty name, and an existing directory, FIFO, device or socket,
    also behind a symbolic link (only regular files are replaced).

    Examples
    --------
    >>> output_path_problem("")
    "expected a file name, got ''"
    >>> output_path_problem("/dev/null")
    'is a character device, not a regular file; not replaced, even with force=True'
    >>> output_path_problem("no-such-file.png") is None
    True
    """
    text = os.fspath(path)
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if not text.strip():
        return f"expected a file name, got {text!r}"
    try:
        mode = os.stat(text).st_mode  # follows a symbolic link: its target is what would be written
    except FileNotFoundError:
        return None  # a new file (or a link to one not made yet)
    except OSError as exc:  # a loop of links, a name too long, ...
        return f"cannot be written: {exc.strerror or exc}"
    kind = _kind_of(mode)
    if kind == "a directory":
        return "is a directory, expected a file name to write"
    if kind is not None:
        return f"is {kind}, not a regular file; not replaced, even with force=True"
    return None


def read_bounded(path, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of an input file, refusing devices and anything over ``limit`` bytes
    before reading it (a FIFO or pipe, ``<(...)``, is read up to the limit).

    Raises
    ------
    SpecError
        ``path`` is a device or socket, or holds more than ``limit`` bytes.
    OSError
        The file cannot be opened or read (``FileNotFoundError``, ``IsADirectoryError``, ...).

    Examples
    --------
    >>> read_bounded("/dev/zero")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: /dev/zero: is a character device, expected a file
    """
    shown = _shown(Path(path))
    mode = os.stat(path).st_mode
    kind = _kind_of(mode)
    if kind == "a directory":
        raise IsADirectoryError(21, "Is a directory", os.fspath(path))
    if kind not in (None, "a FIFO (named pipe)"):
        raise SpecError(shown, f"is {kind}, expected a file")
    too_big = f"is larger than the limit of {limit} bytes for an input file"
    if stat.S_ISREG(mode) and os.stat(path).st_size > limit:
        raise SpecError(shown, too_big)
    with open(path, "rb") as handle:
        data = handle.read(limit + 1)
    if len(data) > limit:
        raise SpecError(shown, too_big)
    return data


def atomic_write_bytes(path, data: bytes, force: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The target file.  Its directory must exist.
    data : bytes
    force : bool
        Overwrite an existing file.  Without it an existing ``path`` is left
        untouched and :class:`SpecError` is raised.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    SpecError
        ``path`` exists (and ``force`` is false), is empty, a directory, a
        FIFO, a device or a socket (even with ``force``), or its directory
        does not exist.  The field of the error is the path.  With ``force``
        a symbolic link is written through: the file it points to is replaced.
    OutputError
        The file system refused the write (also an ``OSError``); the old file,
        if any, is left as it was and no temporary file remains.
    """
    problem = output_path_problem(path)  # before Path(): Path("") is the current folder
    shown = _shown(Path(path)) if os.fspath(path) else "path"
    if problem is not None:
        raise SpecError(shown, problem)
    path = Path(path)
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise SpecError(shown, f"expected bytes to write, got {type(data).__name__}")
    if force and path.is_symlink():  # write through the link: replace the file it points to
        path = Path(os.path.realpath(path))
    directory = path.parent
    if not directory.is_dir():
        raise SpecError(shown, f"cannot write: directory {_shown(directory)} does not exist")
    if path.exists() and not force:
        raise SpecError(shown, "file exists; not overwritten without force=True")
    try:
        fd, tmp_name = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(shown, f"cannot write: {exc.strerror or exc}", exc.errno) from None
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        mode = (path.stat().st_mode & 0o7777) if path.exists() else _new_file_mode()
        os.chmod(tmp, mode)
        if force:
            os.replace(tmp, path)
        else:
            _link_without_overwrite(tmp, path, shown)
        _fsync_directory(directory)
    except OSError as exc:
        raise OutputError(shown, f"cannot write: {exc.strerror or exc}", exc.errno) from None
    finally:
        # After a successful replace the temporary name is gone; after a failure remove it.
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass
    return path


def atomic_write_text(path, text: str, force: bool = False, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write_bytes`).

    The text is written as given (no newline translation), encoded with
    ``encoding`` (UTF-8 by default).
    """
    if not isinstance(text, str):
        raise SpecError(_shown(Path(path)), f"expected text to write, got {type(text).__name__}")
    shown = _shown(Path(path))
    try:
        data = text.encode(encoding)
    except LookupError:
        raise SpecError(shown, f"unknown text encoding {encoding!r}") from None
    except UnicodeEncodeError as exc:
        raise SpecError(shown, f"cannot encode character {exc.start} of the text as {encoding}: {exc.reason}") from None
    return atomic_write_bytes(path, data, force=force)


def _link_without_overwrite(tmp: Path, path: Path, shown: str) -> None:
    """Move ``tmp`` to ``path`` unless ``path`` exists, without a check-then-write race.

    ``os.link`` fails if the target exists, atomically; where hard links are not
    supported (some network or FAT file systems) fall back to check, then rename.
    """
    try:
        os.link(tmp, path)
    except FileExistsError:
        raise SpecError(shown, "file exists; not overwritten without force=True") from None
    except OSError:
        if path.exists():
            raise SpecError(shown, "file exists; not overwritten without force=True") from None
        os.replace(tmp, path)


def _fsync_directory(directory: Path) -> None:
    # Make the rename itself durable (POSIX); Windows cannot open a directory.
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def example_names() -> tuple[str, ...]:
    """Names of the built-in example specs.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.example_names()
    ('bck-6.1', 'first-order', 'servo')
    """
    folder = resources.files("kharitonov_ude") / "_examples"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))
