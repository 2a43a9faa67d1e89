"""flexarm: modelling, simulation and adaptive control of robots with elastic joints.

    >>> import flexarm
    >>> r = flexarm.simulate()                      # the lesson's benchmark
    >>> round(r.summary.rms_error, 6)
    0.005961
    >>> r2 = flexarm.simulate("soft_joint")         # a built-in scenario, or a .toml/.json file
    >>> r3 = flexarm.simulate(plant__stiffness=10)  # overrides
    >>> r4 = flexarm.simulate(actuator__max_torque=0.6, controller__sample_period=1e-3)  # core-v2 options
"""

from ._core import version as __version__
from .scenario import (Actuator, Adaptation, Controller, Disturbance, Gains, Initial, Limits, Plant, Reference,
                       Scenario, ScenarioError, Sensing, Sim, builtin_scenarios, load_scenario)
from .simulation import PROFILE_COLUMNS, SEED_COLUMNS, Result, Summary, simulate


def analyze(*args, **kwargs):
    """The lesson's analyses of a run or scenario: see :func:`flexarm.analysis.analyze`."""
    from .analysis import analyze as _analyze

    return _analyze(*args, **kwargs)


def linearize(*args, **kwargs):
    """A python-control StateSpace of the plant, controller or frozen loop: see :func:`flexarm.linear.linearize`."""
    from .linear import linearize as _linearize

    return _linearize(*args, **kwargs)


#: Submodules reachable as attributes without importing them by hand (``flexarm.analysis``, ...).
_SUBMODULES = ("analysis", "arm", "describe", "io", "linear", "link", "plots", "report", "rundir", "study", "sweep", "units")


def __getattr__(name: str):
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'flexarm' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_SUBMODULES))


__all__ = [
    "Actuator", "Adaptation", "Controller", "Disturbance", "Gains", "Initial", "Limits", "Plant", "Reference",
    "Scenario", "ScenarioError", "Sensing", "Sim", "builtin_scenarios", "load_scenario", "PROFILE_COLUMNS",
    "SEED_COLUMNS", "Result", "Summary", "simulate", "analyze", "linearize", "__version__",
]
