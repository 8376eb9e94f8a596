/* ----------------------------------------------------------------------
   rvelab: fix rve/ellipse/wall
------------------------------------------------------------------------- */

#include "fix_rve_ellipse_wall.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "memory.h"
#include "pair_rve_ellipse.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr double PI = 3.14159265358979323846;

FixRVEEllipseWall::FixRVEEllipseWall(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), hist(nullptr), reduced(0)
{
  const char *syntax = "syntax is 'fix ID group rve/ellipse/wall c_p c_t friction_angle h alpha_c "
                       "[measure depth|area] plane px py nx ny'";
  if (narg != 13 && narg != 15) error->all(FLERR, "Fix {} (rve/ellipse/wall): {}, got {} arguments", id, syntax, narg);
  law.cp = utils::numeric(FLERR, arg[3], false, lmp);
  law.ct = utils::numeric(FLERR, arg[4], false, lmp);
  const double angle = utils::numeric(FLERR, arg[5], false, lmp);
  law.h = utils::numeric(FLERR, arg[6], false, lmp);
  law.alpha_c = utils::numeric(FLERR, arg[7], false, lmp);
  if (!(law.cp > 0.0) || !(law.ct >= 0.0) || !(law.h >= 0.0) || !(law.alpha_c >= 0.0) ||
      !(angle >= 0.0 && angle < 90.0))
    error->all(FLERR, "Fix {} (rve/ellipse/wall): need c_p > 0, c_t >= 0, h >= 0, alpha_c >= 0 and a "
               "friction angle in [0, 90) degrees, got {} {} {} {} {}", id, arg[3], arg[4], arg[5],
               arg[6], arg[7]);
  law.mu = std::tan(angle * PI / 180.0);
  int iarg = 8;
  if (narg == 15) {
    if (strcmp(arg[8], "measure") != 0 || (strcmp(arg[9], "depth") != 0 && strcmp(arg[9], "area") != 0))
      error->all(FLERR, "Fix {} (rve/ellipse/wall): expected 'measure depth|area', got {} {}", id,
                 arg[8], arg[9]);
    law.measure = strcmp(arg[9], "area") == 0 ? RVEEllipse::AREA : RVEEllipse::DEPTH;
    iarg = 10;
  }
  if (strcmp(arg[iarg], "plane") != 0)
    error->all(FLERR, "Fix {} (rve/ellipse/wall): {}; got {} where 'plane' belongs", id, syntax, arg[iarg]);
  point[0] = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
  point[1] = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
  const double nx = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
  const double ny = utils::numeric(FLERR, arg[iarg + 4], false, lmp);
  const double len = std::hypot(nx, ny);
  if (!(len > 0.0) || !std::isfinite(len))
    error->all(FLERR, "Fix {} (rve/ellipse/wall): the plane normal ({}, {}) must be nonzero", id,
               arg[iarg + 3], arg[iarg + 4]);
  normal[0] = nx / len, normal[1] = ny / len;

  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 1;
  restart_peratom = 1;
  create_attribute = 1;
  FixRVEEllipseWall::grow_arrays(atom->nmax);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixRVEEllipseWall::~FixRVEEllipseWall()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(hist);
}

int FixRVEEllipseWall::setmask()
{
  return POST_FORCE | MIN_POST_FORCE;
}

void FixRVEEllipseWall::init()
{
  if (domain->dimension != 2) error->all(FLERR, "Fix {} (rve/ellipse/wall) is 2D only", id);
  if (!(atom->radius_flag && atom->rmass_flag && atom->omega_flag && atom->torque_flag && atom->quat_flag))
    error->all(FLERR, "Fix {} (rve/ellipse/wall) needs atom_style bpm/sphere", id);
  PairRVEEllipse::check_shapes(lmp, "fix rve/ellipse/wall", groupbit);
}

void FixRVEEllipseWall::setup(int)
{
  apply(false);
}

void FixRVEEllipseWall::min_setup(int)
{
  apply(false);
}

void FixRVEEllipseWall::post_force(int)
{
  apply(true);
}

void FixRVEEllipseWall::min_post_force(int)
{
  apply(true);
}

void FixRVEEllipseWall::apply(bool advance)
{
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  double **quat = atom->quat;
  double **ab = PairRVEEllipse::semi_axes(lmp, "fix rve/ellipse/wall");
  const int *mask = atom->mask;
  const double dt = update->dt;
  sums[0] = sums[1] = sums[2] = 0.0;
  reduced = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double s[3];
    RVEEllipse::shape_matrix(ab[i][0], ab[i][1], quat[i], s);
    RVEEllipse::Geometry g;
    if (!RVEEllipse::wall_penetration(s, x[i], point, normal, g)) {
      hist[i][GAMMA] = hist[i][ALPHA] = 0.0;    // separated: the history goes (4.31)
      continue;
    }
    const double *r = g.pb;    // contact point relative to the centre
    const double w = omega[i][2];
    const double u[2] = {v[i][0] - w * r[1], v[i][1] + w * r[0]};
    RVEEllipse::History h;
    h.gamma_e = hist[i][GAMMA];
    h.alpha = hist[i][ALPHA];
    const RVEEllipse::Response res = RVEEllipse::respond(law, g, 0.0, std::hypot(r[0], r[1]), u, dt,
                                                         advance, h);
    hist[i][GAMMA] = h.gamma_e;
    hist[i][ALPHA] = h.alpha;
    const double fx = res.fn * g.n[0] - res.ft * g.n[1], fy = res.fn * g.n[1] + res.ft * g.n[0];
    f[i][0] += fx;
    f[i][1] += fy;
    torque[i][2] += r[0] * fy - r[1] * fx;
    sums[0] += 1.0, sums[1] += fx, sums[2] += fy;
  }
}

double FixRVEEllipseWall::compute_vector(int n)
{
  if (!reduced) {
    MPI_Allreduce(sums, sums_all, 3, MPI_DOUBLE, MPI_SUM, world);
    reduced = 1;
  }
  return sums_all[n];
}

void FixRVEEllipseWall::grow_arrays(int nmax)
{
  memory->grow(hist, nmax, NH, "rve/ellipse/wall:hist");
}

void FixRVEEllipseWall::copy_arrays(int i, int j, int)
{
  for (int c = 0; c < NH; c++) hist[j][c] = hist[i][c];
}

void FixRVEEllipseWall::set_arrays(int i)
{
  for (int c = 0; c < NH; c++) hist[i][c] = 0.0;
}

int FixRVEEllipseWall::pack_exchange(int i, double *buf)
{
  for (int c = 0; c < NH; c++) buf[c] = hist[i][c];
  return NH;
}

int FixRVEEllipseWall::unpack_exchange(int nlocal, double *buf)
{
  for (int c = 0; c < NH; c++) hist[nlocal][c] = buf[c];
  return NH;
}

int FixRVEEllipseWall::pack_restart(int i, double *buf)
{
  buf[0] = NH + 1;
  for (int c = 0; c < NH; c++) buf[c + 1] = hist[i][c];
  return NH + 1;
}

void FixRVEEllipseWall::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int c = 0; c < NH; c++) hist[nlocal][c] = extra[nlocal][m++];
}

int FixRVEEllipseWall::size_restart(int)
{
  return NH + 1;
}

int FixRVEEllipseWall::maxsize_restart()
{
  return NH + 1;
}
