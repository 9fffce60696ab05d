"""numpy's developer tools, loaded only if something uses them (issue 25's fixed cost).

scipy (1.15 and later) clones numpy's namespace for its array-API layer when
``scipy.linalg`` is first imported: ``from numpy import *`` and a ``getattr`` of every
public name. numpy loads its submodules on first access, so the clone imports
``numpy.f2py`` (the Fortran wrapper generator: its ``crackfortran`` compiles hundreds of
regular expressions) and ``numpy.testing`` (unittest with it), 0.4-0.5 s of every run's
start that no run uses. :func:`defer_numpy_tools` hands numpy those two submodules as
the standard library's lazy modules (:class:`importlib.util.LazyLoader`): the clone
binds them, and a module's code runs on the first attribute anything reads from it,
as before. Nothing else changes: the same modules, the same objects, later.

Importing this module defers them (``vsim.sim.runner`` imports it before anything
imports scipy); :func:`defer_numpy_tools` is the same, for a caller's own order.
:func:`hide_pandas` (the recording's child calls it) makes pandas unimportable in a
process that never uses it, where pyarrow would import it only to ask a question.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import sys

#: numpy's submodules for developers, which scipy's namespace clone imports unused.
DEFERRED = ("f2py", "testing")


def defer_numpy_tools(names: tuple[str, ...] = DEFERRED) -> None:
    """Make ``numpy.<name>`` for each of ``names`` a lazy module, unless already imported.

    Call it before the process first imports scipy; a second call does nothing.
    """
    import numpy

    for name in names:
        full = f"numpy.{name}"
        if full in sys.modules or name in vars(numpy):
            continue  # imported already (or deferred already): leave it as it is
        spec = importlib.util.find_spec(full)
        if spec is None or spec.loader is None:
            continue
        spec.loader = importlib.util.LazyLoader(spec.loader)
        module = importlib.util.module_from_spec(spec)
        sys.modules[full] = module
        spec.loader.exec_module(module)  # arms the load on first attribute access
        setattr(numpy, name, module)  # numpy's own __getattr__ then never imports it


defer_numpy_tools()


class _Hidden(importlib.abc.MetaPathFinder):
    """An import finder before every other that says a module is not installed."""

    def __init__(self, top: str) -> None:
        self.top = top

    def find_spec(self, name: str, path: object = None, target: object = None) -> None:
        if name == self.top or name.startswith(f"{self.top}."):
            raise ModuleNotFoundError(f"{name}: hidden from this process", name=name)
        return None


def hide_pandas() -> None:
    """Make ``import pandas`` fail in this process, as if it were not installed.

    For the recording's child (:mod:`vsim.outputs.recording_child`), which never uses
    pandas: pyarrow's ``pa.array``, which the Rerun SDK builds its arrays with, imports
    pandas on its first call only to ask whether its input is a pandas object (0.17 s
    of CPU of the child's start, uncontended), and takes a failed import as "no pandas".
    A process that imported pandas already keeps it. ``importlib.util.find_spec("pandas")``
    then raises ModuleNotFoundError too, instead of returning None.
    """
    if "pandas" in sys.modules or any(isinstance(f, _Hidden) for f in sys.meta_path):
        return
    sys.meta_path.insert(0, _Hidden("pandas"))
