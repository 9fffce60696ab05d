"""Every function and method in ``vsim/`` by its length, longest first (not a test).

A function's length is its lines from the ``def`` line to its last line, nested
functions and its docstring included (decorators left out). It exits 1 when any
function is over ``--limit`` lines (default 80) and its docstring does not say why,
with the phrase "Long because"; the listing marks such functions ``TOO LONG`` and
the ones with a stated reason ``reason``.

    python benchmarks/long_functions.py [--limit 80] [--top 30] [--exclude vsim/sim]

``--exclude`` leaves out the files under a folder (repeatable), for checking one
part of the package while another is being worked on elsewhere.
"""

from __future__ import annotations

import argparse
import ast
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: The phrase a long function's docstring carries to say why it is long.
REASON = "Long because"


@dataclass(frozen=True)
class Function:
    """One function or method: where it is, how long, and whether it says why."""

    path: str
    qualname: str
    lineno: int
    lines: int
    has_reason: bool


def functions_in(path: Path, rel: str) -> list[Function]:
    """Every function and method of one source file, nested ones by dotted name.

    Parameters
    ----------
    path : Path
        The Python file to read.
    rel : str
        Its name as listed (relative to the repository root).
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found: list[Function] = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                name = f"{prefix}{child.name}"
                doc = ast.get_docstring(child) or ""
                found.append(Function(rel, name, child.lineno,
                                      child.end_lineno - child.lineno + 1, REASON in doc))
                visit(child, f"{name}.")
            elif isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.")
            else:
                visit(child, prefix)

    visit(tree, "")
    return found


def all_functions(package: Path, exclude: list[str]) -> list[Function]:
    """Every function under ``package``, longest first, files under ``exclude`` left out."""
    out: list[Function] = []
    skip = [(ROOT / e).resolve() for e in exclude]
    for path in sorted(package.rglob("*.py")):
        if any(path.resolve().is_relative_to(s) for s in skip):
            continue
        out.extend(functions_in(path, str(path.relative_to(ROOT))))
    return sorted(out, key=lambda f: (-f.lines, f.path, f.lineno))


def main(argv: list[str] | None = None) -> int:
    """List the functions and return 1 when one is over the limit without a reason."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=int, default=80, help="lines allowed without a reason")
    ap.add_argument("--top", type=int, default=30,
                    help="how many to list at least (every one over the limit is listed)")
    ap.add_argument("--exclude", action="append", default=[],
                    help="a folder (relative to the repository) to leave out")
    args = ap.parse_args(argv)

    funcs = all_functions(ROOT / "vsim", args.exclude)
    bad = [f for f in funcs if f.lines > args.limit and not f.has_reason]
    for i, f in enumerate(funcs):
        if i >= args.top and f.lines <= args.limit:
            break
        mark = ("TOO LONG" if not f.has_reason else "reason") if f.lines > args.limit else ""
        print(f"{f.lines:5d}  {f.path}:{f.lineno}  {f.qualname}  {mark}".rstrip())
    print(f"{len(funcs)} functions; {len(bad)} over {args.limit} lines without "
          f'"{REASON}" in the docstring')
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
