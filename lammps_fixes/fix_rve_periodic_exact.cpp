/* ----------------------------------------------------------------------
   rvelab: fix rve/periodic with 'enforce exact' (fix_rve_exact.cpp). The
   links x+ - x- = F (X+ - X-) make each connected group of linked frame
   atoms (a face pair, an edge or corner star) one body that only
   translates: x_i = x_g + F (X_i - X_g) about the group's centroid x_g
   (in the metric's weights), equal velocities up to dF/dt (X_i - X_g), and
   under rotate periodic equal orientations and angular velocities. Forces
   are summed over the group and shared in proportion to the weights, the
   torques in proportion to the moments of inertia; in MD the frame
   centroid is then held (its total force removed). One reduction of a few
   numbers per group per projection.
------------------------------------------------------------------------- */

#include "fix_rve_periodic.h"

#include "atom.h"
#include "comm.h"
#include "group.h"

#include "rve_math.h"

#include <algorithm>
#include <cmath>
#include <numeric>

using namespace LAMMPS_NS;
using namespace RVEMath;

/* ----------------------------------------------------------------------
   connected components of the link graph (union-find over frame indices)
------------------------------------------------------------------------- */

void FixRVEPeriodic::find_groups()
{
  std::vector<int> parent(nframe);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (size_t l = 0; l < link_minus.size(); l++) {
    const int a = root(link_minus[l]), b = root(link_plus[l]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);    // the root is the smallest index
  }
  group_of.assign(nframe, -1);
  group_root.clear();
  group_rve.clear();
  for (int q = 0; q < nframe; q++) {
    const int r = root(q);
    if (group_of[r] < 0) {    // r <= q: its group exists once q reaches it
      group_of[r] = (int) group_root.size();
      group_root.push_back(r);
      group_rve.push_back(frame_rve[r]);
    }
    group_of[q] = group_of[r];
  }
  ngroup = (int) group_root.size();
}

// reference centroids, weights and moments of the groups (after gather_reference())
void FixRVEPeriodic::exact_reference()
{
  for (int w = 0; w < 2; w++) {
    group_X[w].assign(3 * ngroup, 0.0);
    group_w[w].assign(ngroup, 0.0);
  }
  group_inertia.assign(ngroup, 0.0);
  for (int q = 0; q < nframe; q++) {
    const int g = group_of[q];
    for (int w = 0; w < 2; w++) {
      const double m = w ? mframe[q] : 1.0;
      group_w[w][g] += m;
      for (int c = 0; c < 3; c++) group_X[w][3 * g + c] += m * Xframe[3 * q + c];
    }
    group_inertia[g] += iframe[q];
  }
  for (int w = 0; w < 2; w++)
    for (int g = 0; g < ngroup; g++)
      for (int c = 0; c < 3; c++) group_X[w][3 * g + c] /= group_w[w][g];
}

/* ----------------------------------------------------------------------
   positions: per group the weighted sums of x, v, I omega and the root's
   orientation; then x_i = x_g + F (X_i - X_g) - s_k with s_k the offset of
   the frame centroid of RVE k from O + F (X_c - O) (MD only)
------------------------------------------------------------------------- */

double FixRVEPeriodic::exact_positions(const Metric &m, bool velocities)
{
  enum { W = 13 };    // sum w x (3), sum w v (3), sum I omega (3), root orientation (4)
  exact_buf.assign(W * ngroup, 0.0);
  const Unwrapper unwrap = unwrapper();
  double **x = atom->x, **v = atom->v;
  const bool rotations = rotation_flag;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], g = group_of[q];
    const double w = weight(q, m);
    double xu[3], *b = &exact_buf[W * g];
    unwrap(i, xu);
    for (int c = 0; c < 3; c++) {
      b[c] += w * xu[c];
      b[3 + c] += w * v[i][c];
    }
    if (!rotations) continue;
    for (int c = 0; c < 3; c++) b[6 + c] += iframe[q] * atom->omega[i][c];
    if (q != group_root[g]) continue;
    double *qi = &state[i][QW];
    if (own_orientation) quat_mul_conj(atom->quat[i], &state[i][RW], qi);
    for (int c = 0; c < 4; c++) b[9 + c] = qi[c];
  }
  sum_exact_buf();
  const double *b_all = exact_sum.data();

  // the frame centroid's offset and velocity per RVE
  exact_work.assign(6 * nrve, 0.0);
  double *shift = exact_work.data();
  if (m.centroid) {
    for (int g = 0; g < ngroup; g++)
      for (int c = 0; c < 6; c++) shift[6 * group_rve[g] + c] += b_all[W * g + c];
    for (int k = 0; k < nrve; k++) {
      const double *o = frame.rves[k].origin;
      const double dX[3] = {centroid_ref[3 * k] - o[0], centroid_ref[3 * k + 1] - o[1],
                            centroid_ref[3 * k + 2] - o[2]};
      double t[3], tv[3];
      matvec3(&fbar[9 * k], dX, t);
      matvec3(&fbar_rate[9 * k], dX, tv);
      double *s = &shift[6 * k];
      for (int c = 0; c < 3; c++) {
        s[c] = s[c] / centroid_mass[k] - o[c] - t[c];
        s[3 + c] = s[3 + c] / centroid_mass[k] - tv[c];
      }
    }
  }

  const int wi = m.mass ? 1 : 0;
  double moved = 0.0;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], g = group_of[q], k = group_rve[g];
    const double *b = &b_all[W * g], *s = &shift[6 * k], *Xg = &group_X[wi][3 * g];
    const double wg = group_w[wi][g];
    const double dX[3] = {Xframe[3 * q] - Xg[0], Xframe[3 * q + 1] - Xg[1], Xframe[3 * q + 2] - Xg[2]};
    double t[3], xu[3];
    matvec3(&fbar[9 * k], dX, t);
    unwrap(i, xu);
    for (int c = 0; c < dim; c++) {
      const double delta = b[c] / wg + t[c] - s[c] - xu[c];
      x[i][c] += delta;
      moved = std::fmax(moved, std::fabs(delta));
    }
    if (velocities) {
      double tv[3];
      matvec3(&fbar_rate[9 * k], dX, tv);
      for (int c = 0; c < dim; c++) v[i][c] = b[3 + c] / wg + tv[c] - s[3 + c];
    }
    if (!rotations) continue;
    double qn[4], norm = 0.0;
    for (int c = 0; c < 4; c++) norm += b[9 + c] * b[9 + c];
    norm = 1.0 / std::sqrt(norm);
    for (int c = 0; c < 4; c++) qn[c] = b[9 + c] * norm;
    for (int c = 0; c < 4; c++) state[i][QW + c] = qn[c];
    if (own_orientation) quat_mul(qn, &state[i][RW], atom->quat[i]);
    if (velocities) {
      double *om = atom->omega[i];
      if (group_inertia[g] > 0.0)
        for (int c = (dim == 2 ? 2 : 0); c < 3; c++) om[c] = b[6 + c] / group_inertia[g];
    }
  }
  return moved;
}

/* ----------------------------------------------------------------------
   forces: the group's force shared by weight, less (MD) the frame's total
   force shared by mass; torques shared by moment of inertia
------------------------------------------------------------------------- */

void FixRVEPeriodic::exact_forces(const Metric &m)
{
  enum { W = 6 };    // sum f (3), sum torque (3)
  exact_buf.assign(W * ngroup, 0.0);
  double **f = atom->f;
  const bool rotations = rotation_flag;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j];
    double *b = &exact_buf[W * group_of[q]];
    for (int c = 0; c < 3; c++) b[c] += f[i][c];
    if (rotations)
      for (int c = 0; c < 3; c++) b[3 + c] += atom->torque[i][c];
  }
  sum_exact_buf();
  const double *b_all = exact_sum.data();
  exact_work.assign(3 * nrve, 0.0);
  double *total = exact_work.data();
  if (m.centroid)
    for (int g = 0; g < ngroup; g++)
      for (int c = 0; c < 3; c++) total[3 * group_rve[g] + c] += b_all[W * g + c];

  const int wi = m.mass ? 1 : 0;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], g = group_of[q], k = group_rve[g];
    const double *b = &b_all[W * g];
    const double share = weight(q, m) / group_w[wi][g];
    const double keep = mframe[q] / centroid_mass[k];
    double fnew[3];
    for (int c = 0; c < 3; c++) fnew[c] = share * b[c] - (m.centroid ? keep * total[3 * k + c] : 0.0);
    if (dim == 2) fnew[2] = f[i][2];
    replace_force(q, f[i], fnew);
    if (!rotations) continue;
    const double ishare = group_inertia[g] > 0.0 ? iframe[q] / group_inertia[g] : 0.0;
    for (int c = (dim == 2 ? 2 : 0); c < 3; c++) atom->torque[i][c] = ishare * b[3 + c];
  }
}

/* ----------------------------------------------------------------------
   per group of n members in igroup dim (n - 1) translations, and in MD the
   dim of each RVE's frame centroid
------------------------------------------------------------------------- */

bigint FixRVEPeriodic::exact_dof(int igroup)
{
  const int bit = group->bitmask[igroup];
  std::vector<int> n(ngroup, 0), n_all(ngroup, 0);
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && (atom->mask[i] & bit) && state[i][FRAME] > 0.0)
      n[group_of[(int) state[i][FRAME] - 1]]++;
  MPI_Allreduce(n.data(), n_all.data(), ngroup, MPI_INT, MPI_SUM, world);
  bigint removed = 0;
  std::vector<int> rve_seen(nrve, 0);
  for (int g = 0; g < ngroup; g++) {
    if (n_all[g] == 0) continue;
    removed += (bigint) dim * (n_all[g] - 1);
    rve_seen[group_rve[g]] = 1;
  }
  if (centroid_flag == 1)
    for (int k = 0; k < nrve; k++) removed += dim * rve_seen[k];
  return removed;
}
