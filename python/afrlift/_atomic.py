"""Write files so that a crash never leaves a user's file half-written."""
from __future__ import annotations

import contextlib
import os
import pathlib
import secrets
from typing import Iterator

_TMP_ATTEMPTS = 100


def _create_temp_beside(path: pathlib.Path) -> pathlib.Path:
    """Create an empty, new temporary file beside ``path`` and return its path.

    Created with mode 0o666 so that the process's umask (and a directory's default ACL) decides
    the permissions, as for any file a program writes: ``tempfile.mkstemp`` would make it 0600,
    and a store shared by a group (umask 002 on a cluster) would then be unreadable to the others.
    """
    for _ in range(_TMP_ATTEMPTS):
        tmp = path.parent / f".{path.name}.{secrets.token_hex(6)}.tmp"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"no free temporary name beside {os.fspath(path)!r} "
                          f"after {_TMP_ATTEMPTS} attempts")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[pathlib.Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only if the block succeeds.

    The file gets the permissions the umask allows (0o666 & ~umask). Writers that add their own
    extension (``np.savez`` with a name) should write to an open file handle of the yielded path
    instead.
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp_path = _create_temp_beside(path)
    try:
        yield tmp_path
        with open(tmp_path, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))
