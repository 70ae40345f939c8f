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
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

/* ----------------------------------------------------------------------
   two bonds at a time: a vector of 2 doubles (SSE2 on x86-64; GCC/Clang
   vector extensions elsewhere), lane-wise IEEE operations, no FMA
------------------------------------------------------------------------- */

typedef double v2d __attribute__((vector_size(16)));
typedef long long v2m __attribute__((vector_size(16)));    // lane masks (0 or -1)

static inline v2d bc(double a)
{
  return v2d{a, a};
}

// lane masks are v2d bit patterns (all ones or all zeros per lane)
#if defined(__SSE2__)
static inline int movemask(v2d m)
{
  return _mm_movemask_pd((__m128d) m);
}
static inline v2d vsqrt(v2d a)
{
  return (v2d) _mm_sqrt_pd((__m128d) a);
}
static inline v2d lt(v2d a, v2d b)
{
  return (v2d) _mm_cmplt_pd((__m128d) a, (__m128d) b);
}
static inline v2d le(v2d a, v2d b)
{
  return (v2d) _mm_cmple_pd((__m128d) a, (__m128d) b);
}
static inline v2d ne(v2d a, v2d b)
{
  return (v2d) _mm_cmpneq_pd((__m128d) a, (__m128d) b);
}
static inline v2d mand(v2d m, v2d a)
{
  return (v2d) _mm_and_pd((__m128d) m, (__m128d) a);
}
static inline v2d mor(v2d m, v2d a)
{
  return (v2d) _mm_or_pd((__m128d) m, (__m128d) a);
}
static inline v2d mandnot(v2d m, v2d a)    // ~m & a
{
  return (v2d) _mm_andnot_pd((__m128d) m, (__m128d) a);
}
#else
static inline int movemask(v2d m)
{
  const v2m b = (v2m) m;
  return (b[0] ? 1 : 0) | (b[1] ? 2 : 0);
}
static inline v2d vsqrt(v2d a)
{
  return v2d{sqrt(a[0]), sqrt(a[1])};
}
static inline v2d lt(v2d a, v2d b)
{
  return (v2d) (v2m) (a < b);
}
static inline v2d le(v2d a, v2d b)
{
  return (v2d) (v2m) (a <= b);
}
static inline v2d ne(v2d a, v2d b)
{
  return (v2d) (v2m) (a != b);
}
static inline v2d mand(v2d m, v2d a)
{
  return (v2d) ((v2m) m & (v2m) a);
}
static inline v2d mor(v2d m, v2d a)
{
  return (v2d) ((v2m) m | (v2m) a);
}
static inline v2d mandnot(v2d m, v2d a)
{
  return (v2d) (~(v2m) m & (v2m) a);
}
#endif
// m ? a : b, lane-wise
static inline v2d vsel(v2d m, v2d a, v2d b)
{
  return mor(mand(m, a), mandnot(m, b));
}

// unaligned load/store of 2 doubles; x/y of lane 0 and of lane 1
static inline v2d load2(const double *p)
{
  v2d a;
  memcpy(&a, p, sizeof(a));
  return a;
}

static inline void store2(double *p, v2d a)
{
  memcpy(p, &a, sizeof(a));
}

static inline v2d lo2(v2d a, v2d b)
{
  return v2d{a[0], b[0]};
}

static inline v2d hi2(v2d a, v2d b)
{
  return v2d{a[1], b[1]};
}

// the lanes of rotate_pair in 'redo' done again by the scalar function,
// from the original vector (x0, y0, z0); out of line, it is rarely needed
template <int DIM>
__attribute__((noinline, cold)) static void rotate_redo(int redo, v2d &x, v2d &y, v2d &z,
                                                        const v2d &x0, const v2d &y0,
                                                        const v2d &z0, const v2d &dx,
                                                        const v2d &dy, const v2d &dz,
                                                        const v2d &rsqinv, const v2d &minv2)
{
  for (int L = 0; L < 2; L++) {
    if (!(redo & (1 << L))) continue;
    double a = x0[L], b = y0[L], c = z0[L];
    rotate_into_plane<DIM>(a, b, c, dx[L], dy[L], dz[L], rsqinv[L], minv2[L]);
    x[L] = a;
    y[L] = b;
    if (DIM == 3) z[L] = c;
  }
}

// rotate_into_plane for two bonds: the series in both lanes, a zero
// vector left as it is; a lane with e >= SERIES_MAX (or NaN) is redone by
// the scalar function
template <int DIM>
static inline void rotate_pair(v2d &x, v2d &y, v2d &z, v2d dx, v2d dy, v2d dz, v2d rsqinv,
                               v2d minv2)
{
  const v2d x0 = x, y0 = y, z0 = z;
  const v2d xd = (DIM == 3) ? x * dx + y * dy + z * dz : x * dx + y * dy;
  const v2d t = xd * rsqinv;
  const v2d e = t * xd * minv2;
  const v2d s = bc(1.0) + e * (bc(0.5) + bc(0.375) * e);
  const v2d nonzero = ne(minv2, bc(0.0));
  x = vsel(nonzero, (x - t * dx) * s, x0);
  y = vsel(nonzero, (y - t * dy) * s, y0);
  if (DIM == 3) z = vsel(nonzero, (z - t * dz) * s, z0);
  const int redo = movemask(mandnot(lt(e, bc(SERIES_MAX)), nonzero));
  if (__builtin_expect(redo != 0, 0))
    rotate_redo<DIM>(redo, x, y, z, x0, y0, z0, dx, dy, dz, rsqinv, minv2);
}

// 1/r^2, 1/|F_s|^2, 1/|M|^2 of the lanes not in 'inrange' by separate
// divisions; out of line, it is rarely needed
template <int DIM>
__attribute__((noinline, cold)) static void reciprocals_redo(int inrange, v2d &rsqinv,
                                                             v2d &sinv, v2d &minv,
                                                             const v2d &rsq, const v2d &s2,
                                                             const v2d &m2)
{
  for (int L = 0; L < 2; L++) {
    if (inrange & (1 << L)) continue;
    rsqinv[L] = 1.0 / rsq[L];
    sinv[L] = inverse_or_zero(s2[L]);
    if (DIM == 3) minv[L] = inverse_or_zero(m2[L]);
  }
}

// mode and released energy (step 7 with the state of this step) of the
// lanes in 'brk' that break; out of line, it is rarely needed
__attribute__((noinline, cold)) static void break_info(int brk, int ten, const v2d &fn,
                                                       const v2d &m2, const v2d &s2,
                                                       const v2d &kb, const int *type,
                                                       const double *hkn, const double *hks,
                                                       int *mode, double *energy)
{
  for (int L = 0; L < 2; L++) {
    if (!(brk & (1 << L))) continue;
    mode[L] = (ten & (1 << L)) ? FixGelBonds::TENSION : FixGelBonds::SHEAR;
    energy[L] = fn[L] * fn[L] * hkn[type[L]] + 0.5 * m2[L] / kb[L] + s2[L] * hks[type[L]];
  }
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
   no breaking, nothing stored); CRIT: TOTAL or SPRING tension criterion;
   ONE: a single bond type (its constants are hoisted out of the loop).

   In 2D (dimension 2: z of positions and velocities, x and y of angular
   velocities, and hence z of F_s and x, y of M are all zero) the terms
   that are exactly zero are left out; the remaining arithmetic is the 3D
   arithmetic, so both give bit-identical results on 2D states.

   Bonds are computed two at a time, one per lane of a 2-double SIMD
   vector (SSE2, the x86-64 baseline). Each lane does exactly the scalar
   IEEE operations of one bond, in the order written, so the results are
   those of a one-bond-at-a-time loop. Rare cases (a stored vector that is
   zero or turned by more than ~1e-3 rad, a product out of range for the
   shared division, a bond that breaks) are finished lane by lane in
   scalar code. Forces, torques, the dissipated energy and the energy and
   virial tallies are accumulated one bond at a time, in bond-list order.
------------------------------------------------------------------------- */

template <int DIM, int SETUP, int CRIT, int ONE> void BondGel::eval()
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
  const int evf = evflag;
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

  const v2d one = bc(1.0);
  const v2d vdt = bc(dt);
  // the constants of type 1 (used for all bonds if ONE)
  const v2d kn1 = bc(kn_[1]), ks1 = bc(ks_[1]), lam21 = bc(lam2_[1]), cn1 = bc(cn_[1]),
            cs1 = bc(cs_[1]), nbond1 = bc(nbond_[1]), sbond1 = bc(sbond_[1]),
            tanphi1 = bc(tanphi_[1]);

  double dissipated = 0.0;

  // Per block of bonds: pass 1 lists the intact bonds in atom-ID order,
  // pass 2 does the divisions and sqrt (long-latency operations that
  // everything else waits for) in a short loop body, so that the CPU
  // overlaps many bonds, pass 3 does the rest with their results at hand.
  constexpr int BLOCK = 128;
  int blk_n[BLOCK + 1], blk_i[BLOCK + 1], blk_j[BLOCK + 1], blk_t[BLOCK + 1];
  v2d g_dx[BLOCK / 2 + 1], g_dy[BLOCK / 2 + 1], g_dz[BLOCK / 2 + 1], g_rinv[BLOCK / 2 + 1],
      g_rsqinv[BLOCK / 2 + 1], g_sinv[BLOCK / 2 + 1], g_minv[BLOCK / 2 + 1];
  // results of pass 3 per bond (o_f, o_ti, o_tj: x and y of one bond)
  v2d o_f[BLOCK + 2], o_ti[BLOCK + 2], o_tj[BLOCK + 2];
  alignas(16) double o_tiz[BLOCK + 2], o_tjz[BLOCK + 2], o_fz[BLOCK + 2], o_diss[BLOCK + 2],
      o_ebond[BLOCK + 2], o_energy[BLOCK + 2];
  int o_brk[BLOCK / 2 + 1], o_mode[BLOCK + 2];

  for (int n0 = 0; n0 < nbondlist; n0 += BLOCK) {
    const int n1 = (n0 + BLOCK < nbondlist) ? n0 + BLOCK : nbondlist;

    // ---- pass 1: intact bonds, pair order (step 1)
    int nblk = 0;
    for (int n = n0; n < n1; n++) {
      const int *bond = bondlist[n];
      const int type = bond[2];
      if (type <= 0) continue;
      // atom-ID order: i has the smaller ID (same operands on both ranks);
      // branch-free, since after atom sorting the swap is a coin toss
      const int a = bond[0];
      const int b = bond[1];
      const bool swap = tag[b] < tag[a];
      blk_n[nblk] = n;
      blk_i[nblk] = swap ? b : a;
      blk_j[nblk] = swap ? a : b;
      blk_t[nblk] = type;
      nblk++;
    }
    if (nblk == 0) continue;
    // an odd count: the last lane computes a copy of the last bond, unused
    blk_n[nblk] = blk_n[nblk - 1];
    blk_i[nblk] = blk_i[nblk - 1];
    blk_j[nblk] = blk_j[nblk - 1];
    blk_t[nblk] = blk_t[nblk - 1];
    const int npair = (nblk + 1) / 2;
    int anybrk = 0;

    // ---- pass 2: geometry (step 1) and the reciprocals
    for (int p = 0; p < npair; p++) {
      const int k = 2 * p;
      const int iA = 3 * blk_i[k], iB = 3 * blk_i[k + 1];
      const int jA = 3 * blk_j[k], jB = 3 * blk_j[k + 1];
      const double *hA = &bondstore[NH * blk_n[k]];
      const double *hB = &bondstore[NH * blk_n[k + 1]];
      // d = x_j - x_i (closest image, as in the bond list)
      const v2d dx = v2d{x[jA + 0], x[jB + 0]} - v2d{x[iA + 0], x[iB + 0]};
      const v2d dy = v2d{x[jA + 1], x[jB + 1]} - v2d{x[iA + 1], x[iB + 1]};
      v2d dz = bc(0.0), rsq;
      if constexpr (DIM == 3) {
        dz = v2d{x[jA + 2], x[jB + 2]} - v2d{x[iA + 2], x[iB + 2]};
        rsq = dx * dx + dy * dy + dz * dz;
      } else {
        rsq = dx * dx + dy * dy;
      }
      // 1/r^2, 1/|F_s|^2 and (3D) 1/|M|^2 from a single division of their
      // product (0 for a zero vector); separate divisions if the product
      // could leave the normal range
      const v2d s0 = v2d{hA[4], hB[4]}, s1 = v2d{hA[5], hB[5]};
      v2d s2, m2 = bc(0.0);
      if constexpr (DIM == 3) {
        const v2d s3 = v2d{hA[6], hB[6]};
        s2 = s0 * s0 + s1 * s1 + s3 * s3;
        const v2d m0 = v2d{hA[1], hB[1]}, m1 = v2d{hA[2], hB[2]}, m3 = v2d{hA[3], hB[3]};
        m2 = m0 * m0 + m1 * m1 + m3 * m3;
      } else {
        s2 = s0 * s0 + s1 * s1;
      }
      const v2d spos = lt(bc(0.0), s2);
      const v2d ps = vsel(spos, s2, one);
      v2d rsqinv, sinv, minv = bc(0.0);
      v2d prod;
      v2d inv;
      if constexpr (DIM == 3) {
        const v2d mpos = lt(bc(0.0), m2);
        const v2d pm = vsel(mpos, m2, one);
        prod = rsq * ps * pm;
        inv = one / prod;
        rsqinv = ps * pm * inv;
        sinv = mand(spos, rsq * pm * inv);
        minv = mand(mpos, rsq * ps * inv);
      } else {
        // pm = 1: the products with it are exact and left out
        prod = rsq * ps;
        inv = one / prod;
        rsqinv = ps * inv;
        sinv = mand(spos, rsq * inv);
      }
      const int inrange = movemask(mand(lt(bc(1.0e-250), prod), lt(prod, bc(1.0e250))));
      if (__builtin_expect(inrange != 3, 0))
        reciprocals_redo<DIM>(inrange, rsqinv, sinv, minv, rsq, s2, m2);
      g_dx[p] = dx;
      g_dy[p] = dy;
      if constexpr (DIM == 3) g_dz[p] = dz;
      g_rsqinv[p] = rsqinv;
      g_rinv[p] = vsqrt(rsqinv);
      g_sinv[p] = sinv;
      if constexpr (DIM == 3) g_minv[p] = minv;
    }

    // ---- pass 3: steps 2-7 for two bonds at a time; the new history is
    // stored (a bond that breaks has it cleared by break_bond in pass 4)
    for (int p = 0; p < npair; p++) {
      const int k = 2 * p;
      const int iA = blk_i[k], iB = blk_i[k + 1];
      const int jA = blk_j[k], jB = blk_j[k + 1];
      double *hA = &bondstore[NH * blk_n[k]];
      double *hB = &bondstore[NH * blk_n[k + 1]];

      v2d kn_t, ks_t, lam2_t, cn_t, cs_t, nbond_t, sbond_t, tanphi_t;
      if constexpr (ONE) {
        kn_t = kn1;
        ks_t = ks1;
        lam2_t = lam21;
        cn_t = cn1;
        cs_t = cs1;
        nbond_t = nbond1;
        sbond_t = sbond1;
        tanphi_t = tanphi1;
      } else {
        const int tA = blk_t[k], tB = blk_t[k + 1];
        kn_t = v2d{kn_[tA], kn_[tB]};
        ks_t = v2d{ks_[tA], ks_[tB]};
        lam2_t = v2d{lam2_[tA], lam2_[tB]};
        cn_t = v2d{cn_[tA], cn_[tB]};
        cs_t = v2d{cs_[tA], cs_[tB]};
        nbond_t = v2d{nbond_[tA], nbond_[tB]};
        sbond_t = v2d{sbond_[tA], sbond_[tB]};
        tanphi_t = v2d{tanphi_[tA], tanphi_[tB]};
      }

      const v2d dx = g_dx[p];
      const v2d dy = g_dy[p];
      const v2d dz = (DIM == 3) ? g_dz[p] : bc(0.0);
      const v2d rsqinv = g_rsqinv[p];
      const v2d rinv = g_rinv[p];
      const v2d nx = dx * rinv;
      const v2d ny = dy * rinv;
      const v2d nz = dz * rinv;
      const v2d ri = v2d{radius[iA], radius[iB]};
      const v2d rj = v2d{radius[jA], radius[jB]};
      const int iA3 = 3 * iA, iB3 = 3 * iB, jA3 = 3 * jA, jB3 = 3 * jB;
      const v2d wiz = v2d{omega[iA3 + 2], omega[iB3 + 2]};
      const v2d wjz = v2d{omega[jA3 + 2], omega[jB3 + 2]};

      // v_rel = (v_j - v_i) - (r_i w_i + r_j w_j) x n; v_n = v_rel.n; v_s = v_rel - v_n n
      const v2d dvx = v2d{v[jA3 + 0], v[jB3 + 0]} - v2d{v[iA3 + 0], v[iB3 + 0]};
      const v2d dvy = v2d{v[jA3 + 1], v[jB3 + 1]} - v2d{v[iA3 + 1], v[iB3 + 1]};
      v2d vrx, vry, vrz, vn, wix, wiy, wjx, wjy;
      if constexpr (DIM == 3) {
        wix = v2d{omega[iA3 + 0], omega[iB3 + 0]};
        wiy = v2d{omega[iA3 + 1], omega[iB3 + 1]};
        wjx = v2d{omega[jA3 + 0], omega[jB3 + 0]};
        wjy = v2d{omega[jA3 + 1], omega[jB3 + 1]};
        const v2d dvz = v2d{v[jA3 + 2], v[jB3 + 2]} - v2d{v[iA3 + 2], v[iB3 + 2]};
        const v2d ax = ri * wix + rj * wjx;
        const v2d ay = ri * wiy + rj * wjy;
        const v2d az = ri * wiz + rj * wjz;
        vrx = dvx - (ay * nz - az * ny);
        vry = dvy - (az * nx - ax * nz);
        vrz = dvz - (ax * ny - ay * nx);
        vn = vrx * nx + vry * ny + vrz * nz;
      } else {
        const v2d az = ri * wiz + rj * wjz;
        vrx = dvx - (-(az * ny));
        vry = dvy - (az * nx);
        vrz = bc(0.0);
        vn = vrx * nx + vry * ny;
      }
      const v2d vsx = vrx - vn * nx;
      const v2d vsy = vry - vn * ny;
      const v2d vsz = (DIM == 3) ? vrz - vn * nz : bc(0.0);

      v2d fn = v2d{hA[0], hB[0]};
      v2d mx = bc(0.0), my = bc(0.0), mz = v2d{hA[3], hB[3]};
      v2d sx = v2d{hA[4], hB[4]}, sy = v2d{hA[5], hB[5]}, sz = bc(0.0);
      if constexpr (DIM == 3) {
        mx = v2d{hA[1], hB[1]};
        my = v2d{hA[2], hB[2]};
        sz = v2d{hA[6], hB[6]};
      }

      // step 2: objectivity, stored vectors into the current frame
      // (2D: M has z only and n lies in the plane, so M is unchanged)
      rotate_pair<DIM>(sx, sy, sz, dx, dy, dz, rsqinv, g_sinv[p]);
      if constexpr (DIM == 3) rotate_pair<DIM>(mx, my, mz, dx, dy, dz, rsqinv, g_minv[p]);

      const v2d rmin = vsel(lt(ri, rj), ri, rj);
      const v2d rmin2 = rmin * rmin;
      const v2d kb = kn_t * lam2_t * rmin2;    // K_n l_k^2 / 4

      if constexpr (!SETUP) {
        // step 3: increments, eq 1 (normal, bending) and eq 2 (shear)
        fn = fn + kn_t * vn * vdt;
        if constexpr (DIM == 3) {
          const v2d wrx = wjx - wix;
          const v2d wry = wjy - wiy;
          const v2d wrz = wjz - wiz;
          const v2d wn = wrx * nx + wry * ny + wrz * nz;
          mx = mx + kb * (wrx - wn * nx) * vdt;
          my = my + kb * (wry - wn * ny) * vdt;
          mz = mz + kb * (wrz - wn * nz) * vdt;
          sz = sz + ks_t * vsz * vdt;
        } else {
          mz = mz + kb * (wjz - wiz) * vdt;
        }
        sx = sx + ks_t * vsx * vdt;
        sy = sy + ks_t * vsy * vdt;

        // step 4: breaking, eq 4 (tension, tested first) then eq 5 (shear)
        const v2d m2 = (DIM == 3) ? mx * mx + my * my + mz * mz : mz * mz;
        const v2d s2 = (DIM == 3) ? sx * sx + sy * sy + sz * sz : sx * sx + sy * sy;
        v2d tension;
        if constexpr (CRIT == TOTAL) {
          tension = le(nbond_t, fn);
        } else {
          // max(F_1, F_2) = F_n/2 + |M|/l_k >= n_bond/2  <=>  |M| >= lambda rmin (n_bond - F_n)
          const v2d rest = nbond_t - fn;
          tension = mor(le(rest, bc(0.0)), le(lam2_t * rmin2 * rest * rest, m2));
        }
        // |F_s| >= s_bond - F_n tan(phi)
        const v2d strength = sbond_t - fn * tanphi_t;
        const v2d shear = mor(le(strength, bc(0.0)), le(strength * strength, s2));
        const int brk = movemask(mor(tension, shear));
        o_brk[p] = brk;
        anybrk |= brk;
        if (__builtin_expect(brk != 0, 0))
          break_info(brk, movemask(tension), fn, m2, s2, kb, &blk_t[k], hkn_, hks_, &o_mode[k],
                     &o_energy[k]);

        hA[0] = fn[0];
        hB[0] = fn[1];
        hA[3] = mz[0];
        hB[3] = mz[1];
        hA[4] = sx[0];
        hB[4] = sx[1];
        hA[5] = sy[0];
        hB[5] = sy[1];
        if constexpr (DIM == 3) {
          hA[1] = mx[0];
          hB[1] = mx[1];
          hA[2] = my[0];
          hB[2] = my[1];
          hA[6] = sz[0];
          hB[6] = sz[1];
        }
      }

      // step 5: Kelvin-Voigt dashpots, eq 3
      const v2d fnv = cn_t * vn;
      const v2d tn = fn + fnv;
      const v2d tx = sx + cs_t * vsx;
      const v2d ty = sy + cs_t * vsy;
      const v2d tz = (DIM == 3) ? sz + cs_t * vsz : bc(0.0);
      if constexpr (!SETUP) {
        const v2d vs2 = (DIM == 3) ? vsx * vsx + vsy * vsy + vsz * vsz : vsx * vsx + vsy * vsy;
        store2(&o_diss[k], (fnv * vn + cs_t * vs2) * vdt);
      }

      // step 6: f_i = N n + S = -f_j; t_i = r_i n x S + M; t_j = r_j n x S - M
      const v2d fx = tn * nx + tx;
      const v2d fy = tn * ny + ty;
      const v2d cz = nx * ty - ny * tx;
      // (f_x, f_y) of each bond side by side, for pass 4
      o_f[k] = lo2(fx, fy);
      o_f[k + 1] = hi2(fx, fy);
      store2(&o_tiz[k], ri * cz + mz);
      store2(&o_tjz[k], rj * cz - mz);
      if constexpr (DIM == 3) {
        store2(&o_fz[k], tn * nz + tz);
        const v2d cx = ny * tz - nz * ty;
        const v2d cy = nz * tx - nx * tz;
        const v2d tix = ri * cx + mx;
        const v2d tiy = ri * cy + my;
        const v2d tjx = rj * cx - mx;
        const v2d tjy = rj * cy - my;
        o_ti[k] = lo2(tix, tiy);
        o_ti[k + 1] = hi2(tix, tiy);
        o_tj[k] = lo2(tjx, tjy);
        o_tj[k + 1] = hi2(tjx, tjy);
      }

      // step 7: strain energy, for the tally
      if (eflag) {
        v2d hkn_t, hks_t;
        if constexpr (ONE) {
          hkn_t = bc(hkn_[1]);
          hks_t = bc(hks_[1]);
        } else {
          hkn_t = v2d{hkn_[blk_t[k]], hkn_[blk_t[k + 1]]};
          hks_t = v2d{hks_[blk_t[k]], hks_[blk_t[k + 1]]};
        }
        // 2D: the zero terms of the 3D sums leave them unchanged
        const v2d m2 = (DIM == 3) ? mx * mx + my * my + mz * mz : mz * mz;
        const v2d s2 = (DIM == 3) ? sx * sx + sy * sy + sz * sz : sx * sx + sy * sy;
        store2(&o_ebond[k], fn * fn * hkn_t + bc(0.5) * m2 / kb + s2 * hks_t);
      }
    }    // pass 3

    // ---- pass 4: one bond at a time in bond-list order: breaks, forces and
    // torques on the atoms, dissipated energy (step 8), tallies. Without
    // breaks and tallies in the block, a loop without calls.
    auto pass4 = [&](auto calls) {
      constexpr bool CALLS = decltype(calls)::value;
      for (int k = 0; k < nblk; k++) {
        const int i = blk_i[k];
        const int j = blk_j[k];
        if constexpr (CALLS && !SETUP) {
          if ((o_brk[k >> 1] >> (k & 1)) & 1) {
            const double xmid[3] = {x[3 * i + 0] + 0.5 * ((const double *) g_dx)[k],
                                    x[3 * i + 1] + 0.5 * ((const double *) g_dy)[k],
                                    x[3 * i + 2] + ((DIM == 3) ? 0.5 * ((const double *) g_dz)[k] : 0.0)};
            fix->break_bond(blk_n[k], o_mode[k], o_energy[k], i < nlocal, xmid, tag[i], tag[j]);
            continue;
          }
        }
        if constexpr (!SETUP) {
          if (i < nlocal) dissipated += o_diss[k];
        }
        const v2d fk = o_f[k];
        if (i < nlocal) {
          store2(&f[3 * i], load2(&f[3 * i]) + fk);
          torque[3 * i + 2] += o_tiz[k];
          if constexpr (DIM == 3) {
            f[3 * i + 2] += o_fz[k];
            store2(&torque[3 * i], load2(&torque[3 * i]) + o_ti[k]);
          }
        }
        if (j < nlocal) {
          store2(&f[3 * j], load2(&f[3 * j]) - fk);
          torque[3 * j + 2] += o_tjz[k];
          if constexpr (DIM == 3) {
            f[3 * j + 2] -= o_fz[k];
            store2(&torque[3 * j], load2(&torque[3 * j]) + o_tj[k]);
          }
        }
        // step 7: virial of f_i at separation x_i - x_j
        if constexpr (CALLS) {
          if (evf)
            ev_tally_xyz(i, j, nlocal, newton_bond, eflag ? o_ebond[k] : 0.0, fk[0], fk[1],
                         (DIM == 3) ? o_fz[k] : 0.0, -((const double *) g_dx)[k],
                         -((const double *) g_dy)[k],
                         (DIM == 3) ? -((const double *) g_dz)[k] : -0.0);
        }
      }
    };
    if (anybrk || evf)
      pass4(std::true_type{});
    else
      pass4(std::false_type{});
  }      // blocks

  // step 8: dissipated energy (released energy is tallied in break_bond)
  if (!SETUP) {
    fix->e_dissipated += dissipated;
    fix->store_dirty = 1;
  }
}

/* ---------------------------------------------------------------------- */

template <int DIM, int SETUP, int CRIT> void BondGel::eval_types()
{
  if (atom->nbondtypes == 1)
    eval<DIM, SETUP, CRIT, 1>();
  else
    eval<DIM, SETUP, CRIT, 0>();
}

template <int DIM, int SETUP> void BondGel::eval_criterion()
{
  if (criterion == TOTAL)
    eval_types<DIM, SETUP, TOTAL>();
  else
    eval_types<DIM, SETUP, SPRING>();
}

void BondGel::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  if (!fix || !fix->store_valid || fix->nstore != neighbor->nbondlist)
    error->one(FLERR, "Bond style gel: bond history is out of date with the bond list");

  const int setup = update->setupflag;
  if (domain->dimension == 3) {
    if (setup) eval_criterion<3, 1>(); else eval_criterion<3, 0>();
  } else {
    if (setup) eval_criterion<2, 1>(); else eval_criterion<2, 0>();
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
