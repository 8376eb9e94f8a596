/* -*- c++ -*- ----------------------------------------------------------
   rvelab: fix rve/ellipse/wall, a plane wall for the elliptical grains of
   pair rve/ellipse, with the same contact law and a history per particle
   (doc/ellipses.md).

   fix ID group rve/ellipse/wall c_p c_t friction_angle h alpha_c [measure depth|area]
       plane px py nx ny
   The wall is the line through (px, py); (nx, ny) points into the free side.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(rve/ellipse/wall,FixRVEEllipseWall);
// clang-format on
#else

#ifndef RVELAB_FIX_RVE_ELLIPSE_WALL_H
#define RVELAB_FIX_RVE_ELLIPSE_WALL_H

#include "ellipse_contact.h"
#include "fix.h"

namespace LAMMPS_NS {

class FixRVEEllipseWall : public Fix {
 public:
  FixRVEEllipseWall(class LAMMPS *, int, char **);
  ~FixRVEEllipseWall() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_vector(int) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

 private:
  enum { GAMMA, ALPHA, NH };    // per-atom history
  RVEEllipse::Law law;
  double point[2], normal[2];
  double **hist;
  double sums[3], sums_all[3];    // contacts, force of the wall on the group (x, y)
  int reduced;
  void apply(bool advance);
};

}    // namespace LAMMPS_NS

#endif
#endif
