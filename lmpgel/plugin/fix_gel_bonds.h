/* -*- c++ -*- ----------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   Fix GEL_BONDS: internal fix created by bond_style gel (fix ID GEL_BONDS).
   It owns
   - the per-bond history (F_n, M[3], F_s[3], damage, reference vector) as per-atom arrays over the
     bond slots of each atom, so that it migrates with the atoms and is
     written to and read from restart files (idiom of fix BOND_HISTORY);
   - a per-bondlist copy of that history (bondstore) that the bond style
     works on, refreshed after every neighbor-list build and written back
     to the atoms before atoms are exchanged;
   - the cumulative energy and break counters (global vector) and the
     list of break events (local array);
   - one spring per pair (special_bonds lj 0 1 1 coul 1 1 1): bonded pairs
     are in the pair's neighbour list with the 1-2 bits, so the contact
     skips them; when a bond breaks, the bits of that pair are cleared in
     the neighbour list before the next force evaluation and the partners
     leave each other's special lists before the next neighbour build
     (what LAMMPS's fix update/special/bonds does for the BPM bonds), so
     the pair is a frictional contact from the next step on.
   Users never create it; it is documented in docs/plugin.md.
------------------------------------------------------------------------- */

#ifndef LMPGEL_FIX_GEL_BONDS_H
#define LMPGEL_FIX_GEL_BONDS_H

#include "fix.h"

#include <utility>
#include <vector>

namespace LAMMPS_NS {

class FixGelBonds : public Fix {
  friend class BondGel;
  friend class BondGelPlain;

 public:
  // history values per bond: F_n, M_x, M_y, M_z, F_s,x, F_s,y, F_s,z, the
  // damage D of a cohesive bond (0 for a brittle one) and the reference
  // vector R of the volumetric term, from the atom with the smaller ID to
  // the other one (3 components, z = 0 in 2D; zero until the term first
  // sees the bond)
  static constexpr int NHIST = 11;
  static constexpr int DAMAGE = 7;    // offset of D in a history row
  static constexpr int REF = 8;       // offset of R in a history row
  static constexpr int NREF = 3;      // components of R
  // values per bond in bondstore: NHIST3 = 7 in 3D (all but D, which is
  // in bonddamage); in 2D (M_x, M_y, F_s,z are zero) NHIST2 = 4: F_n, M_z,
  // F_s,x, F_s,y (the per-atom arrays, migration and restart files keep NHIST)
  static constexpr int NHIST3 = 7;
  static constexpr int NHIST2 = 4;
  static constexpr int store_width(int dimension) { return dimension == 2 ? NHIST2 : NHIST3; }
  // columns of a break event: step, id_i, id_j, mode, x, y, z
  static constexpr int NEVENT = 7;
  enum { TENSION = 1, SHEAR = 2 };

  FixGelBonds(class LAMMPS *, int, char **);
  ~FixGelBonds() override;
  int setmask() override;
  void init() override;

  void setup_pre_exchange() override;
  void pre_exchange() override;
  void min_pre_exchange() override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void min_post_neighbor() override;
  void post_run() override;
  void setup_pre_force(int) override;
  void pre_force(int) override;

  double compute_vector(int) override;
  int modify_param(int, char **) override;

  void write_restart(FILE *) override;
  void restart(char *) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  double memory_usage() override;

  // history of the bond between local atom i and the atom with ID jtag
  // (nullptr if not found); brings the per-atom arrays up to date first
  const double *atom_history(int i, tagint jtag);

  // changes whenever this fix clears the bits of a pair in the pair style's
  // neighbour list (a bonded pair becomes a contact candidate)
  bigint pair_bits_cleared() const { return bits_cleared; }

 protected:
  int nslot;     // bond slots per atom (atom->bond_per_atom)
  int stride;    // doubles per atom in hist = nslot * NHIST
  double **hist;    // per-atom history [nmax][stride]
  int nmax_hist;    // rows of hist allocated so far

  int maxbond;           // allocated rows of bondstore / bondslot
  int nstore;            // rows valid (= neighbor->nbondlist when valid)
  double **bondstore;    // per-bondlist history [maxbond][nstorew]
  double *bonddamage;    // per-bondlist damage D [maxbond]
  double **bondref;      // per-bondlist reference vector R [maxbond][NREF] (smaller ID -> larger; 0: not yet set)
  int nstorew;           // columns of bondstore: store_width(dimension)
  int **bondslot;        // slot of the bond in bondlist[n][0], [n][1] (-1: ghost)
  int store_valid;       // bondstore/bondslot match the current bondlist
  int store_dirty;       // bondstore newer than the per-atom arrays
  bigint generation;     // changes whenever bondlist types may have changed
                         // (store refreshed, bond broken)

  // cumulative totals of this rank (MPI-summed on output)
  double e_dissipated, e_released;
  double e_cohesive;    // dissipated by the softening of cohesive bonds
  double e_volumetric;  // volumetric energy of this rank's atoms at the last evaluation (not a total)
  double n_tension, n_shear;

  // one spring per pair: bonded pairs get no contact (special_lj[1] = 0);
  // pairs (atom IDs) broken since the last pre_force
  int exclude_bonded;
  std::vector<std::pair<tagint, tagint>> newly_broken;
  bigint bits_cleared;    // neighbour-list entries whose 1-2 bits pre_force cleared, so far

  // 0 while 'fix_modify GEL_BONDS breaking no' (the held relaxation of a
  // loader, docs/scenes.md): no bond breaks; they keep their forces,
  // dashpots and history
  int breaking;

  // break events recorded by this rank
  int nevents, maxevents;
  double **events;

  void check_layout();
  void refresh_store();
  void write_back();
  int find_slot(int, tagint) const;
  void break_bond(int n, int mode, double energy, int owner, const double *xmid, tagint itag,
                  tagint jtag);
  void grow_events(int);
  double count_intact() const;
  void remove_broken_specials();
};

}    // namespace LAMMPS_NS

#endif
