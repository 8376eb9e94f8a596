/* -*- c++ -*- ----------------------------------------------------------
   rvelab: fix rve/linear, the linear-displacement (D) frame constraint
   x_q = O + F (X_q - O) by a penalty, with an optional frame-rotation
   penalty (doc/fix_rve_linear.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(rve/linear,FixRVELinear);
// clang-format on
#else

#ifndef RVELAB_FIX_RVE_LINEAR_H
#define RVELAB_FIX_RVE_LINEAR_H

#include "fix_rve.h"

namespace LAMMPS_NS {

class FixRVELinear : public FixRVE {
 public:
  FixRVELinear(class LAMMPS *, int, char **);

 protected:
  enum { ROT_FIXED, ROT_MACRO, ROT_FREE };
  int rotate;    // frame orientation held at identity, at the rotation of F, or free
  std::vector<double> xtarget;    // O + F (X_q - O) per frame atom, M x 3 (update_targets())
  long target_version;            // f_version xtarget was computed for

  int parse_keyword(int, int, char **) override;
  const char *extra_keywords() const override { return ", rotate"; }
  void apply_constraint() override;
  void update_targets();
  void tally_outputs() override;
  double penalty_of(int i, double *a, double *tq, double &r2, double &s2) const;
  void penalty_modes(std::vector<Mode> &modes) override;
  // enforce exact (fix_rve_linear_exact.cpp)
  double exact_positions(const Metric &m, bool velocities) override;
  void exact_forces(const Metric &m) override;
  bigint exact_dof(int igroup) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
