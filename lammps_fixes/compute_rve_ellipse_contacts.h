/* -*- c++ -*- ----------------------------------------------------------
   rvelab: compute rve/ellipse/contacts, the contacts of pair rve/ellipse
   (doc/ellipses.md): per atom the number of contacts; a local array with
   one row per contact (listed once over all ranks): the unit normal from
   A to B (nx ny nz), the normal and tangential force on B (fn ft), the
   contact point (xc yc) and the tags of A (the smaller) and B.
------------------------------------------------------------------------- */

#ifndef RVELAB_COMPUTE_RVE_ELLIPSE_CONTACTS_H
#define RVELAB_COMPUTE_RVE_ELLIPSE_CONTACTS_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeRVEEllipseContacts : public Compute {
 public:
  ComputeRVEEllipseContacts(class LAMMPS *, int, char **);
  ~ComputeRVEEllipseContacts() override;
  void init() override;
  void compute_peratom() override;
  void compute_local() override;
  double memory_usage() override;

 private:
  class PairRVEEllipse *pair = nullptr;
  double *count = nullptr;
  int nmax = 0;
  double **rows = nullptr;
  int nrows_max = 0;
};

}    // namespace LAMMPS_NS

#endif
