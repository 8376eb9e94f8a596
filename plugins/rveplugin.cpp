/* ----------------------------------------------------------------------
   rvelab: registers the rve fix styles with LAMMPS. LAMMPS loads this
   file from LAMMPS_PLUGIN_PATH (set by the lammps Python package from the
   'lammps.plugins' entry point) or through 'plugin load'.
------------------------------------------------------------------------- */

#include "lammpsplugin.h"

#include "fix_rve_linear.h"
#include "fix_rve_periodic.h"
#include "fix_rve_relax.h"
#include "compute_rve_ellipse_contacts.h"
#include "fix_rve_ellipse_history.h"
#include "fix_rve_ellipse_wall.h"
#include "fix_rve_traction.h"
#include "pair_rve_ellipse.h"

#include <cstdio>
#include <dlfcn.h>

using namespace LAMMPS_NS;

#ifndef RVELAB_LAMMPS_VERSION
#error "RVELAB_LAMMPS_VERSION (e.g. \"22 Jul 2025\") must be defined by the build"
#endif
#ifndef RVELAB_LAMMPS_VERSION_NUM
#error "RVELAB_LAMMPS_VERSION_NUM (e.g. 20250722) must be defined by the build"
#endif
#ifndef RVELAB_VERSION
#define RVELAB_VERSION "unknown"
#endif

template <class T> static Fix *fix_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new T(lmp, argc, argv);
}

struct Style {
  const char *name;
  const char *info;
  lammpsplugin_factory2 *creator;
};

static const Style STYLES[] = {
    {"rve/linear", "linear-displacement (D) frame constraint",
     (lammpsplugin_factory2 *) &fix_creator<FixRVELinear>},
    {"rve/periodic", "periodic (P) frame constraint",
     (lammpsplugin_factory2 *) &fix_creator<FixRVEPeriodic>},
    {"rve/traction", "uniform-traction (S) frame constraint",
     (lammpsplugin_factory2 *) &fix_creator<FixRVETraction>},
    {"rve/relax", "leapfrog with implicit mass-proportional damping (quasi-static relaxation)",
     (lammpsplugin_factory2 *) &fix_creator<FixRVERelax>},
    {"rve/ellipse/wall", "plane wall for the ellipses of pair rve/ellipse",
     (lammpsplugin_factory2 *) &fix_creator<FixRVEEllipseWall>},
    {"rve/ellipse/history", "contact history of pair rve/ellipse (internal)",
     (lammpsplugin_factory2 *) &fix_creator<FixRVEEllipseHistory>},
};

static Pair *ellipse_creator(LAMMPS *lmp)
{
  return new PairRVEEllipse(lmp);
}

static Compute *contacts_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new ComputeRVEEllipseContacts(lmp, argc, argv);
}

// The plugin's C++ classes depend on the exact layout of LAMMPS's classes, so
// it refuses to register into any other LAMMPS version. The version is asked
// through the C library interface, which is stable across versions.
static bool version_matches(void *lmp)
{
  using version_fn = int (*)(void *);
  auto host_version = (version_fn) dlsym(RTLD_DEFAULT, "lammps_version");
  const int host = host_version ? host_version(lmp) : -1;
  if (host == RVELAB_LAMMPS_VERSION_NUM) return true;
  fprintf(stderr,
          "ERROR: rvelab plugin (rvelab %s) was built for LAMMPS %d (%s) and refuses to load "
          "into LAMMPS %d: its fix styles are NOT available. Install rvelab against the "
          "matching LAMMPS (pip install lammps[mpi]==<the version rvelab pins>, then reinstall "
          "rvelab).\n",
          RVELAB_VERSION, RVELAB_LAMMPS_VERSION_NUM, RVELAB_LAMMPS_VERSION, host);
  fflush(stderr);
  return false;
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  if (!version_matches(lmp)) return;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;
  for (const Style &s : STYLES) {
    lammpsplugin_t plugin;
    plugin.version = RVELAB_LAMMPS_VERSION;
    plugin.style = "fix";
    plugin.name = s.name;
    plugin.info = s.info;
    plugin.author = "rvelab developers";
    plugin.creator.v2 = s.creator;
    plugin.handle = handle;
    (*register_plugin)(&plugin, lmp);
  }
  lammpsplugin_t pair;
  pair.version = RVELAB_LAMMPS_VERSION;
  pair.style = "pair";
  pair.name = "rve/ellipse";
  pair.info = "frictional contact of 2D ellipses (exact geometry, the thesis's law)";
  pair.author = "rvelab developers";
  pair.creator.v1 = (lammpsplugin_factory1 *) &ellipse_creator;
  pair.handle = handle;
  (*register_plugin)(&pair, lmp);
  lammpsplugin_t compute;
  compute.version = RVELAB_LAMMPS_VERSION;
  compute.style = "compute";
  compute.name = "rve/ellipse/contacts";
  compute.info = "contacts of pair rve/ellipse: counts per atom, normals and forces per contact";
  compute.author = "rvelab developers";
  compute.creator.v2 = (lammpsplugin_factory2 *) &contacts_creator;
  compute.handle = handle;
  (*register_plugin)(&compute, lmp);
}

// lets rvelab (Python) and tests ask which LAMMPS this plugin was built for
extern "C" int rvelab_plugin_lammps_version()
{
  return RVELAB_LAMMPS_VERSION_NUM;
}
