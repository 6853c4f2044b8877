"""Command line: ``python -m uavirl_edu {demo,methods,bench,reproduce,transfer,app,lab}``.

Expected failures speak in one line on stderr, naming the problem: a bad value or an unusable
path exits with status 2, Ctrl-C with 130 (``app``: 0, Ctrl-C is how it stops), SIGTERM with
143, a closed stdout (``| head``) quietly with 141. ``--debug`` anywhere shows the traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import select
import signal
import sys
from pathlib import Path

from .._internal.atomic_files import atomic_write, exit_on_sigterm
from .parser import build_parser

__all__ = ["main", "demo", "list_methods", "check_out_dir", "reproduce_command",
           "transfer_command", "app_command",
           "lab_command", "CommandError"]


def demo(out_dir: Path, seed: int = 0) -> list[dict]:
    """Fly the fewest-turn shortest path from the source to the destination on the default
    world, print a per-step table and write ``demo_map.png``. Returns the per-step rows."""
    from matplotlib.figure import Figure

    from ..baselines import ShortestPathPolicy
    from ..sim.env import UAVEnv
    from ..plots import draw_path, draw_world
    from ..sim.trajectories import rollout

    env = UAVEnv()
    rows = list(rollout(env, ShortestPathPolicy(env, random_state=seed), seed=seed).infos)
    print(f"{'step':>4} {'cell':>4} {'power mW':>8} {'throughput Mbit/s':>17} "
          f"{'interference uW':>15} {'hops to go':>10}")
    for t, row in enumerate(rows[1:], start=1):
        print(f"{t:>4} {row['cell']:>4} {row['power_mw']:>8.0f} "
              f"{row['throughput_bps'] / 1e6:>17.3f} {row['interference_mw'] * 1e3:>15.3f} "
              f"{row['distance_to_destination']:>10}")
    fig = Figure(figsize=(6, 6))
    ax = fig.add_subplot()
    draw_world(ax, env.world)
    draw_path(ax, env.world, env.world.uav.path, env.world.uav.powers)
    ax.set_title("Shortest path, fewest turns, random power\n(shade: UEs in neighbour cells)")
    target = atomic_write(Path(out_dir) / "demo_map.png",
                          lambda handle: fig.savefig(handle, format="png", dpi=100))
    print(f"wrote {target}")
    return rows


def app_command(args: argparse.Namespace) -> int:
    """``app``: serve the simulator app as a page with Voila until Ctrl-C (exit status 0).

    A bad ``--ip``, a port in use or a missing Voila raise :class:`CommandError` before the
    server starts."""
    from . import app_server  # imports no Voila: the server process does

    try:
        app_server.check_ip(args.ip)
    except ValueError as error:
        raise CommandError(str(error)) from None
    try:
        return app_server.serve(args.port, args.ip, open_browser=not args.no_browser)
    except (ValueError, RuntimeError) as error:
        raise CommandError(str(error)) from None


def _grade(args: argparse.Namespace) -> int:
    """``lab grade DIR``: grade every submitted chapter in DIR and write the gradebook."""
    from ..lab.grading import BY_HAND, NOT_A_CHAPTER, grade_submissions, write_gradebook
    out = args.out if args.out is not None else args.submissions / "gradebook.csv"
    problem = check_out_dir(out.parent, own_folder=False)
    if problem is not None:
        raise CommandError(problem.replace("--out = ", "the gradebook's folder = "))
    try:
        rows = grade_submissions(args.submissions, args.notebooks, args.timeout)
    except ValueError as error:
        raise CommandError(str(error)) from None
    totals: dict[str, list[int]] = {}
    for row in rows:
        if row.verdict == NOT_A_CHAPTER:
            print(f"{row.student_file}: skipped, not a chapter")
            continue
        earned = totals.setdefault(row.student_file, [0, 0, 0])
        earned[0] += row.points or 0
        earned[1] += row.max_points if row.points is not None else 0
        earned[2] += row.verdict == BY_HAND
    for name, (points, possible, by_hand) in totals.items():
        extra = f", {by_hand} written answer(s) to grade by hand" if by_hand else ""
        print(f"{name}: {points}/{possible} points{extra}")
    print(f"wrote {write_gradebook(rows, out)}")
    return 0


def lab_command(args: argparse.Namespace) -> int:
    """``lab student``: write the chapters' student versions into ``--out``; ``lab grade``:
    grade submitted chapters into a gradebook; ``lab list``: print every exercise's key and
    title; ``lab data``: rebuild the chapters' stored results."""
    if args.lab_command == "time":
        import nbformat

        from ..lab.student import default_notebooks_dir
        from ..lab.timing import (WORDS_PER_MINUTE, chapter_exercises, planned_minutes,
                                  time_chapters, words_in)
        folder = args.notebooks or default_notebooks_dir()
        seconds = time_chapters(args.chapters, folder)
        print("| chapter | run (s) | words | read (min) | exercises | total (min) |")
        print("|---|---|---|---|---|---|")
        for name, run_s in seconds.items():
            notebook = nbformat.read(folder / name, as_version=4)
            words = words_in(notebook)
            print(f"| [{name[:-6]}]({name}) | {run_s:.0f} | {words:,} | "
                  f"{-(-words // WORDS_PER_MINUTE)} | {len(chapter_exercises(notebook))} | "
                  f"{planned_minutes(notebook, run_s)} |")
        return 0
    if args.lab_command == "data":
        from ..lab.stored import build_stored
        for path in build_stored(args.only):
            print(f"wrote {path}")
        return 0
    if args.lab_command == "grade":
        return _grade(args)
    if args.lab_command == "list":
        from ..lab import exercises
        for key, exercise in exercises().items():
            print(f"{key:<32} {exercise.title}")
        return 0
    problem = check_out_dir(args.out)
    if problem is not None:
        raise CommandError(problem)
    from ..lab.student import write_student_versions
    try:
        written = write_student_versions(args.out, args.notebooks, force=args.force)
    except ValueError as error:
        raise CommandError(str(error).replace("out = ", "--out = ", 1)
                           .replace("force = True / --force", "--force")) from None
    print(f"wrote {len(written)} student notebooks (solutions and hidden tests removed) into "
          f"{args.out}/")
    return 0


def check_out_dir(out: Path, *, own_folder: bool = True) -> str | None:
    """Why ``out`` cannot be the output folder (a one-line message naming ``--out``), or None.

    Allowed: an existing writable folder (or a symlink to one, written through), or a path
    whose nearest existing ancestor is a writable folder (the folders are then made when the
    files are written). Refused: the folder the command runs in or one that holds it (its
    files would mix with the output; allowed with ``own_folder=False``, for a command that
    writes one file), a file, a broken symlink, a name longer than the file system allows.
    Nothing is created here.
    """
    allowed = "expected a writable folder, or a new path inside one"
    try:
        broken_link = out.is_symlink() and not out.exists()
    except OSError as error:  # a name longer than the file system allows, a loop of links
        return f"--out = '{out}' is invalid: {error.strerror.lower()}; {allowed}"
    if broken_link:
        return f"--out = '{out}' is invalid: it is a symlink to a missing folder; {allowed}"
    if out.exists() and not out.is_dir():
        return f"--out = '{out}' is invalid: it is an existing file; {allowed}"
    resolved, here = out.resolve(), Path.cwd().resolve()
    if own_folder and (resolved == here or resolved in here.parents):
        what = ("the current folder" if resolved == here
                else f"'{resolved}', which holds the current folder")
        return (f"--out = '{out}' is invalid: it is {what}, whose own files would mix with "
                f"the output; {allowed} of its own, such as 'figures'")
    ancestor = out
    while not ancestor.exists():
        if ancestor.parent == ancestor:
            break
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        return (f"--out = '{out}' is invalid: '{ancestor}' is a file, so the folder cannot "
                f"be created; {allowed}")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        what = "is not writable" if ancestor == out else f"lies in '{ancestor}', not writable"
        return f"--out = '{out}' is invalid: it {what}; {allowed}"
    return None


def reproduce_command(args: argparse.Namespace) -> int:
    """``reproduce``: run section 4 and print where the files went and the claims' verdicts.

    Returns the exit code: 0 done, 130 interrupted by Ctrl-C (``--out`` is then as it was);
    a bad ``--out`` raises :class:`CommandError` before any training."""
    problem = check_out_dir(args.out)
    if problem is not None:
        raise CommandError(problem)
    # the experiment's modules: only once the arguments are good
    from .._internal.fast import fast_mode
    from ..reproduce import claims, phase_times, reproduce
    from ..reproduce.claims import claims_summary
    budget = {name: value for name, value in (("qlearning_episodes", args.qlearning_episodes),
                                              ("dqn_episodes", args.dqn_episodes))
              if value is not None}
    if args.train_per_channel:
        budget["train_per_channel"] = True
    try:
        result = reproduce(args.out, fast=args.fast or fast_mode(), n_runs=args.runs,
                           paper_dqn=args.paper_dqn, progress=not args.quiet,
                           scheduler=args.scheduler, **budget)
        rows = claims(result)
    except KeyboardInterrupt:
        print(f"interrupted: {args.out}/ is as it was (the new files are written into a "
              "temporary folder and moved in only when complete)", file=sys.stderr)
        return 130
    print(f"wrote the figures, results.json and results.md into {args.out}/ in "
          f"{sum(result.seconds[k] for k in ('experiment_s', 'writing_s')):.0f} s")
    print(phase_times(result.seconds))
    print(claims_summary(rows))
    for claim in rows:
        print(f"  {claim.verdict:<9}  {claim.claim}: {claim.measured}")
    return 0


def transfer_command(args: argparse.Namespace) -> int:
    """``transfer``: run the transfer experiment and print where the files went and each
    family's verdicts. Returns the exit code: 0 done, 130 interrupted (``--out`` is then as
    it was); a bad ``--out`` raises :class:`CommandError` before any training."""
    problem = check_out_dir(args.out)
    if problem is not None:
        raise CommandError(problem)
    from .._internal.fast import fast_mode
    from ..evaluation.transfer import TransferConfig
    from ..reproduce.transfer_report import transfer, transfer_summary

    config = TransferConfig.fast() if args.fast or fast_mode() else TransferConfig()
    changes = {name: value for name, value in (
        ("n_worlds", args.worlds), ("n_learner_worlds", args.learner_worlds),
        ("seeds", None if args.seeds is None else tuple(range(args.seeds))),
        ("families", args.families)) if value is not None}
    if "n_worlds" in changes and "n_learner_worlds" not in changes:
        changes["n_learner_worlds"] = min(config.n_learner_worlds, changes["n_worlds"])
    config = config.replace(scheduler=args.scheduler, **changes)
    command = " ".join(["python -m uavirl_edu transfer", *(
        flag for flag, given in (("--fast", args.fast), (f"--worlds {args.worlds}", args.worlds),
                                 (f"--learner-worlds {args.learner_worlds}",
                                  args.learner_worlds is not None),
                                 (f"--seeds {args.seeds}", args.seeds),
                                 (f"--families {','.join(args.families or ())}", args.families))
        if given)])
    try:
        result, seconds = transfer(args.out, config, progress=not args.quiet, command=command)
    except KeyboardInterrupt:
        print(f"interrupted: {args.out}/ is as it was (the new files are written into a "
              "temporary folder and moved in only when complete)", file=sys.stderr)
        return 130
    print(f"wrote transfer.json, transfer.md and the figures into {args.out}/ in {seconds:.0f} s")
    for family, entry in transfer_summary(result)["families"].items():
        for method, comparison in entry["against_bc"].items():
            beats = comparison["beats_bc"]
            print(f"  {family:<11} {method:<24} beats BC: {beats['verdict']:<9} "
                  f"({beats['k']}/{beats['n']})")
    return 0


class CommandError(Exception):
    """An expected failure of a command: printed as one line, exit status 2."""


def main(argv: list[str] | None = None) -> int:
    """Run a command; returns its exit status (see the module docstring)."""
    parser = build_parser(__doc__)
    args = parser.parse_args(argv)
    try:
        with exit_on_sigterm():
            status = _run(args)
            sys.stdout.flush()  # a reader that left early (``| head``) shows here, not at exit
            return status
    except (CommandError, ValueError, OSError) as error:
        if isinstance(error, BrokenPipeError) and _stdout_reader_gone():
            return 141  # 128 + SIGPIPE, what a shell reports for a command a closed pipe ends
        if args.debug:
            raise
        print(f"{parser.prog} {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if args.debug:
            raise
        print(f"{parser.prog} {args.command}: interrupted", file=sys.stderr)
        return 130
    except SystemExit as stop:  # SIGTERM (exit_on_sigterm)
        if stop.code == 128 + signal.SIGTERM and not args.debug:
            print(f"{parser.prog} {args.command}: terminated", file=sys.stderr)
        raise


def _stdout_reader_gone() -> bool:
    """Whether stdout is a pipe whose reader has gone (POSIX ``poll``)."""
    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        gone = any(event & select.POLLERR for _, event in poller.poll(0))
        if gone:  # what is still buffered then goes to the null device at exit, silently
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return gone
    except (AttributeError, OSError, ValueError):  # no poll (Windows), no file descriptor
        return False


def _run(args: argparse.Namespace) -> int:
    if args.command == "demo":
        problem = check_out_dir(args.out)
        if problem is not None:
            raise CommandError(problem)
        demo(args.out, args.seed)
    elif args.command == "reproduce":
        return reproduce_command(args)
    elif args.command == "transfer":
        return transfer_command(args)
    elif args.command == "app":
        return app_command(args)
    elif args.command == "lab":
        return lab_command(args)
    elif args.command == "methods":
        list_methods()
    elif args.command == "bench":
        from .bench import run_benchmarks

        results = run_benchmarks(fast=args.fast)
        if args.json:
            print(json.dumps(results))
        else:
            for key, value in results.items():
                print(f"{key:>32}: {value:,.3f}")
    return 0


def list_methods() -> list[str]:
    """Print the registry of methods (:mod:`uavirl_edu.evaluation.methods`), one line each: name,
    family, budget key, where it is flown, label. Returns the lines."""
    from ..evaluation import methods as registry

    lines = [f"{'name':<20} {'family':<15} {'budget':<10} {'flown':<22} label"]
    for name in registry.names():
        method = registry.get(name)
        flown = ", ".join(where for where, yes in (
            ("experiment", method.in_experiment), ("if asked", method.optional),
            ("app", method.in_app)) if yes)
        lines.append(f"{name:<20} {method.family:<15} {method.budget or '-':<10} {flown:<22} "
                     f"{method.label}")
    print("\n".join(lines))
    return lines
