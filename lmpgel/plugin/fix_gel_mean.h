/* -*- c++ -*- ----------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   fix gel/mean: the mean of an equal-style variable over the steps of the
   current run, sampled at the end of every step.

     fix ID group gel/mean v_name

   Global scalar (intensive): the mean over steps n0+1 ... n of the run
   that started at step n0 (the last run, between runs; 0 before any step). For a run of N steps that
   starts at a multiple of N it is, bit for bit, what
   "fix ave/time 1 N N v_name" reports at its end.

   Why not fix ave/time: every fix that samples each step (ave/time,
   vector, print) asks LAMMPS to keep every time-dependent compute current
   at the next step (Modify::addstep_compute), and compute pe and pressure,
   which thermo always has, then make every force style tally energies and
   virials at every step. This fix leaves that out, so the variable may use
   forces, positions, fix outputs and computes that need no tally (compute
   reduce, fcm(), ...); one that needs them (compute pe, pressure) stops
   the run with LAMMPS's "Energy was not tallied on needed timestep".
------------------------------------------------------------------------- */

#ifndef LMPGEL_FIX_GEL_MEAN_H
#define LMPGEL_FIX_GEL_MEAN_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixGelMean : public Fix {
 public:
  FixGelMean(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void end_of_step() override;
  double compute_scalar() override;

 private:
  std::string name;    // the variable, without v_
  int ivar;
  bigint first;    // first step of the run the mean is of
  double sum;
  bigint count;
};

}    // namespace LAMMPS_NS

#endif
