"""The declared parameter constraints: what each accepts and refuses, and the message it gives;
and every estimator's declaration names its own parameters."""

import math
import re

import numpy as np
import pytest
from sklearn.base import BaseEstimator

from uavirl_edu._internal.constraints import (BOOLEAN, AnyOf, CheckedBy, Interval, Options,
                                              Predicate, Relation, ValidatedParams, check_value,
                                              validate_params)
from uavirl_edu.bc import BehavioralCloning
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning
from uavirl_edu.irl.maxent import MaxEntIRL
from uavirl_edu.learners import DQN, QLearningLFA


def rejects(constraint, value, message, name="x"):
    """``check_value`` raises exactly ``message``, and ``is_satisfied_by`` says False."""
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        check_value(name, value, constraint)
    if not isinstance(constraint, list):
        assert not constraint.is_satisfied_by(value)


def accepts(constraint, *values):
    for value in values:
        check_value("x", value, constraint)
        if not isinstance(constraint, list):
            assert constraint.is_satisfied_by(value)


# -- Interval ---------------------------------------------------------------------------------
def test_an_integer_interval_takes_python_and_numpy_integers_never_bools_or_floats():
    count = Interval(int, 1, None, closed="left")
    assert count.description == "an integer >= 1"
    accepts(count, 1, 10**30, np.int64(3), np.uint8(1))
    for value in (0, -1, 2.0, np.float64(2.0), True, np.bool_(True), "1", None):
        rejects(count, value, f"x = {value!r} is invalid: expected an integer >= 1")


def test_a_number_interval_takes_integers_and_floats_never_bools():
    unit = Interval(float, 0, 1, closed="both")
    assert unit.description == "a number in [0, 1]"
    accepts(unit, 0, 1, 0.5, np.float32(0.25), np.int64(1))
    for value in (-0.1, 1.5, True, False, math.nan, "0.5", None, [0.5]):
        rejects(unit, value, f"x = {value!r} is invalid: expected a number in [0, 1]")


@pytest.mark.parametrize("closed, description, inside, outside", [
    ("both", "a number in [0, 1]", [0, 1], []),
    ("left", "a number in [0, 1)", [0], [1]),
    ("right", "a number in (0, 1]", [1], [0]),
    ("neither", "a number in (0, 1)", [0.5], [0, 1]),
])
def test_closed_says_which_ends_belong(closed, description, inside, outside):
    interval = Interval(float, 0, 1, closed=closed)
    assert interval.description == description
    accepts(interval, 0.5, *inside)
    for value in outside:
        rejects(interval, value, f"x = {value!r} is invalid: expected {description}")


@pytest.mark.parametrize("interval, description", [
    (Interval(float, 0, None, closed="neither"), "a number > 0"),
    (Interval(float, 0, None, closed="left", finite=True), "a finite number >= 0"),
    (Interval(int, None, 5, closed="right"), "an integer <= 5"),
    (Interval(int, None, 5, closed="neither"), "an integer < 5"),
    (Interval(float, None, None, closed="neither"), "a number"),
])
def test_one_sided_and_unbounded_descriptions(interval, description):
    assert interval.description == description


def test_finite_refuses_inf_and_nan_but_not_large_integers():
    rate = Interval(float, 0, None, closed="neither", finite=True)
    accepts(rate, 1e300, 10**400, np.float32(1e-3))
    for value in (math.inf, math.nan, np.float64(np.inf)):
        rejects(rate, value, f"x = {value!r} is invalid: expected a finite number > 0")
    accepts(Interval(float, 0, None, closed="neither"), math.inf)  # unbounded without finite


def test_an_explicit_description_replaces_the_generic_one():
    gamma = Interval(float, 0, 1, closed="right", description="a discount in (0, 1]")
    rejects(gamma, 0, "gamma = 0 is invalid: expected a discount in (0, 1]", name="gamma")


def test_a_malformed_interval_is_refused():
    with pytest.raises(TypeError, match="kind = <class 'str'> is invalid"):
        Interval(str, 0, 1, closed="both")
    with pytest.raises(ValueError, match="closed = 'open' is invalid"):
        Interval(int, 0, 1, closed="open")
    with pytest.raises(ValueError, match="low = 2 and high = 1 are invalid"):
        Interval(int, 2, 1, closed="both")


# -- Options, Predicate, BOOLEAN --------------------------------------------------------------
def test_options_are_matched_by_type_and_value_in_their_order():
    loss = Options(("mse", "huber"))
    assert loss.description == "one of ['mse', 'huber']"
    accepts(loss, "mse", np.str_("huber"))
    for value in ("l1", "MSE", 1, None, ("mse",), np.array(["mse"])):
        rejects(loss, value, f"loss = {value!r} is invalid: expected one of ['mse', 'huber']",
                name="loss")
    numbers = Options((1, 2))
    accepts(numbers, 1, 2)
    rejects(numbers, True, "x = True is invalid: expected one of [1, 2]")
    rejects(numbers, "1", "x = '1' is invalid: expected one of [1, 2]")


def test_one_option_is_described_by_its_repr():
    assert Options(("hop_limit",)).description == "'hop_limit'"
    with pytest.raises(ValueError, match=r"choices = \(\) is invalid"):
        Options(())


def test_a_predicate_has_its_own_description():
    even = Predicate(lambda v: isinstance(v, int) and v % 2 == 0, "an even integer")
    accepts(even, 0, 4)
    rejects(even, 3, "x = 3 is invalid: expected an even integer")


def test_boolean_is_true_or_false_never_zero_or_one():
    accepts(BOOLEAN, True, False, np.bool_(True))
    for value in (0, 1, "yes", None):
        rejects(BOOLEAN, value, f"double_q = {value!r} is invalid: expected True or False",
                name="double_q")


# -- AnyOf and lists --------------------------------------------------------------------------
def test_a_list_accepts_any_entry_none_standing_for_none():
    every = [None, Interval(int, 1, None, closed="left")]
    accepts(every, None, 5)
    rejects(every, 0, "eval_every = 0 is invalid: expected None or an integer >= 1",
            name="eval_every")
    steps = AnyOf(Options(("hop_limit",)), None, Interval(int, 1, None, closed="left"))
    assert steps.description == "'hop_limit', None or an integer >= 1"
    accepts(steps, "hop_limit", None, 3)
    rejects(steps, True, "x = True is invalid: expected 'hop_limit', None or an integer >= 1")


def test_any_of_takes_an_explicit_description():
    starts = AnyOf(None, Interval(int, 0, None, closed="left"), description="an integer >= 0")
    accepts(starts, None, 0)
    rejects(starts, -1, "x = -1 is invalid: expected an integer >= 0")
    with pytest.raises(ValueError, match=r"constraints = \(\) is invalid"):
        AnyOf()


# -- CheckedBy --------------------------------------------------------------------------------
def test_checked_by_lets_the_owning_function_raise_its_own_message():
    def check_colour(colour: object) -> None:
        if colour not in ("red", "green"):
            raise ValueError(f"colour = {colour!r} is invalid: expected red or green (paint)")

    colour = CheckedBy(check_colour)
    assert colour.description == "a value check_colour accepts"
    accepts(colour, "red")
    rejects(colour, "blue", "colour = 'blue' is invalid: expected red or green (paint)",
            name="colour")


# -- validate_params, Relation, ValidatedParams -----------------------------------------------
CONSTRAINTS = {"n": Interval(int, 1, None, closed="left"), "p": Interval(float, 0, 1,
                                                                         closed="both")}
LIMIT = Relation(("n", "p"), lambda n, p: n * p <= 10,
                 "n = {n!r} and p = {p!r} are invalid: expected n * p <= 10")


def test_validate_params_reports_the_first_bad_value_in_declaration_order():
    with pytest.raises(ValueError, match=r"^n = 0 is invalid"):
        validate_params({"n": 0, "p": 2.0}, CONSTRAINTS, [LIMIT])
    with pytest.raises(ValueError, match=r"^p = 2.0 is invalid"):
        validate_params({"n": 1, "p": 2.0}, CONSTRAINTS, [LIMIT])


def test_relations_are_checked_after_every_constraint_with_their_own_message():
    validate_params({"n": 10, "p": 1.0}, CONSTRAINTS, [LIMIT])
    message = r"^n = 20 and p = 1.0 are invalid: expected n \* p <= 10$"
    with pytest.raises(ValueError, match=message):
        validate_params({"n": 20, "p": 1.0}, CONSTRAINTS, [LIMIT])


class Toy(ValidatedParams, BaseEstimator):
    _parameter_constraints = CONSTRAINTS
    _parameter_relations = (LIMIT,)

    def __init__(self, n: int = 1, p: float = 0.5) -> None:
        self.n = n
        self.p = p


def test_the_hook_reads_the_estimators_attributes_and_replaces_scikit_learns():
    Toy()._validate_params()
    with pytest.raises(ValueError, match=r"^n = 2.5 is invalid: expected an integer >= 1$"):
        Toy(n=2.5)._validate_params()
    with pytest.raises(ValueError, match="are invalid"):
        Toy(n=30, p=1.0)._validate_params()
    assert Toy._validate_params is ValidatedParams._validate_params


ESTIMATORS = [DQN(), QLearningLFA(), MaxEntIRL(), BehavioralCloning(), OptimalExpert(),
              ApprenticeshipLearning(OptimalExpert())]


@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_every_estimator_declares_its_own_parameters_and_its_defaults_pass(estimator):
    params = estimator.get_params(deep=False)
    named = {*estimator._parameter_constraints,
             *(name for relation in estimator._parameter_relations for name in relation.names)}
    assert named <= set(params)
    estimator._validate_params()
