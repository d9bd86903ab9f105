"""One numeric control of the dashboard: its URL key, label, unit, range, step and default."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Control"]


@dataclass(frozen=True)
class Control:
    """One numeric control: id (= URL key), label, unit, UI range, step and default.

    ``lo_open``: the lower end is excluded (a length > 0).
    """

    id: str
    label: str
    unit: str
    lo: float
    hi: float
    step: float
    default: float
    fmt: str = "{:g}"
    lo_open: bool = False

    @property
    def limits(self) -> tuple[float, bool, float, bool, str]:
        """The box for :func:`halfcar.params.check_real`."""
        return (self.lo, not self.lo_open, self.hi, True, self.unit)
