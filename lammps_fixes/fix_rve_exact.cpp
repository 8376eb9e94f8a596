/* ----------------------------------------------------------------------
   rvelab: 'enforce exact' of the rve frame fixes, the hooks shared by D, P
   and S (doc/exact_constraints.md).

   A frame constraint is linear in the positions, C x = b(F). It is imposed
   RATTLE-like, by projection in the metric D (the inverse masses in MD):
   - forces, after every force evaluation: f <- f - C^T (C D C^T)^-1 C D f;
     the removed part is the support force a_q (a_q = m_q xddot_q - f_q);
   - positions and velocities, after every position update:
     x <- x - D C^T (C D C^T)^-1 (C x - b), the same for v with db/dt.
   With projected forces an integrator that is linear in the forces (velocity
   Verlet, fix rve/relax, the thermostats' velocity scaling) keeps C v = db/dt
   and C x = b exactly; the position projection then only removes round-off.
   The forces are projected in post_force(): the part removed is the
   reaction to the interactions (and to the fixes defined before this one).
   What fixes defined after it add in post_force() (damping, thermostats,
   gravity) is projected once more in final_integrate() (in the first
   initial_integrate() of a run for their setup()), without entering the
   reaction: a numerical damping that acts on a held frame atom is no
   support force. A per-particle damping (fix damping/cundall) defined after
   this fix sees the projected forces, so a P group is damped as one body by
   its resultant. The integrators must come after this fix (init() checks).
------------------------------------------------------------------------- */

#include "fix_rve.h"

#include "comm.h"
#include "error.h"
#include "group.h"
#include "modify.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

// the damped-dynamics minimisers step v += dt f / m; the others step along sums of forces
FixRVE::Metric FixRVE::min_metric() const
{
  const char *style = update->minimize_style ? update->minimize_style : "";
  const bool damped = utils::strmatch(style, "^fire") || utils::strmatch(style, "^quickmin");
  return {damped, false};
}

void FixRVE::begin_force_projection()
{
  std::fill(support.begin(), support.end(), 0.0);
  std::fill(multiplier.begin(), multiplier.end(), 0.0);
}

/* ----------------------------------------------------------------------
   a fix that integrates before this one would step with forces not yet
   projected
------------------------------------------------------------------------- */

void FixRVE::check_exact_order()
{
  bool after = false;
  later_forces = 0;
  for (int j = 0; j < modify->nfix; j++) {
    Fix *other = modify->fix[j];
    if (other == this) {
      after = true;
      continue;
    }
    if (!after && (modify->fmask[j] & (INITIAL_INTEGRATE | FINAL_INTEGRATE)))
      error->all(FLERR, "Fix {} ({}) enforce exact: fix {} ({}) integrates, and is defined before "
                 "it, so it would step with forces not yet projected onto the constraint; define "
                 "fix {} before fix {}", id, style, other->id, other->style, id, other->id);
    // enforce2d only zeroes the z components, which the projections of a 2D RVE leave alone
    if (!(modify->fmask[j] & POST_FORCE) || utils::strmatch(other->style, "^enforce2d")) continue;
    if (after)
      later_forces = 1;
    else if (comm->me == 0)
      error->warning(FLERR, "Fix {} ({}) enforce exact: fix {} ({}) is defined before it, so the "
                     "forces it adds enter the support forces (a damping of held frame atoms is no "
                     "reaction); define it after fix {}", id, style, other->id, other->style, id);
  }
}

void FixRVE::project_later_forces()
{
  tally_reaction = 0;
  exact_forces(run_metric());
  tally_reaction = 1;
}

/* ----------------------------------------------------------------------
   MD: the first initial_integrate() after setup projects what fixes
   defined after this one added in their setup() (usually nothing)
------------------------------------------------------------------------- */

void FixRVE::initial_integrate(int)
{
  if (!reproject) return;
  reproject = 0;
  project_later_forces();
}

void FixRVE::final_integrate()
{
  if (later_forces) project_later_forces();
}

/* ----------------------------------------------------------------------
   after the position update. Every fix: a constant F set between runs
   takes effect here when the run skipped its setup (pre no). Exact: the
   rate of a variable F over the step, the tracked orientations of spheres
   turned by this step's omega, then the projection of positions and
   velocities
------------------------------------------------------------------------- */

void FixRVE::post_integrate()
{
  if (f_stale && !f_variable) apply_F_between_runs();
  if (!exact_flag) return;
  const double dt = update->dt;
  if (f_variable || f_stale) {
    evaluate_F();
    for (int j = 0; j < 9 * nrve; j++) fbar_rate[j] = (fbar[j] - fbar_last[j]) / dt;
  } else {
    std::fill(fbar_rate.begin(), fbar_rate.end(), 0.0);
  }
  fbar_last = fbar;
  if (rotation_flag && !own_orientation) {
    const bool planar = (dim == 2);
    for (int i : frame_local) {
      const double *om = atom->omega[i];
      const double w[3] = {planar ? 0.0 : om[0], planar ? 0.0 : om[1], om[2]};
      RVEMath::quat_advance(&state[i][QW], w, dt);
    }
  }
  project_state(run_metric(), true);
}

/* ----------------------------------------------------------------------
   minimisation: the minimiser stepped the positions (and, if damped, the
   velocities) along projected forces, so this removes round-off; a larger
   correction (a damped minimiser's velocity mixing with unequal masses)
   also updates the ghost atoms' copies, which were already communicated
------------------------------------------------------------------------- */

void FixRVE::min_pre_force(int)
{
  project_state(min_metric(), min_metric().mass);
}

void FixRVE::project_state(const Metric &m, bool velocities)
{
  const double moved = exact_positions(m, velocities);
  if (update->whichflag != 2) return;    // in MD the positions are communicated after this
  double moved_all = 0.0;
  MPI_Allreduce(&moved, &moved_all, 1, MPI_DOUBLE, MPI_MAX, world);
  const double size = std::fmax(domain->xprd, std::fmax(domain->yprd, domain->zprd));
  if (moved_all > 1.0e-13 * size) comm->forward_comm();
}

// one reduction of the ranks' shares (a copy on one rank)
void FixRVE::sum_exact_buf()
{
  const int n = (int) exact_buf.size();
  exact_sum.resize(n);
  if (comm->nprocs == 1)
    std::copy(exact_buf.begin(), exact_buf.end(), exact_sum.begin());
  else
    MPI_Allreduce(exact_buf.data(), exact_sum.data(), n, MPI_DOUBLE, MPI_SUM, world);
}

/* ----------------------------------------------------------------------
   support sums a_q (x) (x_q - O) of the owned frame atoms
------------------------------------------------------------------------- */

void FixRVE::tally_exact_support()
{
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || state[i][FRAME] <= 0.0) continue;
    const int q = (int) state[i][FRAME] - 1;
    double xu[3];
    unwrapped(i, xu);
    tally_support(frame_rve[q], &support[3 * q], xu);
  }
}

/* ---------------------------------------------------------------------- */

bigint FixRVE::dof(int igroup)
{
  return exact_flag ? exact_dof(igroup) : 0;
}
