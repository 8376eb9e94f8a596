/* -*- c++ -*- ----------------------------------------------------------
   rvelab: fix rve/traction, the uniform-traction (S) frame constraint
   G = sum_q x_q (x) A_q - |V| F = 0 per RVE by a penalty eps_f/2 |G|^2;
   the current volume is the one enclosed by the frame surface
   (doc/fix_rve_traction.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(rve/traction,FixRVETraction);
// clang-format on
#else

#ifndef RVELAB_FIX_RVE_TRACTION_H
#define RVELAB_FIX_RVE_TRACTION_H

#include "fix_rve.h"

namespace LAMMPS_NS {

class FixRVETraction : public FixRVE {
 public:
  FixRVETraction(class LAMMPS *, int, char **);
  void init() override;

 protected:
  std::vector<std::vector<int>> facet_vertices;    // per facet the frame indices of its vertices
  std::vector<double> volume_now;                  // volume enclosed by the frame surface per RVE
  int volume_stale;                                // 1 if volume_now is older than xframe
  std::vector<double> gmat;                        // G of this step per RVE, nrve x 9
  std::vector<double> frame_area;                  // A_q of every frame atom, M x 3
  std::vector<int> volume_warned;                  // 1 while RVE k's frame volume is <= 0 and said so

  void apply_constraint() override;
  void tally_outputs() override;
  void compute_gmat();
  void penalty_modes(std::vector<Mode> &modes) override;
  double current_volume(int k) override;
  void enclosed_volumes(const std::vector<double> &x, std::vector<double> &vol) const;

  // enforce exact (fix_rve_traction_exact.cpp): G = 0 by the multiplier
  // Lambda, a_q = Lambda A_q; the projections need the inverse of the Gram
  // matrix K = sum_q A_q (x) A_q / w_q per RVE (unit [0] and mass [1] weights)
  std::vector<double> gram_inv[2];    // nrve x 9 (in 2D the upper 2 x 2 block)
  void exact_reference();
  double exact_positions(const Metric &m, bool velocities) override;
  void exact_forces(const Metric &m) override;
  bigint exact_dof(int igroup) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
