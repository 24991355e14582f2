"""The ``perifrac`` command: run, validate, info.

Bad input prints one line, ``perifrac: error: <key>: got <value>; <allowed>`` (a case with
several problems, one such line each, :class:`~perifrac.errors.CaseErrors`), exits with
status 2 and writes nothing. A run that diverges writes its last good state and exits 1, and
so does a run whose outputs cannot be written (a full disk): one line, the files written before
are kept. Output cut short by a closed pipe (``perifrac info CASE | head -1``) ends quietly;
with stdout closed (``perifrac info CASE >&-``) the report is dropped and the command works.
A run that ends short of completion (a static solve that does not converge) prints one error
line, with ``--quiet`` too, and exits 1.

SIGINT is handled from the first line of :func:`main` (from before ``import perifrac`` under
the ``perifrac`` command, :mod:`perifrac_entry`): before a run starts, it stops at once with
one line and status 130; during a run, see :func:`_on_signal`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
EXIT_RUN_FAILED = 1
EXIT_INTERRUPTED = 130  # the shell's convention for SIGINT
EXIT_BROKEN_PIPE = 141  # the shell's convention for SIGPIPE: 128 + signal 13


class _OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit status 2, like every bad input."""

    def error(self, message: str):
        print(f"perifrac: error: {self.prog}: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _parser() -> argparse.ArgumentParser:
    p = _OneLineParser(prog="perifrac", description="Extended bond-based peridynamics.")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command")

    def case_command(name: str, help_: str) -> argparse.ArgumentParser:
        c = sub.add_parser(name, help=help_)
        c.add_argument("case", help="YAML case file")
        c.add_argument(
            "--set",
            dest="overrides",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="override a key by its dotted path, e.g. discretization.dx=0.004",
        )
        c.add_argument("--threads", default=None, help="Numba threads (default: all)")
        return c

    r = case_command("run", "run a case and write its run directory")
    r.add_argument("--out", default=None, help="run directory (default: runs/<case name>)")
    r.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    r.add_argument("--overwrite", action="store_true", help="replace an earlier run in --out")
    r.add_argument(
        "--force",
        action="store_true",
        help="run past the memory and work guards, and write into an --out that holds files "
        "perifrac did not write (they are left alone)",
    )
    case_command("validate", "check a case without solving")
    i = case_command("info", "particles, bonds, memory, stable dt, c0 and s0 of a case")
    i.add_argument("--force", action="store_true", help="build it past the memory guard")
    b = sub.add_parser("bench", help="explicit throughput, beside LAMMPS peri/pmb if installed")
    b.add_argument("--quick", action="store_true", help="small cases, under a minute")
    b.add_argument("--json", default=None, metavar="FILE", help="write the records to FILE")
    v = sub.add_parser("verify", help="rerun the paper's examples against FEM and closed forms")
    v.add_argument("cases", nargs="*", metavar="CASE", help="example names (default: all)")
    v.add_argument("--fast", action="store_true", help="coarse grids, a few minutes")
    v.add_argument("--out", default="runs/verify", help="output folder (default: runs/verify)")
    v.add_argument("--threads", default=None, help="Numba threads (default: all)")
    v.add_argument(
        "--reuse", action="store_true", help="read back completed runs of an earlier verify"
    )
    v.add_argument("--dx", type=float, default=None, help="grid spacing for every study, m")
    rs = sub.add_parser("resume", help="continue an interrupted run from its checkpoint")
    rs.add_argument("run_dir", help="the run directory holding case.yaml and checkpoint.npz")
    rs.add_argument("--threads", default=None, help="Numba threads (default: all)")
    rs.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    ck = sub.add_parser("crack", help="length, tip and direction of each crack of a run")
    ck.add_argument("run_dir", help="a run directory (its last VTK frame, or crack_path.csv)")
    ck.add_argument("--from", dest="start", default=None, metavar="X,Y",
                    help="where the cracks start, m (default: the pre-cracks' ends)")  # fmt: skip
    ck.add_argument("--at", default=None, metavar="S1,S2,...",
                    help="distances along a crack for its direction, m (default: 1, 2 and "
                    "4 horizons)")  # fmt: skip
    ck.add_argument("--json", action="store_true", help="print the report as JSON")
    ex = sub.add_parser("examples", help="list, print or copy the example case files shipped")
    ex.add_argument("name", nargs="?", default=None, metavar="NAME", help="one example")
    ex.add_argument(
        "--copy", default=None, metavar="DIR", help="copy NAME (default: all) into DIR, "
        "with the files it reads; nothing is overwritten"
    )  # fmt: skip
    dc = sub.add_parser("docs", help="print the documentation: a page or a section")
    dc.add_argument(
        "topic", nargs="?", default=None, metavar="TOPIC", help="a page (case-files), "
        "PAGE#SECTION or a SECTION (gauges); default: the list of them"
    )  # fmt: skip
    return p


def _on_startup_signal(signum, frame) -> None:
    """SIGINT before a run's own handlers (imports, parsing, the build): stop at once.

    It raises KeyboardInterrupt, which :func:`main` reports in one line with status 130;
    further SIGINTs are ignored while the process unwinds to that line."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    raise KeyboardInterrupt


def _on_signal(signum, frame) -> None:
    """SIGINT / SIGTERM: the run checkpoints at its next safe point and stops.

    A second signal stops at once: it raises KeyboardInterrupt where the run is (a checkpoint
    being written removes its temporary file and keeps the last complete one), which
    :func:`main` reports in one line with status 130. Further signals are ignored while the
    process unwinds to that line (SIGKILL, or SIGQUIT, still ends it as it stands)."""
    import signal

    from perifrac.run import INTERRUPT

    if INTERRUPT.is_set():  # a second signal: stop now
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        raise KeyboardInterrupt
    INTERRUPT.set()


def _install_handlers() -> None:
    import signal

    from perifrac.run import INTERRUPT

    INTERRUPT.clear()  # a flag left by an earlier run in this process is no signal
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _on_signal)


def _stopped(out: Path | None) -> str:
    """The line printed for a KeyboardInterrupt: a second signal, which stops a run at once,
    or a signal that came before the handlers were installed."""
    from perifrac.output import checkpoint
    from perifrac.parallel.comm import world
    from perifrac.run import INTERRUPT

    if out is None or not INTERRUPT.is_set():
        return "perifrac: stopped by a signal"
    comm = world()
    if (out / checkpoint.name(comm.rank, comm.size)).is_file():
        return (
            "perifrac: stopped at once by a second signal; the last complete checkpoint in "
            f"{out} is kept: continue with `perifrac resume {out}`"
        )
    return f"perifrac: stopped at once by a second signal; no checkpoint had been written to {out}"


def _set_threads(value: str | None) -> None:
    if value is None:
        return
    import numba

    from perifrac.errors import CaseError

    top = numba.config.NUMBA_NUM_THREADS
    try:
        n = int(value)
    except ValueError:
        raise CaseError("--threads", value, f"must be an integer from 1 to {top}") from None
    if not 1 <= n <= top:
        raise CaseError("--threads", n, f"must be between 1 and {top} (NUMBA_NUM_THREADS)")
    numba.set_num_threads(n)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status.

    The signal handlers it finds are put back when it returns (a caller in Python keeps its
    own); in between, SIGINT is perifrac's from the first line (:func:`_on_startup_signal`,
    then :func:`_on_signal` once a run starts)."""
    import signal

    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        signal.signal(signal.SIGINT, _on_startup_signal)
    except ValueError:  # not the main thread: signals are the main thread's to handle
        saved = {}
    try:
        return _guarded(argv)
    except KeyboardInterrupt:  # before _main's own handling: imports, parsing
        print("perifrac: stopped by a signal", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        for sig, handler in saved.items():
            if handler is not None:  # None: a handler not installed from Python
                signal.signal(sig, handler)


def _guarded(argv: list[str] | None) -> int:
    """:func:`_main`, with a closed pipe on stdout ending quietly."""
    from perifrac.process import apply_cli_environment

    apply_cli_environment()  # this process is perifrac's: before OpenMP starts
    try:
        status = _main(argv)
        if sys.stdout is not None:  # None: stdout closed (`>&-`), print() drops the output
            sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
    except BrokenPipeError:
        # the reader left (`| head`): no traceback, and no second error when Python flushes
        # stdout at exit (the recipe of the Python docs, "Note on SIGPIPE")
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_BROKEN_PIPE
    return status


def _main(argv: list[str] | None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.version:
        from perifrac.version import __version__

        print(f"perifrac {__version__}")
        return 0
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    if args.command in ("examples", "docs"):  # no case, no MPI: what a plain install holds
        return _shipped(args)

    from perifrac.errors import CaseError, DivergenceError, Interrupted, OutputError
    from perifrac.output.rundir import check_out
    from perifrac.run import prepare, resume_run, run_case

    try:
        comm = _world()  # several ranks only under an MPI launcher (docs/parallel.md)
    except RuntimeError as exc:
        print(f"perifrac: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    lead = comm.rank == 0  # the rank that talks
    out = None

    if args.command == "crack":
        from perifrac.output.crack_report import run as crack_run

        try:
            text = crack_run(args.run_dir, args.start, args.at, args.json)
        except CaseError as exc:  # not a run directory, no frames, a bad --from or --at
            return _failed(comm, f"perifrac: error: {exc}", EXIT_BAD_INPUT)
        if lead:
            print(text)
        return 0
    if args.command == "bench":
        from perifrac.bench import main as bench_main

        try:
            return bench_main(args.quick, args.json)
        except CaseError as exc:  # a bad --json, before the benchmark runs
            return _failed(comm, f"perifrac: error: {exc}", EXIT_BAD_INPUT)
        except OutputError as exc:
            return _failed(comm, f"perifrac: error: {exc}", EXIT_RUN_FAILED)
    try:
        if comm.size > 1 and args.threads is None and "NUMBA_NUM_THREADS" not in os.environ:
            from perifrac.parallel.comm import threads_per_rank

            _set_threads(str(threads_per_rank(comm)))
        _set_threads(args.threads)
        if args.command == "verify":
            return _verify(args)
        if args.command == "resume":
            out = Path(args.run_dir)
            _install_handlers()
            with _numeric_warnings():
                result = resume_run(out, quiet=args.quiet)
        else:
            case, doubts = _load_case(args.case, args.overrides)
            out = Path(args.out) if getattr(args, "out", None) else Path("runs") / case.name
            if args.command == "run":  # missing parents are made, as `make run`'s runs/
                check_out(out, parents=True)
            force = getattr(args, "force", False)
            prepared = prepare(case, out if args.command == "run" else None, force=force)
            # warnings only for a case that passed every check; a run's come once its
            # directory is claimed, so that a refusal stays one line
            warn = [f"perifrac: warning: {line}" for line in doubts] if lead else []
            if args.command != "run":
                for line in warn:
                    print(line, file=sys.stderr)
            if args.command == "validate":
                model = prepared[0]
                bonds = model.entries_global // 2
                if lead:
                    print(f"{args.case}: valid ({model.n_global} particles, {bonds} bonds)")
                return 0
            if args.command == "info":
                _print_info(case, *prepared, lead)
                return 0
            _install_handlers()
            with _numeric_warnings():
                result = run_case(
                    case,
                    out,
                    quiet=args.quiet,
                    prepared=prepared,
                    overwrite=args.overwrite,
                    force=args.force,
                    warnings=warn,
                )
    except CaseError as exc:  # one line per problem (perifrac.errors.CaseErrors)
        return _failed(comm, _error_lines(exc), EXIT_BAD_INPUT)
    except DivergenceError as exc:
        message = f"perifrac: error: {exc}; last good state written to {out}"
        return _failed(comm, message, EXIT_RUN_FAILED)
    except OutputError as exc:
        message = f"perifrac: error: {exc}; the files written before are kept"
        return _failed(comm, message, EXIT_RUN_FAILED)
    except BrokenPipeError:
        raise
    except OSError as exc:  # an output written outside perifrac.output (a checkpoint ...)
        return _failed(comm, f"perifrac: error: {exc}", EXIT_RUN_FAILED)
    except Interrupted as exc:
        message = f"perifrac: {exc} to {out}; continue with `perifrac resume {out}`"
        return _failed(comm, message, EXIT_INTERRUPTED)
    except KeyboardInterrupt:
        return _failed(comm, _stopped(out), EXIT_INTERRUPTED)
    except Exception as exc:
        if comm.size == 1:
            raise  # a bug: its traceback is what a report needs
        import traceback

        message = "".join(traceback.format_exception(exc)).rstrip()
        return _failed(comm, f"perifrac: internal error\n{message}", EXIT_RUN_FAILED)
    if not args.quiet and lead:
        _print_summary(result.summary, out)
    if result.summary["status"] == "completed":
        return 0
    if lead:  # an error, quiet or not: --quiet drops the progress and the summary only
        print(_short_of_completion(result.summary, out), file=sys.stderr)
    return EXIT_RUN_FAILED


def _error_lines(exc: Exception) -> str:
    """``perifrac: error: `` before each line of an error (a case's several problems)."""
    return "\n".join(f"perifrac: error: {line}" for line in str(exc).splitlines())


def _shipped(args) -> int:
    """``perifrac examples`` and ``perifrac docs``: the example case files and the
    documentation that every install ships (:mod:`perifrac.examples`,
    :mod:`perifrac.manual`)."""
    from perifrac import examples, manual
    from perifrac.errors import CaseError

    try:
        if args.command == "docs":
            page = manual.listing() + "\n" if args.topic is None else manual.lookup(args.topic)
            print(page, end="")
        elif args.copy is not None:
            for path in examples.copy(args.copy, args.name):
                print(path)
        elif args.name is not None:
            print(examples.path(args.name).read_text(encoding="utf-8"), end="")
        else:
            print(examples.summary())
    except CaseError as exc:
        print(f"perifrac: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0


def _short_of_completion(s: dict, out: Path) -> str:
    """The error line of a run that ended with a status other than completed."""
    reason = s.get("stop_reason")
    why = f": {reason}" if reason else ""
    return f"perifrac: error: {s['case']}: {s['status']}{why}; outputs in {out}"


def _world():
    """:func:`perifrac.parallel.comm.world`, its :class:`~perifrac.parallel.comm.LaunchWarning`
    printed as a one-line warning (other warnings are passed on)."""
    import warnings

    from perifrac.parallel.comm import LaunchWarning, world

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", LaunchWarning)
        comm = world()
    for w in caught:
        if issubclass(w.category, LaunchWarning):
            print(f"perifrac: warning: {w.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return comm


def _failed(comm, message: str, code: int) -> int:
    """Report a failure once and return its exit status; on several MPI ranks, end them all.

    A failure that every rank meets (a refused case, a divergence, an interrupt: the ranks
    decide those together) is printed by rank 0, and every rank returns ``code``. A rank
    that failed alone would leave the others waiting in a collective forever: it prints its
    message, naming itself, and aborts the run with ``code``.
    """
    from perifrac.parallel.comm import FAILURE_WAIT

    if comm.size == 1 or comm.all_failed(FAILURE_WAIT):
        if comm.rank == 0:
            print(message, file=sys.stderr)
        return code
    print(
        f"{message} (rank {comm.rank} of {comm.size}, alone: stopping every rank)", file=sys.stderr
    )
    comm.abort(code)
    return code  # not reached under MPI


@contextlib.contextmanager
def _numeric_warnings():
    """Hold numpy's RuntimeWarnings (overflow, invalid value) of a run: one that diverges
    says so in one line (the divergence guard, :class:`~perifrac.errors.DivergenceError`),
    so they are dropped; a run that ends otherwise passes them on at its end. Other warnings
    are shown as they come."""
    import warnings

    from perifrac.errors import DivergenceError

    held = []
    with warnings.catch_warnings():
        shown = warnings.showwarning

        def hold(message, category, filename, lineno, file=None, line=None):
            if issubclass(category, RuntimeWarning):
                held.append((message, category, filename, lineno))
            else:
                shown(message, category, filename, lineno, file, line)

        warnings.showwarning = hold
        try:
            yield
        except DivergenceError:
            held.clear()
            raise
        finally:
            warnings.showwarning = shown
            for args in held:
                warnings.warn_explicit(*args)


def _load_case(path: str, overrides: list[str]):
    """The case and the lines of its CaseWarnings (other warnings are passed on)."""
    import warnings

    from perifrac.case import load_case
    from perifrac.errors import CaseWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", CaseWarning)
        case = load_case(path, overrides)
    for w in caught:
        if not issubclass(w.category, CaseWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return case, [str(w.message) for w in caught if issubclass(w.category, CaseWarning)]


def _verify(args) -> int:
    from perifrac.output.rundir import check_out
    from perifrac.verify import run_verify

    check_out(Path(args.out), parents=True)  # a bad --out is one line and exit 2

    records = run_verify(
        args.cases, fast=args.fast, out=args.out, reuse=args.reuse, dx=args.dx, progress=True
    )
    print(f"perifrac verify: {len(records)} quantities; see {Path(args.out) / 'REPORT.md'}")
    return 0


def _print_info(case, model, dt, lead: bool = True) -> None:
    import numba

    stable = model.stable_dt()  # a reduction: every rank takes part
    counts = _block_counts(model)  # a reduction too
    if not lead:
        return
    from perifrac.build.materials.bond import case_tip
    from perifrac.build.registry import calibrated_factor, material_factory

    law = material_factory(case.material).describe(case.material)
    print(f"case           {case.name} ({case.dimension}, {law})")
    print(f"particles      {model.n_global}")
    print(f"bonds          {model.entries_global // 2} ({model.entries_global} entries)")
    from perifrac.resources import available_memory, estimate

    est = estimate(case)
    print(
        f"memory         {est.memory_bytes / 2**20:.0f} MiB estimated, "
        f"{available_memory() / 2**20:.0f} MiB available"
    )
    print(f"horizon        {model.horizon:.6g} m (m = {case.discretization.horizon_factor:g})")
    if model.lattice.volumes is not None:
        from perifrac.geometry.imported import spacing

        lo, mid, hi = spacing(model.lattice.points)
        import numpy as np

        vol = model.lattice.volumes
        print(
            f"spacing        nearest neighbour {lo:.4g} / {mid:.4g} / {hi:.4g} m (min / median "
            f"/ max); nominal dx {model.lattice.dx:.4g} m"
        )
        print(
            f"volumes        {vol.min():.4g} / {np.median(vol):.4g} / {vol.max():.4g} m^3 "
            f"(min / median / max), {vol.sum():.6g} m^3 in all"
        )
    print(f"stable dt      {stable:.6g} s; this run: {dt:.6g} s")
    factor = calibrated_factor(case)
    for label, text in model.material.info_lines(factor):
        note = ""
        if label == "s0" and factor is not None:
            rows = [] if case_tip(case) == "cut" else ["grown-tip"]
            if getattr(case.material, "surface_correction", "none") != "none":
                rows.append("surface-corrected")
            note = f" (the table's {', '.join(rows)} factor)" if rows else ""
        if label == "s0" and model.blocks is not None:
            note += " (the smallest of the blocks' and interfaces')"
        print(f"{label:<15}{text}{note}")
    if counts is not None:
        _print_blocks(case, model, counts)
    print(f"threads        {numba.get_num_threads()}")


def _block_counts(model):
    """Per block (particles, bonds inside, bonds to other blocks) of the whole body, shape
    (nk, 3); None without blocks. Every rank of a parallel run takes part."""
    if model.blocks is None:
        return None
    import numpy as np

    from perifrac.material.blocks import block_counts

    b = model.bonds
    own = b.indptr[model.n_owned]  # a rank's entries are its own particles' rows
    mine = block_counts(model.blocks, b.rows()[:own], b.indices[:own], model.n_owned)
    total = np.array([model.comm.sum(int(v)) for v in mine.ravel()]).reshape(mine.shape)
    total[:, 1:] //= 2  # each bond is two entries; a bond between blocks counts in both
    return total


def _print_blocks(case, model, counts) -> None:
    """The blocks' lines of ``perifrac info``."""
    names = model.blocks.names
    between = int(counts[:, 2].sum()) // 2
    print(f"blocks         {len(names) - 1} (interface: {case.interface.rule}, {between} bonds)")
    width = max(len(n) for n in names)
    for k, name in enumerate(names):
        particles, inside, across = counts[k]
        spec = case.blocks[k - 1] if k else None
        note = "" if spec is None or spec.breakable else ", unbreakable"
        print(
            f"  {name:<{width}}  {particles} particles, {inside} bonds inside, {across} to "
            f"other blocks, E = {model.blocks.youngs_modulus[k]:.4g} Pa, "
            f"s0 = {model.blocks.critical_stretch[k]:.4g}{note}"
        )


def _print_summary(s: dict, out: Path) -> None:
    print(
        f"{s['case']}: {s['status']} in {s['wall_time_s']:.1f} s, {s['steps']} steps "
        f"({s['solver']}, dt = {s['dt']:.3g} s)"
    )
    print(
        f"  particles {s['n_particles']}, bonds {s['n_bonds']}, dx {s['dx']:g} m, "
        f"horizon {s['horizon']:g} m"
    )
    for name, comps in s["probes"].items():
        vals = ", ".join(f"{k} = {v:.5g} m" for k, v in comps.items())
        print(f"  probe {name}: {vals}")
    for c in s["compare"]:
        if c["rel_error"] is None:
            continue
        print(
            f"  {c['probe']} {c['component']} = {c['ours']:.5g} m; {c['reference_source']}: "
            f"{c['reference']:.5g} m ({100 * c['rel_error']:+.2f} %)"
        )
    if s.get("toughness_factor") is not None:
        print(
            f"  s0 {s['critical_stretch']:.5g}: calibrated, the paper's Eq. 13/14 over the "
            f"toughness factor {s['toughness_factor']:.4g} (K-field problem)"
        )
    for g in s.get("grown_tips", ()):
        print(
            f"  crack {g['crack']} grown {1e3 * g['grown']:.4g} mm (asked {1e3 * g['length']:.4g}"
            f" mm): {g['bonds']} bonds in {g['events']} events, {g['wall_s']:.3g} s"
        )
    cl = s.get("critical_load")
    if cl:
        unit = cl["unit"]
        if cl["value"] is None:  # the search reached its max with every load held
            print(
                f"  critical load: none up to the search's max (last stable {cl['last_stable']}"
                f" {unit}, first damage {cl['first_damage']} {unit})"
            )
        else:
            print(
                f"  critical load {cl['value']} {unit} (last stable {cl['last_stable']} "
                f"{unit}, first damage {cl['first_damage']} {unit}; rule: {cl['failure_rule']})"
            )
    peak = s.get("peak_force")
    if peak:
        from perifrac.output import style

        at = style.si(peak["load"], peak["load_unit"])
        what = f"{peak['column']}, output.peak_force" if "column" in peak else (
            "the drive's force along it")  # fmt: skip
        print(
            f"  peak force {style.si(peak['value'], peak['unit'])} at {at} ({what}, at step"
            f" {peak['step']})"
        )
    print(f"  broken bonds {s['broken_bonds']}, max damage {s['max_damage']:.3g}")
    print(f"  outputs in {out}/ (summary.json, history.csv, series.pvd, *.png)")


if __name__ == "__main__":
    sys.exit(main())
