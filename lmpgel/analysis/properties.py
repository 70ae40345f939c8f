"""The properties of a run that ``results.json`` holds beside the runner's record: the fracture properties,
the energy closure, the quasi-static check, the energy released per broken cross-section
(:mod:`.fracture_energy`), for the pure-shear test the fracture energy (:mod:`.pure_shear`) and for the tensile
test the Poisson ratio (:mod:`.extensometer`).

>>> from lmpgel.analysis import QuasiStatic, properties
>>> QuasiStatic("runs/tensile-low-2d-1234abcd").run().summary()["ok"]     # doctest: +SKIP
>>> properties("runs/tensile-low-2d-1234abcd")["modulus"]                  # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np

from .base import Analysis
from .curves import EnergyBudget, FractureAnalysis, summary_units
from .extensometer import poisson_ratio
from .fracture import kinetic_over_strain
from .fracture_energy import fracture_energy
from .pure_shear import toughness


class QuasiStatic(Analysis):
    """Whether a run was quasi-static: its largest kinetic over strain energy before the peak force, judged
    against the scene's ``quasi_static_limit``; after the peak it is reported, not judged (a scaled mass rings
    there where the real gel is overdamped: docs/scenes.md, "Time step and the dashpot remedy"). Where the
    scene's profile names a point to judge before (``quasi_static_until``: a compression's first failure) and
    the run has it, "the peak" is that point instead.

    Rows count from 10 % of the largest strain energy on (the punch or clamps start at full speed: the
    start-up transient is not part of the check; :func:`~lmpgel.analysis.fracture.kinetic_over_strain`).

    ``fracture``: the run's :class:`FractureAnalysis`, if already computed (else computed where needed).
    Results: ``before``, ``after`` (``None`` where no row counts), ``limit``, ``ok``, ``until`` (the
    point's name, or ``"peak"``).
    """

    def __init__(self, run, fracture: FractureAnalysis | None = None):
        super().__init__(run)
        self.fracture = fracture

    def _conclude(self) -> None:
        r, table = self._results, self.run_folder.series
        peak, r.until = int(np.argmax(table["force"].to_numpy())), "peak"
        name = self.run_folder.profile.get("quasi_static_until")
        if name:
            self.fracture = self.fracture or FractureAnalysis(self.run_folder).run()
            point = self.fracture.results.points[name]
            if point is not None and point.index < peak:
                peak, r.until = point.index, name
        r.before, r.after = kinetic_over_strain(table["kinetic_energy"], table["strain_energy"], peak)
        r.limit = self.run_folder.parameter("quasi_static_limit")
        r.ok = r.before is not None and r.before <= r.limit

    def summary(self) -> dict:
        """The ``quasi_static`` entry of ``results.json`` (``..._before_peak`` and ``..._after_peak``: before and
        after ``judged_until``)."""
        r = self.results
        return {"max_kinetic_over_strain_energy_before_peak": r.before, "limit": r.limit, "ok": r.ok,
                "max_kinetic_over_strain_energy_after_peak": r.after, "judged_until": r.until}


def properties(run, fracture: FractureAnalysis | None = None, budget: EnergyBudget | None = None) -> dict:
    """The flat properties of a run for ``results.json`` (units: their ``units`` entry).

    ``fracture`` and ``budget`` are analyses of ``run`` already computed (the
    report has them); the others are computed here. A run made before the
    energy terms were measured has no budget: its closure is ``None``.
    """
    fracture = fracture or FractureAnalysis(run).run()
    run = fracture.run_folder
    if budget is None:
        try:
            budget = EnergyBudget(run).run()
        except KeyError:
            budget = None
    values = fracture.summary()
    values["energy_closure_error"] = budget.results.closure_error if budget is not None else None
    values["energy_closure_at_fracture"] = budget.results.closure_at_fracture if budget is not None else None
    values["quasi_static"] = QuasiStatic(run, fracture).run().summary()
    released = fracture_energy(run)
    values["released_energy_per_broken_area"] = released.energy if released.broken else None
    values["broken_cross_section"] = released.area
    # the fracture energy (toughness) is what the pure-shear test measures; no other scene does
    values.update(toughness(fracture) if fracture.profile.get("pure_shear") else {"fracture_energy": None})
    # the tensile scene's lateral contraction, by the extensometer the convergence workflow measures nu with
    values["poisson_ratio"] = poisson_ratio(run.folder) if fracture.profile.get("extensometer") else None
    # a gel by toughness: what its resolution can carry of its fracture energy, in one sentence (docs/gels.md)
    note = ((run.record.get("bond_law") or {}).get("origin") or {}).get("toughness", {}).get("note")
    if note:
        values["toughness_note"] = note
    units = summary_units(fracture.profile)
    values["units"] = {k: units.get(k, "-") for k in values}
    return values
