"""Atomic file writes: a reader never sees a half-written output, and a failed run leaves none."""

import os
import pathlib
import tempfile


def _default_mode():
    """0o666 less the process umask: what a plain open() would have given (mkstemp gives 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_text(path, text: str) -> None:
    """Write `text` to `path` through a temporary file in the same folder, then rename it.

    Example (missing folders are made; no temporary file is left behind):

    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> atomic_write_text(folder / "out" / "note.txt", "done\\n")
    >>> (folder / "out" / "note.txt").read_text(), [p.name for p in (folder / "out").iterdir()]
    ('done\\n', ['note.txt'])
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w") as stream:
            stream.write(text)
        os.chmod(temporary, _default_mode())
        os.replace(temporary, path)
    except BaseException:
        pathlib.Path(temporary).unlink(missing_ok=True)
        raise


def atomic_write_bytes_via(path, write) -> None:
    """Call `write(temporary_path)` (e.g. a matplotlib savefig), then rename it onto `path`.

    Example (a writer that fails leaves nothing):

    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> atomic_write_bytes_via(folder / "a.bin", lambda temporary: open(temporary, "wb").write(b"42"))
    >>> def broken(temporary):
    ...     raise RuntimeError("disk full")
    >>> try:
    ...     atomic_write_bytes_via(folder / "b.bin", broken)
    ... except RuntimeError:
    ...     pass
    >>> sorted(p.name for p in folder.iterdir()), (folder / "a.bin").read_bytes()
    (['a.bin'], b'42')
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.",
                                         suffix=path.suffix)
    os.close(handle)
    try:
        write(temporary)
        os.chmod(temporary, _default_mode())
        os.replace(temporary, path)
    except BaseException:
        pathlib.Path(temporary).unlink(missing_ok=True)
        raise
