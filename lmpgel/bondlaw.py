"""The bond law of a scene: its material resolved, for the sample's packing and particle size, into the bonds
``bond_style gel`` gets (per bond, or bond moduli each bond scales by its radii; docs/gels.md).

A gel by measured properties (:data:`lmpgel.materials.MEASURED`) is mapped to bond moduli through the
packing's micro-macro coefficients (:mod:`lmpgel.gels`); a per-bond material is used as it is.

Example
-------
>>> from lmpgel.gels import coefficients
>>> from lmpgel.materials import material
>>> gel = material({"youngs_modulus": 40.0, "fracture_strain": 0.5})     # kPa, -
>>> law = bond_law(gel, "hexagonal", 2, resolution=2.0)
>>> law.style
'gel criterion total scale radii'
>>> c = coefficients("hexagonal", 2)
>>> round(law.bonds.kn * c.modulus_at(1.0), 9), round(c.fracture_strain_at(law.bonds.n_bond / law.bonds.kn), 9)
(40.0, 0.5)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Mapping

import numpy as np

from .gels import (KINDS, VOLUMETRIC_LATTICES, coefficients, edge_factor, toughness, volumetric_fracture, volumetric_limits,
                   volumetric_moduli)
from .materials import MEASURED_KEYS, Material, is_measured
from .parameters import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .samples import Sample


@dataclass
class BondLaw:
    """The bonds of a scene: ``bond_style gel`` options, ``bond_coeff`` and a per-pair representative.

    Attributes
    ----------
    scale
        ``"none"`` (per-bond coefficients) or ``"radii"`` (bond moduli, each bond scaled by its radii).
    bonds
        The material whose ``kn``, ``ks``, ``n_bond``, ``s_bond`` go to ``bond_coeff``: per bond
        [mN/mm, mN] or, scaled, moduli and strengths of the bond material [kPa].
    pair
        A per-bond material standing for a bond of the mean diameter (contacts, walls, the contact
        part of the time step): K = k A / L and strength sigma A at ``resolution``.
    """

    scale: str
    bonds: Material
    pair: Material
    dim: int
    thickness: float = 1.0
    resolution: float = 1.0
    origin: dict = field(default_factory=dict)
    coefficients: dict = field(default_factory=dict)

    @property
    def style(self) -> str:
        """``bond_style`` arguments."""
        return f"gel criterion {self.bonds.criterion}" + (" scale radii" if self.scale == "radii" else "")

    def coeff(self, bond_type: int = 1) -> str:
        """``bond_coeff`` arguments (2D scaled: moduli, strengths, G_b and K_v times the thickness: the plugin's 2D
        cross-section and particle volume are per unit thickness); ``volumetric K_v`` only where the term is used."""
        if self.scale == "none":
            return self.bonds.bond_coeff(bond_type)
        values = self.bonds.as_dict()
        for key in ("kn", "ks", "n_bond", "s_bond", "g_bond", "k_v"):
            values[key] = values[key] * self._factor
        values["bond_scale"] = "none"
        return Material({k: v for k, v in values.items() if k not in MEASURED_KEYS}).bond_coeff(bond_type)

    @property
    def _factor(self) -> float:
        """What a scaled coefficient is multiplied by in ``bond_coeff``: the thickness in 2D, 1 in 3D."""
        return self.thickness if self.dim == 2 else 1.0

    @property
    def volumetric(self) -> bool:
        """Whether the bonds carry the volumetric term (``bond_coeff ... volumetric K_v``, docs/poisson.md)."""
        return self.bonds["k_v"] > 0

    @property
    def volumetric_coeff(self) -> float | None:
        """K_v as ``bond_coeff`` has it (scaled 2D: times the thickness), for the time step; ``None`` without it."""
        if not self.volumetric:
            return None
        return self.bonds["k_v"] * (self._factor if self.scale == "radii" else 1.0)

    @property
    def cohesive(self) -> bool:
        """Whether the bonds are cohesive (``bond_coeff ... cohesive G_b``): the series then has
        ``dissipated_cohesive``."""
        return self.bonds.cohesive

    def per_bond(self, sample: "Sample") -> dict[str, np.ndarray]:
        """Each bond's K_n, K_s [mN/mm], n_bond, s_bond [mN] as the plugin computes them."""
        b = self.bonds
        if self.scale == "none":
            ones = np.ones(sample.n_bonds)
            return {"kn": b.kn * ones, "ks": b.ks * ones, "n_bond": b.n_bond * ones, "s_bond": b.s_bond * ones}
        area, length = bond_geometry(sample.radii[sample.bonds[:, 0]], sample.radii[sample.bonds[:, 1]],
                                     self.dim, self.thickness)
        return {"kn": b.kn * area / length, "ks": b.ks * area / length,
                "n_bond": b.n_bond * area, "s_bond": b.s_bond * area}

    def longest_break_elongation(self, sample: "Sample") -> float:
        """The largest normal elongation at which a bond of the sample breaks [mm]."""
        if self.scale == "none":
            return self.bonds.break_elongation
        return self.bonds.n_bond / self.bonds.kn * float(2 * sample.radii.max())

    def describe(self) -> dict:
        return {"scale": self.scale, "style": self.style, "bond_coeff": self.coeff(1),
                "representative_pair": {k: self.pair[k] for k in ("kn", "ks", "n_bond", "s_bond")},
                "origin": self.origin, "coefficients": self.coefficients}


def bond_geometry(ri, rj, dim: int, thickness: float = 1.0):
    """Cross-section A and length L of bonds between radii ``ri``, ``rj`` (the plugin's ``scale radii``)."""
    r = np.minimum(ri, rj)
    area = 2 * r * thickness if dim == 2 else np.pi * r * r
    return area, ri + rj


def bond_law(mat: Material, packing: str, dim: int, resolution: float, thickness: float = 1.0,
             width: float | None = None, depth: float | None = None) -> BondLaw:
    """The bond law of ``mat`` in a sample of ``packing`` (``hexagonal``/``random``), ``dim`` and mean diameter.

    A per-bond material is used as it is. A scaled one (``bond_scale = "radii"``) and a gel by measured
    properties are resolved to bond moduli, with a representative per-pair material for a bond of the
    mean diameter ``resolution`` [mm]: K = k A / L, strength sigma A (2D: K = k t whatever the diameter).
    ``width``, ``depth`` [mm]: the sample's lateral sizes, for the free-face factor (:func:`edge_factor`;
    default: the table's own sample, i.e. no correction).
    """
    values = mat.as_dict()
    origin: dict = {}
    used: dict = {}
    if is_measured(values):
        moduli, origin, used = _moduli(values, packing, dim, resolution, width, depth)
        values.update(moduli)
        scale = "radii"
    else:
        scale = values["bond_scale"]
    for key in MEASURED_KEYS:
        values[key] = None
    if scale == "none":
        bonds = Material(values, name=mat.name)
        return BondLaw("none", bonds, bonds, dim, thickness, resolution)
    values["bond_scale"] = "radii"
    bonds = Material(values, name=mat.name)
    r = resolution / 2
    area, length = bond_geometry(np.array([r]), np.array([r]), dim, thickness)
    ratio, area = float(area[0] / length[0]), float(area[0])
    pair = Material({**values, "bond_scale": "none", "kn": values["kn"] * ratio, "ks": values["ks"] * ratio,
                     "n_bond": values["n_bond"] * area, "s_bond": values["s_bond"] * area}, name=mat.name)
    return BondLaw("radii", bonds, pair, dim, thickness, resolution, origin, used)


def _moduli(values: Mapping, packing: str, dim: int, resolution: float, width: float | None,
            depth: float | None) -> tuple[dict, dict, dict]:
    """Bond moduli [kPa] of a gel given by measured properties (see the module doc)."""
    c = coefficients(packing, dim)
    edge = None if width is None else edge_factor(resolution, width, depth, dim)
    nu = values.get("poisson_ratio")
    bulk = nu is not None and nu > c.poisson_limits[1] + 1e-12 and c.kind in volumetric_limits()
    alpha = 1.0 if nu is None or bulk else _alpha_for(c, nu)
    fracture = None
    if bulk:        # the term's fracture: the table's at k_s = k_n times the measured factors at nu
        c, fracture = volumetric_fracture(c, nu)
    if not min(c.alpha) <= alpha <= max(c.alpha):
        raise ParameterError(f"k_s / k_n = {alpha:g} is outside the measured table of the {c.kind} packing")
    E = values["youngs_modulus"]
    modulus = c.modulus_at(alpha, edge, resolution)
    kn = E / modulus
    if values.get("fracture_strain") is not None:
        s = c.break_strain_for_fracture_strain(values["fracture_strain"], alpha, resolution)
        strength = kn * c.strength_at(s, alpha, edge, resolution)
    else:
        strength = values["tensile_strength"]
        s = c.break_strain_for_strength(strength / kn, alpha,
                                        f"tensile_strength = {strength:g} kPa with youngs_modulus = {E:g} kPa", edge,
                                        resolution)
    k_v = 0.0
    if bulk:
        if values.get("fracture_energy") is not None:
            raise ParameterError(f"fracture_energy with poisson_ratio = {nu:g}: the toughness map is not measured "
                                 f"with the volumetric term (docs/poisson.md); give one of the two")
        kn, k_v, modulus, mapping = volumetric_bonds(c, nu, E, edge, resolution)
    sigma_n = s * kn
    # shear: not measured (no shear scene). Assumed: the packing's shear strength is to the bond's as its
    # tensile strength to the bond's tensile strength.
    shear = values.get("shear_strength")
    sigma_s = sigma_n if shear is None else sigma_n * shear / strength
    moduli = {"kn": kn, "ks": alpha * kn, "n_bond": sigma_n, "s_bond": sigma_s, "k_v": k_v}
    if values.get("viscous_time") is not None:
        moduli["eta_n"] = moduli["eta_s"] = values["viscous_time"]
    tough = None
    if values.get("fracture_energy") is not None:
        tough = cohesive(values["fracture_energy"], values.get("keep") or "toughness", packing, dim, resolution,
                         kn, sigma_n, E, strength)
        moduli.update(g_bond=tough["g_bond"], n_bond=sigma_n * tough["strength_factor"],
                      s_bond=sigma_s * tough["strength_factor"])
    origin = {"given": {k: values.get(k) for k in MEASURED_KEYS}, "packing": c.kind, "ks_over_kn": alpha,
              "modulus_over_kn": modulus, "edge_factor": c.measured_edge if edge is None else edge,
              "bond_break_strain": s, "expected_poisson_ratio": nu if bulk else c.poisson_at(alpha),
              "expected_fracture_strain": c.fracture_strain_at(s, alpha, resolution),
              "expected_tensile_strength": strength, "size_factors": c.size_factors(resolution),
              "seed_spread": c.seed_spread(resolution)}
    if bulk:
        origin["volumetric"] = {"k_v": k_v, "k_v_over_youngs_modulus": k_v / E,
                                "mapping": mapping, "fracture": fracture}
    if tough is not None:
        origin["toughness"] = tough
    return moduli, origin, {"modulus": modulus, "command": c.command}


def _alpha_for(c, nu: float) -> float:
    """k_s / k_n for ``nu`` within the pair bonds' range; beyond it a packing without the volumetric mapping is
    refused with its range and the lattices that have it."""
    try:
        return c.alpha_for(nu)
    except ParameterError as error:
        if nu <= c.poisson_limits[1]:
            raise
        mapped = " and ".join(f"{kind} (up to {upper:g})" for kind, (upper, _) in volumetric_limits().items())
        raise ParameterError(f"{error}; the volumetric term that reaches higher is mapped for the {mapped} packings "
                             f"only (docs/poisson.md)") from None


def volumetric_bonds(c, nu: float, E: float, edge: float | None, resolution: float) -> tuple[float, float, float, str]:
    """(k_n, K_v [kPa], E / k_n, the mapping's name) of a gel whose Poisson ratio ``nu`` is beyond the pair bonds
    (k_s = k_n).

    The bulk packing's map (:func:`lmpgel.gels.volumetric_moduli`: lattice theory with the term for the hexagonal
    2D lattice in plane stress and fcc 3D, the measured table for the random packings), both moduli divided by the
    free-face factor like the table's (``edge``: default the table's sample's).
    """
    limits = volumetric_limits()
    upper, why = limits[c.kind]
    if nu > upper + 1e-12:
        what = "lattice" if c.kind in VOLUMETRIC_LATTICES else "packing"
        other = [f"; packing = '{packing}' ({kind}) is mapped up to {limits[kind][0]:g}"
                 for (packing, dim), kind in KINDS.items()
                 if dim == c.dim and kind != c.kind and kind in limits and limits[kind][0] >= nu]
        raise ParameterError(f"poisson_ratio = {nu:g}: the {c.kind} {what} with the volumetric term is mapped and "
                             f"measured up to nu = {upper:g} ({why}){''.join(other)}")
    kn_over_e, kv_over_e, mapping = volumetric_moduli(c, nu, resolution)
    edge = c.measured_edge if edge is None else edge
    return E * kn_over_e / edge, E * kv_over_e / edge, edge / kn_over_e, mapping


def psi_peak(sigma_n: float, kn: float, resolution: float) -> float:
    """What a bond of mean diameter ``resolution`` [mm] holds per unit of its cross-section at its strength,
    sigma_n^2 d / (2 k_n) [kPa mm = J/m^2]: the unit of a cohesive bond's ductility m = G_b / psi_peak (m <= 1
    would need a snap-back)."""
    return sigma_n ** 2 * resolution / (2 * kn)


def cohesive(gamma: float, keep: str, packing: str, dim: int, resolution: float, kn: float, sigma_n: float,
             modulus: float, strength: float) -> dict:
    """The cohesive bonds of a gel of fracture energy ``gamma`` [J/m^2] at mean diameter ``resolution`` [mm].

    The measured map (:func:`lmpgel.gels.toughness`) gives the packing's Gamma = ratio(m, d) m psi_peak for
    bonds of ductility m = G_b / psi_peak, psi_peak = sigma_n^2 d / (2 k_n) [kPa mm = J/m^2]; m is found by
    bisection (Gamma grows with m). Below m = 1 a bond would need a snap-back: where even m = 1 gives more
    than ``gamma`` (d beyond d_max, about 2 l_ch, l_ch = E Gamma / S^2), ``keep`` decides: ``"toughness"``
    lowers sigma_n (and sigma_s) until m = 1 gives ``gamma`` (the crack band: Gamma right, an unnotched
    sample's strength too low), ``"strength"`` keeps them and Gamma is the larger m = 1 value. Returns
    ``g_bond``, ``strength_factor`` (on sigma_n, sigma_s), the ductility, the ratio, the expected Gamma,
    l_ch, d_max and ``note``, the consequence in one sentence (results.json's ``toughness_note``).
    """
    table = toughness(packing, dim)
    table.check(resolution)
    psi = psi_peak(sigma_n, kn, resolution)
    reached = lambda m: table.ratio(m, resolution) * m * psi  # noqa: E731
    l_ch = modulus * gamma / strength ** 2
    d_max = _coarsest(lambda d: table.ratio(1.0, d) * psi_peak(sigma_n, kn, d), gamma)
    factor, m = 1.0, 1.0
    if gamma >= reached(1.0):
        low, high = 1.0, 2.0
        while reached(high) < gamma:
            low, high = high, 2 * high
        for _ in range(60):
            m = 0.5 * (low + high)
            low, high = (m, high) if reached(m) < gamma else (low, m)
        note = (f"fracture energy {gamma:.4g} J/m^2 reached with cohesive bonds (ductility G_b / psi_peak "
                f"{m:.3g}; d = {resolution:g} mm <= d_max = {d_max:.3g} mm, l_ch = {l_ch:.3g} mm)")
    elif keep == "toughness":
        factor = (gamma / reached(1.0)) ** 0.5
        note = (f"d = {resolution:g} mm is coarser than d_max = {d_max:.3g} mm (l_ch = E Gamma / S^2 = {l_ch:.3g} "
                f"mm): the bond strength is lowered by {100 * (1 - factor):.0f} % to keep the fracture energy "
                f"{gamma:.4g} J/m^2 (crack band; an unnotched sample's strength is {strength * factor:.3g} kPa, not "
                f"{strength:.3g})")
    else:
        note = (f"d = {resolution:g} mm is coarser than d_max = {d_max:.3g} mm (l_ch = E Gamma / S^2 = {l_ch:.3g} "
                f"mm): the strength is kept and the fracture energy {gamma:.4g} J/m^2 is not reachable at this "
                f"resolution (the bonds break brittle: about {reached(1.0):.3g} J/m^2; refine to d <= {d_max:.3g} mm)")
    expected = reached(m) * factor ** 2
    if m > table.largest_ductility:
        note += f"; beyond the measured ductility {table.largest_ductility:g} the ratio is held"
    return {"g_bond": m * psi * factor ** 2, "strength_factor": factor, "ductility": m,
            "ratio": table.ratio(m, resolution), "expected_fracture_energy": expected, "l_ch": l_ch,
            "d_max": d_max, "keep": keep, "note": note}


def _coarsest(brittle, gamma: float) -> float:
    """The mean diameter d_max [mm] at which the brittle limit ``brittle(d)`` (growing with d) equals ``gamma``."""
    low, high = 1e-3, 1e4
    for _ in range(80):
        mid = (low * high) ** 0.5
        low, high = (mid, high) if brittle(mid) < gamma else (low, mid)
    return low
