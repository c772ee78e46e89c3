# SPDX-License-Identifier: GPL-3.0-or-later
"""The one way the Python side writes a file: to a temporary name beside it (named by the
process, so that two writers of one directory do not rename each other's halves), flushed to
disk, then renamed — no half-written file under its final name."""

import errno
import os


def write_atomically(path, write, binary=False):
    """Calls write(f) on a temporary file beside path and renames it to path when complete.
    $RINGFRAG_FAIL_WRITE (the test hook of every ringfrag writer, docs/output.md): a path
    containing it fails as on a full disk."""
    temporary = f"{path}.{os.getpid()}.tmp"
    try:
        with open(temporary, "wb" if binary else "w",
                  **({} if binary else {"encoding": "utf-8", "newline": ""})) as f:
            fail = os.environ.get("RINGFRAG_FAIL_WRITE")
            if fail and fail in path:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
