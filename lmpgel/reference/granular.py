"""Frictional contact between overlapping particles and against flat walls.

The law is LAMMPS's own ``pair_style granular`` (and ``fix wall/gran
granular``) with the sub-models

    hooke k_n eta_n  tangential linear_history k_t x_gammat mu  damping velocity
    [limit_damping]

reproduced operation by operation from LAMMPS 22Jul2025
(``granular_model.cpp``, ``gran_sub_mod_normal.cpp`` Hooke,
``gran_sub_mod_damping.cpp`` velocity, ``gran_sub_mod_tangential.cpp``
linear_history, ``pair_granular.cpp``, ``fix_wall_gran.cpp``). The formulas
and the reasons for this choice are in ``docs/contact.md``.

LAMMPS orientation is kept: for a pair (i, j), ``nx = (x_i - x_j) / r``,
``vr = v_i - v_j``, and ``forces`` is the force on i; the tangential
history is the elastic tangential displacement of i relative to j. We
always take i as the particle with the smaller ID (LAMMPS's neighbour
list may take either; the law is symmetric up to rounding and its history
flips sign with the pair, as ``fix neigh/history`` does).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: EPSILON of gran_sub_mod_tangential.cpp (frame update threshold)
EPSILON = 1e-10


@dataclass(frozen=True)
class GranularContact:
    """Hookean normal force, viscous normal/tangential damping, linear-history
    tangential spring with a Coulomb cap.

    Parameters
    ----------
    k_n
        Normal stiffness [N/m]: ``F_ne = k_n delta`` (delta = overlap).
    eta_n
        Normal damping [N s/m]: ``F_damp = -eta_n v_n`` (``damping velocity``).
    k_t
        Tangential stiffness [N/m] on the tangential displacement history.
    x_gammat
        Tangential damping as a fraction of ``eta_n`` [-].
    mu
        Coulomb friction coefficient [-].
    limit_damping
        Clip the total normal force at zero, so a separating contact never
        pulls (LAMMPS keyword ``limit_damping``).
    """

    k_n: float
    eta_n: float = 0.0
    k_t: float | None = None
    x_gammat: float = 0.0
    mu: float = 0.5
    limit_damping: bool = True

    def __post_init__(self):
        if self.k_t is None:
            object.__setattr__(self, "k_t", 2.0 / 7.0 * self.k_n)
        if not self.k_n > 0.0:
            raise ValueError(f"contact k_n must be > 0, got {float(self.k_n)!r}")
        if not self.k_t > 0.0:
            raise ValueError(f"contact k_t must be > 0, got {float(self.k_t)!r}")
        for name in ("eta_n", "x_gammat", "mu"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"contact {name} must be >= 0, got {getattr(self, name)!r}")

    @classmethod
    def from_material(cls, mat, which: str = "contact") -> "GranularContact":
        """The particle-particle (``which="contact"``) or particle-wall
        (``"wall"``) law of an ``lmpgel.materials.Material`` (its units)."""
        law = getattr(mat, which)
        return cls(law["k_n"], law["eta_n"], law["k_t"], law["x_gammat"], law["mu"],
                   limit_damping=True)

    # -- LAMMPS commands ---------------------------------------------------
    def model_args(self) -> str:
        """The granular model arguments shared by ``pair_coeff`` and ``fix wall/gran``."""
        s = (f"hooke {float(self.k_n)!r} {float(self.eta_n)!r} "
             f"tangential linear_history {float(self.k_t)!r} {float(self.x_gammat)!r} {float(self.mu)!r} "
             f"damping velocity")
        return s + (" limit_damping" if self.limit_damping else "")

    def pair_commands(self) -> str:
        """``pair_style``/``pair_coeff`` lines (with what they require)."""
        return ("pair_style granular\n"
                f"pair_coeff * * {self.model_args()}\n"
                "special_bonds lj 0 1 1 coul 1 1 1  # one spring per pair: no contact while bonded\n"
                "comm_modify vel yes\n")

    def wall_command(self, fix_id: str, axis: str, lo, hi, group: str = "all") -> str:
        """``fix wall/gran`` line for a flat wall (``lo``/``hi`` may be ``None``)."""
        lo = "NULL" if lo is None else repr(float(lo))
        hi = "NULL" if hi is None else repr(float(hi))
        return (f"fix {fix_id} {group} wall/gran granular {self.model_args()} "
                f"{axis}plane {lo} {hi} contacts")


def _dot(a, b):
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


def _len(a):
    return np.sqrt(_dot(a, a))


def _cross(a, b):
    return np.stack(
        (a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
         a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
         a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), axis=1)


def _rotate_rescale(h, n):
    """``rotate_rescale_vec``: project h normal to n, restore its length."""
    rsht = _dot(h, n)
    shrmag = _len(h)
    h = h - rsht[:, None] * n
    prjmag = _len(h)
    scale = np.divide(shrmag, prjmag, out=np.zeros_like(shrmag), where=prjmag > 0.0)
    return h * scale[:, None]


def granular_forces(law: GranularContact, dx, radsum, radi, radj_torque, vi, vj, wi, wj,
                    ri_w, rj_w, history, dt: float, history_update: bool, pair: bool,
                    info: dict | None = None):
    """``GranularModel::calculate_forces`` for a batch of touching contacts.

    Parameters
    ----------
    dx
        (C, 3) ``x_i - x_j`` (pair) or the signed wall-to-particle vector (wall).
    radsum
        (C,) ``r_i + r_j`` (pair) or ``r_i`` (flat wall).
    radi, radj_torque
        (C,) radii used for the torque lever arms.
    vi, vj, wi, wj
        (C, 3) velocities and angular velocities of i and j (wall: zero).
    ri_w, rj_w
        (C,) radii multiplying the angular velocities (wall: r_i and 0).
    history
        (C, 3) tangential history, updated in place when ``history_update``.
    info
        If a dict, receives ``"sliding"``: (C,) bool, contacts at the Coulomb cap.

    Returns
    -------
    forces, torquesi, torquesj
        Force on i, torques on i and j (``torquesj`` is None for walls).
    """
    rsq = _dot(dx, dx)
    r = np.sqrt(rsq)
    rinv = 1.0 / r
    delta = radsum - r
    nx = dx * rinv[:, None]

    vr = vi - vj
    vnnr = _dot(vr, nx)
    vn = vnnr[:, None] * nx
    vt = vr - vn
    wr = ri_w[:, None] * wi + rj_w[:, None] * wj
    vtr = vt - _cross(wr, nx)

    # normal: Hooke + velocity damping
    Fnormal = law.k_n * delta
    damp_prefactor = law.eta_n
    Fdamp = -damp_prefactor * vnnr
    Fntot = Fnormal + Fdamp
    if law.limit_damping:
        Fntot = np.where(Fntot < 0.0, 0.0, Fntot)
    Fncrit = np.abs(Fntot)

    # tangential: linear_history
    k = law.k_t
    damp = law.x_gammat * damp_prefactor
    Fscrit = Fncrit * law.mu
    if history_update:
        rsht = _dot(history, nx)
        frame_update = (np.abs(rsht) * k) > (EPSILON * Fscrit)
        if np.any(frame_update):
            history[frame_update] = _rotate_rescale(history[frame_update], nx[frame_update])
        history += dt * vtr
    fs = -k * history
    fdamp = -damp * vtr
    fs = fs + fdamp
    magfs = _len(fs)
    over = magfs > Fscrit
    if np.any(over):
        shrmag = _len(history)
        cap = over & (shrmag != 0.0)
        if np.any(cap):
            fs[cap] = fs[cap] * (Fscrit[cap] / magfs[cap])[:, None]
            history[cap] = (-1.0 / k) * (fs[cap] - fdamp[cap])
        fs[over & ~cap] = 0.0

    if info is not None:
        info["sliding"] = over
    forces = Fntot[:, None] * nx + fs
    torq = -_cross(nx, fs)
    if pair:
        torquesi = (radi - 0.5 * delta)[:, None] * torq
        torquesj = (radj_torque - 0.5 * delta)[:, None] * torq
        return forces, torquesi, torquesj
    return forces, radi[:, None] * torq, None


class ContactBook:
    """Tangential histories of the touching pairs, keyed by atom IDs.

    A pair keeps its history while it touches; it is dropped the first
    step it does not (``pair_granular`` zeroes it), and starts from zero
    when it touches again.
    """

    def __init__(self):
        self.keys = np.zeros(0, dtype=np.int64)
        self.history = np.zeros((0, 3))

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        """Histories for ``keys`` (zeros for new contacts)."""
        hist = np.zeros((len(keys), 3))
        if len(self.keys) and len(keys):
            pos = np.searchsorted(self.keys, keys)
            pos = np.minimum(pos, len(self.keys) - 1)
            found = self.keys[pos] == keys
            hist[found] = self.history[pos[found]]
        return hist

    def store(self, keys: np.ndarray, history: np.ndarray):
        order = np.argsort(keys, kind="stable")
        self.keys = keys[order]
        self.history = history[order]


@dataclass
class FlatWall:
    """A fixed flat wall as ``fix wall/gran ... {axis}plane lo hi``.

    A particle interacts with the nearer of the two planes only, as in
    ``fix_wall_gran.cpp``; ``None`` means no plane on that side. The force
    on the wall (minus the sum of the forces it exerts on the particles) is
    recorded every step.

    Parameters
    ----------
    axis
        ``"x"``, ``"y"`` or ``"z"``.
    lo, hi
        Plane positions [m] or None.
    law
        Its contact law (may differ from the particle-particle one).
    name
        Label for the records (default ``wall<k>``).
    """

    axis: str
    lo: float | None
    hi: float | None
    law: GranularContact
    name: str | None = None

    BIG = 1.0e20

    def __post_init__(self):
        if self.axis not in ("x", "y", "z"):
            raise ValueError(f"wall axis must be x, y or z, got {self.axis!r}")
        if self.lo is None and self.hi is None:
            raise ValueError("a wall needs lo or hi")

    @property
    def k(self) -> int:
        return "xyz".index(self.axis)

    def command(self, fix_id: str, group: str = "all") -> str:
        return self.law.wall_command(fix_id, self.axis, self.lo, self.hi, group)

    def compute(self, x, v, omega, radius, history, mask, dt, history_update):
        """Force and torque of the wall on each particle (``FixWallGran::post_force``).

        ``history`` is the (N, 3) per-particle history of this wall,
        updated in place; ``mask`` selects the particles the fix acts on.
        Returns (forces, torques), both (N, 3).
        """
        wlo = -self.BIG if self.lo is None else self.lo
        whi = self.BIG if self.hi is None else self.hi
        k = self.k
        del1 = x[:, k] - wlo
        del2 = whi - x[:, k]
        dist = np.where(del1 < del2, del1, -del2)
        dx = np.zeros_like(x)
        dx[:, k] = dist
        rsq = _dot(dx, dx)
        touch = mask & (rsq < radius * radius)
        history[~touch] = 0.0
        self.n_touching = int(np.count_nonzero(touch))
        self.n_sliding = 0
        F = np.zeros_like(x)
        T = np.zeros_like(x)
        idx = np.flatnonzero(touch)
        if idx.size:
            h = history[idx]
            zeros = np.zeros((idx.size, 3))
            rad = radius[idx]
            info = {}
            f, t, _ = granular_forces(
                self.law, dx[idx], rad, rad, None, v[idx], zeros, omega[idx], zeros,
                rad, np.zeros(idx.size), h, dt, history_update, pair=False, info=info)
            self.n_sliding = int(np.count_nonzero(info["sliding"]))
            history[idx] = h
            F[idx] = f
            T[idx] = t
        return F, T
