/* ----------------------------------------------------------------------
   rvelab: pair_style rve/ellipse
------------------------------------------------------------------------- */

#include "pair_rve_ellipse.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_rve_ellipse_history.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using RVEEllipse::Geometry;
using RVEEllipse::History;
using RVEEllipse::Law;
using RVEEllipse::Response;

static const char *HISTORY_ID = "RVE_ELLIPSE_HISTORY";
static constexpr double PI = 3.14159265358979323846;

PairRVEEllipse::PairRVEEllipse(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  finitecutflag = 1;
  no_virial_fdotr_compute = 1;    // forces go to owned atoms only (newton-off list)
}

PairRVEEllipse::~PairRVEEllipse()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
  if (history && modify->get_fix_by_id(HISTORY_ID)) modify->delete_fix(HISTORY_ID);
}

void PairRVEEllipse::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 0; i <= n; i++)
    for (int j = 0; j <= n; j++) setflag[i][j] = 0;
  ntypes_alloc = n;
  laws.assign((n + 1) * (n + 1), Law());
}

/* ----------------------------------------------------------------------
   pair_style rve/ellipse (no arguments)
------------------------------------------------------------------------- */

void PairRVEEllipse::settings(int narg, char **)
{
  if (narg != 0)
    error->all(FLERR, "pair_style rve/ellipse takes no arguments (the law goes in pair_coeff), got {}",
               narg);
}

/* ----------------------------------------------------------------------
   pair_coeff I J c_p c_t friction_angle h alpha_c [measure depth|area]
------------------------------------------------------------------------- */

void PairRVEEllipse::coeff(int narg, char **arg)
{
  if (narg != 7 && narg != 9)
    error->all(FLERR, "pair_coeff for rve/ellipse: syntax is 'pair_coeff I J c_p c_t friction_angle h "
               "alpha_c [measure depth|area]', got {} arguments", narg);
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  Law law;
  law.cp = utils::numeric(FLERR, arg[2], false, lmp);
  law.ct = utils::numeric(FLERR, arg[3], false, lmp);
  const double angle = utils::numeric(FLERR, arg[4], false, lmp);
  law.h = utils::numeric(FLERR, arg[5], false, lmp);
  law.alpha_c = utils::numeric(FLERR, arg[6], false, lmp);
  if (!(law.cp > 0.0) || !(law.ct >= 0.0) || !(law.h >= 0.0) || !(law.alpha_c >= 0.0))
    error->all(FLERR, "pair_coeff for rve/ellipse: need c_p > 0, c_t >= 0, h >= 0, alpha_c >= 0, got "
               "c_p {} c_t {} h {} alpha_c {}", arg[2], arg[3], arg[5], arg[6]);
  if (!(angle >= 0.0 && angle < 90.0))
    error->all(FLERR, "pair_coeff for rve/ellipse: friction_angle must be in [0, 90) degrees, got {}",
               arg[4]);
  law.mu = std::tan(angle * PI / 180.0);
  if (narg == 9) {
    if (strcmp(arg[7], "measure") != 0)
      error->all(FLERR, "pair_coeff for rve/ellipse: unknown keyword {} (allowed: measure)", arg[7]);
    if (strcmp(arg[8], "depth") == 0)
      law.measure = RVEEllipse::DEPTH;
    else if (strcmp(arg[8], "area") == 0)
      law.measure = RVEEllipse::AREA;
    else
      error->all(FLERR, "pair_coeff for rve/ellipse: measure must be depth or area, got {}", arg[8]);
  }
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      laws[i * (ntypes_alloc + 1) + j] = laws[j * (ntypes_alloc + 1) + i] = law;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "pair_coeff for rve/ellipse: no type pairs in {} {}", arg[0], arg[1]);
}

/* ---------------------------------------------------------------------- */

double **PairRVEEllipse::semi_axes(LAMMPS *lmp, const char *who)
{
  int flag, cols, ghost;
  const int index = lmp->atom->find_custom_ghost("ellipse", flag, cols, ghost);
  if (index < 0 || flag != 1 || cols != 2 || !ghost)
    lmp->error->all(FLERR, "{}: needs the semi-axes of every particle as the per-atom array d2_ellipse "
                    "with 2 columns (a >= b) communicated to ghosts: fix ID all property/atom "
                    "d2_ellipse 2 ghost yes", who);
  return lmp->atom->darray[index];
}

void PairRVEEllipse::check_shapes(LAMMPS *lmp, const char *who, int groupbit)
{
  Atom *atom = lmp->atom;
  double **ab = semi_axes(lmp, who);
  int bad = 0;
  tagint tag = 0;
  double a = 0.0, b = 0.0, r = 0.0;
  for (int i = 0; i < atom->nlocal && !bad; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    a = ab[i][0], b = ab[i][1], r = atom->radius[i];
    if (!(b > 0.0 && a >= b && std::isfinite(a)) || !(r >= a * (1.0 - 1e-12))) bad = 1, tag = atom->tag[i];
  }
  int any = 0;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, lmp->world);
  if (bad)
    lmp->error->one(FLERR, "{}: atom {} has semi-axes a = {}, b = {} and radius {}: an ellipse needs "
                    "a >= b > 0 (aspect ratio a/b >= 1) and its radius (the bounding circle) >= a",
                    who, tag, a, b, r);
  if (any) lmp->error->all(FLERR, "{}: invalid ellipse shapes (see the message of another rank)", who);
}

void PairRVEEllipse::init_style()
{
  if (domain->dimension != 2)
    error->all(FLERR, "pair rve/ellipse is 2D only (3D non-spherical grains are out of scope)");
  if (!(atom->radius_flag && atom->rmass_flag && atom->omega_flag && atom->torque_flag &&
        atom->quat_flag))
    error->all(FLERR, "pair rve/ellipse needs atom_style bpm/sphere (radius, rmass, omega, torque and "
               "the orientation quaternion)");
  if (!comm->ghost_velocity)
    error->all(FLERR, "pair rve/ellipse needs the velocities and orientations of ghost atoms: use "
               "comm_modify vel yes");
  check_shapes(lmp, "pair rve/ellipse", 1);    // group all

  // the history fix: created once, found again after a restart (same ID and style)
  Fix *fix = modify->get_fix_by_id(HISTORY_ID);
  if (!fix) fix = modify->add_fix(fmt::format("{} all rve/ellipse/history", HISTORY_ID));
  history = dynamic_cast<FixRVEEllipseHistory *>(fix);
  if (!history) error->all(FLERR, "pair rve/ellipse: fix {} is not rve/ellipse/history", HISTORY_ID);

  neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_NEWTON_OFF);

  // largest bounding radius per type, for the neighbour bins and ghost cutoff
  const int n = atom->ntypes;
  std::vector<double> local(n + 1, 0.0);
  maxrad.assign(n + 1, 0.0);
  for (int i = 0; i < atom->nlocal; i++)
    local[atom->type[i]] = std::max(local[atom->type[i]], atom->radius[i]);
  MPI_Allreduce(local.data(), maxrad.data(), n + 1, MPI_DOUBLE, MPI_MAX, world);
}

double PairRVEEllipse::init_one(int i, int j)
{
  if (!setflag[i][j])
    error->all(FLERR, "pair rve/ellipse: no pair_coeff for types {} {}", i, j);
  return maxrad[i] + maxrad[j];
}

/* ----------------------------------------------------------------------
   every pair once per rank with a ghost partner counted on both ranks
   (newton-off list); each contact in the order of the tags (A = smaller), so
   both copies of a record see the same numbers
------------------------------------------------------------------------- */

void PairRVEEllipse::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  double **quat = atom->quat, *radius = atom->radius;
  const tagint *tag = atom->tag;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  double **ab = semi_axes(lmp, "pair rve/ellipse");
  const bool advance = !update->setupflag;    // setup re-evaluates, it does not slide
  const double dt = update->dt;
  stamp += 1.0;
  ncontacts = 0;
  rows.clear();
  // the shape matrices of owned and ghost atoms, once per evaluation
  const int nall = nlocal + atom->nghost;
  shapes.resize(3 * (size_t) nall);
  for (int i = 0; i < nall; i++) RVEEllipse::shape_matrix(ab[i][0], ab[i][1], quat[i], &shapes[3 * i]);
  const double *shape = shapes.data();

  const int inum = list->inum;
  const int *ilist = list->ilist, *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int *jlist = firstneigh[i];
    for (int jj = 0; jj < numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1];
      const double rsum = radius[i] + radius[j];
      if (dx * dx + dy * dy >= rsum * rsum) continue;
      const bool i_is_a = tag[i] < tag[j];
      const int A = i_is_a ? i : j, B = i_is_a ? j : i;
      const double d[2] = {i_is_a ? dx : -dx, i_is_a ? dy : -dy};
      const double *sa = &shape[3 * A], *sb = &shape[3 * B];
      double *rec_i = history->find(i, tag[j]);
      double *rec_j = (j < nlocal) ? history->find(j, tag[i]) : nullptr;
      if (!rec_i) rec_i = history->add(i, tag[j]);
      if (j < nlocal && !rec_j) rec_j = history->add(j, tag[i]);
      Geometry g;
      double sep = 0.0;
      const bool touching = rec_i[FixRVEEllipseHistory::TOUCH] > 0.0;
      bool apart = false;
      if (!touching && rec_i[FixRVEEllipseHistory::STAMP] >= 0.0) {
        // apart at the last step: is its separating normal still one?
        const double p = rec_i[FixRVEEllipseHistory::PHI];
        apart = RVEEllipse::penetration_value(sa, sb, d, std::cos(p), std::sin(p)) <= 0.0;
        sep = p;
      }
      if (!apart) apart = !RVEEllipse::penetration(sa, sb, d, rec_i[FixRVEEllipseHistory::PHI], touching, g, sep);
      if (apart) {
        for (double *rec : {rec_i, rec_j}) {
          if (!rec) continue;
          rec[FixRVEEllipseHistory::STAMP] = stamp;
          rec[FixRVEEllipseHistory::TOUCH] = 0.0;
          rec[FixRVEEllipseHistory::GAMMA] = rec[FixRVEEllipseHistory::ALPHA] = 0.0;    // (4.31)
          rec[FixRVEEllipseHistory::PHI] = sep;
        }
        continue;
      }
      // contact point: midpoint of the deepest points; branch vectors from the centres
      const double ra[2] = {0.5 * (g.pa[0] + d[0] + g.pb[0]), 0.5 * (g.pa[1] + d[1] + g.pb[1])};
      const double rb[2] = {ra[0] - d[0], ra[1] - d[1]};
      const double wa = omega[A][2], wb = omega[B][2];
      const double u[2] = {v[B][0] - wb * rb[1] - v[A][0] + wa * ra[1],
                           v[B][1] + wb * rb[0] - v[A][1] - wa * ra[0]};
      History h;    // zero for a new contact: an apart record holds none
      h.gamma_e = rec_i[FixRVEEllipseHistory::GAMMA];
      h.alpha = rec_i[FixRVEEllipseHistory::ALPHA];
      const Law &lw = law(type[A], type[B]);
      const Response r = RVEEllipse::respond(lw, g, std::hypot(ra[0], ra[1]), std::hypot(rb[0], rb[1]),
                                             u, dt, advance, h);
      for (double *rec : {rec_i, rec_j}) {
        if (!rec) continue;
        rec[FixRVEEllipseHistory::STAMP] = stamp;
        rec[FixRVEEllipseHistory::GAMMA] = h.gamma_e;
        rec[FixRVEEllipseHistory::ALPHA] = h.alpha;
        rec[FixRVEEllipseHistory::PHI] = g.phi;
        rec[FixRVEEllipseHistory::TOUCH] = 1.0;
      }
      ncontacts++;
      // force on B: fn n + ft t (t = e3 x n); on A the opposite
      const double fbx = r.fn * g.n[0] - r.ft * g.n[1], fby = r.fn * g.n[1] + r.ft * g.n[0];
      if (A < nlocal) {
        f[A][0] -= fbx;
        f[A][1] -= fby;
        torque[A][2] -= ra[0] * fby - ra[1] * fbx;
      }
      if (B < nlocal) {
        f[B][0] += fbx;
        f[B][1] += fby;
        torque[B][2] += rb[0] * fby - rb[1] * fbx;
      }
      if (A < nlocal) {
        const double row[ROW] = {g.n[0], g.n[1], 0.0, r.fn, r.ft, x[A][0] + ra[0], x[A][1] + ra[1],
                                 (double) tag[A], (double) tag[B]};
        rows.insert(rows.end(), row, row + ROW);
      }
      if (evflag) {
        const double fix_ = i_is_a ? -fbx : fbx, fiy = i_is_a ? -fby : fby;
        ev_tally_xyz(i, j, nlocal, 0, r.energy, 0.0, fix_, fiy, 0.0, -dx, -dy, 0.0);
      }
    }
  }
  history->prune(nlocal, stamp);
}

/* ---------------------------------------------------------------------- */

void PairRVEEllipse::write_restart(FILE *fp)
{
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (!setflag[i][j]) continue;
      const Law &l = law(i, j);
      const double vals[6] = {l.cp, l.ct, l.mu, l.h, l.alpha_c, (double) l.measure};
      fwrite(vals, sizeof(double), 6, fp);
    }
}

void PairRVEEllipse::read_restart(FILE *fp)
{
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (!setflag[i][j]) continue;
      double vals[6];
      if (me == 0) utils::sfread(FLERR, vals, sizeof(double), 6, fp, nullptr, error);
      MPI_Bcast(vals, 6, MPI_DOUBLE, 0, world);
      Law l;
      l.cp = vals[0], l.ct = vals[1], l.mu = vals[2], l.h = vals[3], l.alpha_c = vals[4];
      l.measure = (int) vals[5];
      laws[i * (ntypes_alloc + 1) + j] = laws[j * (ntypes_alloc + 1) + i] = l;
    }
}

void *PairRVEEllipse::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "contacts") == 0) return (void *) &ncontacts;
  return nullptr;
}
