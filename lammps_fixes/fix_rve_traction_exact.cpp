/* ----------------------------------------------------------------------
   rvelab: fix rve/traction with 'enforce exact' (fix_rve_exact.cpp). The
   constraint G = sum_q (x_q - O) (x) A_q - |V| F = 0 is dim^2 linear
   equations per RVE; per Cartesian row r of G they share the Gram matrix
   K = sum_q A_q (x) A_q / w_q. Forces: f_q <- f_q - lambda A_q with
   lambda = N K^-1, N = sum_q f_q (x) A_q / w_q, so a_q = Lambda A_q with the
   multiplier Lambda = -lambda (the first Piola-Kirchhoff stress of the
   thesis's weak form 3.15 once the RVE is at rest). Positions:
   x_q <- x_q - (G K^-1) A_q / w_q, velocities the same with dG/dt. In MD the
   frame centroid is held too; it is independent of G (sum_q A_q = 0).
------------------------------------------------------------------------- */

#include "fix_rve_traction.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "group.h"

#include "rve_math.h"

#include <cmath>

using namespace LAMMPS_NS;
using namespace RVEMath;

/* ----------------------------------------------------------------------
   K^-1 per RVE and metric; a frame whose area vectors do not span the
   space cannot hold G = 0 and is refused
------------------------------------------------------------------------- */

void FixRVETraction::exact_reference()
{
  for (int w = 0; w < 2; w++) {
    gram_inv[w].assign(9 * nrve, 0.0);
    for (int k = 0; k < nrve; k++) {
      double gram[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, scale = 0.0;
      for (int q = 0; q < nframe; q++) {
        if (frame_rve[q] != k) continue;
        const double *a = &frame_area[3 * q], m = w ? mframe[q] : 1.0;
        for (int r = 0; r < 3; r++)
          for (int c = 0; c < 3; c++) gram[3 * r + c] += a[r] * a[c] / m;
      }
      if (dim == 2) gram[2] = gram[5] = gram[6] = gram[7] = 0.0, gram[8] = 1.0;
      for (int r = 0; r < dim; r++) scale = std::fmax(scale, gram[4 * r]);
      const double det = det3(gram);
      if (!(std::fabs(det) > 1.0e-12 * std::pow(scale, dim)))
        error->all(FLERR, "Fix {} (rve/traction) enforce exact: the area vectors of RVE {} in frame "
                   "file {} do not span {} dimensions (det of sum A_q (x) A_q = {:.3g}), so G = 0 "
                   "cannot be imposed", id, k + 1, frame.file, dim, det);
      invert3(gram, &gram_inv[w][9 * k]);
      if (dim == 2) gram_inv[w][9 * k + 8] = 0.0;
    }
  }
}

// c = a b for 3 x 3 row-major, restricted to the first dim rows and columns
static void matmul_dim(const double *a, const double *b, double *c, int dim)
{
  for (int j = 0; j < 9; j++) c[j] = 0.0;
  for (int r = 0; r < dim; r++)
    for (int s = 0; s < dim; s++)
      for (int t = 0; t < dim; t++) c[3 * r + s] += a[3 * r + t] * b[3 * t + s];
}

/* ---------------------------------------------------------------------- */

double FixRVETraction::exact_positions(const Metric &m, bool velocities)
{
  enum { W = 24 };    // sum (x - O) (x) A (9), sum v (x) A (9), sum m x (3), sum m v (3)
  exact_buf.assign(W * nrve, 0.0);
  const Unwrapper unwrap = unwrapper();
  double **x = atom->x, **v = atom->v;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], k = frame_rve[q];
    const double *o = frame.rves[k].origin, *a = &frame_area[3 * q];
    double xu[3], *b = &exact_buf[W * k];
    unwrap(i, xu);
    for (int r = 0; r < 3; r++) {
      const double d = xu[r] - o[r];
      for (int c = 0; c < 3; c++) {
        b[3 * r + c] += d * a[c];
        b[9 + 3 * r + c] += v[i][r] * a[c];
      }
      b[18 + r] += mframe[q] * xu[r];
      b[21 + r] += mframe[q] * v[i][r];
    }
  }
  sum_exact_buf();

  // per RVE: mu = G K^-1, its rate, and the frame centroid's offset (MD)
  const int wi = m.mass ? 1 : 0;
  exact_work.assign(24 * nrve, 0.0);
  double *mu = exact_work.data(), *shift = mu + 18 * nrve;
  for (int k = 0; k < nrve; k++) {
    const double *b = &exact_sum[W * k], *o = frame.rves[k].origin;
    const double vol = frame.rves[k].volume;
    double g[9], gv[9];
    for (int j = 0; j < 9; j++) {
      g[j] = b[j] - vol * fbar[9 * k + j];
      gv[j] = b[9 + j] - vol * fbar_rate[9 * k + j];
    }
    matmul_dim(g, &gram_inv[wi][9 * k], &mu[18 * k], dim);
    matmul_dim(gv, &gram_inv[wi][9 * k], &mu[18 * k + 9], dim);
    if (!m.centroid) continue;
    const double dX[3] = {centroid_ref[3 * k] - o[0], centroid_ref[3 * k + 1] - o[1],
                          centroid_ref[3 * k + 2] - o[2]};
    double t[3], tv[3];
    matvec3(&fbar[9 * k], dX, t);
    matvec3(&fbar_rate[9 * k], dX, tv);
    for (int c = 0; c < 3; c++) {
      shift[6 * k + c] = b[18 + c] / centroid_mass[k] - o[c] - t[c];
      shift[6 * k + 3 + c] = b[21 + c] / centroid_mass[k] - tv[c];
    }
  }

  double moved = 0.0;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], k = frame_rve[q];
    const double *a = &frame_area[3 * q], *mk = &mu[18 * k], *s = &shift[6 * k];
    const double inv_w = 1.0 / weight(q, m);
    double dx[3], dv[3];
    matvec3(mk, a, dx);
    matvec3(mk + 9, a, dv);
    for (int c = 0; c < dim; c++) {
      const double delta = -inv_w * dx[c] - s[c];
      x[i][c] += delta;
      moved = std::fmax(moved, std::fabs(delta));
      if (velocities) v[i][c] -= inv_w * dv[c] + s[3 + c];
    }
  }
  return moved;
}

/* ---------------------------------------------------------------------- */

void FixRVETraction::exact_forces(const Metric &m)
{
  enum { W = 12 };    // N = sum f (x) A / w (9), sum f (3)
  exact_buf.assign(W * nrve, 0.0);
  double **f = atom->f;
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], k = frame_rve[q];
    const double *a = &frame_area[3 * q], inv_w = 1.0 / weight(q, m);
    double *b = &exact_buf[W * k];
    for (int r = 0; r < dim; r++) {
      for (int c = 0; c < 3; c++) b[3 * r + c] += inv_w * f[i][r] * a[c];
      b[9 + r] += f[i][r];
    }
  }
  sum_exact_buf();
  const int wi = m.mass ? 1 : 0;
  exact_work.assign(9 * nrve, 0.0);
  double *lambda = exact_work.data();
  for (int k = 0; k < nrve; k++) {
    matmul_dim(&exact_sum[W * k], &gram_inv[wi][9 * k], &lambda[9 * k], dim);
    if (tally_reaction)
      for (int j = 0; j < 9; j++) multiplier[9 * k + j] -= lambda[9 * k + j];
  }
  for (size_t j = 0; j < frame_local.size(); j++) {
    const int i = frame_local[j], q = frame_local_q[j], k = frame_rve[q];
    const double *total = &exact_sum[W * k + 9];
    const double keep = m.centroid ? mframe[q] / centroid_mass[k] : 0.0;
    double la[3], fnew[3];
    matvec3(&lambda[9 * k], &frame_area[3 * q], la);
    for (int c = 0; c < 3; c++) fnew[c] = f[i][c] - la[c] - keep * total[c];
    if (dim == 2) fnew[2] = f[i][2];
    replace_force(q, f[i], fnew);
  }
}

/* ----------------------------------------------------------------------
   dim^2 per RVE with frame atoms in igroup, and in MD dim for its centroid
------------------------------------------------------------------------- */

bigint FixRVETraction::exact_dof(int igroup)
{
  const int bit = group->bitmask[igroup];
  std::vector<int> n(nrve, 0), n_all(nrve, 0);
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && (atom->mask[i] & bit) && state[i][FRAME] > 0.0)
      n[frame_rve[(int) state[i][FRAME] - 1]] = 1;
  MPI_Allreduce(n.data(), n_all.data(), nrve, MPI_INT, MPI_MAX, world);
  bigint removed = 0;
  for (int k = 0; k < nrve; k++)
    if (n_all[k]) removed += dim * dim + (centroid_flag == 1 ? dim : 0);
  return removed;
}
