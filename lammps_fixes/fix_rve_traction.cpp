/* ----------------------------------------------------------------------
   rvelab: fix rve/traction
------------------------------------------------------------------------- */

#include "fix_rve_traction.h"

#include "comm.h"
#include "error.h"

#include "rve_math.h"
#include "rve_spectrum.h"

#include <algorithm>
#include <cmath>

using namespace LAMMPS_NS;
using namespace RVEMath;

/* ---------------------------------------------------------------------- */

FixRVETraction::FixRVETraction(LAMMPS *lmp, int narg, char **arg) : FixRVE(lmp, narg, arg)
{
  centroid_flag = 1;
  frame_needs = NEED_SURFACE;    // construct() refuses a frame without facets or area vectors
  construct(narg, arg);
  rotation_flag = 0;    // uniform tractions carry no couples

  for (const auto &f : frame.facets) {
    std::vector<int> v;
    for (int i = 0; i < f.nvert; i++) v.push_back(frame.index.at(f.vert[i]));
    facet_vertices.push_back(v);
  }
  frame_area.resize(3 * nframe);
  for (int q = 0; q < nframe; q++)
    for (int c = 0; c < 3; c++) frame_area[3 * q + c] = frame.atoms[q].area[c];
  volume_now.assign(nrve, 0.0);
  for (int k = 0; k < nrve; k++) volume_now[k] = frame.rves[k].volume;
  volume_stale = 0;
  volume_warned.assign(nrve, 0);
  gmat.assign(9 * nrve, 0.0);
}

double FixRVETraction::current_volume(int k)
{
  if (volume_stale) enclosed_volumes(xframe, volume_now);
  volume_stale = 0;
  // a folded or inverted frame encloses no positive volume: say so (once, until it recovers)
  const bool bad = !(volume_now[k] > 0.0);
  if (bad && !volume_warned[k] && comm->me == 0)
    error->warning(FLERR, "Fix {} (rve/traction): the frame surface of RVE {} encloses volume {:.6g} "
                   "<= 0 (det F |V| = {:.6g}): the frame has folded or turned inside out, so its "
                   "stress is not meaningful", id, k + 1, volume_now[k],
                   det3(&fbar[9 * k]) * frame.rves[k].volume);
  volume_warned[k] = bad;
  return volume_now[k];
}

/* ----------------------------------------------------------------------
   the frame must close around a positive volume and its area vectors
   must sum to zero, else G would not vanish under a rigid translation
------------------------------------------------------------------------- */

void FixRVETraction::init()
{
  FixRVE::init();
  std::vector<double> vol(nrve);
  enclosed_volumes(Xframe, vol);
  for (int k = 0; k < nrve; k++) {
    if (!(vol[k] > 0.0))
      error->all(FLERR, "Fix {} (rve/traction): the facets of RVE {} in frame file {} enclose "
                 "volume {} at the reference positions; it must be > 0 (facets counter-clockwise "
                 "seen from outside)", id, k + 1, frame.file, vol[k]);
    double sum[3] = {0.0, 0.0, 0.0}, norm = 0.0;
    for (const auto &a : frame.atoms) {
      if (a.rve != k) continue;
      for (int c = 0; c < 3; c++) sum[c] += a.area[c];
      norm += std::sqrt(a.area[0] * a.area[0] + a.area[1] * a.area[1] + a.area[2] * a.area[2]);
    }
    const double s = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
    if (s > 1.0e-8 * norm)
      error->all(FLERR, "Fix {} (rve/traction): the area vectors of RVE {} in frame file {} sum to "
                 "({} {} {}), |sum| = {:.3g} of sum |A_q|; a closed frame needs sum A_q = 0", id,
                 k + 1, frame.file, sum[0], sum[1], sum[2], s / norm);
  }
  if (exact_flag) exact_reference();
}

/* ----------------------------------------------------------------------
   G = sum_q (x_q - O) (x) A_q - |V| F, a_q = -eps_f G A_q,
   c = eps_f/2 |G|^2, residual |G| / |V|
------------------------------------------------------------------------- */

void FixRVETraction::apply_constraint()
{
  gather_current(false);
  compute_gmat();
  volume_stale = 1;    // computed from xframe when an output asks for it
  if (centroid_flag == 1) centroid_offsets(centroid_d);
  // a_q = -eps_f G A_q plus the centroid force, straight onto the owned frame
  // atoms (tally_outputs() fills aframe for all of them when asked)
  double *const *f = atom->f;
  const int n = (int) frame_local.size();
  const int *local = frame_local.data(), *index = frame_local_q.data(), *rve = frame_rve.data();
  const double *area = frame_area.data(), *g = gmat.data();
  const double *cd = centroid_d.data(), *scale = centroid_scale.data();
  const double ef = eps_f;
  const bool centroid = (centroid_flag == 1);
  for (int j = 0; j < n; j++) {
    const int i = local[j], q = index[j], k = rve[q];
    const double *a = &area[3 * q], *gk = &g[9 * k];
    double t[3];
    for (int r = 0; r < 3; r++)
      t[r] = -ef * (gk[3 * r] * a[0] + gk[3 * r + 1] * a[1] + gk[3 * r + 2] * a[2]);
    if (centroid)
      for (int r = 0; r < 3; r++) t[r] -= scale[q] * cd[3 * k + r];
    double *fi = f[i];
    fi[0] += t[0];
    fi[1] += t[1];
    fi[2] += t[2];
  }
}

// G = sum_q (x_q - O) (x) A_q - |V| F of every RVE from the gathered frame
void FixRVETraction::compute_gmat()
{
  std::fill(gmat.begin(), gmat.end(), 0.0);
  const double *xf = xframe.data(), *area = frame_area.data();
  const int *rve = frame_rve.data();
  // runs of frame atoms of one RVE (usually one run each), summed in registers
  for (int q = 0; q < nframe;) {
    const int k = rve[q];
    const double *o = frame.rves[k].origin;
    double g[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (; q < nframe && rve[q] == k; q++) {
      const double *a = &area[3 * q], *x = &xf[3 * q];
      for (int r = 0; r < 3; r++) {
        const double d = x[r] - o[r];
        g[3 * r] += d * a[0];
        g[3 * r + 1] += d * a[1];
        g[3 * r + 2] += d * a[2];
      }
    }
    for (int j = 0; j < 9; j++) gmat[9 * k + j] += g[j];
  }
  for (int kk = 0; kk < nrve; kk++)
    for (int j = 0; j < 9; j++) {
      gmat[9 * kk + j] -= frame.rves[kk].volume * fbar[9 * kk + j];
      if (dim == 2 && (j == 2 || j == 5 || j >= 6)) gmat[9 * kk + j] = 0.0;
    }
}

// from the gathered frame of this step, the same on all ranks: rank 0 tallies
// (exact: the frame is gathered here, and each rank tallies its own supports)
void FixRVETraction::tally_outputs()
{
  if (exact_flag) {
    gather_current(false);
    compute_gmat();
    volume_stale = 1;
    tally_exact_support();
  }
  if (comm->me != 0) return;
  for (int k = 0; k < nrve; k++) {
    double g2 = 0.0;
    for (int j = 0; j < 9; j++) g2 += gmat[9 * k + j] * gmat[9 * k + j];
    const double v = frame.rves[k].volume;
    tally_max(k, MRESID2, g2 / (v * v));
    if (exact_flag) continue;
    tally_energy(k, 0.5 * eps_f * g2);
    for (int j = 0; j < 9; j++) multiplier[9 * k + j] = -eps_f * gmat[9 * k + j];    // a_q = Lambda A_q
  }
  if (exact_flag) return;
  for (int q = 0; q < nframe; q++) {
    double ga[3];
    matvec3(&gmat[9 * frame_rve[q]], &frame_area[3 * q], ga);
    for (int c = 0; c < 3; c++) aframe[3 * q + c] = -eps_f * ga[c];
  }
  tally_centroid_energy();
  tally_frame_support();
}

/* ----------------------------------------------------------------------
   divergence theorem over the facets: 3D |v| = 1/6 sum (a . (b x c)),
   2D |v| = 1/2 sum (a x b), positions relative to the RVE origin
------------------------------------------------------------------------- */

void FixRVETraction::enclosed_volumes(const std::vector<double> &x, std::vector<double> &vol) const
{
  std::fill(vol.begin(), vol.end(), 0.0);
  for (size_t f = 0; f < facet_vertices.size(); f++) {
    const int k = frame.facets[f].rve;
    const double *o = frame.rves[k].origin;
    double p[3][3];
    for (int i = 0; i < frame.facets[f].nvert; i++)
      for (int c = 0; c < 3; c++) p[i][c] = x[3 * facet_vertices[f][i] + c] - o[c];
    if (dim == 2) {
      vol[k] += 0.5 * (p[0][0] * p[1][1] - p[0][1] * p[1][0]);
    } else {
      const double bxc[3] = {p[1][1] * p[2][2] - p[1][2] * p[2][1], p[1][2] * p[2][0] - p[1][0] * p[2][2],
                             p[1][0] * p[2][1] - p[1][1] * p[2][0]};
      vol[k] += (p[0][0] * bxc[0] + p[0][1] * bxc[1] + p[0][2] * bxc[2]) / 6.0;
    }
  }
}

/* ----------------------------------------------------------------------
   c = eps_f/2 sum_i |sum_q x_qi A_q - ...|^2: per Cartesian component the
   stiffness is eps_f A A^T, whose mass-weighted nonzero eigenvalues are
   those of the dim x dim Gram matrix sum_q A_q (x) A_q / m_q
------------------------------------------------------------------------- */

void FixRVETraction::penalty_modes(std::vector<Mode> &modes)
{
  double lam = 0.0;
  for (int k = 0; k < nrve; k++) {
    std::vector<double> gram(dim * dim, 0.0);
    for (int q = 0; q < nframe; q++) {
      if (frame.atoms[q].rve != k) continue;
      const double *a = frame.atoms[q].area;
      for (int r = 0; r < dim; r++)
        for (int c = 0; c < dim; c++) gram[dim * r + c] += a[r] * a[c] / mframe[q];
    }
    lam = std::max(lam, RVESpectrum::sym_lambda_max(gram, dim));
  }
  modes.push_back({"traction (eps_f, Gram matrix of A_q / sqrt(m_q))", lam, 0});
}
