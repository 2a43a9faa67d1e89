"""flexarm: modelling, simulation and adaptive control of robots with elastic joints.

    >>> import flexarm
    >>> r = flexarm.simulate()                      # the lesson's benchmark
    >>> round(r.summary.rms_error, 6)
    0.005961
    >>> r2 = flexarm.simulate("soft_joint")         # a built-in scenario, or a .toml/.json file
    >>> r3 = flexarm.simulate(plant__stiffness=10)  # overrides
"""

from ._core import version as __version__
from .scenario import (Adaptation, Gains, Initial, Limits, Plant, Reference, Scenario, ScenarioError, Sim,
                       builtin_scenarios, load_scenario)
from .simulation import SEED_COLUMNS, Result, Summary, simulate

__all__ = [
    "Adaptation", "Gains", "Initial", "Limits", "Plant", "Reference", "Scenario", "ScenarioError", "Sim",
    "builtin_scenarios", "load_scenario", "SEED_COLUMNS", "Result", "Summary", "simulate", "__version__",
]
