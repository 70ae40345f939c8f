"""Puncture test (paper section 3, Figs 3a and 4): a flat-faced punch pushed into the sample.

The sample rests on a fixed frictional substrate (``fix wall/gran`` plane
y = 0); the punch is the outside of a moving region (``fix wall/gran/region``:
a block of the punch width in 2D, a cylinder of the punch diameter in 3D)
whose flat face starts on the sample's top and moves down at ``speed``. The
punch force is minus the sum of the forces the punch exerts on the
particles, every step; the normal stress is that force over the punch area
(2D: punch width x ``thickness``).
"""

from __future__ import annotations

import math

from ..parameters import Parameter, ParameterError
from . import Scene


class Puncture(Scene):
    """The puncture scene. Parameters: :data:`lmpgel.scenes.COMMON` plus ``punch_width``."""

    name = "puncture"
    default_shape = "cylinder"
    # templates/puncture.lammps.j2: fix substrate ... yplane 0.0 NULL, fix punch ... region punch
    contact_walls = (("substrate", "yplane 0.0 NULL"), ("punch", "region punch"))
    PARAMETERS = (
        Parameter("punch_width", "mm", 10.0, "punch width (3D: diameter) of the flat-faced punch",
                  low=0.0, high=1e4, low_open=True),
        Parameter("punch_height", "mm", 10.0, "height of the punch body above its face", low=0.0, high=1e4,
                  low_open=True),
    )

    def default_stroke(self) -> float:
        return 0.5 * self.params.height

    def _check(self) -> None:
        super()._check()
        p = self.params
        if p.punch_width >= p.width:
            raise ParameterError(f"punch_width = {p.punch_width:g} mm is not narrower than the sample "
                                 f"(width {p.width:g} mm)")
        if p.punch_width < self.resolution:
            raise ParameterError(f"punch_width = {p.punch_width:g} mm is narrower than a particle "
                                 f"(resolution {self.resolution:g} mm)")
        if self.stroke >= p.height:
            raise ParameterError(f"stroke = {self.stroke:g} mm would push the punch through the sample "
                                 f"(height {p.height:g} mm)")

    def supports(self) -> dict:
        """The particles resting on the substrate (within 5 % of their radius of y = 0)."""
        bottom = self.sample.positions[:, 1] - self.sample.radii
        return {"supported": bottom <= 0.05 * self.sample.radii}

    def geometry(self) -> dict:
        p, sample = self.params, self.sample
        top = float((sample.positions[:, 1] + sample.radii).max())
        centre_x = p.width / 2
        area = p.punch_width * p.thickness if self.dim == 2 else math.pi * p.punch_width**2 / 4
        return {
            "size_text": self.size_text(), "punch_width": p.punch_width,
            "punch_lo": centre_x - p.punch_width / 2, "punch_hi": centre_x + p.punch_width / 2,
            "axis_x": centre_x, "axis_z": (self.depth or 0.0) / 2,
            "punch_bottom": top, "punch_top": top + p.punch_height, "punch_area": area,
        }
