"""claims: one verdict rule for every count over runs (count_verdict), three-valued verdicts,
and the claims of a results.json read back (stored_claims)."""

import pytest

from uavirl_edu.reproduce.counts import AGREE, DIFFER, UNDECIDED, VERDICTS, count_verdict
from uavirl_edu.reproduce.claim_checks import MAIN_LEARNERS, Check
from uavirl_edu.reproduce.claims import (CLAIM_IDS, GUST_CLAIMS, Claim, claim_channel,
                                         claims_summary, stored_claims, verdict_counts)
from uavirl_edu.reproduce.counts import wilson_interval


def test_count_verdict_is_the_side_of_one_half_the_interval_lies_on():
    assert count_verdict(15, 25) == UNDECIDED  # [0.41-0.77]
    assert count_verdict(21, 25) == AGREE  # [0.65-0.94]
    assert count_verdict(4, 25) == DIFFER  # [0.06-0.35]
    assert count_verdict(25, 25) == AGREE and count_verdict(0, 25) == DIFFER
    assert count_verdict(2, 2) == count_verdict(0, 2) == UNDECIDED  # [0.34-1.00], [0-0.66]
    for n in (1, 5, 25, 100):
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert count_verdict(k, n) == (AGREE if lo > 0.5 else DIFFER if hi < 0.5
                                           else UNDECIDED)


@pytest.mark.parametrize("k, n", [(1, 0), (-1, 5), (6, 5), (True, 5), (2.5, 5), (3, "5")])
def test_count_verdict_refuses_a_bad_count(k, n):
    with pytest.raises(ValueError, match="is invalid"):
        count_verdict(k, n)


def test_verdicts_are_three_json_strings_and_nothing_else():
    assert VERDICTS == ("agree", "differ", "undecided") == (AGREE, DIFFER, UNDECIDED)
    with pytest.raises(ValueError, match="verdict = True is invalid"):
        Check(True, "m", "r")
    with pytest.raises(ValueError, match="verdict = 'yes' is invalid"):
        Claim("bc_depth", "c", "5", "9", "yes", "r", "9")


def test_both_readings_of_the_stop_claim_exist_for_both_learners():
    for learner in MAIN_LEARNERS:
        as_written = CLAIM_IDS.index(f"{learner}_stops")
        assert CLAIM_IDS[as_written + 1] == f"{learner}_stops_within_10"
    assert len(set(CLAIM_IDS)) == len(CLAIM_IDS)


def test_claims_summary_counts_every_verdict():
    rows = [Claim(f"c{i}", "c", "p", "m", v, "r", "m")
            for i, v in enumerate([AGREE, DIFFER, DIFFER, UNDECIDED])]
    assert verdict_counts(rows) == {AGREE: 1, DIFFER: 2, UNDECIDED: 1}
    assert claims_summary(rows) == ("Of the paper's 4 claims, 1 agree with our measurement, "
                                    "2 differ and 1 is undecided.")
    assert claims_summary(rows[:3]).endswith("2 differ and 0 are undecided.")


def test_stored_claims_refuses_a_claim_with_other_fields():
    row = {"id": "bc_depth", "claim": "c", "paper": "5", "measured": "9", "verdict": DIFFER,
           "reason": "r", "measured_los": "9"}
    assert stored_claims({"claims": [row]}) == [Claim(**row)]
    with pytest.raises(ValueError, match="other fields"):
        stored_claims({"claims": [row | {"extra": 1}]})
    with pytest.raises(ValueError, match="verdict = 'maybe' is invalid"):
        stored_claims({"claims": [row | {"verdict": "maybe"}]})


def test_each_claim_names_the_channel_its_verdict_is_measured_on():
    assert claim_channel("training_distance_los") == "los"
    assert claim_channel("training_distance_probabilistic") == "probabilistic"
    assert claim_channel("wind_bc_fails") == claim_channel("bc_depth") == "probabilistic"
    assert claim_channel("bc_depth", ["los"]) == "los"  # the main channel did not run


def test_the_gust_claims_are_one_per_learner_the_paper_flies_there():
    # section 4.6: the DQN finds the destination, Q-learning fails to, BC never does
    assert GUST_CLAIMS == {"irl_dqn": True, "irl_qlearning": False, "bc": False}
