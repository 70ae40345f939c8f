"""The random packings' Poisson ratio beyond their pair bonds: the measured volumetric table (issue 30 item 3).

lmpgel/data/volumetric.json (workflows/volumetric_table.py): at k_s = k_n, E / k_n and nu for each K_v / k_n, measured
on the micro-macro table's sample; a gel by measured properties inverts nu for K_v / k_n (docs/poisson.md, "Random
packings"). The mapping is instant; one LAMMPS pull at 4 mm (a few seconds).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import lmpgel
from lmpgel import gels
from lmpgel.analysis.extensometer import moduli
from lmpgel.calibrate import ELASTIC_RANGE, ELASTIC_STEPS, ELASTIC_STRAIN
from lmpgel.materials import material
from lmpgel.parameters import ParameterError
from lmpgel.prepare import scripts
from lmpgel.scenes import scene

GEL = {"youngs_modulus": 40.0, "tensile_strength": 20.0}
RANDOM = [("random", 2), ("random", 3)]


def table(kind) -> gels.VolumetricTable:
    return gels.volumetric_tables()[gels.KINDS[kind]]


def mapped_points(kind):
    """The table's points a gel reaches with the term: above the pair bonds' range, up to the verified limit."""
    t, pair = table(kind), gels.coefficients(*kind).poisson_limits[1]
    return [(r, e, nu) for r, e, nu in zip(t.kv_over_kn, t.modulus, t.poisson) if pair < nu <= t.largest_poisson_ratio]


@pytest.mark.parametrize("kind", RANDOM)
def test_the_mapping_reproduces_its_table_points(kind):
    """Every measured point a gel reaches with the term maps back to its K_v / k_n and the bulk E / k_n (the measured
    one over the table sample's free-face factor; the size factor is 1 at the table's mean diameter)."""
    points = mapped_points(kind)
    assert len(points) >= 2
    t, c = table(kind), gels.coefficients(*kind)
    for ratio, modulus, nu in points:
        kn_over_e, kv_over_e, _ = gels.volumetric_moduli(c, nu, t.resolution)
        assert kn_over_e == pytest.approx(t.measured_edge / modulus, rel=1e-9)
        assert kv_over_e / kn_over_e == pytest.approx(ratio, rel=1e-9)


@pytest.mark.parametrize("kind", RANDOM)
def test_a_gel_on_the_table_sample_gets_the_point_it_asks(kind):
    """On the table's own sample (its mean diameter, 60 mm wide: the free-face factor cancels) a gel asking the
    highest mapped point's nu gets k_s = k_n = E / (E / k_n) and that point's K_v / k_n."""
    ratio, modulus, nu = mapped_points(kind)[-1]
    built = scene("tensile", material({**GEL, "poisson_ratio": nu}), packing=kind[0], dim=kind[1],
                  resolution=table(kind).resolution)
    bonds = built.bonds.bonds
    assert bonds.kn == pytest.approx(40.0 / modulus, rel=1e-9)
    assert bonds.ks == bonds.kn
    assert bonds["k_v"] / bonds.kn == pytest.approx(ratio, rel=1e-9)
    assert built.bonds.origin["expected_poisson_ratio"] == nu


def test_between_the_points_and_at_other_sizes_it_is_the_packings_size_and_free_face_factors():
    """nu 0.45 on the random 2D packing at 4 mm: K_v / k_n interpolated in the table, E / k_n moved by the micro-macro
    size table (the seed mean at 4 mm over that at 2 mm) and the free-face factor (1 - 4/60) / (1 - 2/60)."""
    t, c = table(("random", 2)), gels.coefficients("random", 2)
    ratio = float(np.interp(0.45, t.poisson, t.kv_over_kn))
    youngs = float(np.interp(ratio, t.kv_over_kn, t.modulus))
    size = c.size_factors(4.0)["modulus"] / c.size_factors(2.0)["modulus"]
    built = scene("tensile", material({**GEL, "poisson_ratio": 0.45}), packing="random", resolution=4.0)
    law = built.bonds
    assert law.bonds.kn == pytest.approx(40.0 / (youngs * size * (1 - 4 / 60) / (1 - 2 / 60)), rel=1e-9)
    assert law.bonds["k_v"] == pytest.approx(ratio * law.bonds.kn, rel=1e-9)
    assert law.origin["volumetric"]["mapping"] == "measured table (volumetric.json, random 2D)"
    script = scripts(built)["in.lammps"]
    (line,) = re.findall(r"^bond_coeff +(.*)$", script, flags=re.M)
    assert line.split()[-2] == "volumetric"
    assert "from poisson_ratio 0.45 by the measured table (volumetric.json, random 2D), K_v/E" in script
    assert "lattice theory" not in script
    assert float(line.split()[-1]) == pytest.approx(law.volumetric_coeff, rel=1e-6)


@pytest.mark.parametrize("kind", RANDOM)
def test_above_the_verified_limit_it_is_refused_in_one_line(kind):
    t = table(kind)
    nu = round(t.largest_poisson_ratio + 0.005, 3)
    with pytest.raises(ParameterError) as error:
        scene("tensile", material({**GEL, "poisson_ratio": nu}), packing=kind[0], dim=kind[1], resolution=8.0)
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith(f"poisson_ratio = {nu:g}: the {t.kind} packing with the volumetric term is mapped and "
                              f"measured up to nu = {t.largest_poisson_ratio:g} ({t.limit_note})")


def test_the_table_file_is_checked(tmp_path, monkeypatch):
    """An unknown kind or a nu that does not grow with K_v / k_n (it could not be inverted) is a one-line error
    naming the file."""
    path = tmp_path / "volumetric.json"
    monkeypatch.setattr(gels, "VOLUMETRIC_FILE", path)
    entry = {"kv_over_kn": [0, 1], "modulus": [1, 1.2], "poisson": [0.1, 0.05], "largest_poisson_ratio": 0.09,
             "resolution": 2.0, "width": 60.0}
    for data, match in (({"random-4d": entry}, "unknown packing kind 'random-4d'"),
                        ({"random-2d": entry}, "random-2d's poisson must grow with kv_over_kn")):
        path.write_text(json.dumps(data))
        gels.volumetric_tables.cache_clear()
        with pytest.raises(ParameterError, match=f"{re.escape(str(path))}: {re.escape(match)}"):
            gels.volumetric_tables()
    gels.volumetric_tables.cache_clear()


def test_a_random_2d_pull_has_the_poisson_ratio_and_modulus_asked(tmp_path):
    """nu 0.45 asked on the random 2D packing at 4 mm (298 discs, seed 1), lmpgel calibrate's elastic pull read by the
    extensometer: measured E 40.75 kPa (+1.9 %) and nu 0.452 (docs/poisson.md, "Random packings": the seeds 1-3
    spread +-1.3 kPa and +-0.036 at 4 mm); asserted within 3 % and 0.02."""
    built = scene("tensile", material({**GEL, "poisson_ratio": 0.45}), packing="random", resolution=4.0)
    bonds = built.bonds.bonds
    unbreakable = material({**bonds.as_dict(), "n_bond": 100 * bonds.kn, "s_bond": 100 * bonds.kn})
    stroke = ELASTIC_STRAIN * built.gauge_length
    result = lmpgel.run("tensile", unbreakable, out=tmp_path / "elastic", progress=False, report=False,
                        packing="random", resolution=4.0, stroke=stroke, step_budget=ELASTIC_STEPS,
                        output_interval=stroke / 40, dump_interval=stroke / 20, stop_displacement=0.5 * stroke,
                        restart_interval=0.0)
    assert "volumetric" in (result.folder / "in.lammps").read_text()
    m = moduli(result.folder, ELASTIC_RANGE)
    assert m["poisson_ratio"] == pytest.approx(0.45, abs=0.02)
    assert m["youngs_modulus"] == pytest.approx(40.0, rel=0.03)


def test_a_random_3d_gel_beyond_its_table_is_pointed_to_the_fcc_lattice():
    """nu 0.45 in 3D is beyond the random 3D table (its nu saturates near 0.446) but within the fcc lattice's 0.49:
    the one-line refusal names that packing; at 0.495, beyond both, it names none."""
    gel = {**GEL, "poisson_ratio": 0.45}
    with pytest.raises(ParameterError, match=r"up to nu = 0\.44 .*; packing = 'hexagonal' \(fcc 3D\) is mapped up to "
                                             r"0\.49$"):
        scene("puncture", material(gel), dim=3, resolution=8.0)
    with pytest.raises(ParameterError) as error:
        scene("puncture", material({**gel, "poisson_ratio": 0.495}), dim=3, resolution=8.0)
    assert "packing = " not in str(error.value)
