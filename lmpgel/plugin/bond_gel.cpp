/* ----------------------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   Incremental bond of the hydrogel discrete element model (the paper's
   eqs 1-5). The specification is docs/physics.md; item numbers below
   ("step 2" etc.) refer to its section "One force evaluation of a bond".

   Per bond the history holds, in atom-ID orientation (i = smaller ID):
     F_n  elastic normal force (tension positive)      eq 1
     M    elastic bending moment, perpendicular to n   eq 1 (two sub-springs)
     F_s  elastic shear force, in the tangent plane    eq 2
   The two sub-springs of eq 1 are implied: F_1,2 = F_n/2 +- |M|/l_k with
   l_k = lambda 2 min(r_i, r_j), bending stiffness k_b = K_n l_k^2 / 4.

   MPI consistency (newton_bond off): a bond whose atoms live on two ranks
   is computed by both ranks; both order the pair by atom ID, so they use
   the same operands in the same order, reach the same state and break the
   bond in the same step. Counters, energy totals and break events are
   tallied only by the rank that owns the atom with the smaller ID.
------------------------------------------------------------------------- */

#include "bond_gel.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_gel_bonds.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

#if defined(__GNUC__)
#define _noalias __restrict__
#else
#define _noalias
#endif

static constexpr double DEG2RAD = 3.14159265358979323846 / 180.0;
static const char ID_FIX[] = "GEL_BONDS";

/* ----------------------------------------------------------------------
   step 2 (objectivity): X <- X - (X.n) n, then back to its old length m.
   Arithmetic arranged for a short dependency chain (this is the hot loop):
   - with d = r n and rsqinv = 1/r^2: (X.n) n = (X.d) rsqinv d, so the
     projection does not wait for sqrt and 1/r;
   - the projected length is |X'|^2 = m^2 (1 - e), e = (X.n)^2 / m^2, so the
     rescaling factor is 1/sqrt(1 - e). A bond turns little per step, e is
     tiny, and 1 + e/2 + 3e^2/8 equals 1/sqrt(1 - e) to within 5e^3/16 <
     4e-19 (below double round-off) for e < 1e-6; larger e (and the case
     X parallel to n) take the exact sqrt of m^2 / |X'|^2.
   Either way the result is that of the plain formula to round-off.
------------------------------------------------------------------------- */

static constexpr double SERIES_MAX = 1.0e-6;

template <int DIM>
static inline void rotate_into_plane(double &x, double &y, double &z, double dx, double dy,
                                     double dz, double rsqinv, double minv2)
{
  // minv2 = 1/|X|^2 (computed ahead, in pass 1), 0 if X = 0
  if (minv2 == 0.0) return;
  const double xd = (DIM == 3) ? x * dx + y * dy + z * dz : x * dx + y * dy;
  const double t = xd * rsqinv;
  x -= t * dx;
  y -= t * dy;
  if (DIM == 3) z -= t * dz;
  const double e = t * xd * minv2;
  double s;
  if (e < SERIES_MAX) {
    s = 1.0 + e * (0.5 + 0.375 * e);
  } else {
    const double p2 = (DIM == 3) ? x * x + y * y + z * z : x * x + y * y;
    if (!(p2 > 0.0)) return;    // X was parallel to n: its projection is zero
    s = sqrt(1.0 / (minv2 * p2));
  }
  x *= s;
  y *= s;
  if (DIM == 3) z *= s;
}

static inline double inverse_or_zero(double a)
{
  return (a > 0.0) ? 1.0 / a : 0.0;
}

/* ---------------------------------------------------------------------- */

BondGel::BondGel(LAMMPS *_lmp) :
    Bond(_lmp), kn(nullptr), ks(nullptr), nbond(nullptr), sbond(nullptr), etan(nullptr),
    etas(nullptr), phi(nullptr), lambda(nullptr), cn(nullptr), cs(nullptr), tanphi(nullptr),
    lam2(nullptr), half_inv_kn(nullptr), half_inv_ks(nullptr), id_fix(nullptr),
    fix(nullptr), r_estimate(nullptr)
{
  // broken bonds get type 0; neighbor lists then skip them (NTopoBondPartial)
  partial_flag = 1;
  writedata = 1;
  reinitflag = 0;
  criterion = TOTAL;
  r_estimate_done = 0;

  single_extra = 3;
  svector = new double[single_extra];

  id_fix = utils::strdup(ID_FIX);
  create_fix();
}

/* ---------------------------------------------------------------------- */

BondGel::~BondGel()
{
  delete[] svector;

  if (modify) {
    if (id_fix && modify->get_fix_by_id(id_fix)) modify->delete_fix(id_fix);
  }
  delete[] id_fix;

  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(kn);
    memory->destroy(ks);
    memory->destroy(nbond);
    memory->destroy(sbond);
    memory->destroy(etan);
    memory->destroy(etas);
    memory->destroy(phi);
    memory->destroy(lambda);
    memory->destroy(cn);
    memory->destroy(cs);
    memory->destroy(tanphi);
    memory->destroy(lam2);
    memory->destroy(half_inv_kn);
    memory->destroy(half_inv_ks);
    memory->destroy(r_estimate);
  }
}

/* ----------------------------------------------------------------------
   create fix GEL_BONDS as soon as the box exists (constructor, coeff(),
   read_restart()): early, so that it sits before user fixes in the fix
   list (it must write the history back to the atoms before any later fix
   migrates atoms in pre_exchange), and so that input scripts can refer to
   f_GEL_BONDS before the first run
------------------------------------------------------------------------- */

void BondGel::create_fix()
{
  if (!domain->box_exist || modify->get_fix_by_id(id_fix)) return;
  modify->add_fix(fmt::format("{} all GEL_BONDS", id_fix), 0);
}

/* ---------------------------------------------------------------------- */

void BondGel::allocate()
{
  allocated = 1;
  const int np1 = atom->nbondtypes + 1;

  memory->create(setflag, np1, "bond:setflag");
  for (int i = 1; i < np1; i++) setflag[i] = 0;

  memory->create(kn, np1, "bond:kn");
  memory->create(ks, np1, "bond:ks");
  memory->create(nbond, np1, "bond:nbond");
  memory->create(sbond, np1, "bond:sbond");
  memory->create(etan, np1, "bond:etan");
  memory->create(etas, np1, "bond:etas");
  memory->create(phi, np1, "bond:phi");
  memory->create(lambda, np1, "bond:lambda");
  memory->create(cn, np1, "bond:cn");
  memory->create(cs, np1, "bond:cs");
  memory->create(tanphi, np1, "bond:tanphi");
  memory->create(lam2, np1, "bond:lam2");
  memory->create(half_inv_kn, np1, "bond:half_inv_kn");
  memory->create(half_inv_ks, np1, "bond:half_inv_ks");
  memory->create(r_estimate, np1, "bond:r_estimate");
  for (int i = 0; i < np1; i++) r_estimate[i] = 0.0;
}

/* ----------------------------------------------------------------------
   constants of the kernel derived from the coefficients of type i
------------------------------------------------------------------------- */

void BondGel::derive(int i)
{
  cn[i] = etan[i] * kn[i];    // eq 3: F_n^vs = eta_n K_n v_n
  cs[i] = etas[i] * ks[i];    // eq 3: F_s^vs = eta_s K_s v_s
  tanphi[i] = tan(phi[i] * DEG2RAD);
  lam2[i] = lambda[i] * lambda[i];    // k_b = K_n l_k^2/4 = K_n lambda^2 min(r)^2
  half_inv_kn[i] = 0.5 / kn[i];
  half_inv_ks[i] = 0.5 / ks[i];
}

/* ----------------------------------------------------------------------
   bond_style gel [criterion total|spring]
------------------------------------------------------------------------- */

void BondGel::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "criterion") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "bond_style gel criterion", error);
      if (strcmp(arg[iarg + 1], "total") == 0)
        criterion = TOTAL;
      else if (strcmp(arg[iarg + 1], "spring") == 0)
        criterion = SPRING;
      else
        error->all(FLERR, "Bond style gel criterion must be 'total' or 'spring', got '{}'",
                   arg[iarg + 1]);
      iarg += 2;
    } else {
      error->all(FLERR, "Unknown bond_style gel keyword '{}' (allowed: criterion total|spring)",
                 arg[iarg]);
    }
  }
}

/* ----------------------------------------------------------------------
   bond_coeff T K_n K_s n_bond s_bond eta_n eta_s phi_degrees lambda
------------------------------------------------------------------------- */

void BondGel::coeff(int narg, char **arg)
{
  if (narg != 9)
    error->all(FLERR,
               "Incorrect number of args for bond_coeff gel: expected 9 "
               "(T K_n K_s n_bond s_bond eta_n eta_s phi_degrees lambda), got {}",
               narg);
  if (!allocated) allocate();
  create_fix();

  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);

  const double kn_one = utils::numeric(FLERR, arg[1], false, lmp);
  const double ks_one = utils::numeric(FLERR, arg[2], false, lmp);
  const double nbond_one = utils::numeric(FLERR, arg[3], false, lmp);
  const double sbond_one = utils::numeric(FLERR, arg[4], false, lmp);
  const double etan_one = utils::numeric(FLERR, arg[5], false, lmp);
  const double etas_one = utils::numeric(FLERR, arg[6], false, lmp);
  const double phi_one = utils::numeric(FLERR, arg[7], false, lmp);
  const double lambda_one = utils::numeric(FLERR, arg[8], false, lmp);

  // the negated comparisons also refuse NaN
  if (!(kn_one > 0.0)) error->all(FLERR, "Bond coeff gel: K_n must be > 0, got {}", arg[1]);
  if (!(ks_one > 0.0)) error->all(FLERR, "Bond coeff gel: K_s must be > 0, got {}", arg[2]);
  if (!(nbond_one > 0.0))
    error->all(FLERR, "Bond coeff gel: n_bond must be > 0, got {}", arg[3]);
  if (!(sbond_one > 0.0))
    error->all(FLERR, "Bond coeff gel: s_bond must be > 0, got {}", arg[4]);
  if (!(etan_one >= 0.0))
    error->all(FLERR, "Bond coeff gel: eta_n must be >= 0, got {}", arg[5]);
  if (!(etas_one >= 0.0))
    error->all(FLERR, "Bond coeff gel: eta_s must be >= 0, got {}", arg[6]);
  if (!(phi_one >= 0.0 && phi_one < 90.0))
    error->all(FLERR, "Bond coeff gel: phi_degrees must be in [0, 90), got {}", arg[7]);
  if (!(lambda_one > 0.0 && lambda_one <= 1.0))
    error->all(FLERR, "Bond coeff gel: lambda must be in (0, 1], got {}", arg[8]);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    kn[i] = kn_one;
    ks[i] = ks_one;
    nbond[i] = nbond_one;
    sbond[i] = sbond_one;
    etan[i] = etan_one;
    etas[i] = etas_one;
    phi[i] = phi_one;
    lambda[i] = lambda_one;
    derive(i);
    setflag[i] = 1;
    count++;
  }

  if (count == 0) error->all(FLERR, "Incorrect args for bond coefficients");
}

/* ---------------------------------------------------------------------- */

void BondGel::init_style()
{
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR,
               "Bond style gel requires atom attributes radius, omega and torque: "
               "use atom_style bpm/sphere or atom_style hybrid sphere bond");
  if (atom->molecular != Atom::MOLECULAR)
    error->all(FLERR, "Bond style gel cannot be used with atom style template");
  if (force->newton_bond)
    error->all(FLERR,
               "Bond style gel requires newton_bond off (use 'newton off' or 'newton on off'): "
               "both ranks of a bond split between ranks compute and break it");
  if (!comm->ghost_velocity)
    error->all(FLERR,
               "Bond style gel requires velocities of ghost atoms: use 'comm_modify vel yes'");
  if (force->bond != this)
    error->all(FLERR, "Bond style gel cannot be used as a sub-style of bond_style hybrid");

  if (force->pair && (force->special_lj[1] != 1.0 || force->special_coul[1] != 1.0) &&
      comm->me == 0)
    error->warning(FLERR,
                   "Bond style gel: special_bonds 1-2 weights are not 1.0, so bonded pairs get "
                   "no contact force, also after their bond breaks "
                   "(use 'special_bonds lj/coul 1.0 1.0 1.0' for contact in parallel)");

  // the history keeper; looked up on every init (it may have been unfixed).
  // After read_restart it was created before LAMMPS read the fix section of
  // the restart file; re-create it in place (add_fix with the same ID) so
  // that LAMMPS hands it the stored history, totals and events.
  const std::string cmd = fmt::format("{} all GEL_BONDS", id_fix);
  Fix *ifix = modify->get_fix_by_id(id_fix);
  if (!ifix)
    ifix = modify->add_fix(cmd, 0);
  else if ((modify->nfix_restart_global > 0 || modify->nfix_restart_peratom > 0) &&
           !ifix->restart_reset)
    ifix = modify->add_fix(cmd, 0);
  fix = dynamic_cast<FixGelBonds *>(ifix);
  if (!fix) error->all(FLERR, "Bond style gel: fix {} exists but is not of style GEL_BONDS", id_fix);

  r_estimate_done = 0;
}

/* ----------------------------------------------------------------------
   one evaluation of all bonds, docs/physics.md steps 1-8
   DIM: 2 or 3; SETUP: the set-up evaluation of a run (no increments,
   no breaking, nothing stored); CRIT: TOTAL or SPRING tension criterion.

   In 2D (dimension 2: z of positions and velocities, x and y of angular
   velocities, and hence z of F_s and x, y of M are all zero) the terms
   that are exactly zero are left out; the remaining arithmetic is the 3D
   arithmetic, so both give bit-identical results on 2D states.
------------------------------------------------------------------------- */

template <int DIM, int SETUP, int CRIT> void BondGel::eval()
{
  const int nbondlist = neighbor->nbondlist;
  if (nbondlist == 0) return;

  // flat views of the per-atom arrays (LAMMPS allocates them contiguously):
  // one load per access instead of a pointer load plus a data load
  const double *_noalias x = atom->x[0];
  const double *_noalias v = atom->v[0];
  const double *_noalias omega = atom->omega[0];
  double *_noalias f = atom->f[0];
  double *_noalias torque = atom->torque[0];
  const double *_noalias radius = atom->radius;
  const tagint *_noalias tag = atom->tag;
  int **bondlist = neighbor->bondlist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  const double dt = update->dt;
  double *_noalias bondstore = fix->bondstore[0];
  const int eflag = eflag_either;
  constexpr int NH = FixGelBonds::NHIST;
  // per-type constants as local pointers (not re-read through 'this')
  const double *_noalias kn_ = kn;
  const double *_noalias ks_ = ks;
  const double *_noalias lam2_ = lam2;
  const double *_noalias cn_ = cn;
  const double *_noalias cs_ = cs;
  const double *_noalias nbond_ = nbond;
  const double *_noalias sbond_ = sbond;
  const double *_noalias tanphi_ = tanphi;
  const double *_noalias hkn_ = half_inv_kn;
  const double *_noalias hks_ = half_inv_ks;

  double dissipated = 0.0;

  // Two passes over blocks of bonds. Pass 1 does the divisions and the
  // sqrt (long-latency operations that everything else waits for) in a
  // short loop body, so that the CPU overlaps many bonds; pass 2 does the
  // rest with their results at hand.
  constexpr int BLOCK = 128;
  int blk_n[BLOCK], blk_i[BLOCK], blk_j[BLOCK];
  double blk_d[BLOCK][3], blk_rinv[BLOCK], blk_rsqinv[BLOCK];
  double blk_sinv[BLOCK], blk_minv[BLOCK];    // 1/|F_s|^2, 1/|M|^2 (or 0)

  for (int n0 = 0; n0 < nbondlist; n0 += BLOCK) {
    const int n1 = (n0 + BLOCK < nbondlist) ? n0 + BLOCK : nbondlist;

    // ---- pass 1: pair order and geometry (step 1)
    int nblk = 0;
    for (int n = n0; n < n1; n++) {
      const int *bond = bondlist[n];
      if (bond[2] <= 0) continue;
      // atom-ID order: i has the smaller ID (same operands on both ranks);
      // branch-free, since after atom sorting the swap is a coin toss
      const int a = bond[0];
      const int b = bond[1];
      const bool swap = tag[b] < tag[a];
      const int i = swap ? b : a;
      const int j = swap ? a : b;
      // d = x_j - x_i (closest image, as in the bond list)
      const double dx = x[3 * j + 0] - x[3 * i + 0];
      const double dy = x[3 * j + 1] - x[3 * i + 1];
      const double dz = (DIM == 3) ? x[3 * j + 2] - x[3 * i + 2] : 0.0;
      const double rsq = (DIM == 3) ? dx * dx + dy * dy + dz * dz : dx * dx + dy * dy;
      const double *h = &bondstore[NH * n];
      blk_n[nblk] = n;
      blk_i[nblk] = i;
      blk_j[nblk] = j;
      blk_d[nblk][0] = dx;
      blk_d[nblk][1] = dy;
      blk_d[nblk][2] = dz;
      // 1/r^2, 1/|F_s|^2 and (3D) 1/|M|^2 from a single division of their
      // product (0 for a zero vector); separate divisions if the product
      // could leave the normal range
      const double s2 = (DIM == 3) ? h[4] * h[4] + h[5] * h[5] + h[6] * h[6] : h[4] * h[4] + h[5] * h[5];
      const double m2 = (DIM == 3) ? h[1] * h[1] + h[2] * h[2] + h[3] * h[3] : 0.0;
      const double ps = (s2 > 0.0) ? s2 : 1.0;
      const double pm = (m2 > 0.0) ? m2 : 1.0;
      const double prod = rsq * ps * pm;
      double rsqinv, sinv, minv;
      if (prod > 1.0e-250 && prod < 1.0e250) {
        const double inv = 1.0 / prod;
        rsqinv = ps * pm * inv;
        sinv = (s2 > 0.0) ? rsq * pm * inv : 0.0;
        minv = (m2 > 0.0) ? rsq * ps * inv : 0.0;
      } else {
        rsqinv = 1.0 / rsq;
        sinv = inverse_or_zero(s2);
        minv = inverse_or_zero(m2);
      }
      blk_rsqinv[nblk] = rsqinv;
      blk_rinv[nblk] = sqrt(rsqinv);
      blk_sinv[nblk] = sinv;
      blk_minv[nblk] = minv;
      nblk++;
    }

    // ---- pass 2: steps 2-8
    for (int k = 0; k < nblk; k++) {
      const int n = blk_n[k];
      const int i = blk_i[k];
      const int j = blk_j[k];
      const int type = bondlist[n][2];
      const double kn_t = kn_[type], ks_t = ks_[type], lam2_t = lam2_[type];
      const double cn_t = cn_[type], cs_t = cs_[type];
      const double dx = blk_d[k][0];
      const double dy = blk_d[k][1];
      const double dz = blk_d[k][2];
      const double rsqinv = blk_rsqinv[k];
      const double rinv = blk_rinv[k];
      const double nx = dx * rinv;
      const double ny = dy * rinv;
      const double nz = dz * rinv;
      const double ri = radius[i];
      const double rj = radius[j];
      const double *wi = &omega[3 * i];
      const double *wj = &omega[3 * j];
      double *h = &bondstore[NH * n];

      // v_rel = (v_j - v_i) - (r_i w_i + r_j w_j) x n; v_n = v_rel.n; v_s = v_rel - v_n n
      double vrx, vry, vrz, vn;
      if constexpr (DIM == 3) {
        const double ax = ri * wi[0] + rj * wj[0];
        const double ay = ri * wi[1] + rj * wj[1];
        const double az = ri * wi[2] + rj * wj[2];
        vrx = v[3 * j + 0] - v[3 * i + 0] - (ay * nz - az * ny);
        vry = v[3 * j + 1] - v[3 * i + 1] - (az * nx - ax * nz);
        vrz = v[3 * j + 2] - v[3 * i + 2] - (ax * ny - ay * nx);
        vn = vrx * nx + vry * ny + vrz * nz;
      } else {
        const double az = ri * wi[2] + rj * wj[2];
        vrx = v[3 * j + 0] - v[3 * i + 0] - (-(az * ny));
        vry = v[3 * j + 1] - v[3 * i + 1] - (az * nx);
        vrz = 0.0;
        vn = vrx * nx + vry * ny;
      }
      const double vsx = vrx - vn * nx;
      const double vsy = vry - vn * ny;
      const double vsz = (DIM == 3) ? vrz - vn * nz : 0.0;

      double fn = h[0];
      double mx = 0.0, my = 0.0, mz = h[3];
      double sx = h[4], sy = h[5], sz = 0.0;
      if constexpr (DIM == 3) {
        mx = h[1];
        my = h[2];
        sz = h[6];
      }

      // step 2: objectivity, stored vectors into the current frame
      // (2D: M has z only and n lies in the plane, so M is unchanged)
      rotate_into_plane<DIM>(sx, sy, sz, dx, dy, dz, rsqinv, blk_sinv[k]);
      if constexpr (DIM == 3) rotate_into_plane<DIM>(mx, my, mz, dx, dy, dz, rsqinv, blk_minv[k]);

      const double rmin = (ri < rj) ? ri : rj;
      const double rmin2 = rmin * rmin;
      const double kb = kn_t * lam2_t * rmin2;    // K_n l_k^2 / 4

      if constexpr (!SETUP) {
        // step 3: increments, eq 1 (normal, bending) and eq 2 (shear)
        fn += kn_t * vn * dt;
        if constexpr (DIM == 3) {
          const double wrx = wj[0] - wi[0];
          const double wry = wj[1] - wi[1];
          const double wrz = wj[2] - wi[2];
          const double wn = wrx * nx + wry * ny + wrz * nz;
          mx += kb * (wrx - wn * nx) * dt;
          my += kb * (wry - wn * ny) * dt;
          mz += kb * (wrz - wn * nz) * dt;
          sz += ks_t * vsz * dt;
        } else {
          mz += kb * (wj[2] - wi[2]) * dt;
        }
        sx += ks_t * vsx * dt;
        sy += ks_t * vsy * dt;

        // step 4: breaking, eq 4 (tension, tested first) then eq 5 (shear)
        const double m2 = (DIM == 3) ? mx * mx + my * my + mz * mz : mz * mz;
        const double s2 = (DIM == 3) ? sx * sx + sy * sy + sz * sz : sx * sx + sy * sy;
        int mode = 0;
        if constexpr (CRIT == TOTAL) {
          if (fn >= nbond_[type]) mode = FixGelBonds::TENSION;
        } else {
          // max(F_1, F_2) = F_n/2 + |M|/l_k >= n_bond/2  <=>  |M| >= lambda rmin (n_bond - F_n)
          const double rest = nbond_[type] - fn;
          if (rest <= 0.0 || m2 >= lam2_t * rmin2 * rest * rest) mode = FixGelBonds::TENSION;
        }
        if (!mode) {
          // |F_s| >= s_bond - F_n tan(phi)
          const double strength = sbond_[type] - fn * tanphi_[type];
          if (strength <= 0.0 || s2 >= strength * strength) mode = FixGelBonds::SHEAR;
        }
        if (mode) {
          const double energy = fn * fn * hkn_[type] + 0.5 * m2 / kb + s2 * hks_[type];
          const double xmid[3] = {x[3 * i + 0] + 0.5 * dx, x[3 * i + 1] + 0.5 * dy,
                                  x[3 * i + 2] + 0.5 * dz};
          fix->break_bond(n, mode, energy, i < nlocal, xmid, tag[i], tag[j]);
          continue;
        }

        h[0] = fn;
        h[3] = mz;
        h[4] = sx;
        h[5] = sy;
        if constexpr (DIM == 3) {
          h[1] = mx;
          h[2] = my;
          h[6] = sz;
        }
      }

      // step 5: Kelvin-Voigt dashpots, eq 3
      const double fnv = cn_t * vn;
      const double tn = fn + fnv;
      const double tx = sx + cs_t * vsx;
      const double ty = sy + cs_t * vsy;
      const double tz = (DIM == 3) ? sz + cs_t * vsz : 0.0;
      if (!SETUP && i < nlocal) {
        const double vs2 = (DIM == 3) ? vsx * vsx + vsy * vsy + vsz * vsz : vsx * vsx + vsy * vsy;
        dissipated += (fnv * vn + cs_t * vs2) * dt;
      }

      // step 6: f_i = N n + S = -f_j; t_i = r_i n x S + M; t_j = r_j n x S - M
      const double fx = tn * nx + tx;
      const double fy = tn * ny + ty;
      const double fz = (DIM == 3) ? tn * nz + tz : 0.0;
      const double cz = nx * ty - ny * tx;

      if (i < nlocal) {
        f[3 * i + 0] += fx;
        f[3 * i + 1] += fy;
        torque[3 * i + 2] += ri * cz + mz;
        if constexpr (DIM == 3) {
          f[3 * i + 2] += fz;
          torque[3 * i + 0] += ri * (ny * tz - nz * ty) + mx;
          torque[3 * i + 1] += ri * (nz * tx - nx * tz) + my;
        }
      }
      if (j < nlocal) {
        f[3 * j + 0] -= fx;
        f[3 * j + 1] -= fy;
        torque[3 * j + 2] += rj * cz - mz;
        if constexpr (DIM == 3) {
          f[3 * j + 2] -= fz;
          torque[3 * j + 0] += rj * (ny * tz - nz * ty) - mx;
          torque[3 * j + 1] += rj * (nz * tx - nx * tz) - my;
        }
      }

      // step 7: strain energy; virial of f_i at separation x_i - x_j
      if (evflag) {
        double ebond = 0.0;
        if (eflag)
          ebond = fn * fn * hkn_[type] + 0.5 * (mx * mx + my * my + mz * mz) / kb +
              (sx * sx + sy * sy + sz * sz) * hks_[type];
        ev_tally_xyz(i, j, nlocal, newton_bond, ebond, fx, fy, fz, -dx, -dy, -dz);
      }
    }    // pass 2
  }      // blocks

  // step 8: dissipated energy (released energy is tallied in break_bond)
  if (!SETUP) {
    fix->e_dissipated += dissipated;
    fix->store_dirty = 1;
  }
}

/* ---------------------------------------------------------------------- */

void BondGel::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  if (!fix || !fix->store_valid || fix->nstore != neighbor->nbondlist)
    error->one(FLERR, "Bond style gel: bond history is out of date with the bond list");

  const int setup = update->setupflag;
  const int dim = domain->dimension;

  if (criterion == TOTAL) {
    if (dim == 3) {
      if (setup) eval<3, 1, TOTAL>(); else eval<3, 0, TOTAL>();
    } else {
      if (setup) eval<2, 1, TOTAL>(); else eval<2, 0, TOTAL>();
    }
  } else {
    if (dim == 3) {
      if (setup) eval<3, 1, SPRING>(); else eval<3, 0, SPRING>();
    } else {
      if (setup) eval<2, 1, SPRING>(); else eval<2, 0, SPRING>();
    }
  }
}

/* ----------------------------------------------------------------------
   used by Comm only, for its warning "communication cutoff is shorter
   than a bond length based estimate": the largest current length of a
   bond of this type (an incremental bond has no rest length), divided by
   the factor 1.5 that Comm applies with newton_bond off. Estimated once
   per run from bonds whose both atoms are known on a rank.
------------------------------------------------------------------------- */

double BondGel::equilibrium_distance(int i)
{
  if (!r_estimate_done && allocated) {
    const int ntypes = atom->nbondtypes;
    double *rmax = new double[ntypes + 1];
    for (int t = 0; t <= ntypes; t++) rmax[t] = 0.0;

    double **x = atom->x;
    for (int a = 0; a < atom->nlocal; a++) {
      for (int m = 0; m < atom->num_bond[a]; m++) {
        const int type = atom->bond_type[a][m];
        if (type <= 0 || type > ntypes) continue;
        const int b = atom->map(atom->bond_atom[a][m]);
        if (b < 0) continue;
        double delx = x[a][0] - x[b][0];
        double dely = x[a][1] - x[b][1];
        double delz = x[a][2] - x[b][2];
        domain->minimum_image(FLERR, delx, dely, delz);
        const double r = sqrt(delx * delx + dely * dely + delz * delz);
        if (r > rmax[type]) rmax[type] = r;
      }
    }
    MPI_Allreduce(rmax, r_estimate, ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
    delete[] rmax;
    r_estimate_done = 1;
  }
  if (!allocated) return 0.0;
  return r_estimate[i] / 1.5;
}

/* ----------------------------------------------------------------------
   proc 0 writes coefficients and settings to the restart file
------------------------------------------------------------------------- */

void BondGel::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  const int n = atom->nbondtypes;
  fwrite(&kn[1], sizeof(double), n, fp);
  fwrite(&ks[1], sizeof(double), n, fp);
  fwrite(&nbond[1], sizeof(double), n, fp);
  fwrite(&sbond[1], sizeof(double), n, fp);
  fwrite(&etan[1], sizeof(double), n, fp);
  fwrite(&etas[1], sizeof(double), n, fp);
  fwrite(&phi[1], sizeof(double), n, fp);
  fwrite(&lambda[1], sizeof(double), n, fp);
}

/* ----------------------------------------------------------------------
   proc 0 reads coefficients and settings from the restart file, bcasts
------------------------------------------------------------------------- */

void BondGel::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();

  const int n = atom->nbondtypes;
  double *arrays[8] = {kn, ks, nbond, sbond, etan, etas, phi, lambda};
  for (auto *a : arrays) {
    if (comm->me == 0) utils::sfread(FLERR, &a[1], sizeof(double), n, fp, nullptr, error);
    MPI_Bcast(&a[1], n, MPI_DOUBLE, 0, world);
  }
  for (int i = 1; i <= n; i++) {
    derive(i);
    setflag[i] = 1;
  }
  create_fix();
}

/* ---------------------------------------------------------------------- */

void BondGel::write_restart_settings(FILE *fp)
{
  fwrite(&criterion, sizeof(int), 1, fp);
}

void BondGel::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) utils::sfread(FLERR, &criterion, sizeof(int), 1, fp, nullptr, error);
  MPI_Bcast(&criterion, 1, MPI_INT, 0, world);
}

/* ----------------------------------------------------------------------
   proc 0 writes the Bond Coeffs section of a data file
------------------------------------------------------------------------- */

void BondGel::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nbondtypes; i++)
    utils::print(fp, "{} {} {} {} {} {} {} {} {}\n", i, kn[i], ks[i], nbond[i], sbond[i], etan[i],
                 etas[i], phi[i], lambda[i]);
}

/* ----------------------------------------------------------------------
   for compute bond/local: the state of the bond between local atom i and
   atom j as stored at the last force evaluation.
   fforce * (x_i - x_j) = elastic normal force on i (LAMMPS convention, so
   'force' = -F_n: negative in tension, like bond_style harmonic);
   returns the strain energy (step 7); svector = F_n, |F_s|, |M|.
------------------------------------------------------------------------- */

double BondGel::single(int type, double rsq, int i, int j, double &fforce)
{
  fforce = 0.0;
  svector[0] = svector[1] = svector[2] = 0.0;
  if (type <= 0 || !fix) return 0.0;

  const double *h = nullptr;
  if (i < atom->nlocal) h = fix->atom_history(i, atom->tag[j]);
  if (!h && j < atom->nlocal) h = fix->atom_history(j, atom->tag[i]);
  if (!h) return 0.0;

  const double fn = h[0];
  const double m2 = h[1] * h[1] + h[2] * h[2] + h[3] * h[3];
  const double s2 = h[4] * h[4] + h[5] * h[5] + h[6] * h[6];
  const double ri = atom->radius[i];
  const double rj = atom->radius[j];
  const double rmin = (ri < rj) ? ri : rj;
  const double kb = kn[type] * lam2[type] * rmin * rmin;

  if (rsq > 0.0) fforce = -fn / sqrt(rsq);
  svector[0] = fn;
  svector[1] = sqrt(s2);
  svector[2] = sqrt(m2);

  return fn * fn * half_inv_kn[type] + 0.5 * m2 / kb + s2 * half_inv_ks[type];
}

/* ---------------------------------------------------------------------- */

double BondGel::memory_usage()
{
  double bytes = Bond::memory_usage();
  if (allocated) bytes += 16.0 * (atom->nbondtypes + 1) * sizeof(double);
  return bytes;
}
