"""The exercises of chapters 10-12: the checker accepts the reference answer, says "not yet
right" for a wrong one, "malformed" for one of the wrong kind, "not solved yet" for None."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, ApprenticeshipLearning, UAVEnv, rollout
from uavirl_edu.sim.models import reference_code as rc
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.irl.apprenticeship import feature_expectation
from uavirl_edu.lab import check
from uavirl_edu.lab.checker import CORRECT, MALFORMED, NOT_SOLVED, WRONG
from uavirl_edu.irl.soft_values import expected_feature_expectation, soft_value_iteration
from uavirl_edu.irl.maxent import log_likelihood
from uavirl_edu.widgets import DemonstrationRecorder
from uavirl_edu.widgets.irl_families import REWARD_FAMILIES


@pytest.fixture(scope="module")
def demo(env: UAVEnv, expert):
    return rollout(env, expert)


@pytest.fixture(scope="module")
def hand_flight(env: UAVEnv):
    recorder = DemonstrationRecorder(env)
    recorder.play_script([("N", -1)] * 3 + [("NE", -1)] * 2 + [("SE", -1), ("NE", -1)])
    return recorder.save_demonstration()


@pytest.fixture(scope="module")
def al(env: UAVEnv, hand_flight):
    return ApprenticeshipLearning(OptimalExpert(), max_iter=10, random_state=0,
                                  progress=False).fit([hand_flight], env)


def test_10_code_throughput() -> None:
    def right(p: float, d: float) -> float:
        return float(np.log2(1 + p * 2 * 100.0 ** 2 / d ** 4))

    assert check("10-code-throughput", right).status == CORRECT
    assert check("10-code-throughput", lambda p, d: right(p, d) * np.log(2)).status == WRONG
    assert check("10-code-throughput", lambda p, d: [1.0, 2.0]).status == MALFORMED
    assert check("10-code-throughput", 0.5).status == MALFORMED
    assert check("10-code-throughput", None).status == NOT_SOLVED


def test_10_code_features(code_env: UAVEnv) -> None:
    tables = code_env.world.tables
    hops = code_env.world.hop_distance_to_destination
    counts = tables.neighbour_ue_counts
    i_min, i_max = rc.interference_bounds(counts, tables.interference_mw)

    def right(cell: int, p: int) -> np.ndarray:
        return np.array([(hops[cell] / hops.max()) ** 2, 5.0 * (cell == 24),
                         ((counts[cell] - counts.min()) / (counts.max() - counts.min())) ** 2,
                         (tables.throughput_bps[cell, p] / tables.throughput_bps.max()) ** 2,
                         ((tables.interference_mw[cell, p] - i_min) / (i_max - i_min)) ** 2])

    def unsquared(cell: int, p: int) -> np.ndarray:
        return np.sqrt(right(cell, p))

    def not_implemented(cell: int, p: int) -> np.ndarray:
        raise NotImplementedError()

    assert check("10-code-features", right, env=code_env).status == CORRECT
    assert check("10-code-features", unsquared, env=code_env).status == WRONG
    assert check("10-code-features", lambda c, p: right(c, p)[:4],
                 env=code_env).status == MALFORMED
    assert check("10-code-features", not_implemented, env=code_env).status == NOT_SOLVED


def test_11_soft_value_and_moment_gap(env: UAVEnv, demo) -> None:
    w = np.asarray(DEFAULT_EXPERT_WEIGHTS)
    q = env.features.values[env.tables.next_cell[0], 8, env.tables.power_of_action] @ w
    assert check("11-soft-value", float(np.logaddexp.reduce(q)), env=env).status == CORRECT
    assert check("11-soft-value", float(q.max()), env=env).status == WRONG
    assert check("11-soft-value", [3.4, 1.0], env=env).status == MALFORMED
    gap = feature_expectation([demo], 0.99, "reached") - expected_feature_expectation(
        env, soft_value_iteration(env, w).pi)
    assert check("11-moment-gap", gap, env=env, demo=demo).status == CORRECT
    assert check("11-moment-gap", -gap, env=env, demo=demo).status == WRONG
    assert check("11-moment-gap", gap[:3], env=env, demo=demo).status == MALFORMED
    change = float(log_likelihood(w + 1e-3 * gap, [demo], env) - log_likelihood(w, [demo], env))
    assert change > 0
    assert check("11-likelihood-change", change, env=env, demo=demo).status == CORRECT
    # plausible wrong answers: the first-order prediction, the sign of the change
    assert check("11-likelihood-change", 1e-3 * float(gap @ gap), env=env, demo=demo
                 ).status == WRONG
    assert check("11-likelihood-change", 1.0, env=env, demo=demo).status == WRONG
    assert check("11-likelihood-change", [change], env=env, demo=demo).status == MALFORMED


def test_11_family_cosines() -> None:
    class Families:  # a stand-in with RewardFamilies' unit weights, known answers
        vectors = {f: v / np.linalg.norm(v) for f, v in zip(
            REWARD_FAMILIES, np.array([[1.0, 0, 0, 0, 0], [1, 1, 0, 0, 0], [0, 1, 1, 0, 0]]))}

        def weights(self, family: str) -> np.ndarray:
            return self.vectors[family]

        def cosine(self, a: str, b: str) -> float:
            return float(self.weights(a) @ self.weights(b))

    unit = np.array([Families.vectors[f] for f in REWARD_FAMILIES])
    assert check("11-family-cosines", unit @ unit.T, families=Families()).status == CORRECT
    raw = np.array([[1.0, 0, 0, 0, 0], [1, 1, 0, 0, 0], [0, 1, 1, 0, 0]])
    assert check("11-family-cosines", raw @ raw.T, families=Families()).status == WRONG
    assert check("11-family-cosines", (REWARD_FAMILIES[0], REWARD_FAMILIES[1]),
                 families=Families()).status == MALFORMED
    assert check("11-family-cosines", unit @ unit.T[:, :2], families=Families()
                 ).status == MALFORMED


def test_12_mu_e(hand_flight) -> None:
    mu = (0.99 ** np.arange(len(hand_flight.obs))) @ hand_flight.obs
    assert check("12-mu-e", mu, demonstration=hand_flight).status == CORRECT
    assert check("12-mu-e", (0.99 ** np.arange(len(hand_flight))) @ hand_flight.obs[1:],
                 demonstration=hand_flight).status == WRONG  # the states reached only
    assert check("12-mu-e", mu[:4], demonstration=hand_flight).status == MALFORMED
    assert check("12-mu-e", None, demonstration=hand_flight).status == NOT_SOLVED


def test_12_matching_iterations_and_hyper_distance(env: UAVEnv, al, hand_flight) -> None:
    inputs = {"al": al, "demonstration": hand_flight}
    matching = [r.iteration for r in al.history_
                if list(r.trajectory.cells) == list(hand_flight.cells)]
    assert matching  # the hand flight is the expert's path: some iteration flies it
    assert check("12-matching-iterations", matching, **inputs).status == CORRECT
    # plausible wrong answers: counted from 0, and "none" (the loop matches only mu_E)
    assert check("12-matching-iterations", [i - 1 for i in matching], **inputs
                 ).status == WRONG
    assert check("12-matching-iterations", [], **inputs).status == WRONG
    assert check("12-matching-iterations", True, **inputs).status == MALFORMED
    assert check("12-matching-iterations", None, **inputs).status == NOT_SOLVED
    powers_too = [r.iteration for r in al.history_
                  if list(r.trajectory.cells) == list(hand_flight.cells)
                  and list(r.trajectory.acts) == list(hand_flight.acts)]
    if powers_too != matching:  # the powers do not count
        assert check("12-matching-iterations", powers_too, **inputs).status != CORRECT
    last = al.history_[-1]
    d = float(abs(last.weights @ (al.mu_expert_ - last.mu)))
    assert d == pytest.approx(al.hyper_distances_[-1])
    assert check("12-hyper-distance", d, al=al).status == CORRECT
    assert check("12-hyper-distance", float(last.distance), al=al).status == WRONG
    assert check("12-hyper-distance", [d], al=al).status == MALFORMED


def test_an_exact_planner_apprentice_leads_the_demonstration_by_d(env: UAVEnv, al,
                                                                   hand_flight) -> None:
    """What chapter 12 states from its data: on the reward it recovered, the exact planner's
    return exceeds the demonstration's by the hyper distance D of that iteration."""
    record = al.history_[al.returned_iteration_]
    mu_e = feature_expectation([hand_flight], 0.99)
    lead = record.weights @ (record.mu - mu_e)
    assert lead >= -1e-9
    assert lead == pytest.approx(record.hyper_distance, abs=1e-9)
