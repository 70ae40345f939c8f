/* ----------------------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   fix gel/mean (see fix_gel_mean.h for the command and why it exists).
------------------------------------------------------------------------- */

#include "fix_gel_mean.h"

#include "error.h"
#include "input.h"
#include "modify.h"
#include "utils.h"
#include "update.h"
#include "variable.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixGelMean::FixGelMean(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), ivar(-1), first(-1), sum(0.0), count(0)
{
  if (narg != 4) error->all(FLERR, "Fix gel/mean: expected 1 argument (v_name), got {}", narg - 3);
  if (!utils::strmatch(arg[3], "^v_.+"))
    error->all(FLERR, "Fix gel/mean: the argument must be an equal-style variable v_name, got {}",
               arg[3]);
  name = arg[3] + 2;
  scalar_flag = 1;
  extscalar = 0;
  global_freq = 1;
  nevery = 1;
}

int FixGelMean::setmask()
{
  return END_OF_STEP;
}

void FixGelMean::init()
{
  ivar = input->variable->find(name.c_str());
  if (ivar < 0) error->all(FLERR, "Fix gel/mean: variable {} does not exist", name);
  if (!input->variable->equalstyle(ivar))
    error->all(FLERR, "Fix gel/mean: variable {} is not equal-style", name);
}

/* the variable as fix ave/time evaluates it, without Modify::addstep_compute
   (header). A new run starts a new mean: "run N pre no" calls no fix's
   setup(), so the run is recognised by its first step. */

void FixGelMean::end_of_step()
{
  if (update->firststep != first) {
    first = update->firststep;
    sum = 0.0;
    count = 0;
  }
  modify->clearstep_compute();
  sum += input->variable->compute_equal(ivar);
  count++;
}

double FixGelMean::compute_scalar()
{
  return count ? sum / (double) count : 0.0;
}
