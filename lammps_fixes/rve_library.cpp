/* ----------------------------------------------------------------------
   rvelab: C functions the Python side calls (through ctypes on this
   plugin) to set F and read the outputs of all RVEs of one fix in a single
   call each, instead of one fix_modify or extract_fix per RVE and entry.
   Every function returns 0 on success and -1 on error; the message is then
   in rvelab_last_error(). Functions that reduce over ranks are collective.
------------------------------------------------------------------------- */

#include "fix_rve.h"

#include "lammps.h"
#include "modify.h"

#include <exception>
#include <string>

using namespace LAMMPS_NS;

static std::string last_error;
static std::string last_modes;    // the modes of the last rvelab_fix_modes call

static FixRVE *find_rve_fix(void *handle, const char *id)
{
  auto *lmp = static_cast<LAMMPS *>(handle);
  Fix *fix = lmp->modify->get_fix_by_id(id);
  if (!fix) throw std::runtime_error(std::string("no fix with ID '") + id + "'");
  auto *rve = dynamic_cast<FixRVE *>(fix);
  if (!rve)
    throw std::runtime_error(std::string("fix '") + id + "' is " + fix->style +
                             ", not an rve fix (rve/linear, rve/periodic, rve/traction)");
  return rve;
}

template <class Body> static int guarded(Body body)
{
  try {
    body();
    return 0;
  } catch (std::exception &e) {
    last_error = e.what();
    return -1;
  }
}

extern "C" {

const char *rvelab_last_error()
{
  return last_error.c_str();
}

// number of RVEs of fix id, written to *nrve
int rvelab_fix_nrve(void *handle, const char *id, int *nrve)
{
  return guarded([&] { *nrve = find_rve_fix(handle, id)->rve_count(); });
}

// the smallest det F the fix accepts (keyword min_det), written to *value
int rvelab_fix_min_det(void *handle, const char *id, double *value)
{
  return guarded([&] { *value = find_rve_fix(handle, id)->smallest_det(); });
}

// constant F (n x 9, row-major) for RVEs first..first+n-1 (0-based)
int rvelab_fix_set_F(void *handle, const char *id, int first, int n, const double *f)
{
  return guarded([&] { find_rve_fix(handle, id)->set_F_constant(first, n, f); });
}

// penalty modes of the stability guard (collective): *n modes, one line each in
// rvelab_last_modes() as "lambda rotational name" (omega^2 = eps lambda, lambda
// with the unit style's ftm2v); the current penalties in eps[0] (eps_f) and
// eps[1] (eps_c), 0 while still to be chosen at the first run
int rvelab_fix_modes(void *handle, const char *id, int *n, double *eps)
{
  return guarded([&] {
    const auto modes = find_rve_fix(handle, id)->stability_modes(eps[0], eps[1]);
    last_modes.clear();
    for (const auto &m : modes)
      last_modes += fmt::format("{:.17g} {} {}\n", m.lambda, m.rotational, m.name);
    *n = (int) modes.size();
  });
}

const char *rvelab_last_modes()
{
  return last_modes.c_str();
}

// outputs of all RVEs, nrve x NOUT (collective: every rank must call)
int rvelab_fix_outputs(void *handle, const char *id, double *out)
{
  return guarded([&] { find_rve_fix(handle, id)->copy_outputs(out); });
}
}
