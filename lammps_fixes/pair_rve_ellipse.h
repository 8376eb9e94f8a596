/* -*- c++ -*- ----------------------------------------------------------
   rvelab: pair_style rve/ellipse, frictional contacts of 2D elliptical grains
   with the exact ellipse geometry and the thesis's contact law
   (ellipse_contact.h, doc/ellipses.md).

   Particles are atom_style bpm/sphere atoms: radius = the bounding radius
   (the major semi-axis, so LAMMPS's size neighbour lists apply), rmass,
   omega, torque and the particle's own orientation quaternion, advanced by
   the integrator (fix rve/relax or fix nve/bpm/sphere). The semi-axes
   (a, b) are the custom per-atom array d2_ellipse (fix property/atom
   d2_ellipse 2 ghost yes). Contact histories live in an internal fix
   rve/ellipse/history.
------------------------------------------------------------------------- */

#ifndef RVELAB_PAIR_RVE_ELLIPSE_H
#define RVELAB_PAIR_RVE_ELLIPSE_H

#include "ellipse_contact.h"
#include "pair.h"

#include <vector>

namespace LAMMPS_NS {

class FixRVEEllipseHistory;

class PairRVEEllipse : public Pair {
 public:
  PairRVEEllipse(class LAMMPS *);
  ~PairRVEEllipse() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void *extract(const char *, int &) override;

  // the law of types i, j (1-based)
  const RVEEllipse::Law &law(int i, int j) const { return laws[i * (ntypes_alloc + 1) + j]; }
  // the semi-axes array of the atoms (d2_ellipse), checked in init_style()
  static double **semi_axes(class LAMMPS *, const char *who);
  // check radius >= a >= b > 0 of local atoms of group bit (error names the atom)
  static void check_shapes(class LAMMPS *, const char *who, int groupbit);
  long contacts() const { return ncontacts; }
  // the contacts of the last evaluation whose particle A (the smaller tag) this
  // rank owns, so each contact is listed once over all ranks: ROW values each
  enum { RNX, RNY, RNZ, RFN, RFT, RXC, RYC, RTAGA, RTAGB, ROW };
  const std::vector<double> &contact_rows() const { return rows; }
  FixRVEEllipseHistory *history_fix() const { return history; }

 protected:
  std::vector<RVEEllipse::Law> laws;
  int ntypes_alloc = 0;
  std::vector<double> maxrad;    // largest bounding radius per type
  FixRVEEllipseHistory *history = nullptr;
  double stamp = 0.0;            // counts the force evaluations, marks live records
  long ncontacts = 0;            // contacts of the last evaluation (this rank, owned i)
  std::vector<double> rows;      // contact_rows()
  std::vector<double> shapes;    // S of every owned and ghost atom (xx, xy, yy), this evaluation
  void allocate();
};

}    // namespace LAMMPS_NS

#endif
