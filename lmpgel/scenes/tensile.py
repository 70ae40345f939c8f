"""Uniaxial tension (paper Figs 3b and 5): the sample's ends held by clamps pulled apart.

The particles whose centres lie within ``clamp_length`` of either end are
the clamps: ``fix move linear`` carries them apart along y at half the
clamp separation speed each, without rotation; every other particle is
integrated. With ``clamps = "rigid"`` they are held in x (and
z) too, so the ends cannot contract laterally and a gel with a Poisson
ratio breaks first at the four clamp corners (docs/poisson.md); with
``"sliding"`` they are integrated in x (and z) with their forces, as
frictionless grips: the ends contract with the sample. ``auto`` (the
default) is rigid, the paper's, but for a gel with the volumetric term:
held rigidly, its lateral contraction breaks it at the clamp corners
first, at a strain that falls with the particle size (nu 0.45: fracture
strain 0.29 at 4 mm, 0.20 at 1 mm), so its clamps slide. Nothing acts on the
sample in x but itself, so its x momentum stays zero and the sliding
clamps do not drift sideways together. The force is the pull of the sample on the clamps (the sum of
the forces on each clamp's particles, averaged over the two); stress is
that force over the initial cross-section, strain the clamp separation
over the initial gauge length: the distance between the centres of the
innermost clamped particles, where the rigid clamps end and the bonds that
stretch begin (the clamp zones' nominal edges would leave out up to a
particle row at each end: +8 % strain at 4 mm in the hexagonal lattice,
docs/gels.md).
With ``notch_length`` > 0 the sample has an edge notch: the bonds across
the line y = height / 2 (mid-gauge, between the symmetric clamps) from the
left face over ``notch_length`` are left out of the sample's bond list
(``sample.data``), so the script has no command for it and a sample without
a notch is written exactly as before; the geometry's ``notch`` (its line and
crack tip) is what the morphology draws.
There are no walls.
"""

from __future__ import annotations

from functools import cached_property

from ..parameters import Parameter, ParameterError
from . import Scene
from .profile import PAPER, Figure, Fit, Loader, Profile


def notch_parameter(default: float) -> Parameter:
    """``notch_length``: the edge notch of the tensile and pure-shear scenes (shorter than the width: checked)."""
    return Parameter("notch_length", "mm", default, "edge notch: a cut from the left face at mid-gauge, "
                     "perpendicular to the load; the bonds across it are removed before loading (0: none)",
                     low=0.0, high=1e4, why="0 (no notch) to less than the sample width (checked: a notch "
                     "across the whole width cuts the sample in two)")


class Tensile(Scene):
    """The tensile scene. Parameters: :data:`lmpgel.scenes.COMMON` plus ``clamp_length``, ``notch_length``,
    ``clamps``."""

    name = "tensile"
    default_shape = "block"
    has_walls = False
    #: The hexagonal lattice reproduces the paper's tensile fracture strains at 2 mm
    #: (low 0.40, high 0.61 measured; a random packing breaks at 0.18 / 0.26): docs/scenes.md
    defaults = {"packing": "hexagonal"}
    COLUMNS = ("strain",)
    follows_gel = ("clamps",)      # sliding for a gel with the volumetric term
    PARAMETERS = (
        Parameter("clamp_length", "mm", None, "length of each clamped end zone (auto: the larger of 5 mm "
                  "and two particle diameters; sliding clamps: the outermost row)", low=0.0, high=1e4, low_open=True, auto="auto",
                  why="shorter than half the sample (checked)"),
        notch_parameter(0.0),
        Parameter("clamps", "-", None, "how the clamps hold the ends: 'rigid', carried along y and held in x (and "
                  "z): the ends cannot contract laterally; 'sliding', carried along y and free in x (and z): "
                  "frictionless grips that hold the outermost row at each end (auto clamp_length), the ends contract with the "
                  "sample (auto: sliding for a gel with the volumetric term, else rigid; docs/poisson.md)", kind=str,
                  choices=("rigid", "sliding"), auto="auto"),
    )

    @property
    def clamp_length(self) -> float:
        """Depth of the clamp zones [mm]: as given; auto, the larger of 5 mm and two diameters, or for sliding
        clamps the deeper of the two end rows (:attr:`clamp_zones`)."""
        if self.params.clamp_length or not self.holds_end_rows:
            return self.params.clamp_length or max(5.0, 2 * self.resolution)
        lower, upper = self.clamp_zones
        return max(lower, self.params.height - upper)

    @property
    def clamps(self) -> str:
        """'rigid' or 'sliding': as asked; auto, sliding for a gel with the volumetric term (held rigidly, it breaks
        at the clamp corners first, at a strain that does not converge with the resolution: docs/poisson.md), else
        rigid (the paper's). Pure shear, which shares the clamps and has no such parameter: rigid."""
        if "clamps" not in self.params:
            return "rigid"
        return self.params.clamps or ("sliding" if self.bonds.volumetric else "rigid")

    @property
    def holds_end_rows(self) -> bool:
        """Sliding clamps with the auto clamp length hold only the outermost row at each end: the continuum's
        frictionless grip (u_y given on the end, x free). A zone several rows deep moves as one in y, is not
        stretched and contracts only as far as the gauge pulls it in, so the first bonds break at its edge next to
        the free faces (an 8 mm zone: a nu 0.45 gel's strength fell 17-32 % from 4 to 1 mm, measured with the first
        volumetric strain; docs/scenes.md, "Tensile")."""
        return self.clamps == "sliding" and not self.params.clamp_length

    @property
    def clamp_zones(self) -> tuple[float, float]:
        """(top of the lower clamp zone, bottom of the upper) [mm]: the clamped particles' centres lie up to the
        first and from the second. End rows: centres within half a mean diameter of the outermost at each end."""
        if not self.holds_end_rows:
            return self.clamp_length, self.params.height - self.clamp_length
        y, half = self._packing.positions[:, 1], self.resolution / 2
        return float(y.min() + half), float(y.max() - half)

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
            columns=cls.column_units(), strength="tensile_strength", extensometer=True)

    def default_stroke(self) -> float:
        return 1.0 * self.gauge_length       # engineering strain 1

    @property
    def gauge_length(self) -> float:
        """The initial distance between the innermost clamped particle centres [mm]."""
        y, fixed = self.sample.positions[:, 1], self.supports()["fixed"]
        lower = fixed & (y <= self.clamp_zones[0])
        return float(y[fixed & ~lower].min() - y[lower].max())

    def _check(self) -> None:
        p = self.params
        # (end rows leave the whole sample but two rows: checked without building the packing)
        free = p.height - (2 * self.resolution if self.holds_end_rows else 2 * self.clamp_length)
        if free < 2 * self.resolution:
            raise ParameterError(f"clamp_length = {self.clamp_length:g} mm leaves {free:g} mm between the clamps, "
                                 f"less than two particles (height {p.height:g} mm)")
        if p.notch_length >= p.width:
            raise ParameterError(f"notch_length = {p.notch_length:g} mm must be less than the sample width "
                                 f"{p.width:g} mm (a notch across the whole width cuts the sample in two)")
        super()._check()

    @property
    def notch_y(self) -> float:
        """Where the notch runs: mid-gauge, halfway between the clamps [mm]."""
        return self.params.height / 2

    @cached_property
    def _packing(self):
        """The packing, before any notch."""
        return Scene.sample.func(self)

    @cached_property
    def _notched(self) -> tuple:
        """(the packing with the edge notch's bonds removed where ``notch_length`` > 0, how many were)."""
        from ..samples import notched  # noqa: PLC0415 -- the samples load scipy: imported where they are used
        packed, length = self._packing, self.params.notch_length
        if length == 0:
            return packed, 0
        packed, cut = notched(packed, self.notch_y, length)
        if cut == 0:
            raise ParameterError(f"notch_length = {length:g} mm crosses no bond at resolution {self.resolution:g} mm "
                                 f"(the first particle centres lie further in): give 0 or a longer notch")
        return packed, cut

    @property
    def sample(self):
        return self._notched[0]

    def notch(self) -> dict | None:
        """The notch as the morphology draws it: its line (y, from x0 to the crack tip) and the bonds cut."""
        if self.params.notch_length == 0:
            return None
        x0 = float(self.sample.box[0, 0])
        return {"y": self.notch_y, "x0": x0, "tip": x0 + self.params.notch_length, "bonds_cut": self._notched[1]}

    def supports(self) -> dict:
        """The clamped particles (centres in the clamp zones at either end)."""
        y, (lower, upper) = self.sample.positions[:, 1], self.clamp_zones
        return {"fixed": (y <= lower) | (y >= upper)}

    def geometry(self) -> dict:
        lower, upper = self.clamp_zones
        return {"size_text": self.size_text(), "clamp_length": self.clamp_length, "lower_top": lower,
                "upper_bottom": upper, **({"end_rows": self.resolution / 2} if self.holds_end_rows else {}),
                "gauge_length": self.gauge_length, "cross_section": self.cross_section, "notch": self.notch()}

    def context(self, resume=None, versions=None) -> dict:
        context = super().context(resume, versions)
        context.update(integrate_group="free", loader="clamps", clamps=self.clamps)
        return context

    def parameters(self) -> dict:
        described = super().parameters()
        described["clamp_length"]["value"] = self.clamp_length
        if "clamps" in described:
            described["clamps"]["value"] = self.clamps
        return described
