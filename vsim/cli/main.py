"""The ``vsim`` command line.

Each subcommand lives in its own module under :mod:`vsim.cli` with two
functions: ``add_arguments(parser)`` and ``run(args) -> int``. Only the module
of the command named is imported, and heavy imports happen inside its ``run``,
so that ``vsim --help`` and a command's ``--help`` are instant
(benchmarks/import_time.py).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import signal
import sys
from collections.abc import Sequence
from typing import Any

from vsim import __version__
from vsim.core.errors import VsimError

# name -> (module, one-line help). Keep in the order a new user meets them.
COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("vsim.cli.run", "run one scenario file: history, metrics, recording and report"),
    "campaign": ("vsim.cli.campaign", "run a campaign matrix on Dask, resumable, summarized"),
    "report": ("vsim.cli.report", "rebuild a run's report, metrics, recording from history"),
    "view": ("vsim.cli.view", "open a run's recording in the Rerun Viewer (or say how)"),
    "freq": ("vsim.cli.freq", "frequency-domain validation of a sweep run: host/model "
             "response, delay, MUAD"),
    "compare": ("vsim.cli.compare", "two runs side by side: setup differences, verdicts, "
                "metrics"),
    "targets": ("vsim.cli.targets", "the model airplanes shipped: name, forms, axes, rows, "
                "source"),
    "modes": ("vsim.cli.modes", "modes of the C-5A linear models (Table II/III configs)"),
    "hq": ("vsim.cli.hq", "MIL-F-8785C Levels of C-5A configurations vs pilot ratings"),
    "margins": ("vsim.cli.margins",
                "maneuver point, static and dynamic margin, CAP (seed 003)"),
    "linkage": ("vsim.cli.linkage",
                "compliant elevator linkage: stick travel and force per g vs speed (seed 000)"),
    "ryan92": ("vsim.cli.ryan92", "Ryan 92 VTOL: case and hover modes, hover pitch damper"),
    "calibrate": ("vsim.cli.calibrate", "design and flight-verify the lateral feedback gains"),
    "host": ("vsim.cli.host", "trim the JSBSim host (B26 ...): trim, modes, L_alpha vs C-5A"),
}


#: What ``vsim --help`` shows under the commands: one example a line.
EXAMPLES = """\
examples:
  vsim run scenarios/ils_standard.toml --out runs/ils_standard
  vsim run scenarios/ils_standard.toml --out runs/ils_K --long K --json
  vsim report runs/ils_standard
  vsim compare runs/ils_standard runs/ils_K
  vsim -q campaign scenarios/c5a_program.toml --out runs/program
  vsim COMMAND --help        (each command's options and examples)

-q shows only warnings and errors on stderr; -v adds debug detail. Files are written
only under --out (or a path an option names), never into the current folder unasked.
"""


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line with exit status 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


class _TextHelp(argparse.RawDescriptionHelpFormatter):
    """Help as plain text: the docstrings' line breaks kept, their RST ``literals`` bare."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(text.replace("``", ""))

    def _expand_help(self, action: argparse.Action) -> str:
        return super()._expand_help(action).replace("``", "")


def _add_verbosity(parser: argparse.ArgumentParser, default: object) -> None:
    """``-q`` / ``-v``, before the command or after it (``vsim -q run ...``, ``vsim run -q``)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", dest="verbosity", action="store_const", const=-1,
                       default=default, help="only warnings and errors on stderr")
    group.add_argument("-v", "--verbose", dest="verbosity", action="store_const", const=1,
                       default=default, help="also debug detail on stderr")


def _chosen(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names (its first word that is not a top-level option)."""
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; with ``argv``, only the command it names has its module imported.

    ``vsim --help`` and ``vsim run ...`` then import no other command's module (each
    may import numpy, matplotlib, ...): the help takes what the interpreter's start does.
    Without ``argv`` every command is built in full.
    """
    parser = _Parser(
        prog="vsim",
        description=(
            "Emulate a variable-stability in-flight simulator: a JSBSim host airplane\n"
            "made to fly like a linear model airplane (the C-5A of CAL's 1965 B-26\n"
            "programme) by model following and response feedback."
        ),
        epilog=EXAMPLES,
        formatter_class=_TextHelp,
    )
    parser.add_argument("--version", action="version", version=f"vsim {__version__}")
    _add_verbosity(parser, 0)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    chosen = None if argv is None else _chosen(argv)
    for name, (module_name, help_text) in COMMANDS.items():
        if argv is not None and name != chosen:
            sub.add_parser(name, help=help_text)  # listed in the help, never parsed
            continue
        module = importlib.import_module(module_name)
        p = sub.add_parser(name, help=help_text, formatter_class=_TextHelp,
                           description=(module.__doc__ or help_text).strip())
        _add_verbosity(p, argparse.SUPPRESS)  # absent here: the top level's value stands
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


class _StderrHandler(logging.StreamHandler):
    """A handler to whatever ``sys.stderr`` is when a line is logged, not when it was made.

    One command after another in a process (a test, a notebook) may each swap stderr.
    """

    @property
    def stream(self) -> Any:  # type: ignore[override]
        return sys.stderr

    @stream.setter
    def stream(self, _value: Any) -> None:
        pass  # logging.StreamHandler sets it on construction; stderr is read each time


def _say_notes(verbosity: int = 0) -> None:
    """vsim's logger (progress, notes such as a first compile) as one stderr line each.

    ``verbosity`` -1 (``-q``): warnings and errors only; 0: info; 1 (``-v``): debug.
    """
    log = logging.getLogger("vsim")
    if not any(isinstance(h, _StderrHandler) for h in log.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("vsim: %(message)s"))
        log.addHandler(handler)
    log.setLevel({-1: logging.WARNING, 1: logging.DEBUG}.get(verbosity, logging.INFO))


def one_blas_thread() -> None:
    """One OpenBLAS thread for this process and the ones it starts, unless the user set it.

    numpy's and scipy's OpenBLAS start a thread a core, which spin after each call: vsim's
    matrices are a few dozen rows (the loop is numba's, the designs small), so the second
    thread only took a core from the recording's child or a campaign's other worker. A
    10-s ``vsim run``: 4.2-5.0 s of CPU before, 3.9-4.1 s after. Read by OpenBLAS when
    it loads, so it acts on a console run (before numpy is imported) and on the processes
    a run starts (the recording's child, a campaign's Dask workers); a notebook that has
    imported numpy keeps its threads.
    """
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def arrow_without_huge_pages() -> None:
    """No transparent huge pages in this process, once pyarrow loads, nor in those it starts.

    pyarrow allocates through mimalloc 3, which asks for huge pages where the kernel
    allows them on request; the kernel then zeroes two megabytes at the first touch of
    any page in them. Told not to, mimalloc turns them off for the whole process
    (``prctl(PR_SET_THP_DISABLE)``, inherited by every process it starts), not for its own
    memory alone: numpy's large arrays, which it asks huge pages for, get none either
    (a 64-MiB array here: 66 MiB of huge pages without the setting, none with it).
    A run writes its history once, into fresh memory: measured
    (``perf`` of ``vsim run`` of the main job), zeroing under mimalloc's
    ``mi_page_free_list_extend`` was the history writer's largest cost, which took 29-44 ms
    for a 340-s approach and 11-17 ms for a 100-s one, against 15-16 ms and 8-11 ms
    without huge pages (medians of 5-6 runs each). Read when pyarrow's library loads:
    set before anything imports it, as OpenBLAS's thread count is (:func:`one_blas_thread`);
    a user's own ``MIMALLOC_ALLOW_THP`` wins.
    """
    os.environ.setdefault("MIMALLOC_ALLOW_THP", "0")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``vsim`` console script."""
    one_blas_thread()
    arrow_without_huge_pages()
    words = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(words)
    args = parser.parse_args(words)
    if args.command is None:
        parser.print_help()
        return 2
    _say_notes(args.verbosity)
    if argv is None and args.command in EXIT_WITHOUT_TEARDOWN:
        without_collector()
    stops: list[int] = []
    handlers = _catch_stops(stops)
    try:
        code = int(args._module.run(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
        if argv is None and args.command in EXIT_WITHOUT_TEARDOWN:
            _release_stops(handlers, for_good=True)
            exit_without_teardown(code)
        return code
    except VsimError as exc:
        print(f"vsim {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"vsim {args.command}: {_stopped(exc)}", file=sys.stderr)
        return 143 if signal.SIGTERM in stops else 130
    except BrokenPipeError:
        # the reader went away (``vsim run ... | head``): the run's files are written; say
        # nothing more, and keep the interpreter's exit flush from raising again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a shell reports it
    except OSError as exc:
        # the machine's, not the input's: a full disk, a folder taken away, no permission.
        # One line; what was written before it stays (a campaign resumes from it)
        where = f": {exc.filename}" if exc.filename else ""
        print(f"vsim {args.command}: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 1
    finally:
        _release_stops(handlers, for_good=argv is None)


#: The commands whose console-script process ends without the interpreter's teardown
#: (:func:`exit_without_teardown`): a run, whose files are all written and closed by then.
EXIT_WITHOUT_TEARDOWN = frozenset({"run"})


def without_collector() -> None:
    """Turn the cyclic garbage collector off for the rest of this one-command process.

    A ``vsim run`` process ends without its teardown (:func:`exit_without_teardown`),
    and what it leaves in reference cycles (the report's figures, the designs' python-
    control objects) is small: its peak resident set was the same without the collector
    (277 against 276 MiB, 100 s of the main job; 300 against 299 MiB, 340 s). The
    collector's passes were not: a full one over the imports as they loaded (35 ms)
    and again after the setup (56-80 ms), and one over the figures' hundred thousand
    objects (70-110 ms) before the report was written.
    """
    import gc

    gc.disable()


def exit_without_teardown(code: int) -> None:
    """End the process with ``code`` now: exit handlers run, module teardown skipped.

    A ``vsim run`` process held numba, llvmlite, scipy, matplotlib and JSBSim at its
    end, and Python's teardown of them (every module's globals cleared, their objects
    collected one by one) took 0.3-1.3 s after the command had returned, every file
    written. The exit handlers (``atexit``: logging's flush, ``weakref.finalize``'s
    temporary folders, rerun's own for a live stream) run as at a normal exit, and the
    standard streams are flushed; only the teardown that frees memory the system takes
    back anyway is skipped. With a thread of Python's still running (it would have been
    joined), or a profiler or tracer set (it writes its output after the command), the
    normal exit is left to happen.
    """
    import atexit
    import threading

    if threading.active_count() > 1:
        return
    if sys.getprofile() is not None or sys.gettrace() is not None:
        return  # a profiler (python -m cProfile -o F) or a tracer writes its file at the exit
    atexit._run_exitfuncs()  # what the interpreter's exit calls first
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a reader gone, a stream closed: nothing to lose
            pass
    os._exit(code)


def _catch_stops(stops: list[int]) -> dict[int, object]:
    """SIGTERM stops a command as Ctrl-C does (a KeyboardInterrupt), noted in ``stops``.

    The handlers replaced, to put back; none off the main thread (a test's helper).
    """
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}

    def stop(signum: int, _frame: object) -> None:
        stops.append(signum)
        raise KeyboardInterrupt

    return {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}


def _release_stops(handlers: dict[int, object], for_good: bool) -> None:
    """Put the signal handlers back; the console script ignores stops from here on.

    A Ctrl-C after the command's outcome is said (the interpreter's exit) would only
    print an "Exception ignored" fragment under an exit status already chosen.
    """
    for s, handler in handlers.items():
        signal.signal(s, signal.SIG_IGN if for_good else handler)


def _stopped(exc: KeyboardInterrupt) -> str:
    """The line for a stopped command: where what was written is, and what it lacks."""
    saved = getattr(exc, "saved_to", None)  # vsim.sim.runner.RunInterrupted
    missing = getattr(exc, "missing", ())
    if saved and missing:
        return (f"{exc.args[0] if exc.args else 'interrupted'}; what was flown is in {saved} "
                f"(incomplete: missing {', '.join(missing)}; vsim report {saved} writes them)")
    if saved:
        return f"{exc}; what was flown is in {saved} (incomplete)"
    if missing:  # stopped before the history was whole: nothing was written
        return f"{exc.args[0] if exc.args else 'interrupted'}; nothing written (an earlier run " \
               "in the folder is kept)"
    return str(exc) or "interrupted"  # a campaign says how many runs it kept


if __name__ == "__main__":
    sys.exit(main())
