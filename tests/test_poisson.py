"""A gel's Poisson ratio beyond the pair bonds: the volumetric term, wired (issue 30 item 3; the random packings:
tests/test_poisson_random.py).

docs/poisson.md. No runs here (instant); the tensile runs are in tests/scenes/test_poisson_tensile.py.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from lmpgel import gels
from lmpgel.fidelity import LEVELS, expected_error
from lmpgel.materials import material
from lmpgel.parameters import ParameterError
from lmpgel.prepare import scripts
from lmpgel.scenes import scene
from lmpgel.timestep import stability

GEL = {"youngs_modulus": 40.0, "tensile_strength": 20.0}


def bond_coeff(built) -> list[str]:
    """The ``bond_coeff`` line of the scene's script, split."""
    (line,) = re.findall(r"^bond_coeff +(.*)$", scripts(built)["in.lammps"], flags=re.M)
    return line.split()


@pytest.mark.parametrize("nu", [0.45, 0.49])
def test_a_gel_beyond_the_pair_bonds_gets_the_mapped_volumetric_term(nu):
    """k_s = k_n, k_n and K_v from hexagonal lattice theory with the term, each divided by the free-face factor
    (1 - d/W) like the table's modulus and by the cut lattice's pair-bond E / k_n at k_s = k_n over theory's (1.0002
    in 2D), and K_v times the thickness in 2D on the bond_coeff line."""
    built = scene("tensile", material({**GEL, "poisson_ratio": nu}), resolution=4.0, thickness=2.0)
    cut = gels.coefficients("hexagonal", 2).modulus_at(1.0, 1.0, 4.0) / float(gels.hexagonal_theory(1.0)[0])
    assert cut == pytest.approx(1.0, abs=0.001)
    kn_over_e, kv_over_e = (x / cut for x in gels.hexagonal_volumetric(nu, 1.0))
    edge = 1 - 4.0 / 60.0
    coeff = bond_coeff(built)
    assert coeff[-2] == "volumetric" and len(coeff) == 11
    assert float(coeff[-1]) == pytest.approx(40.0 * kv_over_e / edge * 2.0, rel=1e-12)
    assert float(coeff[1]) == pytest.approx(40.0 * kn_over_e / edge * 2.0, rel=1e-12)
    assert coeff[1] == coeff[2]                                                      # k_s = k_n
    origin = built.bonds.origin
    assert origin["expected_poisson_ratio"] == nu and origin["ks_over_kn"] == 1.0
    assert origin["volumetric"]["k_v"] == pytest.approx(40.0 * kv_over_e / edge, rel=1e-12)
    assert "volumetric K_v [kPa x thickness 2 mm]" in scripts(built)["in.lammps"]


@pytest.mark.parametrize("given", [GEL, {**GEL, "poisson_ratio": 0.2}, {**GEL, "poisson_ratio": 0.27}])
def test_within_the_pair_bonds_there_is_no_term(given):
    """A gel the pair bonds reach has the bond_coeff of before: nine numbers after the type, no keyword."""
    built = scene("tensile", material(given), resolution=4.0)
    assert len(bond_coeff(built)) == 9 and "volumetric" not in scripts(built)["in.lammps"]
    assert built.bonds.volumetric_coeff is None and "volumetric" not in built.bonds.origin


@pytest.mark.parametrize("nu", [0.3, 0.45])
def test_a_3d_gel_on_the_fcc_lattice_gets_the_fcc_mapping(nu):
    """The fcc 3D tensile sample (60 x 60 mm section): k_s = k_n, k_n and K_v from fcc lattice theory with the term
    (lmpgel.gels.fcc_volumetric) divided by the free-face factor (1 - d/W)(1 - d/D) and by the cut lattice's measured
    pair-bond E / k_n at k_s = k_n over theory's (the micro-macro table's 1.7328 / 0.81 against 2 pi / (2 sqrt 2):
    0.963 at 6 mm), K_v as it is on the bond_coeff line (3D: no thickness), the comment naming the fcc mapping."""
    built = scene("tensile", material({**GEL, "poisson_ratio": nu}), dim=3, resolution=6.0)
    edge = (1 - 6.0 / 60.0) ** 2
    cut = gels.coefficients("hexagonal", 3).modulus_at(1.0, 1.0, 6.0) / (2 * gels.FCC_BOND)
    assert cut == pytest.approx(0.963, abs=0.001)
    kn_over_e, kv_over_e = (x / cut for x in gels.fcc_volumetric(nu, 1.0))
    coeff = bond_coeff(built)
    assert coeff[-2] == "volumetric" and coeff[1] == coeff[2]
    assert float(coeff[-1]) == pytest.approx(40.0 * kv_over_e / edge, rel=1e-12)
    assert float(coeff[1]) == pytest.approx(40.0 * kn_over_e / edge, rel=1e-12)
    assert built.bonds.origin["volumetric"]["mapping"] == "fcc_volumetric"
    assert f"from poisson_ratio {nu:g} by fcc lattice theory with the term" in scripts(built)["in.lammps"]


def test_the_3d_time_step_includes_the_bulk_stiffness():
    """In 3D the term is most of the bulk stiffness: the scene's lambda_k is the one with K_v, 1.446 x the pair
    bonds' at nu 0.45 (fcc, 6 mm; 1.41 x with the former theta = S / S0 - 1, whose Hessian was softer at the
    faces' half stars: docs/poisson.md)."""
    built = scene("tensile", material({**GEL, "poisson_ratio": 0.45}), dim=3, resolution=6.0)
    law = built.bonds
    assert law.volumetric_coeff == law.bonds["k_v"]
    ratio = built.stability.lambda_k / stability(built.sample, law.pair, walls=True, bonds=law).lambda_k
    assert ratio == pytest.approx(1.446, rel=0.01)


@pytest.mark.parametrize("kind", [("random", 2), ("random", 3)])
def test_a_packing_without_its_volumetric_table_refuses_it_naming_the_ones_mapped(kind, monkeypatch):
    """Without its measured table (lmpgel/data/volumetric.json; tests/test_poisson_random.py has the random packings
    with it) a packing keeps its pair-bond range and names the packings the term is mapped for."""
    monkeypatch.setattr(gels, "volumetric_tables", lambda: {})
    c = gels.coefficients(*kind)
    low, high = c.poisson_limits
    with pytest.raises(ParameterError, match=rf"poisson_ratio = 0.45: a {c.kind} packing of bonds gives "
                                             rf"{low:.3g} <= nu <= {high:.3g}.*the volumetric term that reaches higher "
                                             rf"is mapped for the hexagonal 2D \(up to 0.49\) and fcc 3D \(up to "
                                             rf"0.49\) packings only"):
        scene("tensile", material({**GEL, "poisson_ratio": 0.45}), packing=kind[0], dim=kind[1], resolution=8.0)


def test_beyond_what_is_measured_and_with_a_toughness_it_is_refused():
    with pytest.raises(ParameterError, match=r"poisson_ratio = 0.495: the hexagonal 2D lattice with the volumetric "
                                             r"term is mapped and measured up to nu = 0.49 \(plane stress"):
        scene("tensile", material({**GEL, "poisson_ratio": 0.495}), resolution=4.0)
    with pytest.raises(ParameterError, match=r"poisson_ratio = 0.495: the fcc 3D lattice with the volumetric term "
                                             r"is mapped and measured up to nu = 0.49 \(docs/poisson.md: the pulls to "
                                             r"fracture at 6, 4 and 3 mm measured up to it\)"):
        scene("tensile", material({**GEL, "poisson_ratio": 0.495}), dim=3, resolution=6.0)
    with pytest.raises(ParameterError, match="fracture_energy with poisson_ratio = 0.45: the toughness map is not "
                                             "measured with the volumetric term"):
        scene("tensile", material({**GEL, "poisson_ratio": 0.45, "fracture_energy": 20.0}), resolution=4.0)
    with pytest.raises(ParameterError, match="poisson_ratio and k_v both given"):
        material({**GEL, "poisson_ratio": 0.45, "k_v": 10.0})


def test_the_time_step_includes_the_bulk_stiffness():
    """The scene's stability bound is the one with K_v (lmpgel.timestep.stability(..., volumetric=)), stiffer than
    without it."""
    built = scene("puncture", material({**GEL, "poisson_ratio": 0.49}), packing="hexagonal", resolution=4.0,
                  thickness=2.0)
    law = built.bonds
    assert law.volumetric_coeff == pytest.approx(2.0 * law.bonds["k_v"], rel=1e-15)
    kwargs = dict(thickness=2.0, walls=True, bonds=law)
    without = stability(built.sample, law.pair, **kwargs)
    assert built.stability.lambda_k == pytest.approx(
        stability(built.sample, law.pair, volumetric=law.volumetric_coeff, **kwargs).lambda_k, rel=1e-12)
    assert built.stability.lambda_k > without.lambda_k


def test_a_bond_material_with_k_v_renders_the_keyword():
    """k_v given directly (a per-bond material): bond_coeff ends with 'volumetric K_v' as given."""
    built = scene("tensile", material({"k_v": 1234.5}), resolution=4.0)
    assert bond_coeff(built)[-2:] == ["volumetric", "1234.5"]
    assert built.bonds.volumetric_coeff == 1234.5


@pytest.mark.parametrize("dim", (2, 3))
def test_the_packaged_study_states_the_tensile_poisson_ratio_s_error_at_every_preset(dim):
    """A gel with the volumetric term in the tensile test: its Poisson ratio's expected error is the fidelity
    study's series of such a gel (E40-fs0.5-nu0.45, its sliding clamps; docs/studies/fidelity.md), a difference:
    the resolution term at draft, the time step at the default's resolution; the finest resolution run is the
    reference (2D: 1 mm, fine's; 3D: 3 mm, the default's: 2 mm was not run, so fine's says 'not measured')."""
    gel = material({**GEL, "poisson_ratio": 0.45})
    e = {level: expected_error(scene("tensile", gel, dim=dim, fidelity=level))["poisson_ratio"] for level in LEVELS}
    assert isinstance(e["draft"]["resolution"], float) and abs(e["draft"]["resolution"]) < 0.02, e
    assert isinstance(e["default"]["time step"], float) and abs(e["default"]["time step"]) < 0.01, e
    if dim == 2:
        assert isinstance(e["default"]["resolution"], float) and e["fine"]["resolution"] == "reference", e
    else:
        assert e["default"]["resolution"] == "reference" and e["fine"]["resolution"] == "not measured", e
    assert "poisson_ratio" not in expected_error(scene("puncture", material(GEL), resolution=4.0))


def test_a_gel_with_the_term_has_sliding_clamps_unless_asked_otherwise():
    """clamps auto: a gel with the volumetric term slides (held rigidly it breaks at the clamp corners first, at a
    strain that falls with the particle size), a pair-bond gel and the per-bond presets keep the paper's rigid ones;
    an explicit choice wins; pure shear's clamps are rigid; parameters.json records the resolved one."""
    bulk = material({**GEL, "poisson_ratio": 0.45})
    assert scene("tensile", bulk, resolution=4.0).clamps == "sliding"
    assert scene("tensile", bulk, resolution=4.0, clamps="rigid").clamps == "rigid"
    assert scene("tensile", material(GEL), resolution=4.0).clamps == "rigid"
    assert scene("tensile", "high").clamps == "rigid"
    assert scene("pure_shear", bulk, resolution=4.0).clamps == "rigid"
    assert scene("tensile", bulk, resolution=4.0).parameters()["clamps"]["value"] == "sliding"
    assert "sliding clamps" in scripts(scene("tensile", bulk, resolution=4.0))["in.lammps"]
    with pytest.raises(ParameterError, match="clamps"):
        scene("tensile", bulk, clamps="glued")


@pytest.mark.parametrize("packing, dim, nu", [("hexagonal", 2, 0.45), ("random", 2, 0.45), ("hexagonal", 3, 0.45),
                                              ("random", 3, 0.44)])
def test_a_gel_with_the_term_is_mapped_to_the_fracture_it_asks_by_the_measured_factors(packing, dim, nu):
    """The fracture of a gel with the term: the micro-macro table's fracture strain and strength at each bond break
    strain times the factors of lmpgel/data/volumetric_fracture.json at nu (recomputed here from the file, linear
    in nu between its points); the gel asks fracture strain 0.3 and gets the break strain that gives it. On the
    hexagonal 2D lattice that is larger than the pair-bond gel's (with the term it breaks earlier: factor 0.82)."""
    import json       # noqa: PLC0415
    entry = json.loads(gels.VOLUMETRIC_FRACTURE_FILE.read_text())[f"{packing}-{dim}d"]
    c = gels.coefficients(packing, dim)
    d = c.resolution
    factor = [np.interp(nu, entry["poisson"], column) for column in np.transpose(entry["fracture_strain"])]
    size = c.size_factors(d)["fracture_strain"]
    curve = np.array((0.0, *c.fracture_strain)) * np.array((0.0, *factor)) * size
    expected = float(np.interp(0.3, curve, (0.0, *c.break_strain)))
    given = {"youngs_modulus": 40.0, "fracture_strain": 0.3}
    term = scene("tensile", material({**given, "poisson_ratio": nu}), packing=packing, dim=dim, resolution=d)
    origin = term.bonds.origin
    assert origin["bond_break_strain"] == pytest.approx(expected, rel=1e-9)
    assert origin["expected_fracture_strain"] == pytest.approx(0.3, rel=1e-9)
    assert origin["volumetric"]["fracture"].startswith("measured")
    pair = scene("tensile", material(given), packing=packing, dim=dim, resolution=d).bonds.origin
    assert packing != "hexagonal" or dim != 2 or origin["bond_break_strain"] > 1.1 * pair["bond_break_strain"]


def test_the_shipped_fracture_factors_cover_every_mapped_packing():
    """Every packing the term is mapped for has its fracture factors, at the micro-macro table's break strains, up to
    its mapped Poisson ratio; each factor within 0.5-1.4 of the table's (measured 0.68-1.36)."""
    import json       # noqa: PLC0415
    data = json.loads(gels.VOLUMETRIC_FRACTURE_FILE.read_text())
    for kind, (upper, _) in gels.volumetric_limits().items():
        (packing, dim), = [k for k, v in gels.KINDS.items() if v == kind]
        entry = data[f"{packing}-{dim}d"]
        assert entry["break_strain"] == list(gels.coefficients(packing, dim).break_strain), kind
        assert max(entry["poisson"]) >= upper - 1e-9, kind
        for column in ("fracture_strain", "strength"):
            assert 0.5 < np.min(entry[column]) and np.max(entry[column]) < 1.4, (kind, column)
