"""The engine's DQN (``DQN.paper(...).fit_runs`` at R = 1) against the textbook's Algorithm 3
(:mod:`uavirl_edu.textbook.algorithm_3`) on the same seed.

Bit-for-bit agreement is impossible for two named reasons, and the tests take each into account:

- *Draw order.* The engine draws each run's random numbers in blocks of 1024 steps
  (:func:`~uavirl_edu.learners.exploration.draw_block`: the exploration uniforms, then the
  random actions, then the minibatch uniforms ``u``, rows ``floor(u * size)``), the textbook one
  at a time as it needs them. :class:`EngineDraws` hands the textbook the engine's numbers in
  the engine's order, so both explore and sample the same.
- *Summation order.* The engine's stacked network multiplies with ``torch.baddbmm`` (and its
  greedy action is a batch of one), the textbook's ``nn.Linear`` with ``addmm``; their
  backward passes sum in another order, so the weights differ by float32 rounding after the
  first Adam step (the returns by float32 against float64 accumulation).

The settings keep ``learning_starts`` within the engine's cap, a tenth of the NUM_EPS *
DIST_LIM steps (the textbook has no cap). With the same draws, the two fly the same flights
(cells and powers of every step, over more than 1,000 steps), end with weights equal to 1e-5
and greedy policies equal in every state, and give ten seeds the same normalised regrets (to
0.005); from the same generator they start from the same weights, bit for bit, and with the
same weights one minibatch's TD targets (eq. (26)) and loss (eq. (29)) are equal.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from uavirl_edu import SimConfig, UAVEnv
from uavirl_edu.learners.dqn import DQN
from uavirl_edu.learners.networks import StackedQNetwork
from uavirl_edu.sim.mdp import FlatMDP
from uavirl_edu.sim.observations import MarkovObservation
from uavirl_edu.policy_tables import policy_actions
from uavirl_edu.regret import regret
from uavirl_edu.textbook.algorithm_3 import GreedyDQN, ReplayMemory, dqn, q_network, training_step

W_SMALL = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])
BLOCK = 1024  # the engine's steps per block of draws
N_EPISODES = 400  # over 1,000 environment steps on the small world


class EngineDraws(np.random.Generator):
    """A Generator that gives the textbook the engine's numbers: first the torch seed, then per
    step (one ``random()`` call) the engine's exploration uniform, random action
    (``integers(n)``) and minibatch rows (``integers(size, size=B)``), drawn in blocks."""

    def __init__(self, seed: int, n_actions: int, batch_size: int) -> None:
        super().__init__(np.random.PCG64(0))
        self.inner = np.random.default_rng(seed)
        self.n_actions, self.batch_size = n_actions, batch_size
        self.t, self.torch_seed_drawn = -1, False

    def random(self, *args, **kwargs):
        self.t += 1
        if self.t % BLOCK == 0:
            self.explore_u = self.inner.random(BLOCK)
            self.random_a = self.inner.integers(self.n_actions, size=BLOCK)
            self.batch_u = self.inner.random((BLOCK, self.batch_size))
        return self.explore_u[self.t % BLOCK]

    def integers(self, high, size=None, **kwargs):
        if not self.torch_seed_drawn:
            self.torch_seed_drawn = True
            return self.inner.integers(high, size=size, **kwargs)
        k = self.t % BLOCK
        return self.random_a[k] if size is None else (self.batch_u[k] * high).astype(np.int64)


class Recorded(UAVEnv):
    """The environment, keeping the (cell, power index) of every state it enters."""

    def reset(self, **kwargs):
        obs, info = super().reset(**kwargs)
        self.flights.append([(info["cell"], info["power_index"])])
        return obs, info

    def step(self, action):
        out = super().step(action)
        self.flights[-1].append((out[4]["cell"], out[4]["power_index"]))
        return out


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """One intra-op thread, as the engine trains: a small network's ops are slower on more."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


@pytest.fixture(scope="module")
def small_env() -> Recorded:
    env = Recorded(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                             ue_seed=9, source_cell=0, destination_cell=5), weights=W_SMALL)
    env.flights = []
    return env


def _engine_flights(model: DQN) -> list[list[tuple[int, int]]]:
    return [[(int(c), int(p)) for c, p in zip(cells, powers) if c >= 0]
            for cells, powers in zip(model.episode_cells_, model.episode_powers_)]


@pytest.mark.parametrize("target_update, double_q", [(0, False), (50, False), (50, True)])
def test_the_engine_at_one_run_is_the_textbook(small_env, target_update, double_q):
    settings = dict(n_episodes=N_EPISODES, learning_starts=100, target_update=target_update,
                    double_q=double_q)
    small_env.flights = []
    textbook = dqn(small_env, random_state=EngineDraws(3, 36, 24), **settings)
    (engine,) = DQN.paper(**settings).fit_runs(small_env, W_SMALL[None], [3])
    assert sum(len(f) - 1 for f in small_env.flights) > 1000
    assert small_env.flights == _engine_flights(engine)
    for ours, theirs in zip(textbook.q_network.parameters(), engine.q_network_.parameters()):
        assert torch.allclose(ours, theirs, rtol=0, atol=1e-5)
    assert np.allclose(textbook.episode_returns, engine.episode_returns_, atol=1e-5)
    assert np.array_equal(policy_actions(textbook, small_env), policy_actions(engine, small_env))


def test_ten_seeds_same_regrets(small_env):
    """The regrets of ten seeds, the engine's ten runs trained as one batch."""
    seeds, settings = list(range(10)), dict(n_episodes=150, learning_starts=40)
    engine = DQN.paper(**settings).fit_runs(small_env, np.tile(W_SMALL, (10, 1)), seeds)
    ours = [regret(dqn(small_env, random_state=EngineDraws(seed, 36, 24), **settings),
                   small_env).normalised_source for seed in seeds]
    theirs = [regret(model, small_env).normalised_source for model in engine]
    assert np.abs(np.array(ours) - theirs).max() < 0.005


def test_same_initial_weights_and_one_minibatch_equal(small_env):
    stacked = StackedQNetwork(5, (30, 30), 36, [torch.Generator().manual_seed(11)])
    online = q_network(5, (30, 30), 36, torch.Generator().manual_seed(11))
    for ours, theirs in zip(online.parameters(), stacked.sequential(0).parameters()):
        assert torch.equal(ours, theirs)
    target = q_network(5, (30, 30), 36, torch.Generator().manual_seed(12))
    target_stacked = StackedQNetwork(5, (30, 30), 36, [torch.Generator().manual_seed(12)])

    mdp = FlatMDP.from_env(small_env, W_SMALL)
    rng = np.random.default_rng(0)
    s = rng.integers(mdp.phi.shape[0], size=24)
    a = rng.integers(36, size=24)
    s_next = mdp.next_state[s, a]
    done = mdp.at_destination[s_next].astype(np.float32)
    done[0] = 1.0
    memory = ReplayMemory(24, 5)
    for row in range(24):
        memory.add(mdp.phi[s[row]], a[row], mdp.reward[s_next[row]], mdp.phi[s_next[row]],
                   done[row])
    batch = [torch.from_numpy(x[None]) for x in (s, a, mdp.reward[s_next].astype(np.float32),
                                                  s_next, done)]
    phi = torch.from_numpy(mdp.phi.astype(np.float32))
    for double_q in (False, True):
        learner = DQN(target_update=1, double_q=double_q, loss="mse")
        with torch.no_grad():
            targets, losses = learner.minibatch_losses(stacked, target_stacked, batch, phi)
        sampled = ReplayMemory.sample(memory, _Identity(), 24)
        assert torch.equal(sampled[1], torch.from_numpy(a))
        optimizer = torch.optim.SGD(online.parameters(), lr=0.0)  # the step moves nothing
        loss = training_step(memory, _Identity(), online, target, optimizer, 24, 0.99, double_q)
        assert loss == pytest.approx(float(losses[0]), rel=1e-6)
        with torch.no_grad():
            best = (online if double_q else target)(sampled[3]).argmax(dim=1, keepdim=True)
            ours = sampled[2] + 0.99 * target(sampled[3]).gather(1, best)[:, 0] * (1 - sampled[4])
        assert torch.allclose(ours, targets[0], rtol=1e-6, atol=1e-7)


class _Identity(np.random.Generator):
    """A Generator whose minibatch is the memory's rows in order."""

    def __init__(self) -> None:
        super().__init__(np.random.PCG64(0))

    def integers(self, high, size=None, **kwargs):
        return np.arange(size)


def test_a_greedy_dqn_flies_and_is_scored(small_env):
    small_env.flights = []
    model = dqn(small_env, n_episodes=30, learning_starts=20, random_state=0)
    assert isinstance(model, GreedyDQN)
    assert model.q_values(np.zeros(5, dtype=np.float32)).shape == (36,)
    assert policy_actions(model, small_env).shape == (FlatMDP.from_env(small_env, W_SMALL)
                                                      .phi.shape[0],)
    again = dqn(small_env, n_episodes=30, learning_starts=20, random_state=0)
    for ours, theirs in zip(model.q_network.parameters(), again.q_network.parameters()):
        assert torch.equal(ours, theirs)  # same seed, same bits


def test_the_textbook_dqn_reads_the_markov_observation_through_the_wrapper():
    # Gymnasium code reads the Markov observation unchanged: the network sizes itself from
    # env.observation_space and the regret scores it on the observation it read
    base = UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                            ue_seed=9, source_cell=0, destination_cell=5), weights=W_SMALL)
    wrapped = MarkovObservation(base)
    model = dqn(wrapped, n_episodes=200, target_update=100, random_state=0)
    assert model.observation == "markov"
    assert model.q_network[0].in_features == 5 + 6 + 1  # phi, a one-hot of 6 cells, hops
    assert dqn(base, n_episodes=2, random_state=0).observation == "features"
    assert regret(model, base).normalised_source <= 0.01  # it learns the small world
    again = dqn(wrapped, n_episodes=200, target_update=100, random_state=0)
    for ours, theirs in zip(model.q_network.parameters(), again.q_network.parameters()):
        assert torch.equal(ours, theirs)  # same seed, same bits


@pytest.mark.parametrize("name, value", [("n_episodes", 0), ("batch_size", 1.5),
                                         ("buffer_size", True), ("target_update", -1),
                                         ("train_frequency", 0), ("learning_starts", "10"),
                                         ("hidden_sizes", (30, 0)), ("hidden_sizes", 30),
                                         ("gamma", 2.0), ("gamma", True),
                                         ("epsilon_min", -0.1), ("learning_rate", 0.0),
                                         ("learning_rate", "fast")])
def test_bad_arguments_are_rejected_before_training(small_env, name, value):
    with pytest.raises(ValueError, match=f"{name} = {re.escape(repr(value))} is invalid"):
        dqn(small_env, **{name: value})


def test_an_env_without_weights_is_rejected(small_env):
    with pytest.raises(ValueError, match="env.weights = None"):
        dqn(UAVEnv(small_env.config), n_episodes=1)
