"""A name imported only for type checking is never used at run time without its import.

``vsim run`` keeps python-control and other slow packages off its path by importing them
inside the functions that need them (docs/outputs.md), with the module-level import under
``if TYPE_CHECKING:`` for the annotations. ruff counts that import as a binding, so a
function that calls ``ct.ss`` and forgets its own ``import control as ct`` passes the
linter and fails only when it is called (a merge left two such functions in
vsim/vss/six_dof_law.py). This test reads every module's syntax tree instead.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

from conftest import ROOT


def _imported(nodes: Iterator[ast.AST]) -> set[str]:
    return {alias.asname or alias.name.split(".")[0] for n in nodes
            if isinstance(n, ast.Import | ast.ImportFrom) for alias in n.names}


def _type_checking_only(tree: ast.Module) -> set[str]:
    """Names the module imports under ``if TYPE_CHECKING:`` and nowhere else at its top."""
    checking, top = set(), set()
    for node in tree.body:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            checking |= _imported(ast.walk(node))
        elif isinstance(node, ast.Import | ast.ImportFrom | ast.If | ast.Try):
            top |= _imported(ast.walk(node))
    return checking - top


def _without_annotations(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> list[ast.AST]:
    """The function's nodes that run: its body, not its annotations (postponed by
    ``from __future__ import annotations``)."""
    body = [n for stmt in fn.body for n in ast.walk(stmt)]
    skip = {id(x) for n in body if isinstance(n, ast.AnnAssign) for x in ast.walk(n.annotation)}
    for n in body:
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef):
            args = [*n.args.posonlyargs, *n.args.args, *n.args.kwonlyargs]
            notes = [a.annotation for a in args if a.annotation] + ([n.returns] if n.returns
                                                                     else [])
            skip |= {id(x) for note in notes for x in ast.walk(note)}
    return [n for n in body if id(n) not in skip]


def _functions(tree: ast.Module) -> list[ast.FunctionDef | ast.AsyncFunctionDef]:
    """The module's functions and its classes' methods (nested ones are in their body)."""
    kinds = ast.FunctionDef | ast.AsyncFunctionDef
    return [n for n in tree.body if isinstance(n, kinds)] + [
        m for c in tree.body if isinstance(c, ast.ClassDef) for m in c.body if isinstance(m, kinds)]


def _unbound_uses(path: Path, base: Path = ROOT) -> list[str]:
    """``file:line function uses name`` for each run-time use of a type-checking-only name
    in a function that does not import it itself."""
    tree = ast.parse(path.read_text())
    names = _type_checking_only(tree)
    found = []
    for fn in _functions(tree) if names else []:
        nodes = _without_annotations(fn)
        unbound = names - _imported(iter(nodes))
        found += [f"{path.relative_to(base).as_posix()}:{n.lineno} {fn.name} uses {n.id}"
                  for n in nodes if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)
                  and n.id in unbound]
    return found


def test_no_function_uses_a_name_imported_only_for_type_checking():
    found = [f for path in sorted((ROOT / "vsim").rglob("*.py")) for f in _unbound_uses(path)]
    assert not found, "\n".join(found)


def test_the_check_finds_a_forgotten_lazy_import(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from __future__ import annotations\nfrom typing import TYPE_CHECKING\n"
                   "if TYPE_CHECKING:\n    import control as ct\n\n"
                   "def good(x: ct.StateSpace) -> ct.StateSpace:\n    import control as ct\n"
                   "    return ct.ss(1, 1, 1, 0)\n\n"
                   "def bad(x: ct.StateSpace) -> None:\n    y: ct.StateSpace = x\n"
                   "    return ct.poles(y)\n")
    assert _unbound_uses(bad, tmp_path) == ["bad.py:12 bad uses ct"]
