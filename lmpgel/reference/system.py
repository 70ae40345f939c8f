"""A scene for the reference kernel: particles, gel bonds, contacts, walls,
prescribed-velocity particles, and the velocity-Verlet integrator.

One step is LAMMPS's ``Verlet::run`` order with

    fix nve/sphere [disc]       (free particles)
    fix move linear vx vy vz    (prescribed particles, not integrated)
    pair_style granular         (contacts, ``granular.py``)
    bond_style gel              (``gel_bond.py``)
    fix wall/gran granular      (flat walls, post_force, in the order given)

that is: initial integrate (half kick, drift); forces at the new positions
with the half-step velocities (pair, then bonds, then walls); final
integrate (half kick). :meth:`System.setup` is LAMMPS's set-up force
evaluation before the first step of a run (``update->setupflag``): forces
and energies without advancing any history.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import gel_bond, granular, neighbors, volumetric
from .gel_bond import BondState, CoeffTable, GelBondCoeffs
from .granular import ContactBook, FlatWall, GranularContact

#: moment-of-inertia factors of fix nve/sphere: I = INERTIA m r^2
INERTIA_SPHERE = 0.4   # solid sphere (3D)
INERTIA_DISC = 0.5     # disc (2D, ``fix nve/sphere disc``)


def sphere_mass(radius, density, dim: int = 3) -> np.ndarray:
    """Particle mass [kg] from radius [m] and density.

    3D: ``density`` per volume [kg/m^3], ``m = 4/3 pi r^3 rho`` (as LAMMPS
    ``read_data``/``set density`` compute it). 2D: discs, density per area
    [kg/m^2], ``m = pi r^2 rho`` (LAMMPS ``set density/disc``).
    """
    r = np.asarray(radius, dtype=float)
    rho = np.asarray(density, dtype=float)
    if dim == 2:
        return rho * (np.pi * r * r)
    return rho * (4.0 * np.pi / 3.0 * r * r * r)


@dataclass
class Event:
    """One broken bond (physics.md item 4)."""

    step: int
    id_i: int
    id_j: int
    mode: str            # "tension" or "shear"
    midpoint: np.ndarray  # (3,) bond midpoint at the break [m]


@dataclass
class MovingGroup:
    """Particles moved at constant velocity (``fix move linear vx vy vz``).

    Their positions are ``x0 + v * (step - step0) * dt``; their velocity is
    set to ``v`` each step; their angular velocity is left as it is (fix
    move linear does not touch omega). The reaction force (the sum of the
    forces on the group after each force evaluation) is recorded.
    """

    index: np.ndarray
    velocity: np.ndarray
    name: str = "moving"


@dataclass
class Records:
    """Time series recorded by :meth:`System.run` (one row per record)."""

    columns: dict = field(default_factory=dict)

    def append(self, row: dict):
        for k, val in row.items():
            self.columns.setdefault(k, []).append(val)

    def __getitem__(self, key):
        return np.asarray(self.columns[key])

    def keys(self):
        return self.columns.keys()

    def as_dict(self) -> dict:
        return {k: np.asarray(v) for k, v in self.columns.items()}


class System:
    """Particles with rotation, gel bonds, contacts and walls.

    Build it with :func:`from_arrays`. State arrays (``x``, ``v``,
    ``omega``, ``f``, ``torque``, ``radius``, ``mass``, ``ids``) are
    numpy arrays in the order given, shape (N, 3) or (N,); in 2D z
    components stay zero and only ``omega[:, 2]`` is non-zero.
    """

    def __init__(self, x, v, omega, radius, mass, ids, dt, dim=3,
                 bonds=None, bond_coeffs=None, criterion="total",
                 contact: GranularContact | None = None,
                 walls=(), moving=(), scale="none"):
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        self.dim = dim
        self.x = np.array(x, dtype=float).reshape(-1, 3)
        n = len(self.x)
        self.v = np.zeros((n, 3)) if v is None else np.array(v, dtype=float).reshape(n, 3)
        self.omega = (np.zeros((n, 3)) if omega is None
                      else np.array(omega, dtype=float).reshape(n, 3))
        self.radius = np.broadcast_to(np.asarray(radius, dtype=float), (n,)).copy()
        self.mass = np.broadcast_to(np.asarray(mass, dtype=float), (n,)).copy()
        self.ids = (np.arange(1, n + 1) if ids is None
                    else np.asarray(ids, dtype=np.int64).copy())
        if len(np.unique(self.ids)) != n:
            raise ValueError("atom IDs must be unique")
        if np.any(self.radius <= 0) or np.any(self.mass <= 0):
            raise ValueError("radii and masses must be > 0")
        if dim == 2:
            if np.any(self.x[:, 2] != 0) or np.any(self.v[:, 2] != 0):
                raise ValueError("2D: z positions and velocities must be zero")
            if np.any(self.omega[:, :2] != 0):
                raise ValueError("2D: rotation is about z only")
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt!r}")
        self.dt = float(dt)
        self.criterion = criterion
        if scale not in gel_bond.SCALES:
            raise ValueError(f"scale must be one of {gel_bond.SCALES}")
        self.scale = scale
        if criterion not in gel_bond.CRITERIA:
            raise ValueError(f"criterion must be one of {gel_bond.CRITERIA}")

        # bonds
        if bonds is None or len(bonds) == 0:
            bonds = np.zeros((0, 3), dtype=np.int64)
        bonds = np.asarray(bonds, dtype=np.int64).reshape(-1, 3)
        if isinstance(bond_coeffs, GelBondCoeffs):
            bond_coeffs = {1: bond_coeffs}
        self.bond_coeffs = dict(bond_coeffs or {})
        if len(bonds):
            missing = set(np.unique(bonds[:, 2]).tolist()) - set(self.bond_coeffs)
            if missing:
                raise ValueError(f"no coefficients for bond types {sorted(missing)}")
            self.table = CoeffTable(self.bond_coeffs)
        else:
            self.table = None
        self.bonds = BondState(bonds[:, 0], bonds[:, 1], bonds[:, 2], self.ids)

        self.contact = contact
        self.contacts = ContactBook()
        self.walls = list(walls)
        for k, w in enumerate(self.walls):
            if w.name is None:
                w.name = f"wall{k}"
        self.wall_history = [np.zeros((n, 6)) for _ in self.walls]

        # prescribed-velocity groups (fix move linear): x0 and step0 fixed here
        self.moving = list(moving)
        self.fixed_mask = np.zeros(n, dtype=bool)
        for g in self.moving:
            g.index = np.asarray(g.index, dtype=np.int64)
            g.velocity = np.asarray(g.velocity, dtype=float).reshape(3)
            g.x0 = self.x[g.index].copy()
            g.step0 = 0
            self.fixed_mask[g.index] = True
        # integrated particles (a slice when all are: cheaper than a mask)
        self.free = slice(None) if not self.moving else np.flatnonzero(~self.fixed_mask)

        self.inertia = INERTIA_DISC if dim == 2 else INERTIA_SPHERE
        self.step = 0
        self.f = np.zeros((n, 3))
        self.torque = np.zeros((n, 3))
        self.ebond = 0.0
        self.volumetric = 0.0    # the volumetric term's part of ebond
        self.dissipated = 0.0
        self.released = 0.0
        self.cohesive = 0.0      # dissipated by the softening of cohesive bonds (cumulative)
        self.events: list[Event] = []
        self.wall_force = {w.name: np.zeros(3) for w in self.walls}
        self.group_force = {g.name: np.zeros(3) for g in self.moving}
        self.n_contacts = 0      # touching pairs at the last evaluation
        self.n_sliding = 0       # of which at the Coulomb cap
        # contact and wall energies (docs/contact.md, "Energy"): elastic at the last
        # evaluation; dissipated and arm work cumulative over the steps
        self.contact_elastic = self.contact_elastic_normal = self.wall_elastic = 0.0
        self.contact_dissipated = self.wall_dissipated = 0.0
        self.contact_slid = self.wall_slid = 0.0
        self.contact_opened = self.wall_opened = 0.0
        self.contact_onset = 0.0
        self.arm_work = 0.0
        self._is_setup = False

    # ------------------------------------------------------------------ forces
    def compute_forces(self, setup: bool = False):
        """Clear and recompute ``f`` and ``torque`` (pair, bonds, walls)."""
        n = len(self.x)
        f = np.zeros((n, 3))
        t = np.zeros((n, 3))
        history_update = not setup

        # contacts (pair_style granular): overlapping pairs without an intact bond (one spring
        # per pair; a bond broken in this step's bond evaluation gives a contact from the next)
        if self.contact is not None:
            a, b = neighbors.touching_pairs(self.x, self.radius, self.dim)
            swap = self.ids[a] > self.ids[b]
            i = np.where(swap, b, a)
            j = np.where(swap, a, b)
            keys = self._pair_keys(i, j)
            if len(self.bonds):
                intact = self.bonds.intact
                free = ~np.isin(keys, self._pair_keys(self.bonds.i[intact], self.bonds.j[intact]))
                i, j, keys = i[free], j[free], keys[free]
            hist = self.contacts.lookup(keys)
            self.n_contacts, self.n_sliding = len(keys), 0
            self.contact_elastic = self.contact_elastic_normal = 0.0
            if len(i):
                ri, rj = self.radius[i], self.radius[j]
                info = {}
                fc, ti, tj = granular.granular_forces(
                    self.contact, self.x[i] - self.x[j], ri + rj, ri, rj,
                    self.v[i], self.v[j], self.omega[i], self.omega[j], ri, rj,
                    hist[:, :3], self.dt, history_update, pair=True, info=info, spring=hist[:, 3:])
                self.n_sliding = int(np.count_nonzero(info["sliding"]))
                pair_energy = info["elastic_n"] + info["elastic_t"]
                pair_onset = info["onset"]
                self.contact_elastic_normal = float(np.sum(info["elastic_n"]))
                self.contact_elastic = self.contact_elastic_normal + float(np.sum(info["elastic_t"]))
                self.contact_dissipated += float(np.sum(info["damped"]) + np.sum(info["slid"]))
                self.contact_slid += float(np.sum(info["slid"]))
                self.arm_work += float(np.sum(info["arm"]))
                _scatter(f, np.concatenate((i, j)), np.concatenate((fc, -fc)))
                _scatter(t, np.concatenate((i, j)), np.concatenate((ti, tj)))
            opened = self.contacts.store(keys, hist, pair_energy if len(i) else None,
                                         pair_onset if len(i) else None)
            self.contact_opened += opened
            self.contact_dissipated += opened
            self.contact_onset += self.contacts.onset

        # gel bonds (eqs 1-5), then the volumetric term with the bonds intact after this step's breaks
        if len(self.bonds):
            volumetric.set_reference_vectors(self.bonds, self.table.K_v, self.x)
            types_before = self.bonds.btype.copy()
            res = gel_bond.compute_bonds(self.bonds, self.table, self.x, self.v, self.omega,
                                         self.radius, self.dt, setup, self.criterion, self.dim,
                                         self.scale)
            bi, bj = self.bonds.i, self.bonds.j
            both = self.bonds.both
            _scatter(f, both, np.concatenate((res.force_i, -res.force_i)))
            _scatter(t, both, np.concatenate((res.torque_i, res.torque_j)))
            vol = volumetric.volumetric(self.bonds, self.table.K_v, self.x, self.radius, self.dim, types_before)
            if vol.energy or vol.released or vol.force_i.any():
                _scatter(f, both, np.concatenate((vol.force_i, -vol.force_i)))
            self.volumetric = vol.energy
            self.ebond = res.energy + vol.energy
            self.dissipated += res.dissipated
            self.released += res.released + vol.released
            self.cohesive += res.cohesive
            for k, mode in zip(res.broken, res.modes):
                ii, jj = bi[k], bj[k]
                self.events.append(Event(self.step, int(self.ids[ii]), int(self.ids[jj]),
                                         gel_bond.MODE_NAMES[int(mode)],
                                         self.x[ii] + 0.5 * (self.x[jj] - self.x[ii])))
        else:
            self.ebond = self.volumetric = 0.0

        # flat walls (fix wall/gran, post_force)
        everyone = np.ones(n, dtype=bool)
        self.wall_elastic = 0.0
        for w, h in zip(self.walls, self.wall_history):
            fw, tw = w.compute(self.x, self.v, self.omega, self.radius, h, everyone,
                               self.dt, history_update)
            f += fw
            t += tw
            self.wall_force[w.name] = -fw.sum(axis=0)
            e = w.energy
            self.wall_elastic += e["elastic_n"] + e["elastic_t"]
            self.wall_dissipated += e["damped"] + e["slid"]
            self.wall_slid += e["slid"]
            self.arm_work += e["arm"]
            self.wall_opened += w.opened
            self.wall_dissipated += w.opened
            self.contact_onset += w.onset

        self.f, self.torque = f, t
        for g in self.moving:
            self.group_force[g.name] = f[g.index].sum(axis=0)

    def _pair_keys(self, i, j):
        """One integer per pair of particles (i has the smaller ID)."""
        return self.ids[i] * (int(self.ids.max()) + 1) + self.ids[j]

    # -------------------------------------------------------------- integrator
    def setup(self):
        """Set-up force evaluation (no history advance), as at the start of a run."""
        self.compute_forces(setup=True)
        self._is_setup = True

    def _kick(self):
        """Half kick of fix nve/sphere on the free particles."""
        free = self.free
        dtf = 0.5 * self.dt
        dtfm = dtf / self.mass[free]
        self.v[free] += dtfm[:, None] * self.f[free]
        dtfrotate = dtf / self.inertia
        r = self.radius[free]
        dtirotate = dtfrotate / (r * r * self.mass[free])
        self.omega[free] += dtirotate[:, None] * self.torque[free]

    def advance(self):
        """One velocity-Verlet step."""
        if not self._is_setup:
            self.setup()
        self.step += 1
        # initial integrate: fix nve/sphere (kick, drift; omega kick)
        free = self.free
        dtf = 0.5 * self.dt
        dtfm = dtf / self.mass[free]
        self.v[free] += dtfm[:, None] * self.f[free]
        self.x[free] += self.dt * self.v[free]
        r = self.radius[free]
        dtirotate = (dtf / self.inertia) / (r * r * self.mass[free])
        self.omega[free] += dtirotate[:, None] * self.torque[free]
        # fix move linear
        for g in self.moving:
            delta = (self.step - g.step0) * self.dt
            self.v[g.index] = g.velocity
            self.x[g.index] = g.x0 + g.velocity * delta
        # forces at t + dt with half-step velocities
        self.compute_forces(setup=False)
        # final integrate
        self._kick()

    def run(self, nsteps: int, every: int = 1, callback=None) -> Records:
        """Set up, then advance ``nsteps`` steps, recording every ``every`` steps.

        As a LAMMPS ``run``: the set-up evaluation happens at the start of
        each call (so two ``run`` calls equal two LAMMPS runs). Row 0 is the
        state after set-up. ``callback(system)`` is called at each record.
        """
        self.setup()
        rec = Records()
        rec.append(self.thermo())
        if callback:
            callback(self)
        for s in range(1, nsteps + 1):
            self.advance()
            if s % every == 0 or s == nsteps:
                rec.append(self.thermo())
                if callback:
                    callback(self)
        return rec

    # --------------------------------------------------------------- outputs
    def thermo(self) -> dict:
        """The recorded quantities of the current step.

        Energies: ``ebond`` (bonds; ``volumetric`` the volumetric term's part of it), ``ke`` and
        ``erotate`` (rotational kinetic
        energy with the integrator's inertia: ``1/2 I w^2``, I = 2/5 m r^2 for
        spheres, 1/2 m r^2 for the discs of 2D, so a spinning disc reports
        ``1/4 m r^2 w^2``), ``dissipated`` (dashpots), ``released`` (broken
        bonds), ``cohesive`` (the softening of cohesive bonds), ``contact_elastic`` (particle contacts, ``contact_elastic_normal``
        its k_n delta^2/2 part), ``wall_elastic``, ``contact_dissipated``,
        ``wall_dissipated`` (``contact_slid``, ``wall_slid`` their Coulomb
        parts, ``contact_opened``, ``wall_opened`` the energy contacts held when
        they opened, dropped with their history), ``contact_onset`` (elastic energy
        contacts and wall contacts hold at their first evaluation) and ``arm_work`` (cumulative work of the contact laws on the
        particles beyond their own balance); docs/contact.md, "Energy".
        """
        m = self.mass
        ke = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", self.v, self.v)))
        I = self.inertia * m * self.radius * self.radius
        erot = 0.5 * float(np.sum(I * np.einsum("ij,ij->i", self.omega, self.omega)))
        row = {
            "step": self.step,
            "time": self.step * self.dt,
            "ebond": self.ebond,
            "volumetric": self.volumetric,
            "ke": ke,
            "erotate": erot,
            "dissipated": self.dissipated,
            "released": self.released,
            "cohesive": self.cohesive,
            "contact_elastic": self.contact_elastic,
            "contact_elastic_normal": self.contact_elastic_normal,
            "wall_elastic": self.wall_elastic,
            "contact_dissipated": self.contact_dissipated,
            "wall_dissipated": self.wall_dissipated,
            "contact_slid": self.contact_slid,
            "wall_slid": self.wall_slid,
            "arm_work": self.arm_work,
            "contact_opened": self.contact_opened,
            "wall_opened": self.wall_opened,
            "contact_onset": self.contact_onset,
            "broken": len(self.events),
            "intact": int(np.count_nonzero(self.bonds.btype > 0)),
        }
        for name, fw in self.wall_force.items():
            for k, c in enumerate("xyz"):
                row[f"{name}_f{c}"] = float(fw[k])
        for name, fg in self.group_force.items():
            for k, c in enumerate("xyz"):
                row[f"{name}_f{c}"] = float(fg[k])
        return row

    def by_id(self, array: np.ndarray) -> np.ndarray:
        """``array`` reordered by increasing atom ID (for comparisons)."""
        return array[np.argsort(self.ids)]


def _scatter(target, index, values):
    """target[index] += values, with repeated indices summed (in order)."""
    flat = (index[:, None] * 3 + np.arange(3)).ravel()
    target += np.bincount(flat, weights=values.ravel(), minlength=target.size).reshape(target.shape)


def from_arrays(x, radius, *, v=None, omega=None, density=None, mass=None, ids=None,
                dt, dim=3, bonds=None, bond_coeffs=None, criterion="total",
                contact=None, walls=(), moving=(), scale="none") -> System:
    """Build a :class:`System` from plain arrays.

    Parameters
    ----------
    x
        (N, 3) positions [m] (z = 0 in 2D).
    radius
        (N,) or scalar radii [m].
    v, omega
        (N, 3) velocities [m/s] and angular velocities [rad/s]; default 0.
    density, mass
        Give one: density (per volume in 3D, per area in 2D, see
        :func:`sphere_mass`) or masses [kg].
    ids
        (N,) atom IDs (default 1..N); bonds are oriented by them.
    dt
        Time step [s].
    dim
        2 (discs, rotation about z) or 3.
    bonds
        (B, 3) rows ``(index_a, index_b, type)`` (zero-based indices).
    bond_coeffs
        ``{type: GelBondCoeffs}`` or one :class:`GelBondCoeffs` for type 1.
    criterion
        ``"total"`` (eq 4, default) or ``"spring"``.
    scale
        ``"none"`` (default: the coefficients are per bond) or ``"radii"`` (moduli and
        strengths, times each bond's geometry: ``bond_style gel scale radii``).
    contact
        :class:`GranularContact` for particle-particle contacts, or None.
    walls
        :class:`FlatWall` objects.
    moving
        :class:`MovingGroup` objects.

    Example
    -------
    >>> from lmpgel import reference as ref
    >>> c = ref.GelBondCoeffs(K_n=9e3, K_s=9e3, n_bond=9e3, s_bond=9e3,
    ...                       eta_n=0.0, eta_s=0.0, phi_degrees=30.0, lam=1.0)
    >>> s = ref.from_arrays([[0, 0, 0], [1e-3, 0, 0]], 0.5e-3, density=1e3, dt=1e-6,
    ...                     dim=2, bonds=[[0, 1, 1]], bond_coeffs=c)
    >>> rec = s.run(10)
    >>> float(rec["ebond"][-1])
    0.0
    """
    x = np.asarray(x, dtype=float).reshape(-1, 3)
    n = len(x)
    radius = np.broadcast_to(np.asarray(radius, dtype=float), (n,))
    if (density is None) == (mass is None):
        raise ValueError("give exactly one of density and mass")
    if mass is None:
        mass = sphere_mass(radius, np.broadcast_to(np.asarray(density, dtype=float), (n,)), dim)
    return System(x, v, omega, radius, mass, ids, dt, dim, bonds, bond_coeffs, criterion,
                  contact, walls, moving, scale)
