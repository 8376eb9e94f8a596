/* ----------------------------------------------------------------------
   rvelab: fix rve/periodic
------------------------------------------------------------------------- */

#include "fix_rve_periodic.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "utils.h"

#include "rve_math.h"
#include "rve_spectrum.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

using namespace LAMMPS_NS;
using namespace RVEMath;

/* ---------------------------------------------------------------------- */

FixRVEPeriodic::FixRVEPeriodic(LAMMPS *lmp, int narg, char **arg) :
    FixRVE(lmp, narg, arg), rotate(ROT_UNSET), link_version(-1)
{
  centroid_flag = 1;
  frame_needs = NEED_LINKS;    // construct() refuses a frame without links, before any callback exists
  construct(narg, arg);
  const bool spins = atom->omega_flag && atom->torque_flag;
  if (rotate == ROT_UNSET) rotate = spins ? ROT_PERIODIC : ROT_FREE;
  rotation_flag = (rotate == ROT_PERIODIC);

  std::vector<int> linked(nframe, 0);
  for (const auto &l : frame.links) {
    const int m = frame.index.at(l.minus), p = frame.index.at(l.plus);
    link_minus.push_back(m);
    link_plus.push_back(p);
    link_rve.push_back(frame.atoms[m].rve);
    linked[m] = linked[p] = 1;
  }
  find_groups();
  int unlinked = 0;
  for (int q = 0; q < nframe; q++) unlinked += !linked[q];
  if (unlinked && comm->me == 0)
    error->warning(FLERR, "Fix {} (rve/periodic): {} frame atoms of frame file {} are in no link "
                   "and so not constrained", id, unlinked, frame.file);
}

/* ----------------------------------------------------------------------
   the link targets F (X+ - X-) follow the reference positions
------------------------------------------------------------------------- */

void FixRVEPeriodic::init()
{
  FixRVE::init();
  link_version = -1;
  if (exact_flag) exact_reference();
}

/* ----------------------------------------------------------------------
   rotate periodic|free
------------------------------------------------------------------------- */

int FixRVEPeriodic::parse_keyword(int iarg, int narg, char **arg)
{
  if (strcmp(arg[iarg], "rotate") != 0) return 0;
  if (iarg + 2 > narg) error->all(FLERR, "Fix {} (rve/periodic): rotate needs a value periodic or free", id);
  if (strcmp(arg[iarg + 1], "periodic") == 0) rotate = ROT_PERIODIC;
  else if (strcmp(arg[iarg + 1], "free") == 0) rotate = ROT_FREE;
  else
    error->all(FLERR, "Fix {} (rve/periodic): rotate must be periodic or free, got '{}'", id,
               arg[iarg + 1]);
  return 2;
}

/* ----------------------------------------------------------------------
   per link r = x+ - x- - F (X+ - X-): a+ = -eps_f r, a- = +eps_f r;
   relative rotation q+ q-^* penalised by eps_c (1 - cos theta), torque on
   + and its opposite on -. Every rank evaluates all links on the gathered
   frame and adds the result to the atoms it owns.
------------------------------------------------------------------------- */

void FixRVEPeriodic::apply_constraint()
{
  gather_current(rotation_flag);
  update_link_targets();
  if (centroid_flag == 1) centroid_offsets(centroid_d);
  std::fill(aframe.begin(), aframe.end(), 0.0);
  std::fill(tframe.begin(), tframe.end(), 0.0);
  // one pass over the links on the gathered arrays, the penalty written out
  // (link_penalty() is the same for the outputs)
  const int nlink = (int) link_minus.size();
  const int *lm = link_minus.data(), *lp = link_plus.data();
  const double *fdx = link_fdX.data(), *xf = xframe.data(), *qf = qframe.data();
  double *af = aframe.data(), *tf = tframe.data();
  const double ef = eps_f, ec2 = 2.0 * eps_c;
  const bool planar = (dim == 2), rotations = rotation_flag;
  for (int l = 0; l < nlink; l++) {
    const int m = lm[l], p = lp[l];
    const double *xp = &xf[3 * p], *xm = &xf[3 * m], *d = &fdx[3 * l];
    const double a0 = ef * (xp[0] - xm[0] - d[0]), a1 = ef * (xp[1] - xm[1] - d[1]);
    const double a2 = planar ? 0.0 : ef * (xp[2] - xm[2] - d[2]);
    double *ap = &af[3 * p], *am = &af[3 * m];
    ap[0] -= a0, ap[1] -= a1, ap[2] -= a2;
    am[0] += a0, am[1] += a1, am[2] += a2;
    if (!rotations) continue;
    // qrel = q+ q-^*; torque -2 eps_c w v on + (rotation_penalty()). It lies
    // along the rotation axis of qrel, which the rotation leaves unchanged, so
    // the torque on - is exactly its opposite
    const double *a = &qf[4 * p], *b = &qf[4 * m];
    const double w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    const double v0 = -a[0] * b[1] + a[1] * b[0] - a[2] * b[3] + a[3] * b[2];
    const double v1 = -a[0] * b[2] + a[1] * b[3] + a[2] * b[0] - a[3] * b[1];
    const double v2 = -a[0] * b[3] - a[1] * b[2] + a[2] * b[1] + a[3] * b[0];
    const double g = ec2 * w;
    double *tp = &tf[3 * p], *tm = &tf[3 * m];
    tp[0] -= g * v0, tp[1] -= g * v1, tp[2] -= g * v2;
    tm[0] += g * v0, tm[1] += g * v1, tm[2] += g * v2;
  }
  apply_frame_forces(rotation_flag);
}

// F (X+ - X-) of every link, redone only when F or the reference changed
void FixRVEPeriodic::update_link_targets()
{
  if (link_version == f_version) return;
  const int nlink = (int) link_minus.size();
  link_fdX.resize(3 * nlink);
  for (int l = 0; l < nlink; l++) {
    double dX[3];
    for (int c = 0; c < 3; c++) dX[c] = Xframe[3 * link_plus[l] + c] - Xframe[3 * link_minus[l] + c];
    matvec3(&fbar[9 * link_rve[l]], dX, &link_fdX[3 * l]);
  }
  link_version = f_version;
}

/* ----------------------------------------------------------------------
   the outputs come from the gathered frame of this step, the same on all
   ranks, so rank 0 alone tallies them
------------------------------------------------------------------------- */

void FixRVEPeriodic::tally_outputs()
{
  if (exact_flag) {
    // the frame is gathered per step only for the penalty; the supports are per rank
    gather_current(rotation_flag);
    tally_exact_support();
  }
  if (comm->me != 0) return;
  update_link_targets();
  const int nlink = (int) link_minus.size();
  for (int l = 0; l < nlink; l++) {
    const int k = link_rve[l];
    double r[3], tq[3], s2;
    const double erot = link_penalty(l, r, tq, s2);
    const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    if (!exact_flag) tally_energy(k, 0.5 * eps_f * r2 + erot);
    tally_max(k, MRESID2, r2);
    if (rotation_flag) tally_max(k, MROT2, s2);
  }
  if (exact_flag) return;
  tally_centroid_energy();
  tally_frame_support();
}

// residual r, torque tq on the + atom and sin^2(theta/2) s2 of link l;
// returns its rotational penalty energy
double FixRVEPeriodic::link_penalty(int l, double *r, double *tq, double &s2) const
{
  const int m = link_minus[l], p = link_plus[l];
  const double *fdX = &link_fdX[3 * l];
  for (int c = 0; c < 3; c++) r[c] = xframe[3 * p + c] - xframe[3 * m + c] - fdX[c];
  if (dim == 2) r[2] = 0.0;
  tq[0] = tq[1] = tq[2] = 0.0;
  s2 = 0.0;
  if (!rotation_flag) return 0.0;
  double qrel[4];
  quat_mul_conj(&qframe[4 * p], &qframe[4 * m], qrel);
  return rotation_penalty(qrel, eps_c, tq, s2);
}

/* ----------------------------------------------------------------------
   the link springs form a graph: omega^2 = eps lambda_max of its Laplacian
   weighted by 1/sqrt(m_i m_j) (moments of inertia for rotations)
------------------------------------------------------------------------- */

void FixRVEPeriodic::penalty_modes(std::vector<Mode> &modes)
{
  std::vector<std::pair<int, int>> edges;
  for (size_t l = 0; l < link_minus.size(); l++) edges.emplace_back(link_minus[l], link_plus[l]);
  const auto tr = RVESpectrum::graph_lambda_max(nframe, edges, mframe);
  if (!tr.exact && comm->me == 0)
    utils::logmesg(lmp, "Fix {} (rve/periodic): a group of {} linked atoms is too large for the "
                   "exact link frequency; the stability limit uses a Gershgorin bound\n", id,
                   tr.largest);
  modes.push_back({"link (eps_f, mass-weighted link graph)", tr.lambda, 0});
  if (!rotation_flag) return;
  std::vector<double> moment(nframe);
  for (int q = 0; q < nframe; q++) {
    const double i = iframe[q];
    moment[q] = i > 0.0 ? i : 1.0e300;    // a point particle has no rotation to constrain
  }
  const auto rot = RVESpectrum::graph_lambda_max(nframe, edges, moment);
  modes.push_back({"link rotation (eps_c, I of the particles)", rot.lambda, 1});
}
