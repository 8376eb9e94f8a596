/* -*- c++ -*- ----------------------------------------------------------
   rvelab: fix rve/periodic, the periodic (P) frame constraint
   x+ - x- = F (X+ - X-) on linked frame atoms by a penalty, with the
   relative rotation of linked sphere atoms penalised
   (doc/fix_rve_periodic.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(rve/periodic,FixRVEPeriodic);
// clang-format on
#else

#ifndef RVELAB_FIX_RVE_PERIODIC_H
#define RVELAB_FIX_RVE_PERIODIC_H

#include "fix_rve.h"

namespace LAMMPS_NS {

class FixRVEPeriodic : public FixRVE {
 public:
  FixRVEPeriodic(class LAMMPS *, int, char **);
  void init() override;

 protected:
  enum { ROT_UNSET = -1, ROT_PERIODIC, ROT_FREE };
  int rotate;                        // relative rotation of linked atoms penalised or free
  std::vector<int> link_minus;       // frame index of the - atom of each link
  std::vector<int> link_plus;        // frame index of the + atom
  std::vector<int> link_rve;         // RVE of each link
  std::vector<double> link_fdX;      // F (X+ - X-) of each link (update_link_targets())
  long link_version;                 // f_version link_fdX was computed for

  int parse_keyword(int, int, char **) override;
  const char *extra_keywords() const override { return ", rotate"; }
  void apply_constraint() override;
  void update_link_targets();
  void tally_outputs() override;
  double link_penalty(int l, double *r, double *tq, double &s2) const;
  void penalty_modes(std::vector<Mode> &modes) override;

  // enforce exact (fix_rve_periodic_exact.cpp): the linked groups (connected
  // components of the link graph: a face pair, an edge or corner star; an
  // unlinked frame atom is a group of its own) move as one body translated
  // by F (X_i - X_g) about the group's centroid
  std::vector<int> group_of;         // group of each frame atom
  std::vector<int> group_root;       // its member with the smallest frame index (its orientation is the group's)
  std::vector<int> group_rve;        // RVE of each group
  int ngroup = 0;
  std::vector<double> group_X[2];    // reference centroid per group, unit [0] and mass [1] weights, G x 3
  std::vector<double> group_w[2];    // member count [0] and mass [1] per group
  std::vector<double> group_inertia; // sum of the members' moments of inertia
  void find_groups();
  void exact_reference();
  double exact_positions(const Metric &m, bool velocities) override;
  void exact_forces(const Metric &m) override;
  bigint exact_dof(int igroup) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
