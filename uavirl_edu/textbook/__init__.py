"""The paper's algorithms as textbook code: one file per algorithm, read top to bottom beside
its pseudo-code, one run at a time through the Gymnasium API.

- :mod:`~uavirl_edu.textbook.algorithm_1`: apprenticeship learning, the max-margin loop of
  Algorithm 1 (eqs. (15), (17)-(22)) over a given inner reinforcement-learning step;
- :mod:`~uavirl_edu.textbook.algorithm_2`: Q-learning with a linear Q over a feature map
  (Algorithm 2, eqs. (25)-(28));
- :mod:`~uavirl_edu.textbook.algorithm_3`: the deep Q-network (Algorithm 3, eqs. (26), (29)).

These files import nothing from the batched engine (:mod:`uavirl_edu.learners`,
:mod:`uavirl_edu.irl`), which trains many runs at once and is tested equal to them.
"""
