"""Uniaxial compression between two rigid platens: the test most gel laboratories run.

The sample (a block in 2D, a cylinder in 3D) stands on a fixed platen
(``fix wall/gran`` plane y = 0); the upper platen (a moving plane region
under ``fix wall/gran/region``) starts on the sample's top and moves down at
``speed``. ``platen_friction`` is the Coulomb friction between the sample
and both platens (0, the default: lubricated, the ends expand freely);
with ``bonded_platens`` the particles whose centres lie within one mean
diameter of a platen are glued to it (held rigidly and moved with it: no
slip, no lift-off). The force is the upper platen's push on the sample
(with bonded platens plus the pull of the sample on the glued layer);
engineering stress is that force over the initial cross-section and
engineering strain the platen displacement over the initial platen gap,
both positive in compression. With ``confined`` frictionless rigid side walls
stand on the sample's lateral faces (a confined compression: uniaxial
strain, its modulus the P-wave modulus; docs/scenes.md, "Compression").
"""

from __future__ import annotations

import numpy as np

from ..files import number
from ..materials import with_overrides
from ..parameters import Parameter, ParameterError
from . import Scene
from .profile import Drawing, Figure, Fit, Loader, Point, Profile


class Compression(Scene):
    """The compression scene. Parameters: :data:`lmpgel.scenes.COMMON` plus ``platen_friction``,
    ``bonded_platens``, ``confined``."""

    name = "compression"
    default_shape = "cylinder"
    #: A squat sample, as rubber and gel laboratories test (discs wider than tall): at 60 x 80 mm the
    #: lubricated 2D block sways and snaps elastically before it fails (docs/scenes.md, "Compression").
    defaults = {"height": 40.0}
    COLUMNS = ("strain",)
    # templates/compression.lammps.j2: fix lower_platen ... yplane 0.0 NULL, fix upper_platen ... region upper_platen
    contact_walls = (("lower_platen", "yplane 0.0 NULL"), ("upper_platen", "region upper_platen"))
    PARAMETERS = (
        Parameter("platen_friction", "-", 0.0, "Coulomb friction between the sample and the platens (0: "
                  "lubricated); replaces the material's wall_friction", low=0.0, high=10.0,
                  why="as wall_friction: 0 (lubricated) to 10 (no slip in practice)"),
        Parameter("bonded_platens", "-", False, "glue the particles within one mean diameter of each platen to "
                  "it (held rigidly: no slip, no lift-off)", kind=bool, choices=(False, True)),
        Parameter("confined", "-", False, "frictionless rigid side walls on the sample's lateral faces, touching "
                  "its outermost particles (2D: planes at its sides; 3D: the cylinder's wall or the block's four "
                  "faces): a confined compression, uniaxial strain (docs/scenes.md, 'Compression')", kind=bool,
                  choices=(False, True)),
    )

    @classmethod
    def profile(cls, dim: int = 2) -> Profile:
        """Compressive engineering stress against strain, the compressive modulus, the failure point."""
        return Profile(
            x="strain", x_label="engineering strain (compressive) [-]", displacement_label="platen displacement [mm]",
            stress_label="engineering stress (compressive) [kPa]",
            fit=Fit("modulus", "strain", "stress", "kPa", "compressive modulus (initial linear fit)"),
            # crushed past its first failure, a squat sample densifies and its stress may climb above that
            # failure's: the highest stress is then no failure, the first peak with a 30 % fall after it is
            points=(Point("fracture", "paper", "failure point (highest force, 30 % fall after it)"),
                    Point("failure", "first_fracture", "first failure (first peak with a 30 % fall after it)")),
            loaders=(Loader("lower platen", "plane", y=(0.0,), side="below"),
                     Loader("upper platen", "plane", y=("platen_y",), side="above", motion=-1.0),
                     Loader("lower bonded layer", "held", y=(None, "lower_top"), when="bonded"),
                     Loader("upper bonded layer", "held", y=("upper_bottom", None), motion=-1.0, when="bonded"),
                     Loader("side walls", "sides", y=(), x=("side_lo", "side_hi"), when="confined")),
            figures=(Figure("curves", ("stress", "strain_energy"),
                            "Compression test: arrows (triangles in ensembles) mark the failure point",
                            "Compression between platens: (a) engineering stress (upper platen force / initial "
                            "cross-section) against engineering strain (platen displacement / initial platen gap), "
                            "both positive in compression, with the linear fit of the compressive modulus (thick "
                            "pale line) over the stated strain range; (b) strain energy of the sample (bonds and "
                            "contacts). Arrows: failure point (peak stress, fracture strain)."),),
            morphology_caption="Fig 2 style, compression", initial_caption="Fig 3 style, compression",
            loader_text="grey: platens and side walls, if any (blue: the particles bonded to the platens, if any)",
            columns=cls.column_units(),
            strength="compressive_strength", quasi_static_until="failure")

    def default_stroke(self) -> float:
        return 0.5 * self.params.height        # engineering strain 0.5

    def _check(self) -> None:
        super()._check()
        if self.travel >= self.params.height:
            raise ParameterError(f"{self.travel_text()} would close the platens on each other "
                                 f"(height {self.params.height:g} mm)")
        if self.params.confined and self.dim == 3 and self.params.packing == "hexagonal" and self.shape == "cylinder":
            raise ParameterError("confined = true: the fcc lattice (packing 'hexagonal', dim 3) cut to a cylinder is "
                                 "faceted, its wall touches a few spheres and holds nothing at small strain; give "
                                 "shape = 'block' (flat faces the side walls touch everywhere)")
        if self.params.confined and self.params.platen_friction != 0:
            raise ParameterError(f"platen_friction = {self.params.platen_friction:g}: a confined compression has "
                                 f"lubricated platens (0) like its side walls, which share their wall law")

    @property
    def layer(self) -> float:
        """Thickness of the layer glued to each bonded platen (particle centres within it) [mm]."""
        return self.resolution

    def supports(self) -> dict:
        """Bonded platens: the glued layers, held rigidly; else the particles resting on the lower platen."""
        y, r = self.sample.positions[:, 1], self.sample.radii
        if self.params.bonded_platens:
            return {"fixed": (y <= self.layer) | (y >= self.top - self.layer)}
        return {"supported": y - r <= 0.05 * r}

    def geometry(self) -> dict:
        p, top = self.params, self.top
        return {"size_text": self.size_text(), "platen_y": top, "platen_gap": top,
                "cross_section": self.cross_section, "platen_friction": p.platen_friction,
                "bonded": p.bonded_platens, "lower_top": self.layer, "upper_bottom": top - self.layer,
                "confined": p.confined, **(self.side_faces() if p.confined else {})}

    def side_faces(self) -> dict:
        """Where the side walls stand: on the outermost particles' surfaces, touching them without overlap.

        ``side_lo``, ``side_hi``: the walls' x in the plane of the pictures (a cylinder's through its axis,
        ``side_axis`` at x = z, radius ``side_radius``); a 3D block also has ``side_z_lo``, ``side_z_hi``.
        """
        x, z, r = self.sample.positions[:, 0], self.sample.positions[:, 2], self.sample.radii
        if self.shape == "cylinder":
            axis = self.params.width / 2
            radius = float((np.hypot(x - axis, z - axis) + r).max())
            return {"side_axis": axis, "side_radius": radius, "side_lo": axis - radius, "side_hi": axis + radius}
        faces = {"side_lo": float((x - r).min()), "side_hi": float((x + r).max())}
        if self.dim == 3:
            faces.update(side_z_lo=float((z - r).min()), side_z_hi=float((z + r).max()))
        return faces

    def side_walls(self, geometry: dict) -> list:
        """The side walls as (wall fix ID, geometry): the template's fixes and the contact energy's walls."""
        if not geometry["confined"]:
            return []
        if "side_radius" in geometry:
            return [("side_walls", "region side_walls")]
        planes = [("side_walls", "xplane", "side_lo", "side_hi")]
        if self.dim == 3:
            planes.append(("side_walls_z", "zplane", "side_z_lo", "side_z_hi"))
        return [(fix, f"{plane} {number(geometry[lo])} {number(geometry[hi])}") for fix, plane, lo, hi in planes]

    def context(self, resume=None, versions=None) -> dict:
        context = super().context(resume, versions)
        # the platens' friction replaces the material's wall friction (the platens are this scene's only walls)
        context["material"] = with_overrides(self.bonds.pair, {"wall_friction": self.params.platen_friction})
        context["side_walls"] = self.side_walls(context["geometry"])
        context["contact_walls"] += context["side_walls"]
        if self.params.bonded_platens:
            context.update(integrate_group="free", loader="platens")
        else:
            context["loader"] = "platen"
        return context


class Sides(Drawing):
    """A confined sample's side walls: grey bands beyond the planes x = ``x[0]`` and x = ``x[1]``."""

    name = "sides"

    def place(self, loader, at, shift, initial, positions):
        return {"x0": at(loader["x"][0]), "x1": at(loader["x"][1])}

    def plot(self, ax, placed, band, lo, hi):
        for x0, x1 in ((placed["x0"] - band, placed["x0"]), (placed["x1"], placed["x1"] + band)):
            ax.axvspan(x0, x1, color="0.55", alpha=0.6, zorder=0)
        return [min(lo[0], placed["x0"] - band), lo[1]], [max(hi[0], placed["x1"] + band), hi[1]]
