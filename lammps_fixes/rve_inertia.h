/* -*- c++ -*- ----------------------------------------------------------
   rvelab: the moment of inertia of a particle, one definition for the
   integrator (fix rve/relax) and the stability guard of the frame fixes.
   A particle with semi-axes in d2_ellipse is an ellipse of uniform areal
   density, I = m (a^2 + b^2) / 4 (the thesis, 4.52); any other finite-size
   particle a solid sphere, I = 0.4 m r^2 (as fix nve/sphere; also for 2D discs).
------------------------------------------------------------------------- */

#ifndef RVELAB_RVE_INERTIA_H
#define RVELAB_RVE_INERTIA_H

#include "atom.h"

namespace RVEInertia {

// the semi-axes array d2_ellipse, or nullptr when the atoms have none
inline double **semi_axes(LAMMPS_NS::Atom *atom)
{
  int flag, cols;
  const int index = atom->find_custom("ellipse", flag, cols);
  if (index < 0 || flag != 1 || cols != 2) return nullptr;
  return atom->darray[index];
}

// moment of inertia of local atom i with mass m and radius r (ab from semi_axes())
inline double moment(double m, double r, double *const *ab, int i)
{
  if (ab && ab[i][1] > 0.0) return 0.25 * m * (ab[i][0] * ab[i][0] + ab[i][1] * ab[i][1]);
  return 0.4 * m * r * r;
}

}    // namespace RVEInertia

#endif
