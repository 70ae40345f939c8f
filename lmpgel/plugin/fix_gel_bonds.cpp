/* ----------------------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   Fix GEL_BONDS, the state keeper of bond_style gel (see fix_gel_bonds.h).

   Data flow of the history, per run:
     setup:      setup_pre_exchange (write back) -> exchange/borders/neighbor
                 -> setup_post_neighbor (refresh bondstore from the atoms)
     each step:  bond compute works on bondstore[n] (n = bondlist index)
     reneighbor: pre_exchange (write back) -> ... -> post_neighbor (refresh)
     end of run: post_run (write back), so that commands between runs
                 (write_restart, write_data, displace_atoms, ...) see it.
   Broken bonds are cleared in the atom arrays at once (break_bond).
------------------------------------------------------------------------- */

#include "fix_gel_bonds.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr int DELTA_BOND = 8192;
static constexpr int DELTA_EVENT = 1024;
// cumulative totals in the restart record: dissipated, released, tension, shear, cohesive
static constexpr int NTOTAL = 5;
// first value of the global restart record: layout version of this fix
// (7304: the reference vector R of the volumetric term in every history row;
// 7303: its reference length r0; 7302: the damage D and the cohesive total;
// 7301 before)
static constexpr double RESTART_TAG = 7304.0;

/* ---------------------------------------------------------------------- */

FixGelBonds::FixGelBonds(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), hist(nullptr), bondstore(nullptr), bonddamage(nullptr), bondref(nullptr), bondslot(nullptr),
    events(nullptr)
{
  if (narg != 3) error->all(FLERR, "Illegal fix GEL_BONDS command: it is created by bond_style gel");

  nslot = atom->bond_per_atom;
  stride = nslot * NHIST;

  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange = stride;

  vector_flag = 1;
  size_vector = 7;
  global_freq = 1;
  extvector = 1;

  local_flag = 1;
  size_local_rows = 0;
  size_local_cols = NEVENT;
  local_freq = 1;
  array_local = nullptr;

  maxbond = nstore = 0;
  nstorew = NHIST3;
  generation = 0;
  bits_cleared = 0;
  nmax_hist = 0;
  store_valid = store_dirty = 0;

  e_dissipated = e_released = e_cohesive = e_volumetric = 0.0;
  n_tension = n_shear = 0.0;
  nevents = maxevents = 0;
  exclude_bonded = 0;
  breaking = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixGelBonds::~FixGelBonds()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);

  memory->destroy(hist);
  memory->destroy(bondstore);
  memory->destroy(bonddamage);
  memory->destroy(bondref);
  memory->destroy(bondslot);
  memory->destroy(events);
}

/* ---------------------------------------------------------------------- */

int FixGelBonds::setmask()
{
  int mask = 0;
  mask |= PRE_EXCHANGE;
  mask |= POST_NEIGHBOR;
  mask |= MIN_PRE_EXCHANGE;
  mask |= MIN_POST_NEIGHBOR;
  mask |= POST_RUN;
  mask |= PRE_FORCE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixGelBonds::init()
{
  check_layout();
  // BondGel::init_style has checked the special_bonds weights
  exclude_bonded = (force->pair != nullptr) && (force->special_lj[1] == 0.0);
  newly_broken.clear();
}

/* ----------------------------------------------------------------------
   the number of bond slots per atom can grow after this fix was created
   (e.g. read_data extra/bond/per/atom); re-lay the per-atom arrays
------------------------------------------------------------------------- */

void FixGelBonds::check_layout()
{
  if (atom->bond_per_atom == nslot) return;
  if (store_valid && store_dirty) write_back();
  store_valid = 0;

  const int newslot = atom->bond_per_atom;
  const int newstride = newslot * NHIST;
  const int keep = ((newslot < nslot) ? newslot : nslot) * NHIST;
  double **old = hist;
  hist = nullptr;
  memory->create(hist, nmax_hist, (newstride > 0) ? newstride : 1, "gel:hist");
  for (int i = 0; i < nmax_hist; i++) {
    for (int k = 0; k < keep; k++) hist[i][k] = old[i][k];
    for (int k = keep; k < newstride; k++) hist[i][k] = 0.0;
  }
  memory->destroy(old);
  nslot = newslot;
  stride = newstride;
  maxexchange = stride;
}

void FixGelBonds::setup_pre_exchange()
{
  check_layout();
  pre_exchange();
}

/* ----------------------------------------------------------------------
   atoms are about to move between ranks or be re-sorted:
   the per-atom arrays must hold the current history, bondstore is stale
------------------------------------------------------------------------- */

void FixGelBonds::pre_exchange()
{
  if (store_valid && store_dirty) write_back();
  store_valid = 0;
  if (exclude_bonded) remove_broken_specials();
}

/* ----------------------------------------------------------------------
   the partner of every broken bond (type 0) of an owned atom leaves its
   1-2 special list (if still there), so that the next neighbour build
   gives the pair a contact. With special weights lj 0 1 1 coul 1 1 1
   LAMMPS builds no 1-3 and 1-4 lists: all three counts are the 1-2 count.
------------------------------------------------------------------------- */

void FixGelBonds::remove_broken_specials()
{
  int **nspecial = atom->nspecial;
  tagint **special = atom->special;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    for (int m = 0; m < atom->num_bond[i]; m++) {
      if (atom->bond_type[i][m] != 0) continue;
      const tagint partner = atom->bond_atom[i][m];
      tagint *slist = special[i];
      const int n1 = nspecial[i][0];
      int k = 0;
      while (k < n1 && slist[k] != partner) k++;
      if (k == n1) continue;    // removed before
      for (; k < n1 - 1; k++) slist[k] = slist[k + 1];
      nspecial[i][0] = nspecial[i][1] = nspecial[i][2] = n1 - 1;
    }
  }
}

/* ----------------------------------------------------------------------
   bonds broken in the last force evaluation: their pairs lose the 1-2 bits
   in the pair style's neighbour list (the list is kept until the next
   build). Both ranks of a split bond break it; the pair sits in the list
   of an owned atom of one of them.
------------------------------------------------------------------------- */

void FixGelBonds::pre_force(int /*vflag*/)
{
  if (newly_broken.empty()) return;
  NeighList *list = force->pair ? force->pair->list : nullptr;
  if (!list) {
    newly_broken.clear();
    return;
  }
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  for (const auto &pair : newly_broken) {
    for (int a = 0; a < 2; a++) {
      const tagint mine = a ? pair.second : pair.first;
      const tagint other = a ? pair.first : pair.second;
      const int i = atom->map(mine);
      if (i < 0 || i >= nlocal) continue;
      int *jlist = list->firstneigh[i];
      const int jnum = list->numneigh[i];
      for (int jj = 0; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if (tag[j] == other && jlist[jj] != j) {
          jlist[jj] = j;
          bits_cleared++;
        }
      }
    }
  }
  newly_broken.clear();
}

void FixGelBonds::setup_pre_force(int vflag)
{
  pre_force(vflag);
}

void FixGelBonds::min_pre_exchange()
{
  pre_exchange();
}

/* ---------------------------------------------------------------------- */

void FixGelBonds::setup_post_neighbor()
{
  refresh_store();
}

void FixGelBonds::post_neighbor()
{
  refresh_store();
}

void FixGelBonds::min_post_neighbor()
{
  refresh_store();
}

/* ---------------------------------------------------------------------- */

void FixGelBonds::post_run()
{
  if (store_valid && store_dirty) write_back();
}

/* ----------------------------------------------------------------------
   slot of the intact bond from local atom i to the atom with ID jtag
------------------------------------------------------------------------- */

int FixGelBonds::find_slot(int i, tagint jtag) const
{
  const int nb = atom->num_bond[i];
  const tagint *batom = atom->bond_atom[i];
  const int *btype = atom->bond_type[i];
  for (int m = 0; m < nb; m++)
    if (batom[m] == jtag && btype[m] > 0) return m;
  return -1;
}

/* ----------------------------------------------------------------------
   build bondstore (history per bondlist entry) and bondslot (where each
   entry lives in the atoms' bond lists) after a neighbor-list build.
   With newton_bond off bondlist[n][0] is always a local atom; the other
   one is local or a ghost. A local atom's slot is the history source.
------------------------------------------------------------------------- */

void FixGelBonds::refresh_store()
{
  const int nbondlist = neighbor->nbondlist;
  int **bondlist = neighbor->bondlist;

  const int w = store_width(domain->dimension);
  if (nbondlist > maxbond || w != nstorew) {
    if (nbondlist > maxbond) maxbond = nbondlist + DELTA_BOND;
    nstorew = w;
    memory->destroy(bondstore);
    memory->destroy(bonddamage);
    memory->destroy(bondref);
    memory->destroy(bondslot);
    memory->create(bondstore, maxbond, nstorew, "gel:bondstore");
    memory->create(bonddamage, maxbond, "gel:bonddamage");
    memory->create(bondref, maxbond, NREF, "gel:bondref");
    memory->create(bondslot, maxbond, 2, "gel:bondslot");
  }

  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;

  for (int n = 0; n < nbondlist; n++) {
    const int i0 = bondlist[n][0];
    const int i1 = bondlist[n][1];
    double *store = bondstore[n];

    if (bondlist[n][2] <= 0) {
      bondslot[n][0] = bondslot[n][1] = -1;
      for (int k = 0; k < nstorew; k++) store[k] = 0.0;
      bonddamage[n] = 0.0;
      for (int k = 0; k < NREF; k++) bondref[n][k] = 0.0;
      continue;
    }

    const int s0 = (i0 < nlocal) ? find_slot(i0, tag[i1]) : -1;
    const int s1 = (i1 < nlocal) ? find_slot(i1, tag[i0]) : -1;
    if ((i0 < nlocal && s0 < 0) || (i1 < nlocal && s1 < 0) || (s0 < 0 && s1 < 0)) {
      // one local atom no longer holds the bond: it was broken by the
      // copy of this bond on another rank (or across a periodic boundary)
      // whose arithmetic differed by round-off. Broken for good here too.
      for (int a = 0; a < 2; a++) {
        const int ia = bondlist[n][a];
        const int sa = (a == 0) ? s0 : s1;
        if (sa < 0) continue;
        atom->bond_type[ia][sa] = 0;
        for (int k = 0; k < NHIST; k++) hist[ia][sa * NHIST + k] = 0.0;
      }
      bondlist[n][2] = 0;
      bondslot[n][0] = bondslot[n][1] = -1;
      for (int k = 0; k < nstorew; k++) store[k] = 0.0;
      bonddamage[n] = 0.0;
      for (int k = 0; k < NREF; k++) bondref[n][k] = 0.0;
      continue;
    }

    bondslot[n][0] = s0;
    bondslot[n][1] = s1;
    const double *src = (s0 >= 0) ? &hist[i0][s0 * NHIST] : &hist[i1][s1 * NHIST];
    if (nstorew == NHIST3) {
      for (int k = 0; k < NHIST3; k++) store[k] = src[k];
    } else {
      // 2D: F_n, M_z, F_s,x, F_s,y
      store[0] = src[0];
      store[1] = src[3];
      store[2] = src[4];
      store[3] = src[5];
    }
    bonddamage[n] = src[DAMAGE];
    for (int k = 0; k < NREF; k++) bondref[n][k] = src[REF + k];
  }

  nstore = nbondlist;
  store_valid = 1;
  store_dirty = 0;
  generation++;
}

/* ----------------------------------------------------------------------
   copy bondstore back into the per-atom arrays of the local atoms
------------------------------------------------------------------------- */

void FixGelBonds::write_back()
{
  int **bondlist = neighbor->bondlist;
  for (int n = 0; n < nstore; n++) {
    if (bondlist[n][2] <= 0) continue;
    const double *store = bondstore[n];
    double row[NHIST];
    if (nstorew == NHIST3) {
      for (int k = 0; k < NHIST3; k++) row[k] = store[k];
    } else {
      // 2D: F_n, M_z, F_s,x, F_s,y from bondstore; M_x, M_y, F_s,z (not
      // in bondstore, not changed by the kernel) from the slot that
      // refresh_store copied from, as a full copy of that row would
      const int s0 = bondslot[n][0];
      const double *src = (s0 >= 0) ? &hist[bondlist[n][0]][s0 * NHIST]
                                    : &hist[bondlist[n][1]][bondslot[n][1] * NHIST];
      row[0] = store[0];
      row[1] = src[1];
      row[2] = src[2];
      row[3] = store[1];
      row[4] = store[2];
      row[5] = store[3];
      row[6] = src[6];
    }
    row[DAMAGE] = bonddamage[n];
    for (int k = 0; k < NREF; k++) row[REF + k] = bondref[n][k];
    for (int a = 0; a < 2; a++) {
      const int s = bondslot[n][a];
      if (s < 0) continue;
      double *dst = &hist[bondlist[n][a]][s * NHIST];
      for (int k = 0; k < NHIST; k++) dst[k] = row[k];
    }
  }
  store_dirty = 0;
}

/* ----------------------------------------------------------------------
   bond n of bondlist breaks in this step (called by both ranks of a split
   bond; only the owner, the rank of the smaller atom ID, tallies it)
------------------------------------------------------------------------- */

void FixGelBonds::break_bond(int n, int mode, double energy, int owner, const double *xmid,
                             tagint itag, tagint jtag)
{
  int **bondlist = neighbor->bondlist;
  bondlist[n][2] = 0;
  generation++;

  for (int a = 0; a < 2; a++) {
    const int s = bondslot[n][a];
    if (s < 0) continue;
    const int i = bondlist[n][a];
    atom->bond_type[i][s] = 0;
    double *dst = &hist[i][s * NHIST];
    for (int k = 0; k < NHIST; k++) dst[k] = 0.0;
    bondslot[n][a] = -1;
  }
  for (int k = 0; k < nstorew; k++) bondstore[n][k] = 0.0;
  bonddamage[n] = 0.0;
  for (int k = 0; k < NREF; k++) bondref[n][k] = 0.0;
  if (exclude_bonded) newly_broken.emplace_back(itag, jtag);

  if (!owner) return;

  e_released += energy;
  if (mode == TENSION)
    n_tension += 1.0;
  else
    n_shear += 1.0;

  if (nevents == maxevents) grow_events(maxevents + DELTA_EVENT);
  double *ev = events[nevents++];
  ev[0] = (double) update->ntimestep;
  ev[1] = (double) itag;
  ev[2] = (double) jtag;
  ev[3] = (double) mode;
  ev[4] = xmid[0];
  ev[5] = xmid[1];
  ev[6] = xmid[2];
  size_local_rows = nevents;
}

/* ---------------------------------------------------------------------- */

void FixGelBonds::grow_events(int n)
{
  maxevents = n;
  memory->grow(events, maxevents, NEVENT, "gel:events");
  array_local = events;
}

/* ----------------------------------------------------------------------
   history of the bond between local atom i and atom jtag, for single()
------------------------------------------------------------------------- */

const double *FixGelBonds::atom_history(int i, tagint jtag)
{
  if (store_valid && store_dirty) write_back();
  const int m = find_slot(i, jtag);
  if (m < 0) return nullptr;
  return &hist[i][m * NHIST];
}

/* ----------------------------------------------------------------------
   intact bonds: each is stored by both of its atoms (newton_bond off);
   count it at the atom with the smaller ID
------------------------------------------------------------------------- */

double FixGelBonds::count_intact() const
{
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  const int *num_bond = atom->num_bond;
  tagint **bond_atom = atom->bond_atom;
  int **bond_type = atom->bond_type;

  bigint count = 0;
  for (int i = 0; i < nlocal; i++)
    for (int m = 0; m < num_bond[i]; m++)
      if (bond_type[i][m] > 0 && tag[i] < bond_atom[i][m]) count++;
  return (double) count;
}

/* ----------------------------------------------------------------------
   fix_modify GEL_BONDS breaking yes|no: "no" suspends eqs 4-5 (the bonds
   keep their forces, dashpots and history), so that a packing relaxed
   under a held loader is judged for breaks only once it is at rest
------------------------------------------------------------------------- */

int FixGelBonds::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "breaking") != 0) return 0;
  if (narg < 2) error->all(FLERR, "Illegal fix_modify {} breaking: expected yes or no", id);
  breaking = utils::logical(FLERR, arg[1], false, lmp);
  return 2;
}

/* ----------------------------------------------------------------------
   [1] energy dissipated by the dashpots, [2] elastic energy released by
   broken bonds, [3] bonds broken in tension, [4] in shear, [5] intact bonds,
   [6] energy dissipated by the softening of cohesive bonds, [7] the
   volumetric energy at the last force evaluation (part of ebond; 0 without
   the term)
------------------------------------------------------------------------- */

double FixGelBonds::compute_vector(int n)
{
  double one = 0.0;
  switch (n) {
    case 0:
      one = e_dissipated;
      break;
    case 1:
      one = e_released;
      break;
    case 2:
      one = n_tension;
      break;
    case 3:
      one = n_shear;
      break;
    case 4:
      one = count_intact();
      break;
    case 5:
      one = e_cohesive;
      break;
    case 6:
      one = e_volumetric;
      break;
    default:
      break;
  }
  double all;
  MPI_Allreduce(&one, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

/* ----------------------------------------------------------------------
   global restart record: totals and all break events, gathered on rank 0.
   The per-atom history is written next by Modify, so write it back first.
------------------------------------------------------------------------- */

void FixGelBonds::write_restart(FILE *fp)
{
  if (store_valid && store_dirty) write_back();

  double mine[NTOTAL] = {e_dissipated, e_released, n_tension, n_shear, e_cohesive};
  double tot[NTOTAL];
  MPI_Allreduce(mine, tot, NTOTAL, MPI_DOUBLE, MPI_SUM, world);

  const int me = comm->me;
  const int nprocs = comm->nprocs;
  int count = nevents * NEVENT;
  int *counts = nullptr, *displs = nullptr;
  if (me == 0) {
    counts = new int[nprocs];
    displs = new int[nprocs];
  }
  MPI_Gather(&count, 1, MPI_INT, counts, 1, MPI_INT, 0, world);

  int ntotal = 0;
  if (me == 0)
    for (int p = 0; p < nprocs; p++) {
      displs[p] = ntotal;
      ntotal += counts[p];
    }

  const int nhead = NTOTAL + 2;
  double *list = nullptr;
  if (me == 0) list = new double[nhead + ntotal];
  double dummy = 0.0;
  double *sendbuf = (nevents > 0) ? events[0] : &dummy;
  MPI_Gatherv(sendbuf, count, MPI_DOUBLE, (me == 0) ? list + nhead : nullptr, counts, displs,
              MPI_DOUBLE, 0, world);

  if (me == 0) {
    list[0] = RESTART_TAG;
    for (int k = 0; k < NTOTAL; k++) list[1 + k] = tot[k];
    list[NTOTAL + 1] = (double) (ntotal / NEVENT);
    int size = (nhead + ntotal) * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), nhead + ntotal, fp);
  }

  delete[] list;
  delete[] counts;
  delete[] displs;
}

/* ----------------------------------------------------------------------
   all ranks get the record; rank 0 takes over the totals and events
------------------------------------------------------------------------- */

void FixGelBonds::restart(char *buf)
{
  auto *list = (double *) buf;
  if (list[0] != RESTART_TAG)
    error->all(FLERR,
               "Fix GEL_BONDS: restart record has layout {}, this plugin reads layout {} only "
               "(a restart file of another lmpgel version: start again from the data file)",
               list[0], RESTART_TAG);

  e_dissipated = e_released = n_tension = n_shear = e_cohesive = 0.0;
  nevents = 0;
  if (comm->me == 0) {
    e_dissipated = list[1];
    e_released = list[2];
    n_tension = list[3];
    n_shear = list[4];
    e_cohesive = list[5];
    const int nev = static_cast<int>(list[NTOTAL + 1]);
    if (nev > maxevents) grow_events(nev + DELTA_EVENT);
    for (int e = 0; e < nev; e++)
      for (int k = 0; k < NEVENT; k++) events[e][k] = list[NTOTAL + 2 + e * NEVENT + k];
    nevents = nev;
  }
  size_local_rows = nevents;
}

/* ---------------------------------------------------------------------- */

void FixGelBonds::grow_arrays(int nmax)
{
  // new rows start zeroed: atoms read from a data file get no set_arrays()
  memory->grow(hist, nmax, (stride > 0) ? stride : 1, "gel:hist");
  for (int i = nmax_hist; i < nmax; i++)
    for (int k = 0; k < stride; k++) hist[i][k] = 0.0;
  if (nmax > nmax_hist) nmax_hist = nmax;
}

void FixGelBonds::copy_arrays(int i, int j, int /*delflag*/)
{
  if (stride > 0) memcpy(hist[j], hist[i], sizeof(double) * stride);
}

void FixGelBonds::set_arrays(int i)
{
  for (int k = 0; k < stride; k++) hist[i][k] = 0.0;
}

int FixGelBonds::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < stride; k++) buf[k] = hist[i][k];
  return stride;
}

int FixGelBonds::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < stride; k++) hist[nlocal][k] = buf[k];
  return stride;
}

/* ---------------------------------------------------------------------- */

int FixGelBonds::pack_restart(int i, double *buf)
{
  buf[0] = stride + 1;
  for (int k = 0; k < stride; k++) buf[k + 1] = hist[i][k];
  return stride + 1;
}

void FixGelBonds::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;

  // skip to the nth set of extra values
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int nstored = static_cast<int>(extra[nlocal][m]) - 1;
  m++;

  const int ncopy = (nstored < stride) ? nstored : stride;
  for (int k = 0; k < ncopy; k++) hist[nlocal][k] = extra[nlocal][m + k];
  for (int k = ncopy; k < stride; k++) hist[nlocal][k] = 0.0;
}

int FixGelBonds::size_restart(int /*i*/)
{
  return stride + 1;
}

int FixGelBonds::maxsize_restart()
{
  return stride + 1;
}

/* ---------------------------------------------------------------------- */

double FixGelBonds::memory_usage()
{
  double bytes = (double) atom->nmax * stride * sizeof(double);
  bytes += (double) maxbond * ((nstorew + 1 + NREF) * sizeof(double) + 2 * sizeof(int));
  bytes += (double) maxevents * NEVENT * sizeof(double);
  return bytes;
}
