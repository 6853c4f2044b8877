"""The command line (``python -m uavirl_edu``) and its services: the benchmarks and the app's
server. The experiment's methods and budgets are in :mod:`uavirl_edu.evaluation`."""
