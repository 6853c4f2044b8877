"""The command line's arguments: ``python -m uavirl_edu``'s commands, their options and the
types that check each value before any work starts."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

__all__ = ["build_parser"]


def _integer_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse type: an integer >= ``minimum``."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} is invalid: expected an integer >= "
                                             f"{minimum}")
        return value
    return parse


_positive = _integer_at_least(1)
_seed = _integer_at_least(0)


def _port(text: str) -> int:
    """An argparse type: a TCP port, an integer in 1..65535."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: expected a TCP port, an integer "
                                         "in 1..65535")
    return value


_FAMILIES = ("ue_layouts", "endpoints", "grid_7x7", "grid_10x10")
"""The world families (:data:`uavirl_edu.sim.world_families.FAMILIES`, tested equal; named
here so that the parser imports nothing heavy)."""


def _families(text: str) -> tuple[str, ...]:
    """An argparse type: distinct world families, comma-separated."""
    names = tuple(name.strip() for name in text.split(","))
    if not names or len(set(names)) != len(names) or not set(names) <= set(_FAMILIES):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: expected distinct families "
                                         f"from {','.join(_FAMILIES)}, comma-separated")
    return names


def _scheduler(text: str) -> str:
    """An argparse type: a Dask scheduler's address (``tcp://HOST:PORT``)."""
    from .._internal.workers import check_scheduler

    try:
        check_scheduler(text)
    except ValueError as error:
        message = str(error).replace(f"scheduler = {text!r}", repr(text), 1)
        raise argparse.ArgumentTypeError(message.replace("expected None or", "expected",
                                                         1)) from None
    return text


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error as one line (``--help`` shows the usage)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser(description: str | None = None) -> argparse.ArgumentParser:
    """The parser of every command, its arguments typed and checked (an error is one line)."""
    parser = _Parser(prog="python -m uavirl_edu", description=description)
    parser.add_argument("--debug", action="store_true", help=(debug := "show the traceback "
                        "of an error instead of one line"))
    common = _Parser(add_help=False)  # --debug after a command too; absent there, kept as is
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=debug)
    sub = parser.add_subparsers(dest="command", required=True)
    scheduler_help = ("run the tasks on the Dask cluster of this scheduler (e.g. "
                      "tcp://127.0.0.1:8786; the cluster extra) instead of this machine's cores")
    p_demo = sub.add_parser("demo", parents=[common], help="fly the shortest path and draw the map")
    p_demo.add_argument("--out", type=Path, default=Path("figures"), help="output folder")
    p_demo.add_argument("--seed", type=_seed, default=0,
                        help="seed of the random powers (an integer >= 0)")
    sub.add_parser("methods", parents=[common], help="list the registry of methods (name, "
                   "family, budget, where flown, label)")
    p_bench = sub.add_parser("bench", parents=[common], help="speed benchmarks")
    p_bench.add_argument("--json", action="store_true", help="print one JSON object")
    p_bench.add_argument("--fast", action="store_true", help="shrink every budget")
    p_repro = sub.add_parser("reproduce", parents=[common], help="regenerate the figures and "
                             "numbers of the paper's section 4 (results.json, results.md, PNGs)")
    p_repro.add_argument("--fast", action="store_true",
                         help="3 runs and tiny training budgets (also when UAVIRL_FAST=1)")
    p_repro.add_argument("--runs", type=_positive, default=None,
                         help="number of runs, seeds 0..N-1 (default 25; 3 with --fast)")
    p_repro.add_argument("--out", type=Path, default=Path("figures"),
                         help="output folder (default: figures)")
    p_repro.add_argument("--qlearning-episodes", type=_positive, default=None,
                         help="Q-learning episodes per IRL iteration (default 1e4)")
    p_repro.add_argument("--dqn-episodes", type=_positive, default=None,
                         help="DQN episodes per IRL iteration (default 1e4, the paper's budget)")
    p_repro.add_argument("--no-paper-dqn", dest="paper_dqn", action="store_false",
                         help="skip the paper's Algorithm 3 with Table 2's values (trained by "
                         "default beside the package's DQN: a gradient step per move, 4 "
                         "times the default DQN's steps)")
    p_repro.add_argument("--train-per-channel", action="store_true",
                         help="train the learners again in every channel (default: once per "
                         "run, flown in both channels)")
    p_repro.add_argument("--quiet", action="store_true", help="no progress bar")
    p_repro.add_argument("--scheduler", type=_scheduler, default=None, help=scheduler_help)
    p_transfer = sub.add_parser("transfer", parents=[common], help="fly the rewards recovered "
                                "in the paper's world in unseen worlds (transfer.json, "
                                "transfer.md, PNGs)")
    p_transfer.add_argument("--fast", action="store_true", help="6 worlds per family, 2 with "
                            "learners, 2 seeds, tiny budgets (also when UAVIRL_FAST=1)")
    p_transfer.add_argument("--out", type=Path, default=Path("figures"),
                            help="output folder (default: figures)")
    p_transfer.add_argument("--worlds", type=_positive, default=None, help="unseen worlds per "
                            "family for the planners, BC and the baselines (default 100)")
    p_transfer.add_argument("--learner-worlds", type=_seed, default=None, help="of those, the "
                            "worlds the DQN and Q-learning train in (default 25)")
    p_transfer.add_argument("--seeds", type=_positive, default=None, help="paper-world runs, "
                            "seeds 0..N-1 (default 5)")
    p_transfer.add_argument("--families", type=_families, default=None, help="comma-separated "
                            "world families (default: all: " + ",".join(_FAMILIES) + ")")
    p_transfer.add_argument("--scheduler", type=_scheduler, default=None, help=scheduler_help)
    p_transfer.add_argument("--quiet", action="store_true", help="no progress bar")
    p_app = sub.add_parser("app", parents=[common], help="serve the simulator app as a web page "
                           "(Voila, the app extra); Ctrl-C stops it")
    p_app.add_argument("--port", type=_port, default=8866, help="TCP port (default 8866)")
    p_app.add_argument("--ip", default="127.0.0.1",
                       help="address to listen on (default 127.0.0.1: this machine only; "
                       "0.0.0.0 opens the app, and its kernels, to every network)")
    p_app.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    p_lab = sub.add_parser("lab", parents=[common], help="the lab kit: student versions of the "
                           "chapters, the list of exercises")
    lab_sub = p_lab.add_subparsers(dest="lab_command", required=True)
    p_student = lab_sub.add_parser("student", parents=[common], help="write the chapters "
                                   "without their solutions (nbgrader's markers)")
    p_student.add_argument("--out", type=Path, required=True, help="output folder")
    p_student.add_argument("--force", action="store_true",
                           help="replace student notebooks already in --out (a student's "
                           "edits are lost)")
    p_student.add_argument("--notebooks", type=Path, default=None,
                           help="the chapters' folder (default: this clone's notebooks/)")
    lab_sub.add_parser("list", parents=[common], help="every exercise's key and title")
    p_grade = lab_sub.add_parser("grade", parents=[common], help="run every submitted chapter "
                                 "in DIR in a fresh kernel with its hidden tests and write a "
                                 "gradebook (CSV)")
    p_grade.add_argument("submissions", type=Path, help="folder of submitted chapters "
                         "(searched recursively, e.g. one subfolder per student)")
    p_grade.add_argument("--out", type=Path, help="the gradebook (default: DIR/gradebook.csv)")
    p_grade.add_argument("--timeout", type=_positive, default=300,
                         help="seconds each notebook may run (default 300)")
    p_grade.add_argument("--notebooks", type=Path, default=None,
                         help="the instructor's chapters (default: this clone's notebooks/)")
    p_time = lab_sub.add_parser("time", parents=[common], help="run each chapter in a fresh "
                                "kernel at its defaults and print the lab guide's table "
                                "(seconds, words, exercises, minutes)")
    p_time.add_argument("chapters", nargs="*", help="chapter prefixes (default: all), e.g. 05")
    p_time.add_argument("--notebooks", type=Path, default=None,
                        help="the chapters' folder (default: this clone's notebooks/)")
    p_data = lab_sub.add_parser("data", parents=[common], help="rebuild the chapters' stored "
                                "results of long trainings (uavirl_edu/data/chapters)")
    p_data.add_argument("--only", default=None, help="rebuild just this one (NN-what)")
    return parser
