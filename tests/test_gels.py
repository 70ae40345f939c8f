"""Gels by what is measured (lmpgel/gels.py): measured properties -> bond moduli, refusals, the scene's bonds.

No runs here (instant); the runs are in tests/scenes/test_measured_gels.py.
"""

from __future__ import annotations

import json
import math
import re
import runpy
from pathlib import Path

import numpy as np
import pytest

import pandas as pd

from lmpgel import bondlaw, gels
from lmpgel.materials import material, with_overrides
from lmpgel.parameters import ParameterError
from lmpgel.scenes import scene
from lmpgel.timestep import stability

GEL = {"youngs_modulus": 40.0, "fracture_strain": 0.5}


def test_a_measured_file_round_trips_into_bond_moduli(tmp_path):
    """E / k_n and the fracture strain of the table come back from the moduli the file maps to."""
    (tmp_path / "gel.toml").write_text("youngs_modulus = 40     # kPa\nfracture_strain = 0.5\n")
    gel = material(tmp_path / "gel.toml")
    assert gel.is_measured and gel.name == "gel"
    for packing, dim in gels.micro_macro():
        d = 4.0 if dim == 2 else 8.0
        s = scene("tensile", gel, packing=packing, dim=dim, resolution=d)
        law, c = s.bonds, gels.coefficients(packing, dim)
        assert law.scale == "radii" and law.style.endswith("scale radii")
        kn = law.bonds.kn
        edge = (1 - d / 60.0) ** (dim - 1)                                   # free faces of the 60 mm sample
        assert law.origin["edge_factor"] == pytest.approx(edge, rel=1e-12)
        size = c.size_factors(d)["modulus"]                                 # 1 for the lattices
        assert kn * c.bulk_modulus_at(1.0) * edge * size == pytest.approx(40.0, rel=1e-12)
        assert law.bonds.ks == pytest.approx(kn, rel=1e-12)                 # no poisson_ratio: k_s = k_n
        strain = law.bonds.n_bond / kn
        assert c.fracture_strain_at(strain, resolution=d) == pytest.approx(0.5, rel=1e-9)
        assert law.bonds.s_bond == law.bonds.n_bond                          # as the presets: s_bond = n_bond
        # bond_coeff: moduli and strengths; in 2D times the thickness (the plugin's A is per unit thickness)
        factor = s.params.thickness if dim == 2 else 1.0
        coeff = [float(x) for x in law.coeff(1).split()]
        assert coeff[1:5] == pytest.approx([kn * factor, kn * factor, strain * kn * factor, strain * kn * factor])
        script = s.render()
        assert re.search(r"^bond_style\s+gel criterion total scale radii$", script, re.M)
        assert f"bond_coeff      {law.coeff(1)}" in script


def test_si_units_and_json_give_the_same_gel(tmp_path):
    (tmp_path / "gel.json").write_text('{"units": "SI", "youngs_modulus": 40e3, "tensile_strength": 15e3}')
    si = material(tmp_path / "gel.json")
    model = material({"youngs_modulus": 40.0, "tensile_strength": 15.0})
    assert si["youngs_modulus"] == pytest.approx(40.0) and si["tensile_strength"] == pytest.approx(15.0)
    a = scene("tensile", si, resolution=4.0).bonds.bonds
    b = scene("tensile", model, resolution=4.0).bonds.bonds
    assert (a.kn, a.n_bond) == pytest.approx((b.kn, b.n_bond), rel=1e-12)
    c = gels.coefficients("hexagonal", 2)
    edge = gels.edge_factor(4.0, 60.0)
    assert b.kn * c.strength_at(b.n_bond / b.kn, edge=edge) == pytest.approx(15.0, rel=1e-9)


def test_per_bond_stiffness_is_the_same_at_every_resolution_in_2d_and_grows_with_size_in_3d():
    """Representative pair (contacts, walls): K = k A / L at the mean diameter d: k t in 2D, k pi d / 4 in 3D."""
    gel = material(GEL)
    for d in (4.0, 2.0):
        law = scene("tensile", gel, resolution=d).bonds
        assert law.pair.kn == pytest.approx(law.bonds.kn)                  # t = 1 mm
    pair3 = scene("tensile", gel, dim=3, resolution=8.0).bonds
    assert pair3.pair.kn == pytest.approx(pair3.bonds.kn * math.pi * 8.0 / 4)
    assert pair3.pair.n_bond == pytest.approx(pair3.bonds.n_bond * math.pi * 16.0)


@pytest.mark.parametrize("data, words", [
    ({**GEL, "kn": 5000.0}, "youngs_modulus and kn both given"),
    ({**GEL, "ks": 5000.0}, "youngs_modulus and ks both given"),
    ({**GEL, "n_bond": 5.0}, "fracture_strain and n_bond both given"),
    ({"youngs_modulus": 40.0, "tensile_strength": 20.0, "n_bond": 5.0}, "tensile_strength and n_bond both given"),
    ({**GEL, "poisson_ratio": 0.1, "ks": 1.0}, "both given"),
    ({**GEL, "shear_strength": 10.0, "s_bond": 5.0}, "shear_strength and s_bond both given"),
    ({**GEL, "viscous_time": 0.1, "eta_n": 0.1}, "viscous_time and eta_n both given"),
    ({**GEL, "bond_scale": "radii"}, "youngs_modulus and bond_scale both given"),
    ({**GEL, "tensile_strength": 20.0}, "one of fracture_strain, tensile_strength"),
    ({"fracture_strain": 0.5}, "needs youngs_modulus"),
    ({"youngs_modulus": 40.0}, "one of fracture_strain, tensile_strength"),
])
def test_mixing_a_property_with_the_coefficient_it_determines_is_refused(data, words):
    with pytest.raises(ParameterError, match=words):
        material(data)


def test_a_file_names_itself_in_the_refusal_and_overrides_are_checked_too(tmp_path):
    (tmp_path / "mixed.toml").write_text("youngs_modulus = 40\nfracture_strain = 0.5\nkn = 100\n")
    with pytest.raises(ParameterError, match=r"mixed.toml.*youngs_modulus and kn both given"):
        material(tmp_path / "mixed.toml")
    with pytest.raises(ParameterError, match="youngs_modulus and kn both given"):
        with_overrides(material(GEL), {"kn": 100.0})              # --set kn=100 on a measured gel
    stiffer = with_overrides(material(GEL), {"youngs_modulus": 80.0})
    assert stiffer["youngs_modulus"] == 80.0 and stiffer.name == "custom+youngs_modulus=80"


@pytest.mark.parametrize("kind", list(gels.micro_macro()))
def test_a_poisson_ratio_beyond_the_packing_is_refused_with_its_limit(kind):
    c = gels.coefficients(*kind)
    low, high = c.poisson_limits
    asked = -0.1          # above its range every packing gets the volumetric term: test_poisson(_random).py
    with pytest.raises(ParameterError, match=rf"poisson_ratio = {asked:g}: a {c.kind} packing of bonds gives "
                                             rf"{low:.3g} <= nu <= {high:.3g}"):
        scene("tensile", material({**GEL, "poisson_ratio": asked}), packing=kind[0], dim=kind[1],
              resolution=4.0 if kind[1] == 2 else 8.0)
    # inside the range: k_s / k_n comes from the measured nu(alpha), and gives that nu back
    nu = 0.5 * (low + high)
    alpha = c.alpha_for(nu)
    assert c.poisson_at(alpha) == pytest.approx(nu, abs=1e-9)
    d = 4.0 if kind[1] == 2 else 8.0
    law = scene("tensile", material({**GEL, "poisson_ratio": nu}), packing=kind[0], dim=kind[1], resolution=d).bonds
    assert law.bonds.ks / law.bonds.kn == pytest.approx(alpha, rel=1e-9)
    assert law.bonds.kn * c.modulus_at(alpha, law.origin["edge_factor"], d) == pytest.approx(40.0, rel=1e-9)


def test_targets_beyond_the_table_are_refused_with_the_limit():
    c = gels.coefficients("hexagonal", 2)
    with pytest.raises(ParameterError, match=rf"fracture_strain = 5: beyond the measured table .*largest "
                                             rf"{c.fracture_strain[-1]:.3g}"):
        scene("tensile", material({"youngs_modulus": 40.0, "fracture_strain": 5.0}), resolution=4.0)
    with pytest.raises(ParameterError, match=r"tensile_strength = 400 kPa with youngs_modulus = 40 kPa"):
        scene("tensile", material({"youngs_modulus": 40.0, "tensile_strength": 400.0}), resolution=4.0)


def test_the_hexagonal_table_follows_lattice_theory():
    """The 2D hexagonal lattice's measured E / k_n and nu against lattice theory (tests/engine/test_lattice.py).

    The sample at 2 mm is 30 discs wide and the discs at its free edges lack neighbours: as measured it is
    1.9-3.3 % below theory; over the load-bearing width (1 - d/W, lmpgel.gels.edge_factor) it is the bulk,
    0.0-1.5 % above theory (the most at k_s / k_n = 0.1, where the edge discs' rotation matters most).
    Tolerances: 2 % on the bulk modulus, 0.03 on nu (measured 0.006-0.016 below theory).
    """
    c = gels.coefficients("hexagonal", 2)
    theory_e, theory_nu = gels.hexagonal_theory(np.array(c.alpha))
    bulk = np.array([c.bulk_modulus_at(a) for a in c.alpha])
    assert bulk == pytest.approx(theory_e, rel=0.02)
    assert bulk[-1] == pytest.approx(theory_e[-1], rel=1e-3)      # k_s = k_n: 1.7321 against 1.7321
    assert np.asarray(c.poisson) == pytest.approx(theory_nu, abs=0.03)
    assert (np.asarray(c.modulus) < theory_e).all()               # as measured the free edges soften


def test_the_time_step_uses_each_bonds_own_stiffness():
    """Hexagonal (one diameter): every bond is the representative pair, so the bound is the per-bond gel's.
    Random (radius ratio 2): each bond's K = k 2 min(r) t / (r_i + r_j) <= k t, so the bound is lower."""
    gel = material(GEL)
    hexagonal = scene("tensile", gel, resolution=4.0)
    per_bond = stability(hexagonal.sample, hexagonal.bonds.pair, walls=False)
    assert hexagonal.stability.lambda_k == pytest.approx(per_bond.lambda_k, rel=1e-9)
    assert hexagonal.stability.lambda_c == pytest.approx(per_bond.lambda_c, rel=1e-9)
    random = scene("tensile", gel, packing="random", resolution=4.0)
    own = random.bonds.per_bond(random.sample)["kn"]
    assert own.max() <= random.bonds.pair.kn * (1 + 1e-12) and own.min() < 0.9 * random.bonds.pair.kn
    assert random.stability.lambda_k < stability(random.sample, random.bonds.pair, walls=False).lambda_k


def test_per_bond_presets_are_unchanged():
    s = scene("tensile", "high", resolution=4.0)
    assert s.bonds.scale == "none" and s.bonds.pair is s.bonds.bonds
    assert "scale radii" not in s.render() and "bond_coeff      1 9000.0 9000.0 9000.0 9000.0" in s.render()


@pytest.mark.parametrize("dim", [2, 3])
def test_a_random_packing_is_the_seed_mean_gel_at_every_tabulated_resolution(dim):
    """A random packing's fracture strain falls as it is refined (2D: seed means 0.586 at 4 mm, 0.376 at 1 mm for
    bonds that give 0.5 on the table's seed at 2 mm) and its modulus moves by a few % (3D: -15 % from 6 to 3 mm):
    its size table scales the bond modulus and raises the bond break strain to match, so the asked modulus and
    fracture strain are the expected ones at every resolution, and the seeds' spread travels with them. The
    hexagonal 2D lattice has no size table, and the fcc one is the table's from 6 mm up: their properties are
    the table's there, with no seed spread (docs/gels.md)."""
    gel = material(GEL)
    c = gels.coefficients("random", dim)
    breaks = []
    for d, modulus, fracture in zip(*(c.size[k] for k in ("resolution", "modulus", "fracture_strain"))):
        law = bondlaw.bond_law(gel, "random", dim, resolution=d, width=60.0, depth=60.0 if dim == 3 else None)
        origin = law.origin
        assert origin["expected_fracture_strain"] == pytest.approx(0.5, rel=1e-9)
        assert origin["size_factors"]["fracture_strain"] == pytest.approx(fracture, rel=1e-12)
        assert c.fracture_strain_at(origin["bond_break_strain"]) == pytest.approx(0.5 / fracture, rel=1e-9)
        assert law.bonds.kn * c.modulus_at(1.0, origin["edge_factor"]) * modulus == pytest.approx(40.0, rel=1e-9)
        assert 0 < origin["seed_spread"] < 0.3
        breaks.append(origin["bond_break_strain"])
    assert breaks == sorted(breaks, reverse=True)                 # finer packing (first): stronger bonds
    # beyond the measured diameters the nearest factor holds
    lo, hi = min(c.size["resolution"]), max(c.size["resolution"])
    assert c.size_factors(lo / 2) == c.size_factors(lo) and c.size_factors(2 * hi) == c.size_factors(hi)
    lattice = bondlaw.bond_law(gel, "hexagonal", dim, resolution=4.0 * dim - 2, width=60.0).origin
    assert set(lattice["size_factors"].values()) == {1.0} and lattice["seed_spread"] is None
    # the reachable fracture strain shrinks with the factor, and the refusal says where
    largest = c.fracture_strain[-1] * c.size["fracture_strain"][0]
    with pytest.raises(ParameterError, match=rf"largest {largest:.3g} at {lo:g} mm"):
        bondlaw.bond_law(material({"youngs_modulus": 40.0, "fracture_strain": 0.95}), "random", dim, resolution=lo)


def test_the_fcc_lattice_is_the_asked_gel_below_3_mm_by_its_size_table():
    """The fcc block cut at 2 mm is 6.6 % stiffer and 5.8 % stronger than the free-face factor makes it (measured
    with the extensometer: 40.00, 40.28, 40.41, 41.50, 42.65 kPa at 6, 4, 3, 2.5, 2 mm for E = 40 kPa without
    the table; docs/gels.md): its size table divides the bond modulus by that factor at every tabulated diameter,
    and a lattice has no seed spread."""
    gel = material(GEL)
    c = gels.coefficients("hexagonal", 3)
    assert c.size["resolution"] == (2.0, 2.5, 3.0, 4.0, 6.0) and c.size_factors(6.0)["modulus"] == 1.0
    for d, modulus, fracture in zip(*(c.size[k] for k in ("resolution", "modulus", "fracture_strain"))):
        origin = (law := bondlaw.bond_law(gel, "hexagonal", 3, resolution=d, width=60.0, depth=60.0)).origin
        assert origin["size_factors"]["modulus"] == pytest.approx(modulus, rel=1e-12)
        assert law.bonds.kn * c.modulus_at(1.0, origin["edge_factor"]) * modulus == pytest.approx(40.0, rel=1e-9)
        assert origin["expected_fracture_strain"] == pytest.approx(0.5, rel=1e-9) and origin["seed_spread"] is None
        assert c.fracture_strain_at(origin["bond_break_strain"]) == pytest.approx(0.5 / fracture, rel=1e-9)


def test_the_docs_hold_the_table_of_the_code():
    """One source of truth: docs/gels.md shows lmpgel/data/micro_macro.json as docs_table() renders it."""
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "gels.md").read_text()
    assert gels.docs_table() in text


# The table as lmpgel/gels.py held it in Python literals before it became lmpgel/data/micro_macro.json (the size
# tables' comments are their "note" there): kept for the one check that the move changed no number.
FORMER_TABLE = {
    ('hexagonal', 2): {
        'alpha': (0.1, 0.25, 0.5, 1.0),
        'modulus': (1.2059, 1.3011, 1.4415, 1.6747),
        'poisson': (0.2737, 0.2146, 0.1293, -0.0057),
        'break_strain': (0.1, 0.25, 0.5, 1.0),
        'fracture_strain': (0.1162, 0.2959, 0.6098, 0.9281),
        'strength': (0.1949, 0.4954, 1.0184, 1.5476),
        'fracture_factor': (0.7835, 0.8516, 0.9367, 1.0),
        'command': 'python workflows/micro_macro.py', 'note': 'tensile scene at 2 mm, seed 1',
        'resolution': 2.0, 'width': 60.0},
    ('random', 2): {
        'alpha': (0.1, 0.25, 0.5, 1.0),
        'modulus': (0.4951, 0.6155, 0.7633, 0.919),
        'poisson': (0.384, 0.2831, 0.1895, 0.0623),
        'break_strain': (0.1, 0.25, 0.5, 1.0, 1.5, 2.0),
        'fracture_strain': (0.0612, 0.1483, 0.283, 0.5731, 0.8662, 1.166),
        'strength': (0.0536, 0.1309, 0.26, 0.5284, 0.7988, 1.071),
        'fracture_factor': (1.1262, 1.1408, 1.0485, 1.0),
        'command': 'python workflows/micro_macro.py (break strains 1.5, 2: --kinds random-2d --alphas 1 '
                   '--break-strains 1.5,2)', 'note': 'tensile scene at 2 mm, seed 1',
        'resolution': 2.0, 'width': 60.0,
        # the seed mean over seeds 1-10 at each resolution, relative to the table (its seed 1 at 2 mm): the
        # disordered network's modulus, fracture strain and strength move as it is refined (docs/gels.md, "Size
        # effect"); spread: the seeds' standard deviation of the fracture strain over its mean
        'size': {'resolution': (1.0, 1.5, 2.0, 3.0, 4.0),
                 'modulus': (0.9382, 0.9544, 0.9902, 1.0417, 1.0407),
                 'fracture_strain': (0.7085, 0.8367, 0.9004, 1.0986, 1.1775),
                 'strength': (0.6536, 0.7829, 0.8516, 1.0801, 1.1314),
                 'spread': (0.181, 0.173, 0.098, 0.112, 0.061),
                 'seeds': 10, 'data': 'docs/data/random_2d_size_effect.csv',
                 'command': 'python workflows/gel_convergence.py --packing random --resolutions 4,3,2,1.5,1 '
                            '--seeds 1,2,3,4,5 (without the size table) and --seeds 6,7,8,9,10 (with the table of '
                            'seeds 1-5)'}},
    ('hexagonal', 3): {
        'alpha': (0.1, 0.25, 0.5, 1.0),
        'modulus': (0.7575, 0.9595, 1.2538, 1.7328),
        'poisson': (0.2831, 0.219, 0.1306, -0.0057),
        'break_strain': (0.1, 0.25, 0.5, 1.0),
        'fracture_strain': (0.1272, 0.3209, 0.6544, 0.9222),
        'strength': (0.2209, 0.5556, 1.1286, 1.586),
        'fracture_factor': (1.0942, 1.1702, 1.2435, 1.0),
        'command': 'python workflows/micro_macro.py', 'note': 'tensile scene at 6 mm, seed 1',
        'resolution': 6.0, 'width': 60.0, 'depth': 60.0,
        # the lattice cut to the block is not quite one lattice at every size: below 3 mm it is stiffer and
        # stronger than the free-face factor makes it (docs/gels.md, "Size effect"); one sample per diameter
        'size': {'resolution': (2.0, 2.5, 3.0, 4.0, 6.0),
                 'modulus': (1.0663, 1.0376, 1.0103, 1.007, 1.0),
                 'fracture_strain': (0.9952, 0.9959, 0.9974, 0.9978, 1.0),
                 'strength': (1.0581, 1.0324, 1.0071, 1.0046, 1.0),
                 'seeds': 1, 'data': 'docs/data/fcc_3d_size_effect.csv',
                 'command': 'python workflows/gel_convergence.py --dim 3 --resolutions 6,4,3,2.5,2 (without the '
                            'size table)'}},
    ('random', 3): {
        'alpha': (0.1, 0.25, 0.5, 1.0),
        'modulus': (0.3567, 0.4734, 0.6056, 0.7902),
        'poisson': (0.2309, 0.167, 0.1006, 0.0116),
        'break_strain': (0.1, 0.25, 0.5, 1.0),
        'fracture_strain': (0.0851, 0.213, 0.4277, 0.8659),
        'strength': (0.0625, 0.1549, 0.3177, 0.6422),
        'fracture_factor': (1.3099, 1.1942, 1.1074, 1.0),
        'command': 'python workflows/micro_macro.py', 'note': 'tensile scene at 6 mm, seed 1',
        'resolution': 6.0, 'width': 60.0, 'depth': 60.0,
        # 2 mm: measured with the 3 mm factors applied (the table's value then), so its factors are those
        # times the measured ratio to the asked gel (docs/gels.md, "Size effect")
        'size': {'resolution': (2.0, 3.0, 4.0, 6.0),
                 'modulus': (0.7421, 0.8447, 0.9371, 0.9941),
                 'fracture_strain': (0.7657, 0.7913, 0.9024, 1.0055),
                 'strength': (0.6251, 0.6789, 0.8246, 0.9671),
                 'spread': (0.042, 0.037, 0.054, 0.025),
                 'seeds': 3, 'data': 'docs/data/random_3d_size_effect.csv, docs/data/random_3d_size_effect_2mm.csv',
                 'command': 'python workflows/gel_convergence.py --dim 3 --packing random --resolutions 6,4 '
                            '--seeds 1,2,3; --resolutions 3 --seeds 1,2 (without the size table); --resolutions 2 '
                            '--seeds 1,2 (with the table of 3-6 mm)'}},
}


def _without_notes(table: dict) -> dict:
    return {k: {**e, **({"size": {s: v for s, v in e["size"].items() if s != "note"}} if "size" in e else {})}
            for k, e in table.items()}


def test_the_table_read_from_its_file_is_the_former_literals_to_the_digit():
    table = gels.micro_macro()
    assert _without_notes(table) == FORMER_TABLE                            # tuples, floats and strings, ==
    assert [list(e) for e in table.values()] == [list(e) for e in FORMER_TABLE.values()]     # and the key order
    assert all("note" in e["size"] for e in table.values() if "size" in e)


@pytest.mark.parametrize("given", [GEL, {"youngs_modulus": 12.0, "tensile_strength": 5.0, "poisson_ratio": 0.2}])
def test_a_bond_law_through_the_file_is_the_one_through_the_literals_to_the_bit(given, monkeypatch):
    def laws():
        samples = [("hexagonal", 2, 4.0), ("random", 2, 1.5), ("hexagonal", 3, 8.0), ("random", 3, 3.0)]
        return [bondlaw.bond_law(material(given), p, dim, resolution=d, width=60.0, depth=60.0 if dim == 3 else None)
                for p, dim, d in samples]
    now = laws()
    monkeypatch.setattr(gels, "micro_macro", lambda: FORMER_TABLE)
    before = laws()
    for a, b in zip(now, before):
        assert (a.bonds.kn, a.bonds.ks, a.bonds.n_bond, a.bonds.s_bond) == (b.bonds.kn, b.bonds.ks, b.bonds.n_bond,
                                                                           b.bonds.s_bond)
        assert a.origin == b.origin
    # measured before the move (tensile scene, the first gel): hexagonal 2D at 4 mm, random 3D at 3 mm
    if given is GEL:
        assert (now[0].bonds.kn, now[0].bonds.n_bond) == (24.73790614950226, 10.205666920549673)
        assert (now[3].bonds.kn, now[3].bonds.n_bond) == (53.784641736239706, 39.42232606801393)


def test_an_unknown_kind_in_the_file_is_refused_naming_the_file(tmp_path, monkeypatch):
    (tmp_path / "micro_macro.json").write_text('{"square-2d": {}}')
    monkeypatch.setattr(gels, "MICRO_MACRO_FILE", tmp_path / "micro_macro.json")
    gels.micro_macro.cache_clear()
    try:
        with pytest.raises(ParameterError, match=r"micro_macro.json: unknown packing kind 'square-2d' \(allowed: hexa"):
            gels.micro_macro()
    finally:
        gels.micro_macro.cache_clear()


WORKFLOW = runpy.run_path(str(Path(__file__).resolve().parents[1] / "workflows" / "micro_macro.py"))


def _runs(kind: str, entry: dict, alphas=None, strains=None, mid: float = 0.25) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The workflow's measured rows that give ``entry`` (of its alphas and break strains, or of those asked)."""
    packing, dim = kind.rsplit("-", 1)[0], int(kind[-2])
    base = {"kind": kind, "packing": packing, "dim": dim, "resolution": entry["resolution"]}
    alphas = alphas or entry["alpha"]
    strains = strains or entry["break_strain"]
    at = lambda index, column, value: entry[column][entry[index].index(value)]  # noqa: E731
    elastic = pd.DataFrame([{**base, "alpha": a, "E_over_kn": at("alpha", "modulus", a),
                             "poisson": at("alpha", "poisson", a)} for a in alphas])
    reference = at("break_strain", "fracture_strain", mid)
    fracture = [{**base, "alpha": a, "break_strain": mid, "strength_over_kn": math.nan,
                 "fracture_strain": at("alpha", "fracture_factor", a) * reference} for a in alphas if a != 1.0]
    fracture += [{**base, "alpha": 1.0, "break_strain": s, "fracture_strain": at("break_strain", "fracture_strain", s),
                  "strength_over_kn": at("break_strain", "strength", s)} for s in strains]
    return elastic, pd.DataFrame(fracture)


def test_the_workflows_writer_gives_the_file_from_its_measured_rows_to_the_byte():
    """--write-data: each kind's entry from the rows that measured it, merged into the file, is the file."""
    text = gels.MICRO_MACRO_FILE.read_text()
    data = json.loads(text)
    for kind, old in data.items():
        elastic, fracture = _runs(kind, old)
        new = WORKFLOW["entry"](elastic, fracture, 0.25, old["command"])
        data[kind] = WORKFLOW["merge"](old, new)
    assert WORKFLOW["written"](data) == text


def test_a_run_of_some_rows_replaces_those_and_keeps_the_others():
    """The random 2D break strains 1.5, 2 were measured apart (--alphas 1 --break-strains 1.5,2): the same rows."""
    full = json.loads(gels.MICRO_MACRO_FILE.read_text())["random-2d"]
    old = {**full, "break_strain": full["break_strain"][:4], "fracture_strain": full["fracture_strain"][:4],
           "strength": full["strength"][:4], "modulus": [0.0, *full["modulus"][1:]]}
    new = WORKFLOW["entry"](*_runs("random-2d", full, alphas=(0.1, 1.0), strains=(0.25, 1.5, 2.0)), 0.25, "again")
    merged = WORKFLOW["merge"](old, new)
    assert {k: list(v) if isinstance(v, tuple) else v for k, v in merged.items()} == {
        **full, "command": f"{full['command']}; again"}                   # modulus at 0.1 measured again
    elsewhere = WORKFLOW["merge"]({**old, "resolution": 4.0}, new)           # another sample: replaced whole
    assert elsewhere == new and "size" not in elsewhere


def test_a_measured_gel_survives_the_run_folders_spec():
    """A resumed run rebuilds the scene from the spec (runfolder.spec_of / scene_from_spec): the same script."""
    from lmpgel.case import scene_from_spec, spec_of
    s = scene("tensile", material({**GEL, "name": "gel"}), resolution=4.0)
    assert scene_from_spec(spec_of(s)).render() == s.render()


def test_docstring_example():
    import doctest
    failures, _ = doctest.testmod(gels)
    assert failures == 0
