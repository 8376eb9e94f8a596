/* ----------------------------------------------------------------------
   rvelab: fix rve/linear with 'enforce exact' (fix_rve_exact.cpp): every
   frame atom is at O + F (X_q - O) with velocity dF/dt (X_q - O), its force
   is removed (a_q = -f_q, as the target does not accelerate within a step)
   and, under rotate fixed|macro, its torque and angular velocity too, its
   orientation held at the target's. No communication: each rank projects
   the frame atoms it owns.
------------------------------------------------------------------------- */

#include "fix_rve_linear.h"

#include "atom.h"
#include "comm.h"
#include "group.h"

#include "rve_math.h"

#include <cmath>

using namespace LAMMPS_NS;
using namespace RVEMath;

double FixRVELinear::exact_positions(const Metric &, bool velocities)
{
  update_targets();
  double **x = atom->x, **v = atom->v;
  const Unwrapper unwrap = unwrapper();
  const bool rotations = rotation_flag;
  const double identity[4] = {1.0, 0.0, 0.0, 0.0};
  double moved = 0.0;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], k = frame_rve[q];
    const double *t = &xtarget[3 * q];
    double xu[3];
    unwrap(i, xu);
    for (int c = 0; c < dim; c++) {
      const double delta = t[c] - xu[c];
      x[i][c] += delta;
      moved = std::fmax(moved, std::fabs(delta));
    }
    if (velocities) {
      const double *o = frame.rves[k].origin;
      const double dX[3] = {Xframe[3 * q] - o[0], Xframe[3 * q + 1] - o[1], Xframe[3 * q + 2] - o[2]};
      double vt[3];
      matvec3(&fbar_rate[9 * k], dX, vt);
      for (int c = 0; c < dim; c++) v[i][c] = vt[c];
    }
    if (!rotations) continue;
    const double *qt = rotate == ROT_MACRO ? &fbar_qrot[4 * k] : identity;
    for (int c = 0; c < 4; c++) state[i][QW + c] = qt[c];
    if (own_orientation) quat_mul(qt, &state[i][RW], atom->quat[i]);
    if (velocities) {
      double *om = atom->omega[i];
      if (dim == 3) om[0] = om[1] = 0.0;
      om[2] = 0.0;
    }
  }
  return moved;
}

void FixRVELinear::exact_forces(const Metric &)
{
  double **f = atom->f;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j];
    const double fnew[3] = {0.0, 0.0, dim == 2 ? f[i][2] : 0.0};
    replace_force(q, f[i], fnew);
    if (!rotation_flag) continue;
    double *t = atom->torque[i];
    if (dim == 3) t[0] = t[1] = 0.0;
    t[2] = 0.0;
  }
}

// dim translations of every frame atom in group igroup
bigint FixRVELinear::exact_dof(int igroup)
{
  const int bit = group->bitmask[igroup];
  bigint n = 0, n_all = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && (atom->mask[i] & bit) && state[i][FRAME] > 0.0) n++;
  MPI_Allreduce(&n, &n_all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return dim * n_all;
}
