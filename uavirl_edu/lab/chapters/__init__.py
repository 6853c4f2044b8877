"""The exercises of each chapter, one module a chapter (``chNN_<subject>.py``), registered with
:func:`uavirl_edu.lab.checker.register` when the module is imported."""
