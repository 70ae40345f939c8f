"""Parameters with units, defaults and allowed ranges: one source of truth.

Every physical or numerical input of lmpgel (material, scene, numerics) is
a :class:`Parameter`: its name, model unit, default, allowed range and one
line of description live here and nowhere else. Validation, the CLI's
``--set key=value``, the templates and the docs all read these objects.

Model units
-----------
LAMMPS runs with ``units lj`` read as the consistent set millimetre,
kilogram, second, millinewton (1 mN = 1 kg mm s^-2). Derived units follow:
stiffness mN/mm (= N/m), energy mN mm (= uJ), stress mN/mm^2 (= kPa),
density kg/mm^3 (water: 1e-6): :data:`lmpgel.units.MODEL`. A value given in
SI (a material file of ``units = "SI"``) is in :func:`lmpgel.units.si` of
its parameter's unit, converted by :func:`lmpgel.units.factor`; a value
given as text may carry its unit (``--set youngs_modulus=0.04MPa``).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from . import units

class ParameterError(ValueError):
    """An input value that is unknown, of the wrong type or out of range."""


@dataclass(frozen=True)
class Parameter:
    """One input quantity.

    Parameters
    ----------
    name
        Key used in files, ``--set`` and templates.
    unit
        Model unit (:data:`lmpgel.units.MODEL` and units derived from them); ``"-"`` for dimensionless.
    default
        Default value, in model units (``None``: chosen automatically).
    description
        One line, for messages and docs.
    low, high
        Allowed range (``None``: unbounded); ``low_open``/``high_open`` make
        the bound exclusive.
    kind
        ``float``, ``int``, ``str`` or ``bool``.
    choices
        Allowed values of a ``str`` parameter.
    auto
        Text that means "choose automatically" (e.g. ``"auto"``), stored as ``None``.
    why
        Why the range is what it is (for the parameter tables of the docs).
    """

    name: str
    unit: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    kind: type = float
    choices: tuple | None = None
    auto: str | None = None
    why: str = ""

    # -- messages -------------------------------------------------------
    @property
    def unit_label(self) -> str:
        return units.label(self.unit)

    @property
    def si_unit(self) -> str:
        """The unit a value of this parameter is in in SI (:func:`lmpgel.units.si`: ``kPa``: Pa)."""
        return units.si(self.unit)

    @property
    def si_factor(self) -> float:
        """model value = SI value x this (``kPa``: 0.001)."""
        return units.factor(self.si_unit, self.unit)

    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices)) + (f" (or '{self.auto}')" if self.auto else "")
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        text = " and ".join(parts) if parts else "any value"
        if self.auto:
            text += f" (or '{self.auto}')"
        return text

    def _fail(self, value, why: str, number=None, as_text: bool = False) -> ParameterError:
        """``number``: what a text with its own unit (``'40 MPa'``) reads as in this parameter's unit; ``as_text``:
        the value is text that says no number in this unit (``'40 kpa'``)."""
        unit = f" {self.unit_label}" if self.unit not in ("-", "") else ""
        given = (repr(value) if as_text else f"{value!r}{unit}" if number is None else
                 f"{value!r} (= {number:g}{f' {self.unit}' if unit else ''})")
        return ParameterError(f"{self.name} = {given}: {why}; allowed: {self.range_text()}"
                              f"{unit} ({self.description})")

    def _number(self, value) -> tuple[float, float | None]:
        """(``value`` as a number, the same again if it was text with a unit): text may carry its unit and is then
        read in this parameter's (``--set youngs_modulus=0.04MPa`` as a material file's ``"0.04 MPa"``); a bare
        number is in this unit."""
        if isinstance(value, str):
            with contextlib.suppress(ValueError):
                return float(value), None
            try:
                number = units.parse(value, self.unit or "-")
            except units.UnitError as exc:
                raise self._fail(value, str(exc), as_text=True) from None
            return number, number
        try:
            if isinstance(value, bool):
                raise TypeError
            return float(value), None
        except (TypeError, ValueError):
            raise self._fail(value, f"not a{'n integer' if self.kind is int else ' number'}") from None

    # -- checking -------------------------------------------------------
    def validate(self, value):
        """The value coerced to :attr:`kind`, or :class:`ParameterError` naming name, range and unit."""
        if value is None or (self.auto is not None and value == self.auto):
            if self.auto is not None or self.default is None:
                return None
            raise self._fail(value, "a value is required")
        if self.kind is bool:
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.lower() in ("true", "yes", "1", "false", "no", "0"):
                return value.lower() in ("true", "yes", "1")
            raise self._fail(value, "not a boolean")
        if self.kind is str:
            value = str(value)
            if self.choices and value not in self.choices:
                raise self._fail(value, "not an allowed choice")
            return value
        number, read = self._number(value)
        if not math.isfinite(number):
            raise self._fail(value, "not finite", read)
        if self.kind is int:
            if number != int(number):
                raise self._fail(value, "not an integer", read)
            number = int(number)
        if self.choices and number not in self.choices:
            raise self._fail(value, "not an allowed choice", read)
        if self.low is not None and (number < self.low or (self.low_open and number == self.low)):
            raise self._fail(value, "out of range", read)
        if self.high is not None and (number > self.high or (self.high_open and number == self.high)):
            raise self._fail(value, "out of range", read)
        return number

    def from_si(self, value):
        """Convert a value given in SI units to model units (then validate)."""
        if self.kind is not float or value is None or value == self.auto:
            return self.validate(value)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise self._fail(value, "not a number") from None
        return self.validate(number * self.si_factor)

    def to_si(self, value):
        if self.kind is not float or value is None:
            return value
        return value / self.si_factor

    def describe(self, value=None) -> dict:
        """Name, value, unit and description (for the run folder's parameters.json)."""
        value = self.default if value is None else value
        entry = {"value": value, "unit": self.unit, "description": self.description}
        if self.kind is float and value is not None and self.si_factor != 1.0:
            entry["si"] = [value / self.si_factor, self.si_unit]
        return entry


class ParameterSet(Mapping):
    """Validated values of a group of :class:`Parameter` (read-only mapping).

    Unknown keys are refused with the list of known ones.
    """

    kind = "parameter"

    def __init__(self, parameters: Iterable[Parameter], values: Mapping | None = None, si: bool = False,
                 kind: str | None = None):
        if kind:
            self.kind = kind
        self.parameters = {p.name: p for p in parameters}
        self._values = {name: p.validate(p.default) for name, p in self.parameters.items()}
        self.update(values or {}, si=si)

    def update(self, values: Mapping, si: bool = False) -> "ParameterSet":
        for key, value in values.items():
            parameter = self.parameter(key)
            self._values[key] = parameter.from_si(value) if si else parameter.validate(value)
        self.check()
        return self

    def parameter(self, key: str) -> Parameter:
        if key not in self.parameters:
            known = ", ".join(sorted(self.parameters))
            raise ParameterError(f"unknown {self.kind} parameter {key!r}; known: {known}")
        return self.parameters[key]

    def check(self) -> None:
        """Checks across parameters (overridden by subclasses)."""

    def __getitem__(self, key):
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self):
        return len(self._values)

    def __getattr__(self, key):
        values = self.__dict__.get("_values", {})
        name = key.rstrip("_")
        if name in values:
            return values[name]
        raise AttributeError(key)

    def as_dict(self) -> dict:
        return dict(self._values)

    def describe(self) -> dict:
        return {name: self.parameters[name].describe(value) for name, value in self._values.items()}

    def __repr__(self):
        body = ", ".join(f"{k}={v!r}" for k, v in self._values.items())
        return f"{type(self).__name__}({body})"


def at_defaults(values: Mapping[str, Any], parameters: Iterable[Parameter]) -> dict:
    """``values`` with every one of ``parameters`` they lack at its default.

    A record (a run folder's, a study series') lists no parameter that came after it: lmpgel ran that one at
    its default, so a record is read through this before it is compared with what is asked now.
    """
    return {**{p.name: p.default for p in parameters}, **values}


def parameter_table(parameters: Iterable[Parameter]) -> str:
    """A Markdown table of parameters (name, unit, default, range, description) for the docs."""
    parameters = list(parameters)
    why = any(p.why for p in parameters)
    rows = ["| name | unit | default | allowed | meaning |" + (" why this range |" if why else ""),
            "|---|---|---|---|---|" + ("---|" if why else "")]
    for p in parameters:
        default = p.auto if (p.default is None and p.auto) else p.default
        rows.append(f"| `{p.name}` | {p.unit_label} | {default} | {p.range_text()} | {p.description} |"
                    + (f" {p.why} |" if why else ""))
    return "\n".join(rows)

