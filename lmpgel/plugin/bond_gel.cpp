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
#include "citeme.h"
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
#include <limits>
#include <type_traits>

#if defined(__x86_64__) || defined(__SSE2__)
#include <immintrin.h>
#endif

using namespace LAMMPS_NS;

static const char cite_bond_gel[] =
    "bond_style gel (lmpgel): the hydrogel discrete element model of\n\n"
    "@Misc{hydrogel_dem,\n"
    " title = {Simulation of fracture behaviour of hydrogel by discrete element method},\n"
    " howpublished = {Letter},\n"
    " note = {particle model with a two-sub-spring normal bond, a shear bond, Kelvin-Voigt "
    "dashpots, tension and Mohr-Coulomb shear breaks (its eqs 1-5); authors, journal, year "
    "and DOI are not given in the copy lmpgel was built from}\n"
    "}\n\n";

static constexpr double MY_PI_GEL = 3.14159265358979323846;
static constexpr double DEG2RAD = MY_PI_GEL / 180.0;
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

/* ----------------------------------------------------------------------
   step 3 (3D twist): X (perpendicular to n) turned by theta about n,
   X <- X cos(theta) + (n x X) sin(theta). The SIMD kernel uses the Taylor
   series of cos and sin below TWIST_SERIES_MAX (truncation below
   theta^7/5040 < 2e-18, under round-off) and this function above it.
------------------------------------------------------------------------- */

static constexpr double TWIST_SERIES_MAX = 1.0e-2;

static inline void turn_one(double &x, double &y, double &z, double nx, double ny, double nz,
                            double theta)
{
  const double c = cos(theta), s = sin(theta);
  const double ox = x, oy = y, oz = z;
  x = ox * c + (ny * oz - nz * oy) * s;
  y = oy * c + (nz * ox - nx * oz) * s;
  z = oz * c + (nx * oy - ny * ox) * s;
}

static inline double inverse_or_zero(double a)
{
  return (a > 0.0) ? 1.0 / a : 0.0;
}

/* ----------------------------------------------------------------------
   cohesive bond (docs/physics.md, "Cohesive bonds (option)"), one bond
   after the increments of step 3: the damage D of this step from the
   failure index kappa of eqs 4-5 on the undamaged forces (eq 5's friction
   with the normal force the bond carried, damaged in tension by the last
   step's D), linear softening in kappa to zero at kappa_f = G_b A kappa^2 /
   psi, psi the undamaged energy of the parts that damage (normal force in
   tension, bending, shear):
     D = 0 (kappa <= 1), 1 (psi >= G_b A kappa), else
     G_b A kappa (kappa - 1) / (G_b A kappa^2 - psi);
   never below the last step's D. Returns D; 'dissipated' is the energy
   dissipated by the damage growth, (psi_old + psi) / 2 (D - D_old);
   'tension' whether the tension index drove it (a break's mode). An
   undamaged bond that goes to D = 1 in one step (a type with G_b = 0, or
   G_b A below the energy at the peak: a snap-back) is a brittle break:
   nothing dissipated, 'released' its whole strain energy; otherwise a
   break releases what D leaves (the compression of the normal force).
------------------------------------------------------------------------- */

template <int CRIT>
static inline double cohesive_step(double fn, double m2, double s2, double kb, double hkn,
                                   double hks, double nbond, double sbond, double tanphi,
                                   double lk2, double gA, double dold, double psi_old,
                                   double &dissipated, double &released, int &tension)
{
  constexpr double INF = std::numeric_limits<double>::infinity();
  // eq 4: criterion total F_n / n_bond; spring (F_n + |M| / (lambda r_min)) / n_bond
  const double fi_n = (CRIT == 0) ? fn / nbond : (fn + sqrt(m2 / lk2)) / nbond;
  const double carried = (fn > 0.0) ? (1.0 - dold) * fn : fn;
  const double strength = sbond - carried * tanphi;
  const double fi_s = (strength > 0.0) ? sqrt(s2) / strength : INF;
  tension = fi_n >= fi_s;
  const double kappa = tension ? fi_n : fi_s;
  const double psi = ((fn > 0.0) ? fn * fn * hkn : 0.0) + 0.5 * m2 / kb + s2 * hks;
  double d = 0.0;
  if (kappa > 1.0) {
    if (!(kappa < INF) || psi >= gA * kappa)
      d = 1.0;
    else
      d = gA * kappa * (kappa - 1.0) / (gA * kappa * kappa - psi);
  }
  if (!(d > dold)) d = dold;
  const double compression = (fn < 0.0) ? fn * fn * hkn : 0.0;
  if (d >= 1.0 && dold == 0.0) {
    dissipated = 0.0;
    released = compression + psi;
  } else {
    dissipated = 0.5 * (psi_old + psi) * (d - dold);
    released = compression;
  }
  return d;
}

/* ----------------------------------------------------------------------
   SIMD kernel (bond_gel_kernel.inc): W bonds at a time, lane-wise IEEE
   operations without FMA, so that every instruction set gives the same
   results bit for bit. Compiled twice: SSE2 (W = 2, the x86-64 baseline,
   or GCC/Clang generic vectors elsewhere) and, on x86-64 with GCC, AVX
   (W = 4) for CPUs that have it (chosen at run time; -march is not used,
   so the plugin runs on any x86-64).
------------------------------------------------------------------------- */

namespace {

// what the kernel reads, and the per-block arrays it shares with pass 1
// (input) and pass 4 (output) of BondGel::eval
struct GelKernelArgs {
  const double *x, *v, *omega, *radius;
  double *bondstore;
  const double *kn, *ks, *lam2, *cn, *cs, *nbond, *sbond, *tanphi, *hkn, *hks;
  const double *gcoh;    // cohesive: G_b per type
  double *damage;        // cohesive: D per bond-list entry
  double dt;
  int eflag;
};

struct GelBlock {
  static constexpr int BLOCK = 128;        // bonds per block
  static constexpr int SIZE = BLOCK + 4;    // room for padding to 4 lanes
  // pass 1: bond-list index, type, i, j of the block's bonds, padded to a
  // multiple of 4 lanes (pointers into BondGel's list kept between
  // bond-list changes)
  const int *n, *t, *il, *jl;
  // with 'scale radii' or cohesive: the bond's area A, A / L and L / A (L = r_i + r_j)
  const double *ga, *gk, *igk;
  alignas(64) double dx[SIZE], dy[SIZE], dz[SIZE];         // d = x_j - x_i
  // pass 3: forces, torques, dissipated and bond energy; brk: lane bits of
  // the bonds that break per vector, with their mode and released energy
  alignas(64) double fx[SIZE], fy[SIZE], fz[SIZE], tix[SIZE], tiy[SIZE], tiz[SIZE], tjx[SIZE],
      tjy[SIZE], tjz[SIZE], diss[SIZE], ebond[SIZE], energy[SIZE], coh[SIZE];
  int brk[SIZE], mode[SIZE];
};

typedef int (*GelBlockFn)(const GelKernelArgs &, GelBlock &, int);

#include "gel_simd.h"

namespace simd2 {
#include "bond_gel_kernel.inc"
}    // namespace simd2

#ifdef LMPGEL_AVX
#pragma GCC push_options
#pragma GCC target("avx")
namespace simd4 {
#include "bond_gel_kernel.inc"
}    // namespace simd4
#pragma GCC pop_options
#endif

// the kernel for this CPU: lanes and the instantiation
template <int DIM, int SETUP, int CRIT, int ONE, int SCALE, int COH>
static GelBlockFn gel_block_fn(int &lanes)
{
#ifdef LMPGEL_AVX
  static const bool avx = __builtin_cpu_supports("avx");
  if (avx) {
    lanes = simd4::W;
    return &simd4::gel_block_entry<DIM, SETUP, CRIT, ONE, SCALE, COH>;
  }
#endif
  lanes = simd2::W;
  return &simd2::gel_block_entry<DIM, SETUP, CRIT, ONE, SCALE, COH>;
}

}    // namespace

/* ---------------------------------------------------------------------- */

BondGel::BondGel(LAMMPS *_lmp) :
    Bond(_lmp), kn(nullptr), ks(nullptr), nbond(nullptr), sbond(nullptr), etan(nullptr),
    etas(nullptr), phi(nullptr), lambda(nullptr), gcoh(nullptr), cohesive(0), kv(nullptr),
    volumetric(0), unbreakable(nullptr),
    cn(nullptr), cs(nullptr), tanphi(nullptr),
    lam2(nullptr), half_inv_kn(nullptr), half_inv_ks(nullptr), id_fix(nullptr),
    fix(nullptr), r_estimate(nullptr), ord_n(nullptr), ord_t(nullptr), ord_i(nullptr),
    ord_j(nullptr), ord_ga(nullptr), ord_gk(nullptr), ord_igk(nullptr), blkstart(nullptr),
    blkcount(nullptr), vol_type(nullptr), vol_ref(nullptr), vol_sum(nullptr),
    vol_coef(nullptr),
    maxvolbond(0), maxvolatom(0), maxorder(0), maxblk(0),
    order_valid(0), order_ncalls(-1), order_generation(-1), order_nbondlist(-1),
    order_bondlist(nullptr)
{
  if (lmp->citeme) lmp->citeme->add(cite_bond_gel);

  // broken bonds get type 0; neighbor lists then skip them (NTopoBondPartial)
  partial_flag = 1;
  writedata = 1;
  reinitflag = 0;
  criterion = TOTAL;
  scale = NONE;
  r_estimate_done = 0;

  single_extra = 5;
  svector = new double[single_extra];
  comm_forward = 9;    // the volumetric term's force coefficient G (D x D) of each ghost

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
  memory->destroy(ord_n);
  memory->destroy(ord_t);
  memory->destroy(ord_i);
  memory->destroy(ord_j);
  memory->destroy(ord_ga);
  memory->destroy(ord_gk);
  memory->destroy(ord_igk);
  memory->destroy(blkstart);
  memory->destroy(blkcount);
  memory->destroy(vol_type);
  memory->destroy(vol_ref);
  memory->destroy(vol_sum);
  memory->destroy(vol_coef);

  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(kn);
    memory->destroy(ks);
    memory->destroy(nbond);
    memory->destroy(sbond);
    memory->destroy(unbreakable);
    memory->destroy(gcoh);
    memory->destroy(kv);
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
  memory->create(unbreakable, np1, "bond:unbreakable");
  for (int i = 0; i < np1; i++) unbreakable[i] = std::numeric_limits<double>::infinity();
  memory->create(gcoh, np1, "bond:gcoh");
  for (int i = 0; i < np1; i++) gcoh[i] = 0.0;
  memory->create(kv, np1, "bond:kv");
  for (int i = 0; i < np1; i++) kv[i] = 0.0;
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
  cohesive = volumetric = 0;
  for (int t = 1; t <= atom->nbondtypes; t++) {
    if (gcoh[t] > 0.0) cohesive = 1;
    if (kv[t] > 0.0) volumetric = 1;
  }
}

/* ----------------------------------------------------------------------
   the value of keyword arg[iarg] as its index in choices (the enum order),
   or an error naming the allowed values
------------------------------------------------------------------------- */

int BondGel::keyword_choice(int narg, char **arg, int iarg,
                            const std::vector<std::string> &choices) const
{
  const std::string keyword = fmt::format("bond_style gel {}", arg[iarg]);
  if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, keyword, error);
  for (std::size_t k = 0; k < choices.size(); k++)
    if (choices[k] == arg[iarg + 1]) return (int) k;
  std::string allowed;
  for (const auto &c : choices) allowed += (allowed.empty() ? "'" : " or '") + c + "'";
  error->all(FLERR, "Bond style gel {} must be {}, got '{}'", arg[iarg], allowed, arg[iarg + 1]);
  return -1;
}

/* ----------------------------------------------------------------------
   bond_style gel [criterion total|spring] [scale none|radii]
------------------------------------------------------------------------- */

void BondGel::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "criterion") == 0) {
      criterion = keyword_choice(narg, arg, iarg, {"total", "spring"});
      iarg += 2;
    } else if (strcmp(arg[iarg], "scale") == 0) {
      scale = keyword_choice(narg, arg, iarg, {"none", "radii"});
      iarg += 2;
    } else {
      error->all(FLERR,
                 "Unknown bond_style gel keyword '{}' (allowed: criterion total|spring, "
                 "scale none|radii)",
                 arg[iarg]);
    }
  }
}

/* ----------------------------------------------------------------------
   bond_coeff T K_n K_s n_bond s_bond eta_n eta_s phi_degrees lambda
              [cohesive G_b] [volumetric K_v]
------------------------------------------------------------------------- */

void BondGel::coeff(int narg, char **arg)
{
  if (narg < 9 || narg > 13 || narg % 2 == 0)
    error->all(FLERR,
               "Incorrect number of args for bond_coeff gel: expected 9 "
               "(T K_n K_s n_bond s_bond eta_n eta_s phi_degrees lambda) or 11 (and cohesive G_b), "
               "11 or 13 with volumetric K_v, got {}",
               narg);
  double gcoh_one = 0.0, kv_one = 0.0;
  for (int iarg = 9; iarg < narg; iarg += 2) {
    const bool is_coh = strcmp(arg[iarg], "cohesive") == 0;
    if (!is_coh && strcmp(arg[iarg], "volumetric") != 0)
      error->all(FLERR, "Unknown bond_coeff gel keyword '{}' (allowed: cohesive G_b, volumetric K_v)",
                 arg[iarg]);
    double &value = is_coh ? gcoh_one : kv_one;
    if (value != 0.0) error->all(FLERR, "Bond coeff gel: keyword '{}' given twice", arg[iarg]);
    value = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    // the negated comparisons also refuse NaN
    if (is_coh && !(value > 0.0))
      error->all(FLERR, "Bond coeff gel: cohesive G_b must be > 0 (energy/area), got {}", arg[iarg + 1]);
    if (!is_coh && !(value > 0.0 && std::isfinite(value)))
      error->all(FLERR, "Bond coeff gel: volumetric K_v must be > 0 (a modulus, pressure units), got {}",
                 arg[iarg + 1]);
  }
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
    gcoh[i] = gcoh_one;
    kv[i] = kv_one;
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

  // one spring per pair (docs/design.md, "One spring per pair"): bonded
  // pairs stay in the pair style's neighbour list with weight 0 (lj 0,
  // coul 1) and fix GEL_BONDS gives them the contact when the bond breaks;
  // 1-3 and 1-4 weights of 1 keep the special lists to 1-2 partners.
  // 'lj/coul 1 1 1' (contact in parallel with the bond) is accepted for
  // comparison.
  if (force->pair) {
    const double *lj = force->special_lj, *coul = force->special_coul;
    const bool far_one = lj[2] == 1.0 && lj[3] == 1.0 && coul[2] == 1.0 && coul[3] == 1.0;
    const bool exclude = lj[1] == 0.0 && coul[1] == 1.0 && far_one;
    const bool parallel = lj[1] == 1.0 && coul[1] == 1.0 && far_one;
    if (!exclude && !parallel)
      error->all(FLERR,
                 "Bond style gel requires 'special_bonds lj 0 1 1 coul 1 1 1' (a bonded pair "
                 "has no contact until its bond breaks) or 'special_bonds lj/coul 1 1 1' "
                 "(contact in parallel), got lj {} {} {} coul {} {} {}",
                 lj[1], lj[2], lj[3], coul[1], coul[2], coul[3]);
  }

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
   scale radii: the bond's cross-section A and length L from the radii of
   its two particles, as in PFC's parallel bond: a cylinder of radius
   rbar = min(r_i, r_j) (2D: a slab of width 2 rbar per unit thickness) and
   length L = r_i + r_j, so that K = k A / L and strength = sigma A give
   the same modulus and fracture strain at every particle size. Radii do
   not change during a run, so A is computed when the order is built.
------------------------------------------------------------------------- */

void BondGel::bond_geometry(int i, int j, double &area, double &area_per_length,
                            double &length_per_area) const
{
  const double ri = atom->radius[i], rj = atom->radius[j];
  const double rbar = (ri < rj) ? ri : rj;
  area = (domain->dimension == 2) ? 2.0 * rbar : MY_PI_GEL * rbar * rbar;
  area_per_length = area / (ri + rj);
  length_per_area = (ri + rj) / area;
}

/* ----------------------------------------------------------------------
   pass 1 of eval, kept between bond-list changes: per block of BLOCK
   bond-list entries, the intact bonds in bond-list order as
   (n, type, i, j), i the atom with the smaller ID (the same operands on
   both ranks). Valid until the next neighbour-list build (atom sorting and
   exchange happen only then) or until a bond type changes (a break, a
   store refresh: fix->generation).
------------------------------------------------------------------------- */

void BondGel::build_order()
{
  constexpr int BLOCK = GelBlock::BLOCK;
  const int nbondlist = neighbor->nbondlist;
  int **bondlist = neighbor->bondlist;
  const tagint *tag = atom->tag;

  const int nblocks = (nbondlist + BLOCK - 1) / BLOCK;
  if (nblocks > maxblk) {
    maxblk = nblocks;
    memory->destroy(blkstart);
    memory->destroy(blkcount);
    memory->create(blkstart, maxblk, "bond:blkstart");
    memory->create(blkcount, maxblk, "bond:blkcount");
  }
  const int need = nbondlist + 3 * nblocks;    // room for padding to 4 lanes
  if (need > maxorder) {
    maxorder = need;
    memory->destroy(ord_n);
    memory->destroy(ord_t);
    memory->destroy(ord_i);
    memory->destroy(ord_j);
    memory->create(ord_n, maxorder, "bond:ord_n");
    memory->create(ord_t, maxorder, "bond:ord_t");
    memory->create(ord_i, maxorder, "bond:ord_i");
    memory->create(ord_j, maxorder, "bond:ord_j");
    memory->destroy(ord_ga);    // re-made below if needed
    memory->destroy(ord_gk);
    memory->destroy(ord_igk);
  }
  const bool geometry = scale == RADII || cohesive;
  if (geometry && !ord_ga) {
    memory->create(ord_ga, maxorder, "bond:ord_ga");
    memory->create(ord_gk, maxorder, "bond:ord_gk");
    memory->create(ord_igk, maxorder, "bond:ord_igk");
  }

  int m = 0;
  for (int blk = 0; blk < nblocks; blk++) {
    const int n0 = blk * BLOCK;
    const int n1 = (n0 + BLOCK < nbondlist) ? n0 + BLOCK : nbondlist;
    const int m0 = m;
    blkstart[blk] = m0;
    for (int n = n0; n < n1; n++) {
      const int *bond = bondlist[n];
      const int type = bond[2];
      if (type <= 0) continue;
      const int ia = bond[0];
      const int ib = bond[1];
      const bool swap = tag[ib] < tag[ia];
      ord_n[m] = n;
      ord_t[m] = type;
      ord_i[m] = swap ? ib : ia;
      ord_j[m] = swap ? ia : ib;
      if (geometry) bond_geometry(ia, ib, ord_ga[m], ord_gk[m], ord_igk[m]);
      m++;
    }
    blkcount[blk] = m - m0;
    if (m == m0) continue;
    // the last lanes compute copies of the last bond, unused
    for (int k = m - m0; k % 4; k++, m++) {
      ord_n[m] = ord_n[m - 1];
      ord_t[m] = ord_t[m - 1];
      ord_i[m] = ord_i[m - 1];
      ord_j[m] = ord_j[m - 1];
      if (geometry) {
        ord_ga[m] = ord_ga[m - 1];
        ord_gk[m] = ord_gk[m - 1];
        ord_igk[m] = ord_igk[m - 1];
      }
    }
  }

  order_valid = 1;
  order_ncalls = neighbor->ncalls;
  order_nbondlist = nbondlist;
  order_bondlist = bondlist;
  order_generation = fix->generation;
}

/* ----------------------------------------------------------------------
   one evaluation of all bonds, docs/physics.md steps 1-8
   DIM: 2 or 3; SETUP: the set-up evaluation of a run (no increments,
   no breaking, nothing stored); CRIT: TOTAL or SPRING tension criterion;
   ONE: a single bond type (its constants are hoisted out of the loop);
   SCALE: 'scale radii' (each bond's coefficients times its geometry);
   COH: a bond type is cohesive (the damage path of the kernel; the
   brittle default compiles without it).

   In 2D (dimension 2: z of positions and velocities, x and y of angular
   velocities, and hence z of F_s and x, y of M are all zero) the terms
   that are exactly zero are left out; the remaining arithmetic is the 3D
   arithmetic, so both give bit-identical results on 2D states.

   Per block of bonds: pass 1 lists the intact bonds in atom-ID order;
   the SIMD kernel (bond_gel_kernel.inc) does pass 2, the divisions and
   sqrt (long-latency operations that everything else waits for) in a
   short loop body, so that the CPU overlaps many bonds, and pass 3, the
   rest of steps 2-7, W bonds at a time; pass 4 applies the results one
   bond at a time in bond-list order: breaks, forces and torques on the
   atoms, dissipated energy, energy and virial tallies. Each lane does
   exactly the scalar operations of one bond, so the results are those of
   a one-bond-at-a-time loop.
------------------------------------------------------------------------- */

template <int DIM, int SETUP, int CRIT, int ONE, int SCALE, int COH> void BondGel::eval()
{
  const int nbondlist = neighbor->nbondlist;
  if (nbondlist == 0) return;

  int lanes;
  const GelBlockFn kernel = gel_block_fn<DIM, SETUP, CRIT, ONE, SCALE, COH>(lanes);

  GelKernelArgs a;
  a.x = atom->x[0];
  a.v = atom->v[0];
  a.omega = atom->omega[0];
  a.radius = atom->radius;
  a.bondstore = fix->bondstore[0];
  a.kn = kn;
  a.ks = ks;
  a.lam2 = lam2;
  a.cn = cn;
  a.cs = cs;
  // breaking suspended (fix_modify GEL_BONDS breaking no): infinite strengths,
  // so that eqs 4-5 hold for no bond and nothing else changes
  a.nbond = fix->breaking ? nbond : unbreakable;
  a.sbond = fix->breaking ? sbond : unbreakable;
  a.tanphi = tanphi;
  a.hkn = half_inv_kn;
  a.hks = half_inv_ks;
  a.gcoh = gcoh;
  a.damage = fix->bonddamage;
  a.dt = update->dt;
  a.eflag = eflag_either;

  // flat views of the per-atom arrays (LAMMPS allocates them contiguously)
  const double *_noalias x = atom->x[0];
  double *_noalias f = atom->f[0];
  double *_noalias torque = atom->torque[0];
  const tagint *_noalias tag = atom->tag;
  int **bondlist = neighbor->bondlist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  const int eflag = eflag_either;
  const int evf = evflag;
  const int lanebits = (lanes == 4) ? 2 : 1;

  // pass 1 list: rebuilt only when the bond list (or a bond type) changed
  if (SETUP || !order_valid || order_ncalls != neighbor->ncalls ||
      order_nbondlist != nbondlist || order_bondlist != bondlist ||
      order_generation != fix->generation)
    build_order();

  double dissipated = 0.0, softened = 0.0;
  GelBlock b;    // ~14 kB, on the stack
  constexpr int BLOCK = GelBlock::BLOCK;

  for (int n0 = 0; n0 < nbondlist; n0 += BLOCK) {
    // ---- pass 1: intact bonds, pair order (step 1), from the list kept
    // between bond-list changes (build_order), padded to 4 lanes
    const int blk = n0 / BLOCK;
    const int nblk = blkcount[blk];
    if (nblk == 0) continue;
    b.n = ord_n + blkstart[blk];
    b.t = ord_t + blkstart[blk];
    b.il = ord_i + blkstart[blk];
    b.jl = ord_j + blkstart[blk];
    if constexpr (SCALE || COH) {
      b.ga = ord_ga + blkstart[blk];
      b.gk = ord_gk + blkstart[blk];
      b.igk = ord_igk + blkstart[blk];
    }

    // ---- passes 2 and 3 (steps 1-7)
    const int anybrk = kernel(a, b, nblk);

    // ---- pass 4: one bond at a time in bond-list order: breaks, forces
    // and torques on the atoms, dissipated energy (step 8), tallies.
    // Without breaks and tallies in the block, a loop without calls.
    auto pass4 = [&](auto calls) {
      constexpr bool CALLS = decltype(calls)::value;
      for (int k = 0; k < nblk; k++) {
        const int i = b.il[k];
        const int j = b.jl[k];
        if constexpr (CALLS && !SETUP) {
          if ((b.brk[k >> lanebits] >> (k & (lanes - 1))) & 1) {
            if constexpr (COH) {
              if (i < nlocal) softened += b.coh[k];    // its last softening step
            }
            const double xmid[3] = {x[3 * i + 0] + 0.5 * b.dx[k], x[3 * i + 1] + 0.5 * b.dy[k],
                                    x[3 * i + 2] + ((DIM == 3) ? 0.5 * b.dz[k] : 0.0)};
            fix->break_bond(b.n[k], b.mode[k], b.energy[k], i < nlocal, xmid, tag[i], tag[j]);
            continue;
          }
        }
        if constexpr (!SETUP) {
          if (i < nlocal) dissipated += b.diss[k];
          if constexpr (COH) {
            if (i < nlocal) softened += b.coh[k];
          }
        }
        if (i < nlocal) {
          f[3 * i + 0] += b.fx[k];
          f[3 * i + 1] += b.fy[k];
          torque[3 * i + 2] += b.tiz[k];
          if constexpr (DIM == 3) {
            f[3 * i + 2] += b.fz[k];
            torque[3 * i + 0] += b.tix[k];
            torque[3 * i + 1] += b.tiy[k];
          }
        }
        if (j < nlocal) {
          f[3 * j + 0] -= b.fx[k];
          f[3 * j + 1] -= b.fy[k];
          torque[3 * j + 2] += b.tjz[k];
          if constexpr (DIM == 3) {
            f[3 * j + 2] -= b.fz[k];
            torque[3 * j + 0] += b.tjx[k];
            torque[3 * j + 1] += b.tjy[k];
          }
        }
        // step 7: virial of f_i at separation x_i - x_j
        if constexpr (CALLS) {
          if (evf)
            ev_tally_xyz(i, j, nlocal, newton_bond, eflag ? b.ebond[k] : 0.0, b.fx[k], b.fy[k],
                         (DIM == 3) ? b.fz[k] : 0.0, -b.dx[k], -b.dy[k],
                         (DIM == 3) ? -b.dz[k] : -0.0);
        }
      }
    };
    if ((!SETUP && anybrk) || evf)
      pass4(std::true_type{});
    else
      pass4(std::false_type{});
  }    // blocks

  // step 8: dissipated energy (released energy is tallied in break_bond)
  if (!SETUP) {
    fix->e_dissipated += dissipated;
    fix->e_cohesive += softened;
    fix->store_dirty = 1;
  }
}

/* ---------------------------------------------------------------------- */

template <int DIM, int SETUP, int CRIT> void BondGel::eval_types()
{
  // cohesive: one path for any number of types (the damage costs more than
  // the per-type gathers)
  if (cohesive) {
    if (scale == RADII) eval<DIM, SETUP, CRIT, 0, 1, 1>(); else eval<DIM, SETUP, CRIT, 0, 0, 1>();
  } else if (atom->nbondtypes == 1) {
    if (scale == RADII) eval<DIM, SETUP, CRIT, 1, 1, 0>(); else eval<DIM, SETUP, CRIT, 1, 0, 0>();
  } else {
    if (scale == RADII) eval<DIM, SETUP, CRIT, 0, 1, 0>(); else eval<DIM, SETUP, CRIT, 0, 0, 0>();
  }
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
  const int three = domain->dimension == 3;
  // volumetric term: its bonds' lengths before the kernel breaks any (the
  // energy a break releases needs them), its forces after
  if (volumetric) {
    if (three) volumetric_start<3>(); else volumetric_start<2>();
  }
  if (three) {
    if (setup) eval_criterion<3, 1>(); else eval_criterion<3, 0>();
  } else {
    if (setup) eval_criterion<2, 1>(); else eval_criterion<2, 0>();
  }
  if (volumetric) {
    if (three) volumetric_forces<3>(); else volumetric_forces<2>();
  } else {
    fix->e_volumetric = 0.0;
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
  fwrite(&gcoh[1], sizeof(double), n, fp);
  fwrite(&kv[1], sizeof(double), n, fp);
}

/* ----------------------------------------------------------------------
   proc 0 reads coefficients and settings from the restart file, bcasts
------------------------------------------------------------------------- */

void BondGel::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();

  const int n = atom->nbondtypes;
  double *arrays[10] = {kn, ks, nbond, sbond, etan, etas, phi, lambda, gcoh, kv};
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

// first value of the bond style's restart record: its layout (7303: with
// K_v per type; 7302: with G_b per type; the files before it began with the
// criterion, 0 or 1)
static constexpr int RESTART_LAYOUT = 7303;

void BondGel::write_restart_settings(FILE *fp)
{
  fwrite(&RESTART_LAYOUT, sizeof(int), 1, fp);
  fwrite(&criterion, sizeof(int), 1, fp);
  fwrite(&scale, sizeof(int), 1, fp);
}

void BondGel::read_restart_settings(FILE *fp)
{
  int layout = 0;
  if (comm->me == 0) utils::sfread(FLERR, &layout, sizeof(int), 1, fp, nullptr, error);
  MPI_Bcast(&layout, 1, MPI_INT, 0, world);
  if (layout != RESTART_LAYOUT)
    error->all(FLERR,
               "Bond style gel: the restart file has bond layout {}, this plugin reads layout {} "
               "only (a restart file of another lmpgel version: start again from the data file)",
               (layout == 0 || layout == 1) ? std::string("7301 or older") : std::to_string(layout),
               RESTART_LAYOUT);
  if (comm->me == 0) {
    utils::sfread(FLERR, &criterion, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &scale, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&criterion, 1, MPI_INT, 0, world);
  MPI_Bcast(&scale, 1, MPI_INT, 0, world);
}

/* ----------------------------------------------------------------------
   proc 0 writes the Bond Coeffs section of a data file
------------------------------------------------------------------------- */

void BondGel::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nbondtypes; i++) {
    utils::print(fp, "{} {} {} {} {} {} {} {} {}", i, kn[i], ks[i], nbond[i], sbond[i], etan[i],
                 etas[i], phi[i], lambda[i]);
    if (gcoh[i] > 0.0) utils::print(fp, " cohesive {}", gcoh[i]);
    if (kv[i] > 0.0) utils::print(fp, " volumetric {}", kv[i]);
    utils::print(fp, "\n");
  }
}

/* ----------------------------------------------------------------------
   for compute bond/local: the state of the bond between local atom i and
   atom j as stored at the last force evaluation.
   fforce * (x_i - x_j) = elastic normal force on i (LAMMPS convention, so
   'force' = -F_n: negative in tension, like bond_style harmonic);
   returns the strain energy (step 7); svector = F_n, |F_s|, |M| (carried:
   a cohesive bond's times 1 - D), the load ratio: eqs 4-5 as load over
   strength, max(F_n / n_bond [criterion total] or (F_n + |M| / (lambda
   r_min)) / n_bond [spring], |F_s| / (s_bond - F_n tan phi)), of the
   undamaged forces; a brittle bond breaks when it reaches 1, a cohesive one
   starts to soften (+inf where the shear strength is gone), and the damage D.
------------------------------------------------------------------------- */

double BondGel::single(int type, double rsq, int i, int j, double &fforce)
{
  fforce = 0.0;
  svector[0] = svector[1] = svector[2] = svector[3] = svector[4] = 0.0;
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
  double area = 1.0, area_per_length = 1.0, length_per_area = 1.0;
  if (scale == RADII) bond_geometry(i, j, area, area_per_length, length_per_area);
  const double kb = kn[type] * area_per_length * lam2[type] * rmin * rmin;

  // cohesive: the carried forces are the undamaged ones times 1 - D (the
  // normal force in tension only); brittle bonds have D = 0
  const double damage = h[FixGelBonds::DAMAGE];
  const double keep = 1.0 - damage;
  const double keepn = (fn > 0.0) ? keep : 1.0;
  if (rsq > 0.0) fforce = -keepn * fn / sqrt(rsq);
  svector[0] = keepn * fn;
  svector[1] = keep * sqrt(s2);
  svector[2] = keep * sqrt(m2);
  svector[4] = damage;
  const double nb = nbond[type] * area;
  const double tension = (criterion == TOTAL) ? fn / nb : (fn + sqrt(m2) / (sqrt(lam2[type]) * rmin)) / nb;
  const double strength = sbond[type] * area - svector[0] * tanphi[type];
  const double shear = (strength > 0.0) ? sqrt(s2) / strength : std::numeric_limits<double>::infinity();
  svector[3] = (tension > shear) ? tension : shear;

  return (keepn * fn * fn * half_inv_kn[type] + keep * s2 * half_inv_ks[type]) * length_per_area +
      keep * 0.5 * m2 / kb;
}

/* ---------------------------------------------------------------------- */

double BondGel::memory_usage()
{
  double bytes = Bond::memory_usage();
  if (allocated) bytes += 18.0 * (atom->nbondtypes + 1) * sizeof(double);
  bytes += (double) maxvolbond * (sizeof(int) + 3.0 * sizeof(double)) + 49.0 * maxvolatom * sizeof(double);
  bytes += (4.0 * sizeof(int) + ((scale == RADII || cohesive) ? 3.0 * sizeof(double) : 0.0)) * maxorder;
  bytes += 2.0 * sizeof(int) * maxblk;
  return bytes;
}
