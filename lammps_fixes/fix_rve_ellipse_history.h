/* -*- c++ -*- ----------------------------------------------------------
   rvelab: fix rve/ellipse/history, the contact history of pair rve/ellipse
   (created by the pair style, not by users). Each atom carries the records
   of its current contacts, keyed by the partner's tag: the elastic
   tangential displacement, the hardening variable and the last normal angle.
   Both atoms of a contact hold the same record, so it migrates with either
   atom and goes to restart files without a partner lookup (doc/ellipses.md).
------------------------------------------------------------------------- */

#ifndef RVELAB_FIX_RVE_ELLIPSE_HISTORY_H
#define RVELAB_FIX_RVE_ELLIPSE_HISTORY_H

#include "fix.h"
#include "lmptype.h"

namespace LAMMPS_NS {

class FixRVEEllipseHistory : public Fix {
 public:
  // one record: partner tag, evaluation stamp, gamma_e, alpha, normal angle phi,
  // and whether the pair touches (1) or is apart with phi a separating normal (0):
  // pairs whose bounding circles overlap keep a record, so the next step tries
  // that normal first and a pair that stays apart costs one evaluation
  enum { TAG, STAMP, GAMMA, ALPHA, PHI, TOUCH, NV };
  static constexpr int MAXC = 40;                    // records per atom
  static constexpr int WIDTH = 1 + MAXC * NV;        // count, then records

  FixRVEEllipseHistory(class LAMMPS *, int, char **);
  ~FixRVEEllipseHistory() override;
  int setmask() override { return 0; }

  // the record of atom i (local) with partner tag j, nullptr if none
  double *find(int i, tagint j) const;
  // a new record (zero history, apart) of atom i with partner j; errors out when full
  double *add(int i, tagint j);
  // drop the records of local atoms 0..n-1 not stamped with `stamp`
  void prune(int n, double stamp);
  int count(int i) const { return (int) rec[i][0]; }
  // the number of contacts of local atom i (records that touch)
  int contacts(int i) const
  {
    int n = 0;
    for (int m = 0; m < count(i); m++) n += rec[i][1 + NV * m + TOUCH] > 0.0;
    return n;
  }

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

 private:
  double **rec;
  int used(int i) const { return 1 + NV * (int) rec[i][0]; }
};

}    // namespace LAMMPS_NS

#endif
