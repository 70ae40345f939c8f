/* -*- c++ -*- ----------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   bond_style gel [criterion total|spring] [scale none|radii]
   bond_coeff T K_n K_s n_bond s_bond eta_n eta_s phi_degrees lambda [cohesive G_b] [volumetric K_v]

   With 'volumetric K_v' the bonds of type T also carry the many-body
   volumetric term E_v = sum_i K_v V_i theta_i^2 / 2 of their particles
   (docs/physics.md, "Volumetric term (option)"; bond_gel_volumetric.cpp).
   With 'cohesive G_b' the bonds of type T soften past their strength and
   dissipate G_b per unit of their cross-section before they break
   (docs/physics.md, "Cohesive bonds (option)").
   With 'scale radii' each bond's K_n, K_s are the type's values times A/L
   and its n_bond, s_bond times A, from its own radii (bond_geometry): the
   coefficients are then moduli and strengths of the bond material.

   Incremental parallel bond of the hydrogel model (eqs 1-5 of the paper),
   exactly as specified in docs/physics.md; interface in docs/plugin.md.
------------------------------------------------------------------------- */

#ifndef LMPGEL_BOND_GEL_H
#define LMPGEL_BOND_GEL_H

#include "bond.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class BondGel : public Bond {
 public:
  enum { TOTAL = 0, SPRING = 1 };
  enum { NONE = 0, RADII = 1 };

  BondGel(class LAMMPS *);
  ~BondGel() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  double memory_usage() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

 protected:
  int criterion;
  int scale;    // NONE or RADII

  // per-type coefficients as given
  double *kn, *ks, *nbond, *sbond, *etan, *etas, *phi, *lambda;
  double *gcoh;           // cohesive: G_b per type (energy/area); 0 = brittle
  int cohesive;           // a bond type is cohesive: the kernel's cohesive path
  double *kv;             // volumetric: K_v per type (pressure); 0 = no volumetric term
  int volumetric;         // a bond type has the volumetric term
  double *unbreakable;    // +inf per type: the strengths while breaking is suspended
  // derived per-type constants of the kernel
  double *cn, *cs, *tanphi, *lam2, *half_inv_kn, *half_inv_ks;

  char *id_fix;
  class FixGelBonds *fix;

  double *r_estimate;    // per-type bond-length estimate for equilibrium_distance()
  int r_estimate_done;

  // pass 1 of the kernel, kept between bond-list changes: per block of
  // BLOCK bond-list entries, the intact bonds in bond-list order (index n,
  // type, i, j; i has the smaller ID) from blkstart[k], blkcount[k] of
  // them, padded to a multiple of 4 with copies of the last one
  int *ord_n, *ord_t, *ord_i, *ord_j;
  // scale radii or cohesive: A, A / L, L / A of each listed bond
  double *ord_ga, *ord_gk, *ord_igk;
  int *blkstart, *blkcount;
  int maxorder, maxblk;
  int order_valid;
  bigint order_ncalls, order_generation;
  int order_nbondlist;
  int **order_bondlist;
  // volumetric term: per bond-list entry the type of a volumetric bond intact
  // at the start of the step (0 otherwise) and its reference vector R (3 per
  // entry, from bondlist[n][0] to [n][1]); per atom the sums (kept bonds:
  // A, B, sum r0^D, sum K_v r0^D; bonds broken in this step: the same) and the
  // force coefficient G (3 x 3) forward-communicated to the ghosts
  int *vol_type;
  double *vol_ref, *vol_sum, *vol_coef;
  int maxvolbond, maxvolatom;
  template <int DIM> void volumetric_start();
  template <int DIM> void volumetric_forces();

  void build_order();
  void bond_geometry(int, int, double &, double &, double &) const;

  int keyword_choice(int, char **, int, const std::vector<std::string> &) const;
  void allocate();
  void create_fix();
  void derive(int);
  template <int DIM, int SETUP, int CRIT, int ONE, int SCALE, int COH> void eval();
  template <int DIM, int SETUP, int CRIT> void eval_types();
  template <int DIM, int SETUP> void eval_criterion();
};

}    // namespace LAMMPS_NS

#endif
