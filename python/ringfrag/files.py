# SPDX-License-Identifier: GPL-3.0-or-later
"""The one way the Python side writes a file: to a temporary name beside it (named by the
process, so that two writers of one directory do not rename each other's halves), flushed to
disk, then renamed — no half-written file under its final name. Also the command line of the
table tools (reproduction, screening), which write their table that way."""

import argparse
import errno
import json
import os
import sys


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


def table_tool_main(argv, name, description, dirs_help, compute, markdown, errors):
    """The command line of a tool that turns directories into a Markdown table: prints
    markdown(compute(dirs)); with --out DIR also writes DIR/NAME.md and DIR/NAME.json (the
    result). An exception of the types `errors` is a bad directory: one line, status 2."""
    parser = argparse.ArgumentParser(prog=f"python3 -m ringfrag.{name}", description=description)
    parser.add_argument("dirs", nargs="+", help=dirs_help)
    parser.add_argument("--out", help=f"also write {name}.md and {name}.json here")
    args = parser.parse_args(argv)
    try:
        result = compute(args.dirs)
    except errors as why:
        print(f"ringfrag: {name}: {why}", file=sys.stderr)
        return 2
    text = markdown(result)
    sys.stdout.write(text)
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        for suffix, content in (("md", text), ("json", json.dumps(result, indent=1))):
            write_atomically(os.path.join(args.out, f"{name}.{suffix}"),
                             lambda f, c=content: f.write(c))
    return 0
