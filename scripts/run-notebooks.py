#!/usr/bin/env python3
"""Runs every notebook of python/examples/ (or those named) with nbclient, failing on
any error; with --check-stripped, only checks that none is committed with outputs.

    python scripts/run-notebooks.py [--timeout SECONDS] [NOTEBOOK ...]
    python scripts/run-notebooks.py --check-stripped [NOTEBOOK ...]
"""

import argparse
import json
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent


def unstripped(path):
    """The problems of a notebook that is not stripped of its outputs."""
    problems = []
    document = json.loads(path.read_text(encoding="utf-8"))
    for n, cell in enumerate(document.get("cells", []), 1):
        if cell.get("cell_type") != "code":
            continue
        if cell.get("outputs"):
            problems.append(f"cell {n} has outputs")
        if cell.get("execution_count") is not None:
            problems.append(f"cell {n} has an execution count")
    return problems


def execute(path, timeout):
    import nbclient
    import nbformat

    notebook = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        notebook,
        timeout=timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", type=pathlib.Path)
    parser.add_argument("--timeout", type=int, default=300, help="seconds per cell")
    parser.add_argument("--check-stripped", action="store_true")
    args = parser.parse_args()
    notebooks = args.notebooks or sorted((ROOT / "python" / "examples").glob("*.ipynb"))
    if not notebooks:
        print("no notebooks found", file=sys.stderr)
        return 1
    failed = 0
    for path in notebooks:
        if args.check_stripped:
            problems = unstripped(path)
            for p in problems:
                print(f"{path}: {p} (commit notebooks with their outputs cleared)", file=sys.stderr)
            failed += bool(problems)
            continue
        start = time.monotonic()
        try:
            execute(path, args.timeout)
        except Exception as e:  # any cell error, timeout or dead kernel fails the run
            print(f"{path}: FAILED: {e}", file=sys.stderr)
            failed += 1
            continue
        print(f"{path}: ran in {time.monotonic() - start:.1f} s")
    if args.check_stripped and not failed:
        print(f"{len(notebooks)} notebooks, all stripped of outputs")
    return 1 if failed else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
