"""Uniaxial tension (paper Figs 3b and 5): the sample's ends held by rigid clamps pulled apart.

The particles whose centres lie within ``clamp_length`` of either end are
the clamps: ``fix move linear`` carries them apart along y at half the
clamp separation speed each, without rotation; every other particle is
integrated. The force is the pull of the sample on the clamps (the sum of
the forces on each clamp's particles, averaged over the two); stress is
that force over the initial cross-section, strain the clamp separation
over the initial gauge length: the distance between the centres of the
innermost clamped particles, where the rigid clamps end and the bonds that
stretch begin (the clamp zones' nominal edges would leave out up to a
particle row at each end: +8 % strain at 4 mm in the hexagonal lattice,
docs/gels.md).
There are no walls.
"""

from __future__ import annotations

from ..parameters import Parameter, ParameterError
from . import Scene
from .profile import PAPER, Figure, Fit, Loader, Profile


class Tensile(Scene):
    """The tensile scene. Parameters: :data:`lmpgel.scenes.COMMON` plus ``clamp_length``."""

    name = "tensile"
    default_shape = "block"
    has_walls = False
    #: The hexagonal lattice reproduces the paper's tensile fracture strains at 2 mm
    #: (low 0.40, high 0.61 measured; a random packing breaks at 0.18 / 0.26): docs/scenes.md
    defaults = {"packing": "hexagonal"}
    COLUMNS = {"strain": "-"}
    PARAMETERS = (
        Parameter("clamp_length", "mm", None, "length of each clamped end zone (auto: the larger of 5 mm "
                  "and two particle diameters)", low=0.0, high=1e4, low_open=True, auto="auto"),
    )

    @property
    def clamp_length(self) -> float:
        return self.params.clamp_length or max(5.0, 2 * self.resolution)

    @classmethod
    def profile(cls, dim: int = 2) -> Profile:
        """Engineering stress against strain, the modulus; clamps drawn around their particles."""
        return Profile(
            x="strain", x_label="engineering strain [-]", displacement_label="clamp separation [mm]",
            stress_label="engineering stress [kPa]",
            fit=Fit("modulus", "strain", "stress", "kPa", "modulus (initial linear fit)"),
            points=(PAPER,),
            loaders=(Loader("lower clamp", "held", y=(None, "lower_top"), motion=-0.5),
                     Loader("upper clamp", "held", y=("upper_bottom", None), motion=0.5)),
            figures=(Figure("curves", ("stress",), "Tensile test (Fig 5 style): stress-strain; arrows mark the "
                            "fracture point",
                            "Fig 5 style: engineering stress (clamp force / initial cross-section) against "
                            "engineering strain (clamp separation / gauge length). Arrows: fracture point (tensile "
                            "strength, fracture strain). Thick pale lines: the linear fit of the modulus over the "
                            "stated strain range."),),
            morphology_caption="Fig 2c/d style", initial_caption="Fig 3b style", loader_text="blue: clamps",
            columns=cls.column_units(), strength="tensile_strength")

    def default_stroke(self) -> float:
        return 1.0 * self.gauge_length       # engineering strain 1

    @property
    def gauge_length(self) -> float:
        """The initial distance between the innermost clamped particle centres [mm]."""
        y, fixed = self.sample.positions[:, 1], self.supports()["fixed"]
        lower = fixed & (y <= self.clamp_length)
        return float(y[fixed & ~lower].min() - y[lower].max())

    def _check(self) -> None:
        free = self.params.height - 2 * self.clamp_length
        if free < 2 * self.resolution:
            raise ParameterError(f"clamp_length = {self.clamp_length:g} mm leaves {free:g} mm between the clamps, "
                                 f"less than two particles (height {self.params.height:g} mm)")
        super()._check()

    def supports(self) -> dict:
        """The clamped particles (centres within clamp_length of either end), held rigidly."""
        y = self.sample.positions[:, 1]
        return {"fixed": (y <= self.clamp_length) | (y >= self.params.height - self.clamp_length)}

    def geometry(self) -> dict:
        p = self.params
        return {"size_text": self.size_text(), "clamp_length": self.clamp_length,
                "lower_top": self.clamp_length, "upper_bottom": p.height - self.clamp_length,
                "gauge_length": self.gauge_length, "cross_section": self.cross_section}

    def context(self, resume=None, versions=None) -> dict:
        context = super().context(resume, versions)
        context.update(integrate_group="free", loader="clamps")
        return context

    def parameters(self) -> dict:
        described = super().parameters()
        described["clamp_length"]["value"] = self.clamp_length
        return described
