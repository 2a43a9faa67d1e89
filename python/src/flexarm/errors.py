"""The package's error types, below every other module (flexarm.scenario re-exports them)."""

from __future__ import annotations

__all__ = ["ScenarioError"]


class ScenarioError(ValueError):
    """An invalid scenario: ``key`` is the dotted key, ``rule`` the rule it breaks."""

    def __init__(self, key: str, rule: str):
        super().__init__(f"{key}: {rule}")
        self.key = key
        self.rule = rule
