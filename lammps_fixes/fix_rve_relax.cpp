/* ----------------------------------------------------------------------
   rvelab: fix rve/relax
------------------------------------------------------------------------- */

#include "fix_rve_relax.h"

#include "rve_inertia.h"
#include "rve_math.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "update.h"
#include "utils.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ----------------------------------------------------------------------
   fix ID group rve/relax alpha A
------------------------------------------------------------------------- */

FixRVERelax::FixRVERelax(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), alpha(0.0), rotations(0)
{
  if (narg != 5 || strcmp(arg[3], "alpha") != 0)
    error->all(FLERR, "Fix {} (rve/relax): syntax is 'fix ID group rve/relax alpha A' with A >= 0, "
               "got {} arguments", id, narg);
  set_alpha(arg[4]);
  time_integrate = 1;
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  dynamic_group_allow = 1;
}

void FixRVERelax::set_alpha(const char *word)
{
  const double a = utils::numeric(FLERR, word, false, lmp);
  if (!(a >= 0.0))
    error->all(FLERR, "Fix {} (rve/relax): alpha must be >= 0, got {}", id, word);
  alpha = a;
}

int FixRVERelax::setmask()
{
  return INITIAL_INTEGRATE;
}

void FixRVERelax::init()
{
  rotations = atom->omega_flag && atom->torque_flag && atom->radius_flag;
  if (!atom->rmass_flag && !atom->mass)
    error->all(FLERR, "Fix {} (rve/relax) needs per-atom or per-type masses", id);
}

/* ----------------------------------------------------------------------
   leapfrog with implicit damping (4.52): velocities are half-step values,
   v <- [(1 - alpha dt/2) v + dt f/m] / (1 + alpha dt/2), then x += dt v (4.53);
   the same for omega with torque / I (rve_inertia.h), then the particle's own
   orientation quaternion, if it has one (atom_style bpm/sphere), turns by
   omega dt (in 2D about z only). The forces in atom->f are those of the
   current positions (from the end of the previous step). Stable for any
   alpha: a heavily damped step is a gradient step of size dt^2 / (m (1 + alpha dt/2)).
------------------------------------------------------------------------- */

void FixRVERelax::initial_integrate(int)
{
  const double dt = update->dt;
  const double c = 0.5 * alpha * dt;
  const double keep = (1.0 - c) / (1.0 + c), kick = dt * force->ftm2v / (1.0 + c);
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double m = atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
    for (int d = 0; d < 3; d++) {
      v[i][d] = keep * v[i][d] + kick * f[i][d] / m;
      x[i][d] += dt * v[i][d];
    }
  }
  if (!rotations) return;
  double **omega = atom->omega, **torque = atom->torque, **quat = atom->quat_flag ? atom->quat : nullptr;
  double *const *ab = RVEInertia::semi_axes(atom);
  const bool planar = domain->dimension == 2;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || atom->radius[i] == 0.0) continue;
    const double inertia = RVEInertia::moment(atom->rmass[i], atom->radius[i], ab, i);
    for (int d = 0; d < 3; d++) omega[i][d] = keep * omega[i][d] + kick * torque[i][d] / inertia;
    if (!quat) continue;
    const double w[3] = {planar ? 0.0 : omega[i][0], planar ? 0.0 : omega[i][1], omega[i][2]};
    RVEMath::quat_advance(quat[i], w, dt);
  }
}

/* ----------------------------------------------------------------------
   fix_modify ID alpha A (the driver follows the schedule 4.54 this way)
------------------------------------------------------------------------- */

int FixRVERelax::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "alpha") != 0) return 0;
  if (narg < 2) error->all(FLERR, "Fix {} (rve/relax): fix_modify alpha needs a value >= 0", id);
  set_alpha(arg[1]);
  return 2;
}

double FixRVERelax::compute_scalar()
{
  return alpha;
}
