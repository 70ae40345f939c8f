"""The pure-numpy reference kernel of the lmpgel model.

The executable specification that ``bond_style gel`` (the C++ plugin) is
tested against, step by step: ``docs/physics.md`` for the bond (eqs 1-5 of
the paper), ``docs/contact.md`` for contacts and walls.

Quick start::

    from lmpgel import reference as ref
    coeffs = ref.GelBondCoeffs(K_n=9e3, K_s=9e3, n_bond=9e3, s_bond=9e3,
                               eta_n=0.01, eta_s=0.01, phi_degrees=30.0, lam=1.0)
    system = ref.from_arrays(x, radius, density=1e3, dt=1e-6, dim=2,
                             bonds=bonds, bond_coeffs=coeffs,
                             contact=ref.GranularContact(k_n=1e4, damping_n=0.1, mu=0.5))
    records = system.run(1000, every=10)
    records["ebond"], system.x, system.events

Modules: :mod:`.gel_bond` (eqs 1-5), :mod:`.granular` (contact and wall
law), :mod:`.neighbors`, :mod:`.system` (scene and integrator). Its cost
per bond-step is measured by workflows/bench_bond_kernel.py; the same
system as a LAMMPS data file and script, for the comparison tests, is test
support code (tests/lammps_io.py): nothing in this package talks to LAMMPS.
"""

from .gel_bond import BondState, GelBondCoeffs, compute_bonds
from .granular import FlatWall, GranularContact, granular_forces
from .system import Event, MovingGroup, Records, System, from_arrays, sphere_mass

__all__ = [
    "BondState", "Event", "FlatWall", "GelBondCoeffs", "GranularContact", "MovingGroup",
    "Records", "System", "compute_bonds", "from_arrays", "granular_forces", "sphere_mass",
]
