"""What this machine's core allows the DQN's update: the bare arithmetic, and the float32 peak.

:func:`bare_update_rate` times the bare PyTorch loop of one batched training step of Algorithm
3 at the engine's defaults (the stacked networks of R runs, a forward pass of the online network
on s and s', of the target network on s', Double DQN's targets, the Huber loss, autograd's
backward pass and a fused Adam step; no environment, no replay memory, no bookkeeping), and
counts its floating-point operations. :func:`peak_flops` is the rate of one large float32
matrix product on one thread. Their ratio says how far the small matrices of the update are
from what the core can do; the engine's rate over either says what its loop costs around them.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import torch
import torch.nn.functional as F

from ..learners.networks import StackedQNetwork, torch_threads

__all__ = ["update_flops", "bare_update_rate", "peak_flops"]


def update_flops(sizes: Sequence[int], batch_size: int, n_forward: int = 3) -> int:
    """Floating-point operations of one run's training step for layer widths ``sizes``
    (inputs first): ``n_forward`` forward passes over the minibatch (online on s and s',
    target on s') and the backward pass of one (the weights' gradients of every layer, the
    inputs' of every layer but the first), 2 per multiply-add."""
    macs = [fan_in * fan_out for fan_in, fan_out in zip(sizes[:-1], sizes[1:])]
    return 2 * batch_size * (n_forward * sum(macs) + sum(macs) + sum(macs[1:]))


def bare_update_rate(n_runs: int = 25, batch_size: int = 24,
                     sizes: Sequence[int] = (5, 30, 30, 36), seconds: float = 2.0
                     ) -> tuple[float, float]:
    """(run-updates per second, FLOP/s) of the bare training-step loop, on one thread, best of
    three timings of about ``seconds / 3`` each."""
    generator = torch.Generator().manual_seed(0)
    online = StackedQNetwork(sizes[0], tuple(sizes[1:-1]), sizes[-1],
                             [generator] * n_runs)
    target = StackedQNetwork(sizes[0], tuple(sizes[1:-1]), sizes[-1], [generator] * n_runs)
    optimizer = torch.optim.Adam(online.parameters(), lr=1e-3, fused=True)
    obs = torch.rand(n_runs, batch_size, sizes[0], generator=generator)
    next_obs = torch.rand(n_runs, batch_size, sizes[0], generator=generator)
    actions = torch.randint(sizes[-1], (n_runs, batch_size, 1), generator=generator)
    rewards = torch.rand(n_runs, batch_size, generator=generator)

    def update() -> None:
        with torch.no_grad():
            best = online(next_obs).argmax(dim=2, keepdim=True)
            td_target = rewards + 0.99 * target(next_obs).gather(2, best)[..., 0]
        old_val = online(obs).gather(2, actions)[..., 0]
        loss = F.smooth_l1_loss(old_val, td_target, reduction="none").mean(dim=1).sum()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    with torch_threads(1):
        for _ in range(20):  # warm-up
            update()
        best_rate = 0.0
        for _ in range(3):
            n, start = 0, time.perf_counter()
            while time.perf_counter() - start < seconds / 3:
                update()
                n += 1
            best_rate = max(best_rate, n / (time.perf_counter() - start))
    run_updates = best_rate * n_runs
    return run_updates, run_updates * update_flops(sizes, batch_size)


def peak_flops(size: int = 1024, repeats: int = 5) -> float:
    """FLOP/s of a (size x size) float32 matrix product on one thread, the best of
    ``repeats``."""
    generator = torch.Generator().manual_seed(0)
    a = torch.rand(size, size, generator=generator)
    b = torch.rand(size, size, generator=generator)
    best = float("inf")
    with torch_threads(1):
        torch.mm(a, b)  # warm-up
        for _ in range(repeats):
            start = time.perf_counter()
            torch.mm(a, b)
            best = min(best, time.perf_counter() - start)
    return 2 * size ** 3 / best
