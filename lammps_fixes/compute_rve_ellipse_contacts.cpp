/* ----------------------------------------------------------------------
   rvelab: compute rve/ellipse/contacts
------------------------------------------------------------------------- */

#include "compute_rve_ellipse_contacts.h"

#include "atom.h"
#include "error.h"
#include "fix_rve_ellipse_history.h"
#include "force.h"
#include "memory.h"
#include "pair_rve_ellipse.h"
#include "update.h"

using namespace LAMMPS_NS;

ComputeRVEEllipseContacts::ComputeRVEEllipseContacts(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg)
{
  if (narg != 3) error->all(FLERR, "Compute {} (rve/ellipse/contacts) takes no arguments", id);
  peratom_flag = 1;
  size_peratom_cols = 0;
  local_flag = 1;
  size_local_cols = PairRVEEllipse::ROW;
}

ComputeRVEEllipseContacts::~ComputeRVEEllipseContacts()
{
  memory->destroy(count);
  memory->destroy(rows);
}

void ComputeRVEEllipseContacts::init()
{
  pair = dynamic_cast<PairRVEEllipse *>(force->pair_match("rve/ellipse", 1));
  if (!pair) error->all(FLERR, "Compute {} (rve/ellipse/contacts) needs pair_style rve/ellipse", id);
}

// the touching records of the contact history are the current contacts
void ComputeRVEEllipseContacts::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax) {
    memory->destroy(count);
    nmax = atom->nmax;
    memory->create(count, nmax, "rve/ellipse/contacts:count");
    vector_atom = count;
  }
  FixRVEEllipseHistory *hist = pair->history_fix();
  for (int i = 0; i < atom->nlocal; i++)
    count[i] = (hist && (atom->mask[i] & groupbit)) ? hist->contacts(i) : 0.0;
}

void ComputeRVEEllipseContacts::compute_local()
{
  invoked_local = update->ntimestep;
  const std::vector<double> &src = pair->contact_rows();
  const int n = (int) (src.size() / PairRVEEllipse::ROW);
  if (n > nrows_max) {
    memory->destroy(rows);
    nrows_max = n;
    memory->create(rows, nrows_max, PairRVEEllipse::ROW, "rve/ellipse/contacts:rows");
  }
  for (int r = 0; r < n; r++)
    for (int c = 0; c < PairRVEEllipse::ROW; c++) rows[r][c] = src[PairRVEEllipse::ROW * r + c];
  size_local_rows = n;
  array_local = rows;
}

double ComputeRVEEllipseContacts::memory_usage()
{
  return (double) (nmax + (double) nrows_max * PairRVEEllipse::ROW) * sizeof(double);
}
