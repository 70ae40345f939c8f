/* -*- c++ -*- ----------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   The C interface through which LAMMPS loads a plugin. The LAMMPS wheel
   does not ship this header, so we declare it ourselves. The layout must
   match what LAMMPS (src/plugin.cpp, 22 Jul 2025) expects: LAMMPS calls
   lammpsplugin_init(lmp, dso_handle, register_function) and copies the
   struct that the plugin passes to register_function(struct, lmp).
   Field order and types below are that ABI (unchanged since 2021):
   version, style, name, info, author, creator (a union of the two factory
   signatures), handle.
------------------------------------------------------------------------- */

#ifndef LMPGEL_LAMMPSPLUGIN_H
#define LMPGEL_LAMMPSPLUGIN_H

#ifdef __cplusplus
extern "C" {
#endif

// factory for pair, bond, angle, ... styles: Style *(LAMMPS *)
typedef void *(lammpsplugin_factory1)(void *);
// factory for fix, compute, region styles: Style *(LAMMPS *, int narg, char **arg)
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
  const char *version;    // LAMMPS version string the plugin was built against
  const char *style;      // "bond", "fix", ...
  const char *name;       // style name as used in input scripts
  const char *info;       // one-line description printed when loading
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;    // DSO handle, passed through for reference counting
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);

// entry point looked up with dlsym(); must have C linkage
void lammpsplugin_init(void *lmp, void *handle, void *regfunc);

#ifdef __cplusplus
}
#endif

#endif
