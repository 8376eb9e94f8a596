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

// fixes and computes are made from (lmp, argc, argv), pair styles from lmp alone
template <class T> static void *with_args(void *lmp, int argc, char **argv)
{
  return new T((LAMMPS *) lmp, argc, argv);
}

template <class T> static void *without_args(void *lmp)
{
  return new T((LAMMPS *) lmp);
}

struct Style {
  const char *kind;    // "fix", "pair" or "compute"
  const char *name;
  const char *info;
  lammpsplugin_factory1 *v1;    // pair styles
  lammpsplugin_factory2 *v2;    // the others
};

static const Style STYLES[] = {
    {"fix", "rve/linear", "linear-displacement (D) frame constraint", nullptr, &with_args<FixRVELinear>},
    {"fix", "rve/periodic", "periodic (P) frame constraint", nullptr, &with_args<FixRVEPeriodic>},
    {"fix", "rve/traction", "uniform-traction (S) frame constraint", nullptr, &with_args<FixRVETraction>},
    {"fix", "rve/relax", "leapfrog with implicit mass-proportional damping (quasi-static relaxation)", nullptr,
     &with_args<FixRVERelax>},
    {"fix", "rve/ellipse/wall", "plane wall for the ellipses of pair rve/ellipse", nullptr,
     &with_args<FixRVEEllipseWall>},
    {"fix", "rve/ellipse/history", "contact history of pair rve/ellipse (internal)", nullptr,
     &with_args<FixRVEEllipseHistory>},
    {"pair", "rve/ellipse", "frictional contact of 2D ellipses (exact geometry, the thesis's law)",
     &without_args<PairRVEEllipse>, nullptr},
    {"compute", "rve/ellipse/contacts", "contacts of pair rve/ellipse: counts per atom, normals and forces",
     nullptr, &with_args<ComputeRVEEllipseContacts>},
};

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
    plugin.style = s.kind;
    plugin.name = s.name;
    plugin.info = s.info;
    plugin.author = "rvelab developers";
    if (s.v1)
      plugin.creator.v1 = s.v1;
    else
      plugin.creator.v2 = s.v2;
    plugin.handle = handle;
    (*register_plugin)(&plugin, lmp);
  }
}

// lets rvelab (Python) and tests ask which LAMMPS this plugin was built for
extern "C" int rvelab_plugin_lammps_version()
{
  return RVELAB_LAMMPS_VERSION_NUM;
}
