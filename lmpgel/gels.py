"""Gels by what is measured: the micro-macro coefficients that take measured properties to bond moduli.

A laboratory knows a gel by its Young's modulus, its fracture strain or
tensile strength, perhaps its Poisson ratio; lmpgel's bond law (eqs 1-5)
knows stiffnesses and strengths per bond. A per-bond gel is a different gel
at every particle size (its break elongation n_bond / K_n is a length). A
gel by measured properties is mapped to **bond moduli** instead (:mod:`lmpgel.bondlaw`), and the plugin's
``bond_style gel scale radii`` gives each bond its own stiffness and
strength from its geometry (docs/plugin.md):

    K_n = k_n A / L,   K_s = k_s A / L,   n_bond = sigma_n A,   s_bond = sigma_s A,
    A = pi min(r_i, r_j)^2 (2D: 2 min(r_i, r_j) t),   L = r_i + r_j,

so a bond's break strain sigma_n / k_n is the same at every particle size
and the packing's modulus, Poisson ratio, fracture strain and strength are
properties of the packing *kind*, not of its resolution. The coefficients
that relate the two (E / k_n, nu as functions of k_s / k_n; the fracture
strain and strength as functions of the bond break strain sigma_n / k_n)
are measured once per packing kind with the tensile scene
(``workflows/micro_macro.py --write-data``) and kept in
``lmpgel/data/micro_macro.json`` (:func:`micro_macro`), the one source of truth the docs (docs/gels.md) copy.

Three levels, each resolved into the next where the sample is known (the
scene):

1. measured properties (:data:`lmpgel.materials.MEASURED`: ``youngs_modulus``, ...),
2. bond moduli (a material with ``bond_scale = "radii"``: ``kn``, ``ks`` in
   kPa, ``n_bond``, ``s_bond`` in kPa),
3. per-bond coefficients (the plugin, from each bond's radii).

The table's modulus and strength are corrected for the sample's free faces
(:func:`edge_factor`: a layer of half a particle on each free face carries
almost nothing), so a coarse sample has the asked modulus and strength too.

Example
-------
>>> c = coefficients("hexagonal", 2)
>>> c.kind, round(c.modulus_at(1.0), 4)      # E / k_n at k_s = k_n, measured on the 60 mm wide lattice at 2 mm
('hexagonal 2D', 1.6747)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from .parameters import ParameterError

#: The measured toughness map (workflows/toughness_map.py --write-data): Gamma / G_b against the bonds' ductility.
TOUGHNESS_FILE = Path(__file__).resolve().parent / "data" / "toughness.json"
#: The measured volumetric table of the random packings (workflows/volumetric_table.py --write-data).
VOLUMETRIC_FILE = Path(__file__).resolve().parent / "data" / "volumetric.json"
#: The fracture of the gels with the volumetric term over the micro-macro table's (workflows/volumetric_fracture.py).
VOLUMETRIC_FRACTURE_FILE = Path(__file__).resolve().parent / "data" / "volumetric_fracture.json"
#: Packing kinds: (packing parameter, dim) -> name in the docs.
KINDS = {("hexagonal", 2): "hexagonal 2D", ("random", 2): "random 2D", ("hexagonal", 3): "fcc 3D",
         ("random", 3): "random 3D"}


def hexagonal_theory(alpha):
    """2D hexagonal lattice with scaled bonds (K_n = k_n t): E / k_n and nu at k_s / k_n = ``alpha``.

    Lattice theory (tests/engine/test_lattice.py): E t = 2 sqrt(3) K_n (K_n + K_s) / (3 K_n + K_s),
    nu = (K_n - K_s) / (3 K_n + K_s); with K = k t (A / L = 2 r t / 2 r) the thickness cancels.
    """
    alpha = np.asarray(alpha, dtype=float)
    return 2 * np.sqrt(3) * (1 + alpha) / (3 + alpha), (1 - alpha) / (3 + alpha)


#: Solid fraction of the 2D hexagonal packing (discs of the lattice spacing): the volumetric term adds K_v times it to
#: the packing's area modulus (docs/physics.md, "Volumetric term (option)").
HEXAGONAL_FRACTION = np.pi / (2 * np.sqrt(3))

def _checked(nu, alpha, upper: float, kind: str):
    """``nu``, ``alpha`` as arrays, refused below the pair bonds' own Poisson ratio (1 - alpha) / (3 + alpha) (the same
    in both lattices) or from ``upper`` on."""
    nu, alpha = np.asarray(nu, dtype=float), np.asarray(alpha, dtype=float)
    lowest = (1 - alpha) / (3 + alpha)
    if np.any(nu < lowest - 1e-12) or np.any(nu >= upper):
        raise ParameterError(f"poisson_ratio must be in [{float(np.min(lowest)):.4g}, {upper:g}) for the {kind} "
                             f"packing at k_s/k_n = {float(np.min(alpha)):g} with the volumetric term, "
                             f"got {float(np.max(nu)):g}")
    return nu, alpha


def hexagonal_volumetric(nu, alpha=1.0):
    """Hexagonal 2D lattice with the volumetric term: ``(k_n / E, K_v / E)`` for a Poisson ratio ``nu``.

    ``alpha`` is k_s / k_n.

    Lattice theory with the term (affine deformation stays an equilibrium: every disc is a centre of symmetry,
    and its six bonds' volumetric strain is the trace of the strain): shear modulus mu = sqrt(3) k_n (1 + alpha) / 4,
    area modulus K = sqrt(3) k_n / 2 + K_v phi (phi = :data:`HEXAGONAL_FRACTION`), E = 4 K mu / (K + mu), nu =
    (K - mu) / (K + mu); so k_n = 2 E / (sqrt(3) (1 + alpha) (1 + nu)) and K_v = (E / (2 (1 - nu)) - sqrt(3) k_n / 2)
    / phi. ``nu`` from the pair bonds' own (1 - alpha) / (3 + alpha) (:func:`hexagonal_theory`, K_v = 0) up to 1;
    tests/plugin/test_volumetric_lattice.py measures it on a pulled lattice.
    """
    nu, alpha = _checked(nu, alpha, 1.0, "hexagonal 2D")
    kn = 2.0 / (np.sqrt(3) * (1 + alpha) * (1 + nu))
    return kn, (1.0 / (2 * (1 - nu)) - np.sqrt(3) * kn / 2) / HEXAGONAL_FRACTION


#: The fcc lattice of scaled bonds (K_n = k_n pi d / 4, d^3 / sqrt(2) of volume per sphere): K_n d^2 / volume over k_n.
FCC_BOND = np.pi / (2 * np.sqrt(2))
#: Solid fraction of the fcc packing: the volumetric term adds K_v times it to the packing's Lame constant.
FCC_FRACTION = np.pi / (3 * np.sqrt(2))


def _fcc_constants(alpha):
    """(C11, C12) / k_n of the fcc lattice of pair bonds at k_s / k_n = ``alpha`` (:func:`fcc_theory`)."""
    return FCC_BOND * (1 + alpha), FCC_BOND * (1 - alpha) / 2


def fcc_theory(alpha):
    """fcc lattice with scaled bonds: E / k_n and nu along a cube axis at k_s / k_n = ``alpha``.

    Lattice theory (the 12 bonds' normal and contact-point shear springs, affine strain, no particle rotation:
    every sphere is a centre of symmetry): cubic, C11 = c k_n (1 + alpha), C12 = c k_n (1 - alpha) / 2, C44 = c k_n
    (1 + alpha) / 2, c = :data:`FCC_BOND`; along a cube axis (the scenes' x, y, z) E = 2 c k_n (1 + 3 alpha) / (3 +
    alpha), nu = (1 - alpha) / (3 + alpha). The Zener ratio 2 C44 / (C11 - C12) = 2 (1 + alpha) / (1 + 3 alpha) is 1
    at alpha = 1 only: there the lattice is isotropic (tests/engine/test_lattice.py measures it).
    """
    alpha = np.asarray(alpha, dtype=float)
    return 2 * FCC_BOND * (1 + 3 * alpha) / (3 + alpha), (1 - alpha) / (3 + alpha)


def fcc_volumetric(nu, alpha=1.0):
    """fcc lattice with the volumetric term: ``(k_n / E, K_v / E)`` for a Poisson ratio ``nu`` along a cube axis.

    Each sphere's 12 bonds measure the trace of the strain (theta = tr eps), so the term adds lambda_v = K_v phi
    (phi = :data:`FCC_FRACTION`) to C11 and C12 of :func:`fcc_theory` and nothing to C44. Along a cube axis nu =
    C12 / (C11 + C12), E = (C11 - C12) (C11 + 2 C12) / (C11 + C12). At alpha = 1 the lattice stays isotropic
    (C11 - C12 = 2 C44): mu = c k_n, lambda = K_v phi, so k_n = E / (2 c (1 + nu)) and K_v = nu E / ((1 + nu)
    (1 - 2 nu) phi), the isotropic material's Lame constants. ``nu`` from the pair bonds' (1 - alpha) / (3 + alpha)
    up to 0.5; tests/plugin/test_volumetric_lattice.py measures it on a pulled lattice.
    """
    nu, alpha = _checked(nu, alpha, 0.5, "fcc 3D")
    c11, c12 = _fcc_constants(alpha)
    lame = (nu * (c11 + c12) - c12) / (1 - 2 * nu)          # lambda_v / k_n
    youngs = (c11 - c12) * (c11 + 2 * c12 + 3 * lame) / (c11 + c12 + 2 * lame)
    return 1 / youngs, lame / youngs / FCC_FRACTION


#: The lattices mapped with the volumetric term, by kind: (the mapping, the largest Poisson ratio a gel by measured
#: properties gets with it, measured on the tensile scene: docs/poisson.md).
VOLUMETRIC_LATTICES = {KINDS["hexagonal", 2]: (hexagonal_volumetric, 0.49),
                       KINDS["hexagonal", 3]: (fcc_volumetric, 0.49)}
#: Each mapped lattice's theory of its pair bonds alone (E / k_n and nu at k_s / k_n).
PAIR_THEORIES = {KINDS["hexagonal", 2]: hexagonal_theory, KINDS["hexagonal", 3]: fcc_theory}


@dataclass(frozen=True)
class VolumetricTable:
    """The measured volumetric table of a random packing (an entry of lmpgel/data/volumetric.json).

    A random packing has no lattice theory of the term: at k_s = k_n, E / k_n and nu were measured for each
    K_v / k_n by the micro-macro table's elastic pull on its sample, the mean over ``seeds``
    (workflows/volumetric_table.py). nu grows with K_v / k_n; ``largest_poisson_ratio`` is the largest nu the pulls
    to fracture verified (docs/poisson.md).
    """

    kind: str
    kv_over_kn: tuple[float, ...]
    modulus: tuple[float, ...]
    poisson: tuple[float, ...]
    largest_poisson_ratio: float
    resolution: float
    width: float
    depth: float | None = None
    dim: int = 2
    seeds: tuple[int, ...] = (1,)
    modulus_sd: tuple[float, ...] = ()
    poisson_sd: tuple[float, ...] = ()
    command: str = ""
    note: str = ""
    limit_note: str = ""

    @property
    def measured_edge(self) -> float:
        """:func:`edge_factor` of the sample the table was measured on."""
        return edge_factor(self.resolution, self.width, self.depth, self.dim)

    def ratio_for(self, nu: float) -> float:
        """K_v / k_n that gives the Poisson ratio ``nu`` (linear between the measured points)."""
        if not self.poisson[0] <= nu <= self.poisson[-1]:
            raise ParameterError(f"poisson_ratio = {nu:g}: the {self.kind} volumetric table covers {self.poisson[0]:g} "
                                 f"to {self.poisson[-1]:g} ({VOLUMETRIC_FILE})")
        return float(np.interp(nu, self.poisson, self.kv_over_kn))

    def moduli(self, nu: float, size: float = 1.0) -> tuple[float, float]:
        """``(k_n / E, K_v / E)`` of the bulk packing (no free faces) for a Poisson ratio ``nu``; ``size``: the
        packing's modulus at the sample's mean diameter over that at the table's (:meth:`Coefficients.size_factors`)."""
        ratio = self.ratio_for(nu)
        youngs = float(np.interp(ratio, self.kv_over_kn, self.modulus)) / self.measured_edge * size
        return 1 / youngs, ratio / youngs


@lru_cache(maxsize=None)
def volumetric_tables() -> dict[str, VolumetricTable]:
    """The measured volumetric tables by kind name (``random 2D``, ...); empty without lmpgel/data/volumetric.json."""
    data = json.loads(VOLUMETRIC_FILE.read_text()) if VOLUMETRIC_FILE.exists() else {}
    kinds = {f"{packing}-{dim}d": (packing, dim) for packing, dim in KINDS if packing == "random"}
    tables = {}
    for key, entry in data.items():
        if key not in kinds:
            raise ParameterError(f"{VOLUMETRIC_FILE}: unknown packing kind {key!r} (allowed: {', '.join(kinds)})")
        table = VolumetricTable(kind=KINDS[kinds[key]], dim=kinds[key][1], **_tuples(entry))
        if np.any(np.diff(table.poisson) <= 0):
            raise ParameterError(f"{VOLUMETRIC_FILE}: {key}'s poisson must grow with kv_over_kn, got {table.poisson}")
        tables[table.kind] = table
    return tables


#: Why each lattice's mapping stops where it does (docs/poisson.md).
LATTICE_LIMITS = {KINDS["hexagonal", 2]: "plane stress; docs/poisson.md",
                  KINDS["hexagonal", 3]: "docs/poisson.md: the pulls to fracture at 6, 4 and 3 mm measured up to it"}


def volumetric_limits() -> dict[str, tuple[float, str]]:
    """The packing kinds mapped with the volumetric term: the largest Poisson ratio each is mapped to, and why."""
    limits = {kind: (upper, LATTICE_LIMITS[kind]) for kind, (_, upper) in VOLUMETRIC_LATTICES.items()}
    limits.update({kind: (t.largest_poisson_ratio, t.limit_note) for kind, t in volumetric_tables().items()})
    return limits


@lru_cache(maxsize=None)
def _volumetric_fracture_data() -> dict:
    return json.loads(VOLUMETRIC_FRACTURE_FILE.read_text()) if VOLUMETRIC_FRACTURE_FILE.exists() else {}


def volumetric_fracture(c: "Coefficients", nu: float) -> tuple["Coefficients", str]:
    """The coefficients ``c`` of a packing (k_s = k_n) with the fracture of its gel with the volumetric term at
    Poisson ratio ``nu``, and where that comes from.

    Pulled with sliding clamps, such a gel contracts laterally and its bonds across the load shear more: on the
    lattices it breaks at a fracture strain 12-18 % and a strength 20-30 % below the pair-bond gel's of the same E
    and bond break strain (break strains up to 0.5). At each break strain of the table its fracture strain and
    strength are the table's times the factors measured by workflows/volumetric_fracture.py (linear in nu between
    the measured ones, the nearest beyond them; docs/poisson.md, "Fracture in tension"). A kind without them
    is refused: its break strain would be the pair-bond table's, 16-30 % off, silently.
    """
    key = next(f"{packing}-{dim}d" for (packing, dim), kind in KINDS.items() if kind == c.kind)
    entry = _volumetric_fracture_data().get(key)
    if entry is None:
        raise ParameterError(f"poisson_ratio = {nu:g} with a fracture property: the fracture of the {c.kind} packing "
                             f"with the volumetric term is not measured ({VOLUMETRIC_FRACTURE_FILE} has no {key}; "
                             f"python workflows/volumetric_fracture.py --kinds {key} --write-data)")
    if not np.allclose(entry["break_strain"], c.break_strain):
        raise ParameterError(f"{VOLUMETRIC_FRACTURE_FILE}: {key}'s break strains {entry['break_strain']} are not the "
                             f"micro-macro table's {list(c.break_strain)}: re-measure it")
    fracture = [np.interp(nu, entry["poisson"], column) for column in np.transpose(entry["fracture_strain"])]
    strength = [np.interp(nu, entry["poisson"], column) for column in np.transpose(entry["strength"])]
    return (replace(c, fracture_strain=tuple(float(f) for f in np.multiply(c.fracture_strain, fracture)),
                    strength=tuple(float(g) for g in np.multiply(c.strength, strength))),
            f"measured ({VOLUMETRIC_FRACTURE_FILE.name}, {key}, nu {min(entry['poisson']):g}-"
            f"{max(entry['poisson']):g})")


def volumetric_moduli(c: "Coefficients", nu: float, resolution: float | None = None) -> tuple[float, float, str]:
    """``(k_n / E, K_v / E, mapping)`` of the bulk packing of kind ``c`` with the term at Poisson ratio ``nu``, k_s =
    k_n: lattice theory (:data:`VOLUMETRIC_LATTICES`) or the measured table (:func:`volumetric_tables`, its
    modulus moved with the packing's size table to ``resolution``); ``mapping`` names which. Lattice theory is for
    the infinite lattice: both moduli are divided by the cut lattice's measured E / k_n of the pair bonds at k_s =
    k_n (the micro-macro table's, free faces divided out, at ``resolution``) over its theory's (:data:`PAIR_THEORIES`;
    fcc 0.963 at 6 mm, 0.973 at 3 mm; hexagonal 2D 1.0002), so that the gel with the term keeps the softness of
    the lattice as cut (docs/poisson.md, "fcc 3D")."""
    if c.kind in VOLUMETRIC_LATTICES:
        mapping = VOLUMETRIC_LATTICES[c.kind][0]
        cut = c.modulus_at(1.0, 1.0, resolution) / float(PAIR_THEORIES[c.kind](1.0)[0])
        kn_over_e, kv_over_e = (float(x) / cut for x in mapping(nu, 1.0))
        return kn_over_e, kv_over_e, mapping.__name__
    table = volumetric_tables()[c.kind]
    size = 1.0 if resolution is None else \
        c.size_factors(resolution)["modulus"] / c.size_factors(table.resolution)["modulus"]
    return (*table.moduli(nu, size), f"measured table ({VOLUMETRIC_FILE.name}, {c.kind})")


# The micro-macro table, measured by workflows/micro_macro.py (its command and sample with each entry).
# alpha = k_s / k_n; modulus = E / k_n and poisson = nu at each alpha (unbreakable pull to clamp strain
# 0.04, virtual extensometer in the middle of the gauge), as measured on the sample of the entry (its free
# faces included: Coefficients.bulk_modulus_at divides them out); break_strain = sigma_n / k_n with the
# packing's fracture strain (clamp strain at the peak stress) and strength / k_n at alpha = 1; for other
# alpha, fracture_factor = the fracture strain at alpha / at alpha = 1, at break strain 0.25; size: the
# size effect (workflows/gel_convergence.py; its note says how it was measured).
#: The measured micro-macro table (workflows/micro_macro.py --write-data), one entry per "packing-<dim>d".
MICRO_MACRO_FILE = Path(__file__).resolve().parent / "data" / "micro_macro.json"


def _tuples(value):
    """JSON lists back to the tuples the coefficients hold (the table is read-only)."""
    if isinstance(value, list):
        return tuple(value)
    return {k: _tuples(v) for k, v in value.items()} if isinstance(value, dict) else value


@lru_cache(maxsize=None)
def micro_macro() -> dict[tuple[str, int], dict]:
    """The measured micro-macro table by (packing, dim); empty without its file (no gel by measured properties)."""
    data = json.loads(MICRO_MACRO_FILE.read_text()) if MICRO_MACRO_FILE.exists() else {}
    kinds = {f"{packing}-{dim}d": (packing, dim) for packing, dim in KINDS}
    unknown = sorted(set(data) - set(kinds))
    if unknown:
        raise ParameterError(f"{MICRO_MACRO_FILE}: unknown packing kind {unknown[0]!r} (allowed: {', '.join(kinds)})")
    return {kinds[key]: _tuples(entry) for key, entry in data.items()}


@dataclass(frozen=True)
class Coefficients:
    """The measured micro-macro coefficients of one packing kind (an entry of :func:`micro_macro`)."""

    kind: str
    alpha: tuple[float, ...]
    modulus: tuple[float, ...]
    poisson: tuple[float, ...]
    break_strain: tuple[float, ...]
    fracture_strain: tuple[float, ...]
    strength: tuple[float, ...]
    fracture_factor: tuple[float, ...]
    command: str = ""
    note: str = ""
    #: the sample the table was measured on: mean diameter, width, depth (3D) [mm], dimension
    resolution: float = 2.0
    width: float = 60.0
    depth: float | None = None
    dim: int = 2
    #: the size effect: the seed-mean modulus, fracture strain and strength at each mean diameter ``resolution``
    #: of the table's sample, as factors on the table's (a disordered packing; the fcc lattice below 3 mm; none
    #: for the hexagonal 2D lattice, the same at every resolution); ``spread``: the seeds' standard deviation of
    #: the fracture strain over its mean (a random packing only)
    size: dict | None = None

    def _size_at(self, name: str, resolution: float) -> float:
        """The size table's ``name`` at ``resolution``: linear in log d, constant beyond the measured ones."""
        return float(np.interp(math.log(resolution), np.log(self.size["resolution"]), self.size[name]))

    def size_factors(self, resolution: float | None) -> dict[str, float]:
        """Factors on the table's modulus, fracture strain and strength at mean diameter ``resolution`` [mm].

        1 for a packing without a size table and for ``resolution=None`` (the table as measured: one seed at
        its resolution).
        """
        names = ("modulus", "fracture_strain", "strength")
        if self.size is None or resolution is None:
            return dict.fromkeys(names, 1.0)
        return {name: self._size_at(name, resolution) for name in names}

    def seed_spread(self, resolution: float) -> float | None:
        """The seeds' relative standard deviation of the fracture strain at ``resolution`` (None: a lattice)."""
        return None if self.size is None or "spread" not in self.size else self._size_at("spread", resolution)

    @property
    def measured_edge(self) -> float:
        """:func:`edge_factor` of the sample the table was measured on."""
        return edge_factor(self.resolution, self.width, self.depth, self.dim)

    # -- elastic ---------------------------------------------------------
    def modulus_at(self, alpha: float, edge: float | None = None, resolution: float | None = None) -> float:
        """E / k_n at k_s / k_n = alpha (linear in log alpha between measured points).

        ``edge``: the :func:`edge_factor` of the sample it is for (default: the measured sample's, i.e. the
        table as measured); the bulk value is the measured one divided by the measured sample's factor.
        ``resolution``: :meth:`size_factors`.
        """
        measured = float(np.interp(math.log(alpha), np.log(self.alpha), self.modulus))
        measured *= self.size_factors(resolution)["modulus"]
        return measured if edge is None else measured / self.measured_edge * edge

    def bulk_modulus_at(self, alpha: float) -> float:
        """E / k_n of the bulk packing (no free faces)."""
        return self.modulus_at(alpha, 1.0)

    def poisson_at(self, alpha: float) -> float:
        return float(np.interp(math.log(alpha), np.log(self.alpha), self.poisson))

    @property
    def poisson_limits(self) -> tuple[float, float]:
        """Smallest and largest Poisson ratio of the measured alpha range."""
        return min(self.poisson), max(self.poisson)

    def alpha_for(self, nu: float) -> float:
        """k_s / k_n that gives the Poisson ratio ``nu``; :class:`ParameterError` outside the packing's range."""
        low, high = self.poisson_limits
        if not low - 1e-12 <= nu <= high + 1e-12:
            raise ParameterError(
                f"poisson_ratio = {nu:g}: a {self.kind} packing of bonds gives {low:.3g} <= nu <= {high:.3g} "
                f"(k_s / k_n from {max(self.alpha):g} down to {min(self.alpha):g}, measured); hydrogels near 0.5 "
                f"are beyond pair bonds with shear stiffness (at most about 1/3 in 2D, 1/4 in 3D): "
                f"docs/gels.md, 'What the model cannot reach'")
        order = np.argsort(self.poisson)          # nu falls as alpha grows
        log_alpha = np.interp(nu, np.asarray(self.poisson)[order], np.log(self.alpha)[order])
        return float(math.exp(log_alpha))

    # -- fracture --------------------------------------------------------
    def _factor(self, alpha: float) -> float:
        return float(np.interp(math.log(alpha), np.log(self.alpha), self.fracture_factor))

    def _fracture_curve(self, alpha: float, resolution: float | None) -> tuple[np.ndarray, np.ndarray]:
        """Bond break strains and the packing's fracture strains at them (through the origin)."""
        factor = self._factor(alpha) * self.size_factors(resolution)["fracture_strain"]
        return np.array((0.0,) + tuple(self.break_strain)), np.array((0.0,) + tuple(self.fracture_strain)) * factor

    def _strength_curve(self, alpha: float, resolution: float | None, edge: float | None):
        """Bond break strains and the packing's strength / k_n at them (``edge``: as modulus_at)."""
        factor = self._factor(alpha) * self.size_factors(resolution)["strength"]
        if edge is not None:
            factor *= edge / self.measured_edge
        return np.array((0.0,) + tuple(self.break_strain)), np.array((0.0,) + tuple(self.strength)) * factor

    def fracture_strain_at(self, break_strain: float, alpha: float = 1.0, resolution: float | None = None) -> float:
        """The packing's fracture strain for a bond break strain sigma_n / k_n (``resolution``: size_factors)."""
        return float(np.interp(break_strain, *self._fracture_curve(alpha, resolution)))

    def strength_at(self, break_strain: float, alpha: float = 1.0, edge: float | None = None,
                    resolution: float | None = None) -> float:
        """The packing's tensile strength / k_n for a bond break strain sigma_n / k_n."""
        return float(np.interp(break_strain, *self._strength_curve(alpha, resolution, edge)))

    def _at(self, resolution: float | None) -> str:
        return "" if resolution is None or self.size is None else f" at {resolution:g} mm"

    def break_strain_for_fracture_strain(self, strain: float, alpha: float, resolution: float | None = None) -> float:
        s, e = self._fracture_curve(alpha, resolution)
        if not strain <= e[-1] * (1 + 1e-12):
            raise ParameterError(
                f"fracture_strain = {strain:g}: beyond the measured table of the {self.kind} packing (largest "
                f"{e[-1]:.3g}{self._at(resolution)} at k_s / k_n = {alpha:.3g}, bond break strain {s[-1]:g}); "
                f"docs/gels.md")
        return float(np.interp(strain, e, s))

    def break_strain_for_strength(self, strength_over_kn: float, alpha: float, what: str,
                                  edge: float | None = None, resolution: float | None = None) -> float:
        s, g = self._strength_curve(alpha, resolution, edge)
        if not strength_over_kn <= g[-1] * (1 + 1e-12):
            raise ParameterError(
                f"{what}: tensile strength / bond modulus {strength_over_kn:.3g} is beyond the measured table of the "
                f"{self.kind} packing (largest {g[-1]:.3g}{self._at(resolution)}, fracture strain "
                f"{self.fracture_strain_at(s[-1], alpha, resolution):.3g}); docs/gels.md")
        return float(np.interp(strength_over_kn, g, s))


def coefficients(packing: str, dim: int) -> Coefficients:
    """The measured coefficients of a packing kind; :class:`ParameterError` if it has none."""
    key, table = (packing, int(dim)), micro_macro()
    if key not in table:
        measured = ", ".join(KINDS[k] for k in table) or "none"
        raise ParameterError(f"a gel by measured properties needs the micro-macro coefficients of its packing; "
                             f"{KINDS.get(key, key)} has none (measured: {measured}; workflows/micro_macro.py)")
    return Coefficients(kind=KINDS[key], dim=int(dim), **table[key])


def edge_factor(resolution: float, width: float, depth: float | None = None, dim: int = 2) -> float:
    """The load-bearing share of a sample's nominal cross-section: (1 - d/W) in 2D, (1 - d/W)(1 - d/D) in 3D.

    The particles at a free face lack neighbours outside it, so a layer of about half a particle on each
    face carries (almost) nothing: the sample's modulus and strength over its nominal section are the
    bulk ones times this factor. Measured: the 2D hexagonal lattice at 2 mm (W = 60 mm) gives E / k_n =
    1.6744, times 1 / (1 - 2/60) = 1.7321, lattice theory 1.7321; its tensile modulus and strength from
    4 mm to 1 mm follow (1 - d/W) within 1 %, and the fcc block's from 6 to 4 mm (1 - d/W)^2
    (docs/gels.md, "Free faces").
    """
    factor = 1.0 - resolution / width
    if dim == 3:
        factor *= 1.0 - resolution / (depth or width)
    return factor


def docs_table() -> str:
    """The micro-macro table of docs/gels.md, generated from :func:`micro_macro` (tests check the docs hold it)."""
    rows = ["| packing (measured at) | k_s/k_n | E/k_n measured | E/k_n bulk (/ free-face factor) | nu | "
            "fracture strain / fracture strain at k_s = k_n |", "|---|---|---|---|---|---|"]
    for key, entry in micro_macro().items():
        c = coefficients(*key)
        for a, e, nu, f in zip(entry["alpha"], entry["modulus"], entry["poisson"], entry["fracture_factor"]):
            rows.append(f"| {KINDS[key]} ({c.resolution:g} mm, x{c.measured_edge:.4g}) | {a:g} | {e:.4g} | "
                        f"{e / c.measured_edge:.4g} | {nu:.3f} | {f:.3f} |")
    rows += ["", "| packing | bond break strain sigma_n/k_n | fracture strain | tensile strength / k_n |",
             "|---|---|---|---|"]
    for key, entry in micro_macro().items():
        for s, e, g in zip(entry["break_strain"], entry["fracture_strain"], entry["strength"]):
            rows.append(f"| {KINDS[key]} | {s:g} | {e:.4g} | {g:.4g} |")
    rows += ["", "| packing (seeds) | mean diameter [mm] | particles across | modulus factor | fracture strain "
             "factor | strength factor | seed spread of the fracture strain |", "|---|---|---|---|---|---|---|"]
    for key, entry in micro_macro().items():
        size = entry.get("size")
        if size is None:
            continue
        spreads = size.get("spread", (None,) * len(size["resolution"]))      # a lattice has no seeds
        for d, m, e, g, sd in zip(*(size[k] for k in ("resolution", "modulus", "fracture_strain", "strength")),
                                  spreads):
            rows.append(f"| {KINDS[key]} ({size['seeds']}) | {d:g} | {entry['width'] / d:.3g} | {m:.4g} | {e:.4g} | "
                        f"{g:.4g} | {'-' if sd is None else f'{100 * sd:.0f} %'} |")
    return "\n".join(rows)


# -- toughness: cohesive bonds ---------------------------------------------------
@dataclass(frozen=True)
class Toughness:
    """The measured toughness map of one packing kind (an entry of lmpgel/data/toughness.json).

    ``rows``: pure-shear runs, each (resolution d [mm], ductility m, Gamma / G_b), where the ductility
    m = G_b / psi_peak is the bond's cohesive energy over what a bond of the mean diameter holds per unit of
    its cross-section at its strength, psi_peak = sigma_n^2 d / (2 k_n) (m <= 1: the bond breaks brittle,
    a softening would need a snap-back).
    """

    kind: str
    rows: tuple[tuple[float, float, float], ...]
    command: str = ""

    def _curve(self, resolution: float) -> tuple[np.ndarray, np.ndarray]:
        rows = sorted((m, r) for d, m, r in self.rows if d == resolution)
        return np.log([m for m, _ in rows]), np.array([r for _, r in rows])

    @property
    def resolutions(self) -> list[float]:
        return sorted({d for d, _, _ in self.rows})

    def ratio(self, ductility: float, resolution: float) -> float:
        """Gamma / G_b: linear in log m at each measured resolution, then in log d; constant beyond both."""
        ds = self.resolutions
        at = [float(np.interp(math.log(max(ductility, 1.0)), *self._curve(d))) for d in ds]
        return float(np.interp(math.log(resolution), np.log(ds), at))

    @property
    def largest_ductility(self) -> float:
        return max(m for _, m, _ in self.rows)

    def check(self, resolution: float) -> None:
        """Refuse a mean diameter outside the measured resolutions: the ratio moves with d (docs/gels.md)."""
        low, high = self.resolutions[0], self.resolutions[-1]
        if not low <= resolution <= high:
            raise ParameterError(f"fracture_energy: the {self.kind} packing's toughness map covers d = {low:g} to "
                                 f"{high:g} mm (measured: workflows/toughness_map.py); resolution = {resolution:g} mm "
                                 f"is outside it")


@lru_cache(maxsize=None)
def _toughness_data() -> dict:
    return json.loads(TOUGHNESS_FILE.read_text()) if TOUGHNESS_FILE.exists() else {}


def toughness(packing: str, dim: int) -> Toughness:
    """The measured toughness map of a packing kind; :class:`ParameterError` if it has none."""
    key = f"{packing}-{int(dim)}d"
    data = _toughness_data()
    if key not in data:
        measured = ", ".join(data) or "none"
        raise ParameterError(f"fracture_energy: the {KINDS.get((packing, int(dim)), key)} packing has no measured "
                             f"toughness map (measured: {measured}; workflows/toughness_map.py)")
    entry = data[key]
    return Toughness(KINDS[(packing, int(dim))], tuple(tuple(r) for r in entry["rows"]), entry.get("command", ""))
