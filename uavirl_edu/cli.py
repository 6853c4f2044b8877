"""Command line: ``python -m uavirl_edu {demo,bench}``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .baselines import ShortestPathPolicy
from .env import UAVEnv
from .io import atomic_write

__all__ = ["main", "demo"]


def demo(out_dir: Path, seed: int = 0) -> list[dict]:
    """Fly the fewest-turn shortest path from the source to the destination on the default
    world, print a per-step table and write ``demo_map.png``. Returns the per-step rows."""
    from matplotlib.figure import Figure

    from .plots import draw_path, draw_world

    env = UAVEnv()
    policy = ShortestPathPolicy(env, random_state=seed)
    obs, info = env.reset(seed=seed)
    rows = [info]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
        rows.append(info)
        done = terminated or truncated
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uavirl_edu", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p_demo = sub.add_parser("demo", help="fly the shortest path and draw the map")
    p_demo.add_argument("--out", type=Path, default=Path("figures"), help="output folder")
    p_demo.add_argument("--seed", type=int, default=0, help="seed of the random powers")
    p_bench = sub.add_parser("bench", help="speed benchmarks")
    p_bench.add_argument("--json", action="store_true", help="print one JSON object")
    p_bench.add_argument("--fast", action="store_true", help="shrink every budget")
    args = parser.parse_args(argv)
    if args.command == "demo":
        demo(args.out, args.seed)
    elif args.command == "bench":
        from .bench import run_benchmarks

        results = run_benchmarks(fast=args.fast)
        if args.json:
            print(json.dumps(results))
        else:
            for key, value in results.items():
                print(f"{key:>24}: {value:,.3f}")
    return 0
