/* -*- c++ -*- ----------------------------------------------------------
   rvelab: fix rve/relax, the thesis's integrator for quasi-static
   relaxation of granular RVEs: central differences with mass-proportional
   global damping C = alpha M treated implicitly (Dettmar 2006, 4.52-4.53),
   for translations and rotations of spheres, discs and ellipses, whose
   orientation quaternion it advances (doc/fix_rve_relax.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(rve/relax,FixRVERelax);
// clang-format on
#else

#ifndef RVELAB_FIX_RVE_RELAX_H
#define RVELAB_FIX_RVE_RELAX_H

#include "fix.h"

namespace LAMMPS_NS {

class FixRVERelax : public Fix {
 public:
  FixRVERelax(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  int modify_param(int, char **) override;
  double compute_scalar() override;

 protected:
  double alpha;    // global damping factor alpha_g (1/time)
  int rotations;   // 1 if the atoms carry omega and torque
  void set_alpha(const char *word);
};

}    // namespace LAMMPS_NS

#endif
#endif
