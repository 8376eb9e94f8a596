/* ----------------------------------------------------------------------
   rvelab: fix rve/linear
------------------------------------------------------------------------- */

#include "fix_rve_linear.h"

#include "atom.h"
#include "error.h"

#include "rve_math.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace RVEMath;

static constexpr int ROT_UNSET = -1;

/* ---------------------------------------------------------------------- */

FixRVELinear::FixRVELinear(LAMMPS *lmp, int narg, char **arg) :
    FixRVE(lmp, narg, arg), rotate(ROT_UNSET), target_version(-1)
{
  construct(narg, arg);
  // the thesis holds frame orientations fixed; atoms without rotation have nothing to hold
  const bool spins = atom->omega_flag && atom->torque_flag;
  if (rotate == ROT_UNSET) rotate = spins ? ROT_FIXED : ROT_FREE;
  rotation_flag = (rotate != ROT_FREE);
}

/* ----------------------------------------------------------------------
   rotate fixed|macro|free
------------------------------------------------------------------------- */

int FixRVELinear::parse_keyword(int iarg, int narg, char **arg)
{
  if (strcmp(arg[iarg], "rotate") != 0) return 0;
  if (iarg + 2 > narg) error->all(FLERR, "Fix {} (rve/linear): rotate needs a value fixed, macro or free", id);
  if (strcmp(arg[iarg + 1], "fixed") == 0) rotate = ROT_FIXED;
  else if (strcmp(arg[iarg + 1], "macro") == 0) rotate = ROT_MACRO;
  else if (strcmp(arg[iarg + 1], "free") == 0) rotate = ROT_FREE;
  else
    error->all(FLERR, "Fix {} (rve/linear): rotate must be fixed, macro or free, got '{}'", id,
               arg[iarg + 1]);
  return 2;
}

/* ----------------------------------------------------------------------
   a_q = -eps_f (x_q - O - F (X_q - O)); torque from eps_c (1 - cos theta)
   of the frame orientation relative to identity or to the rotation of F.
   apply_constraint() adds them, tally_outputs() recomputes them for the
   outputs from the same (unchanged) positions and orientations.
------------------------------------------------------------------------- */

void FixRVELinear::apply_constraint()
{
  update_targets();
  // one pass over the owned frame atoms: turn the orientation by this step's
  // omega, then the penalty of penalty_of() written out
  double *const *f = atom->f;
  double *const *torque = atom->torque;
  double *const *st = state;
  const Unwrapper unwrap = unwrapper();
  const int n = (int) frame_local.size();
  const int *local = frame_local.data(), *index = frame_local_q.data();
  const double *xt = xtarget.data(), *qt = fbar_qrot.data();
  const double ef = eps_f, ec2 = 2.0 * eps_c, dt = step_dt;
  const bool advance = orientations_pending, planar = (dim == 2);
  const int rot = rotation_flag ? rotate : ROT_FREE;
  for (int j = 0; j < n; j++) {
    const int i = local[j];
    const double *t = &xt[3 * index[j]];
    double xu[3];
    unwrap(i, xu);
    double *fi = f[i];
    fi[0] -= ef * (xu[0] - t[0]);
    fi[1] -= ef * (xu[1] - t[1]);
    fi[2] -= ef * (xu[2] - t[2]);
    if (rot == ROT_FREE) continue;
    double *qi = st[i] + QW;
    track_orientation(i, qi, advance, planar, dt);
    // torque -2 eps_c w v of the relative rotation (w, v) (rotation_penalty())
    double qrel[4];
    const double *q = qi;
    if (rot == ROT_MACRO) {
      quat_mul_conj(qi, &qt[4 * ((int) st[i][RVE] - 1)], qrel);
      q = qrel;
    }
    const double g = ec2 * q[0];
    double *ti = torque[i];
    if (!planar) {
      ti[0] -= g * q[1];
      ti[1] -= g * q[2];
    }
    ti[2] -= g * q[3];
  }
}

// O + F (X_q - O) of every frame atom, redone only when F or the reference changed
void FixRVELinear::update_targets()
{
  if (target_version == f_version) return;
  xtarget.resize(3 * nframe);
  for (int q = 0; q < nframe; q++) {
    const int k = frame.atoms[q].rve;
    const double *o = frame.rves[k].origin;
    const double d[3] = {Xframe[3 * q] - o[0], Xframe[3 * q + 1] - o[1], Xframe[3 * q + 2] - o[2]};
    double *t = &xtarget[3 * q];
    matvec3(&fbar[9 * k], d, t);
    for (int c = 0; c < 3; c++) t[c] += o[c];
  }
  target_version = f_version;
}

void FixRVELinear::tally_outputs()
{
  // all local atoms, not frame_local: outputs may be asked between runs
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || state[i][FRAME] <= 0.0) continue;
    const int k = (int) state[i][RVE] - 1;
    double a[3], tq[3], r2, s2, xu[3];
    const double erot = penalty_of(i, a, tq, r2, s2);
    unwrapped(i, xu);
    if (exact_flag) {    // the reaction of the last projection, no penalty energy
      tally_support(k, &support[3 * ((int) state[i][FRAME] - 1)], xu);
    } else {
      tally_support(k, a, xu);
      tally_energy(k, 0.5 * eps_f * r2 + erot);
    }
    tally_max(k, MRESID2, r2);
    if (rotation_flag) tally_max(k, MROT2, s2);
  }
}

// support force a, torque tq, squared residual r2, sin^2(theta/2) s2 of local
// frame atom i; returns the rotational penalty energy
double FixRVELinear::penalty_of(int i, double *a, double *tq, double &r2, double &s2) const
{
  const int k = (int) state[i][RVE] - 1;
  double xu[3], xt[3];
  unwrapped(i, xu);
  target_position(i, xt);
  r2 = 0.0;
  for (int c = 0; c < 3; c++) {
    const double r = xu[c] - xt[c];
    a[c] = -eps_f * r;
    r2 += r * r;
  }
  tq[0] = tq[1] = tq[2] = 0.0;
  s2 = 0.0;
  if (!rotation_flag) return 0.0;
  if (rotate == ROT_FIXED) return rotation_penalty(&state[i][QW], eps_c, tq, s2);    // target 1
  double qrel[4];
  quat_mul_conj(&state[i][QW], &fbar_qrot[4 * k], qrel);
  return rotation_penalty(qrel, eps_c, tq, s2);
}

/* ----------------------------------------------------------------------
   every frame atom has its own spring: omega^2 = eps_f / m_q, eps_c / I_q
------------------------------------------------------------------------- */

void FixRVELinear::penalty_modes(std::vector<Mode> &modes)
{
  double lam_f = 0.0, lam_c = 0.0;
  for (int q = 0; q < nframe; q++) {
    lam_f = std::max(lam_f, 1.0 / mframe[q]);
    const double moment = iframe[q];
    if (moment > 0.0) lam_c = std::max(lam_c, 1.0 / moment);
  }
  modes.push_back({"translation (eps_f/m)", lam_f, 0});
  if (rotation_flag) modes.push_back({"rotation (eps_c/I)", lam_c, 1});
}
