/* ----------------------------------------------------------------------
   rvelab: fix rve/ellipse/history
------------------------------------------------------------------------- */

#include "fix_rve_ellipse_history.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

using namespace LAMMPS_NS;

FixRVEEllipseHistory::FixRVEEllipseHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), rec(nullptr)
{
  if (narg != 3)
    error->all(FLERR, "Fix {} (rve/ellipse/history) is created by pair_style rve/ellipse and takes "
               "no arguments", id);
  restart_peratom = 1;
  create_attribute = 1;
  FixRVEEllipseHistory::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) rec[i][0] = 0.0;
}

FixRVEEllipseHistory::~FixRVEEllipseHistory()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(rec);
}

double *FixRVEEllipseHistory::find(int i, tagint j) const
{
  double *r = rec[i];
  const int n = (int) r[0];
  const double tj = (double) j;
  for (int m = 0; m < n; m++)
    if (r[1 + NV * m + TAG] == tj) return &r[1 + NV * m];
  return nullptr;
}

double *FixRVEEllipseHistory::add(int i, tagint j)
{
  double *r = rec[i];
  const int n = (int) r[0];
  if (n >= MAXC)
    error->one(FLERR, "pair rve/ellipse: atom {} has more than {} partners within its bounding circle "
               "(the history holds {} per atom); the size ratio of the grains is too large or they "
               "overlap deeply", atom->tag[i], MAXC, MAXC);
  double *e = &r[1 + NV * n];
  e[TAG] = (double) j;
  e[STAMP] = -1.0;
  e[GAMMA] = e[ALPHA] = e[PHI] = e[TOUCH] = 0.0;
  r[0] = n + 1;
  return e;
}

void FixRVEEllipseHistory::prune(int nlocal, double stamp)
{
  for (int i = 0; i < nlocal; i++) {
    double *r = rec[i];
    const int n = (int) r[0];
    int kept = 0;
    for (int m = 0; m < n; m++) {
      const double *e = &r[1 + NV * m];
      if (e[STAMP] != stamp) continue;
      if (kept != m)
        for (int v = 0; v < NV; v++) r[1 + NV * kept + v] = e[v];
      kept++;
    }
    r[0] = kept;
  }
}

void FixRVEEllipseHistory::grow_arrays(int nmax)
{
  memory->grow(rec, nmax, WIDTH, "rve/ellipse/history:rec");
}

void FixRVEEllipseHistory::copy_arrays(int i, int j, int)
{
  const int n = used(i);
  for (int v = 0; v < n; v++) rec[j][v] = rec[i][v];
}

void FixRVEEllipseHistory::set_arrays(int i)
{
  rec[i][0] = 0.0;
}

int FixRVEEllipseHistory::pack_exchange(int i, double *buf)
{
  const int n = used(i);
  for (int v = 0; v < n; v++) buf[v] = rec[i][v];
  return n;
}

int FixRVEEllipseHistory::unpack_exchange(int nlocal, double *buf)
{
  const int n = 1 + NV * (int) buf[0];
  for (int v = 0; v < n; v++) rec[nlocal][v] = buf[v];
  return n;
}

int FixRVEEllipseHistory::pack_restart(int i, double *buf)
{
  const int n = used(i);
  buf[0] = n + 1;
  for (int v = 0; v < n; v++) buf[v + 1] = rec[i][v];
  return n + 1;
}

void FixRVEEllipseHistory::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  const int n = 1 + NV * (int) extra[nlocal][m];
  for (int v = 0; v < n; v++) rec[nlocal][v] = extra[nlocal][m++];
}

int FixRVEEllipseHistory::size_restart(int i)
{
  return used(i) + 1;
}

int FixRVEEllipseHistory::maxsize_restart()
{
  return WIDTH + 1;
}

double FixRVEEllipseHistory::memory_usage()
{
  return (double) atom->nmax * WIDTH * sizeof(double);
}
