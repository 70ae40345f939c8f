/* ----------------------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   The volumetric term of bond_style gel ('bond_coeff ... volumetric K_v'),
   docs/physics.md, section "Volumetric term (option)". Per particle i,
   over its intact bonds b of volumetric types (D the dimension, R_b the
   bond's reference vector from i to its partner, x_j - x_i when the term
   first saw it, r_b the current one, r0_b = |R_b|):
     A_i = sum_b R_b R_b^T,  B_i = sum_b r_b R_b^T,  F_i = B_i A_i^-1
     theta_i = J_i - 1,  J_i = det F_i = det B_i / det A_i
     E_i = K_i V_i theta_i^2 / 2,  K_i = sum_b K_v,b r0_b^D / sum_b r0_b^D
   (V_i the particle's volume): the exact volume change of the affine fit
   of the particle's star. A star with det A_i <= DEGENERATE (tr A_i / D)^D
   (fewer than D independent bonds, or nearly so) has no term. The force
   of each bond is the exact derivative of sum_i E_i,
     dE / dr_b = (G_i + G_j) R_b,  G_i = K_i V_i theta_i cof(B_i) / det A_i
   (from j the bond is -r_b with reference -R_b): +(G_i + G_j) R_b on i,
   the opposite on j; not central, but E is rotation invariant, so the
   total force and torque vanish. A bond broken in this step leaves its
   particles' sums; the drop of their energy is booked as released energy.

   MPI (newton_bond off): every bond of a local atom is in the rank's bond
   list, so the local sums are complete; G of the ghosts comes by forward
   communication. Energies are tallied by the owners of the particles.
------------------------------------------------------------------------- */

#include "bond_gel.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "fix_gel_bonds.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"

#include <cmath>

using namespace LAMMPS_NS;

static constexpr double MY_PI_VOL = 3.14159265358979323846;
// a star is degenerate below this fraction of the det A of an isotropic one
// with the same tr A: its stiffness tr(A^-1) K V is then at most about
// 1 / DEGENERATE times the isotropic star's (docs/physics.md)
static constexpr double DEGENERATE = 0.1;
// per-atom sums (A, U = B - A as 3 x 3 row-major, sum r0^D, sum K_v r0^D)
// of the kept bonds, then of those broken in this step
static constexpr int NPART = 20;
static constexpr int NSUM = 2 * NPART;
static constexpr int NCOEF = 9;    // G_i, 3 x 3 row-major

template <int DIM> static inline double power_dim(double r)
{
  return (DIM == 3) ? r * r * r : r * r;
}

template <int DIM> static inline double det(const double *m)
{
  if (DIM == 2) return m[0] * m[4] - m[1] * m[3];
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
      m[2] * (m[3] * m[7] - m[4] * m[6]);
}

// the cofactor matrix, d det M / d M (no division: defined for a singular M)
template <int DIM> static inline void cofactor(const double *m, double *c)
{
  if (DIM == 2) {
    c[0] = m[4];
    c[1] = -m[3];
    c[3] = -m[1];
    c[4] = m[0];
    return;
  }
  c[0] = m[4] * m[8] - m[5] * m[7];
  c[1] = m[5] * m[6] - m[3] * m[8];
  c[2] = m[3] * m[7] - m[4] * m[6];
  c[3] = m[2] * m[7] - m[1] * m[8];
  c[4] = m[0] * m[8] - m[2] * m[6];
  c[5] = m[1] * m[6] - m[0] * m[7];
  c[6] = m[1] * m[5] - m[2] * m[4];
  c[7] = m[2] * m[3] - m[0] * m[5];
  c[8] = m[0] * m[4] - m[1] * m[3];
}

/* ----------------------------------------------------------------------
   one particle from its sums s (A, U = B - A = sum_b (r_b - R_b) R_b^T,
   sum r0^D, sum K_v r0^D): energy, and G (if given) = K V theta cof(B) /
   det A; 0 for a degenerate star. theta = det(A + U) / det A - 1 expanded
   in U (2D: cof A : U + det U; 3D: also cof U : A), so that it keeps its
   relative precision at small strains
------------------------------------------------------------------------- */

template <int DIM> static double particle_energy(const double *s, double volume, double *g)
{
  if (g)
    for (int k = 0; k < NCOEF; k++) g[k] = 0.0;
  const double *a = s, *u = s + 9;
  const double tr = (a[0] + a[4] + a[8]) / DIM;
  const double deta = det<DIM>(a);
  if (!(deta > DEGENERATE * power_dim<DIM>(tr))) return 0.0;
  double ca[NCOEF] = {0.0}, cu[NCOEF] = {0.0};
  cofactor<DIM>(a, ca);
  double change = det<DIM>(u);
  for (int k = 0; k < NCOEF; k++) change += ca[k] * u[k];
  if (DIM == 3) {
    cofactor<DIM>(u, cu);
    for (int k = 0; k < NCOEF; k++) change += cu[k] * a[k];
  }
  const double theta = change / deta;
  const double kvol = s[19] / s[18] * volume;
  if (g) {
    double b[NCOEF], c[NCOEF] = {0.0};
    for (int k = 0; k < NCOEF; k++) b[k] = a[k] + u[k];
    cofactor<DIM>(b, c);
    const double scale = kvol * theta / deta;
    for (int k = 0; k < NCOEF; k++) g[k] = scale * c[k];
  }
  return 0.5 * kvol * theta * theta;
}

/* ----------------------------------------------------------------------
   before the kernel: the volumetric bonds intact at the start of the step
   (their type and reference vector from bondlist[n][0] to bondlist[n][1],
   kept for those the kernel breaks); a bond the term has not seen yet takes
   its current vector as R (the sample is made stress free: the set-up of
   its first run). The fix stores R from the smaller atom ID to the larger.
------------------------------------------------------------------------- */

template <int DIM> void BondGel::volumetric_start()
{
  const int nbondlist = neighbor->nbondlist;
  if (nbondlist > maxvolbond) {
    maxvolbond = nbondlist;
    memory->destroy(vol_type);
    memory->destroy(vol_ref);
    memory->create(vol_type, maxvolbond, "bond:vol_type");
    memory->create(vol_ref, 3 * maxvolbond, "bond:vol_ref");
  }
  int **bondlist = neighbor->bondlist;
  double **x = atom->x;
  const tagint *tag = atom->tag;
  double **ref = fix->bondref;
  for (int n = 0; n < nbondlist; n++) {
    const int type = bondlist[n][2];
    vol_type[n] = (type > 0 && kv[type] > 0.0) ? type : 0;
    if (!vol_type[n]) continue;
    const int i = bondlist[n][0], j = bondlist[n][1];
    const double sign = (tag[i] < tag[j]) ? 1.0 : -1.0;
    double *r = ref[n];
    if (r[0] == 0.0 && r[1] == 0.0 && r[2] == 0.0) {
      for (int k = 0; k < DIM; k++) r[k] = sign * (x[j][k] - x[i][k]);
      fix->store_dirty = 1;
    }
    for (int k = 0; k < 3; k++) vol_ref[3 * n + k] = sign * r[k];
  }
}

/* ----------------------------------------------------------------------
   after the kernel: sums, strains, energies (the released part of the
   bonds broken in this step), G of every atom, forces and virial
------------------------------------------------------------------------- */

template <int DIM> void BondGel::volumetric_forces()
{
  const int nlocal = atom->nlocal;
  if (atom->nmax > maxvolatom) {
    maxvolatom = atom->nmax;
    memory->destroy(vol_sum);
    memory->destroy(vol_coef);
    memory->create(vol_sum, NSUM * maxvolatom, "bond:vol_sum");
    memory->create(vol_coef, NCOEF * maxvolatom, "bond:vol_coef");
  }
  for (int a = 0; a < NSUM * nlocal; a++) vol_sum[a] = 0.0;

  const int nbondlist = neighbor->nbondlist;
  int **bondlist = neighbor->bondlist;
  const double *_noalias x = atom->x[0];
  double *_noalias f = atom->f[0];

  // the pair as listed: every value below is symmetric in i, j (R R^T, r R^T, G_i + G_j) or
  // exactly antisymmetric (r, R, the forces), so each rank of a split bond gets the same bits
  // in either order
  auto pair_of = [&](int n, int &i, int &j, double d[3]) {
    i = bondlist[n][0];
    j = bondlist[n][1];
    d[0] = x[3 * j + 0] - x[3 * i + 0];
    d[1] = x[3 * j + 1] - x[3 * i + 1];
    d[2] = (DIM == 3) ? x[3 * j + 2] - x[3 * i + 2] : 0.0;
  };

  for (int n = 0; n < nbondlist; n++) {
    const int type = vol_type[n];
    if (!type) continue;
    int i, j;
    double d[3];
    pair_of(n, i, j, d);
    const double *rr = vol_ref + 3 * n;
    const double r0d = power_dim<DIM>(sqrt(rr[0] * rr[0] + rr[1] * rr[1] + rr[2] * rr[2]));
    const int off = (bondlist[n][2] > 0) ? 0 : NPART;    // broken in this step
    for (const int a : {i, j}) {
      if (a >= nlocal) continue;
      double *s = vol_sum + NSUM * a + off;
      for (int p = 0; p < DIM; p++)
        for (int q = 0; q < DIM; q++) {
          s[3 * p + q] += rr[p] * rr[q];
          s[9 + 3 * p + q] += (d[p] - rr[p]) * rr[q];
        }
      s[18] += r0d;
      s[19] += kv[type] * r0d;
    }
  }

  // per local atom: energy after this step's breaks, the energy those
  // breaks released, and the force coefficient G
  const double *radius = atom->radius;
  double evol = 0.0, released = 0.0;
  for (int a = 0; a < nlocal; a++) {
    const double *s = vol_sum + NSUM * a;
    const double ra = radius[a];
    const double volume = (DIM == 3) ? 4.0 / 3.0 * MY_PI_VOL * ra * ra * ra : MY_PI_VOL * ra * ra;
    const double ea = particle_energy<DIM>(s, volume, vol_coef + NCOEF * a);
    if (s[NPART + 18] > 0.0) {
      double before[NPART];
      for (int k = 0; k < NPART; k++) before[k] = s[k] + s[NPART + k];
      released += particle_energy<DIM>(before, volume, nullptr) - ea;
    }
    evol += ea;
    if (eflag_atom) eatom[a] += ea;
  }
  if (eflag_global) energy += evol;
  fix->e_volumetric = evol;
  fix->e_released += released;

  comm->forward_comm(this);

  const int newton_bond = force->newton_bond;
  for (int n = 0; n < nbondlist; n++) {
    if (!vol_type[n] || bondlist[n][2] <= 0) continue;
    int i, j;
    double d[3];
    pair_of(n, i, j, d);
    // (G_i + G_j) R on i, its opposite on j
    const double *gi = vol_coef + NCOEF * i, *gj = vol_coef + NCOEF * j;
    const double *rr = vol_ref + 3 * n;
    double fv[3] = {0.0, 0.0, 0.0};
    for (int p = 0; p < DIM; p++)
      for (int q = 0; q < DIM; q++) fv[p] += (gi[3 * p + q] + gj[3 * p + q]) * rr[q];
    if (i < nlocal) {
      f[3 * i + 0] += fv[0];
      f[3 * i + 1] += fv[1];
      if (DIM == 3) f[3 * i + 2] += fv[2];
    }
    if (j < nlocal) {
      f[3 * j + 0] -= fv[0];
      f[3 * j + 1] -= fv[1];
      if (DIM == 3) f[3 * j + 2] -= fv[2];
    }
    if (evflag) ev_tally_xyz(i, j, nlocal, newton_bond, 0.0, fv[0], fv[1], fv[2], -d[0], -d[1], -d[2]);
  }
}

template void BondGel::volumetric_start<2>();
template void BondGel::volumetric_start<3>();
template void BondGel::volumetric_forces<2>();
template void BondGel::volumetric_forces<3>();

/* ----------------------------------------------------------------------
   G of the ghosts: its D x D block
------------------------------------------------------------------------- */

int BondGel::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/, int * /*pbc*/)
{
  const int dim = domain->dimension;
  int m = 0;
  for (int k = 0; k < n; k++) {
    const double *g = vol_coef + NCOEF * list[k];
    for (int p = 0; p < dim; p++)
      for (int q = 0; q < dim; q++) buf[m++] = g[3 * p + q];
  }
  return m;
}

void BondGel::unpack_forward_comm(int n, int first, double *buf)
{
  const int dim = domain->dimension;
  int m = 0;
  for (int k = 0; k < n; k++) {
    double *g = vol_coef + NCOEF * (first + k);
    for (int p = 0; p < 3; p++)
      for (int q = 0; q < 3; q++) g[3 * p + q] = (p < dim && q < dim) ? buf[m++] : 0.0;
  }
}
