/* -*- c++ -*- ----------------------------------------------------------
   rvelab: shared machinery of the boundary-frame constraints rve/linear,
   rve/periodic and rve/traction (doc/fix_rve_linear.rst).

   The fix group holds every atom of the RVE(s); the frame file names the
   frame atoms q and groups atoms into RVEs by tag range. Per atom the fix
   keeps its reference position X, an orientation quaternion (sphere atoms)
   and its frame and RVE index; per RVE the deformation gradient F and the
   outputs. A derived class only computes its constraint forces.
------------------------------------------------------------------------- */

#ifndef RVELAB_FIX_RVE_H
#define RVELAB_FIX_RVE_H

#include "fix.h"
#include "rve_frame.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixRVE : public Fix {
 public:
  // columns of the per-atom state array (also the per-atom output, 1-based in docs)
  enum { SX, SY, SZ, QW, QX, QY, QZ, FRAME, RVE, NSTATE };
  static constexpr int NRESTART = FRAME;    // X and quaternion go to restart files
  // indices of the per-RVE output vector
  enum { OSIGMA = 0, OPK1 = 9, OVOL = 18, ORESID = 19, OROT = 20, OENERGY = 21, NOUT = 22 };

  FixRVE(class LAMMPS *, int, char **);
  ~FixRVE() override;
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_integrate() override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  double compute_array(int, int) override;
  int modify_param(int, char **) override;

  void write_restart(FILE *) override;
  void restart(char *) override;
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

 protected:
  RVEFrame::Frame frame;    // parsed frame file
  int nrve;                 // number of RVEs K
  int dim;                  // 2 or 3

  double **state;    // per-atom state, NSTATE columns

  // deformation gradient: each of the 9 entries a constant or an equal-style variable
  double fconst[9];                  // constant entries
  std::string fvar[9];               // variable names ("" = constant)
  int fvar_index[9];                 // variable indices, looked up in init()
  std::vector<double> fbar;          // current F per RVE, nrve x 9 row-major
  std::vector<double> fbar_inv;      // inverse of fbar
  std::vector<double> fbar_qrot;     // unit quaternion of the polar rotation of fbar, nrve x 4

  double eps_f, eps_c;     // translational and rotational penalty
  int eps_f_auto;          // 1 until eps_f is chosen from the timestep
  int eps_c_auto;          // 1 until eps_c is chosen from eps_f and the frame radii
  int remap_flag;          // 1: affine map of all RVE atoms when F changes between runs
  int inertia_flag;        // 1: include -sum m a (x) x in the stress
  int rotation_flag;       // 1: frame orientations are tracked and penalised

  // per-RVE sums of one step: support sum a (x) (x-O), energy, inertia sum f (x) (x-O)
  enum { ASUP = 0, AENERGY = 9, AINERTIA = 10, NACC = 19 };
  enum { MRESID = 0, MROT = 1, NMAX = 2 };
  std::vector<double> acc, acc_all;    // nrve x NACC, local and reduced
  std::vector<double> mx, mx_all;      // nrve x NMAX, local and reduced
  std::vector<double> out;             // nrve x NOUT outputs
  int reduced;                         // 1 once outputs of this step are reduced

  // --- hooks for the derived constraints ---
  // parse the arguments and set up per-atom state; called by the derived constructor
  // (not by this one, so that the virtual parse_keyword() reaches the derived class),
  // as its last statement that can fail: it registers the per-atom callbacks
  void construct(int narg, char **arg);
  // extra keywords of the derived style, for the unknown-keyword message
  virtual const char *extra_keywords() const { return ""; }
  // parse a style-specific keyword at arg[iarg]; return the number of words used, 0 if unknown
  virtual int parse_keyword(int iarg, int narg, char **arg);
  // add constraint forces (and torques) on owned atoms, tallying through the helpers below
  virtual void apply_constraint() = 0;
  // volume |v| of RVE k in the current configuration
  virtual double current_volume(int k);

  // helpers for apply_constraint()
  void unwrapped(int i, double *xu) const;    // unwrapped position of local atom i
  void target_position(int i, double *xt) const;    // O + F (X - O) of local atom i
  void tally_support(int k, const double *a, const double *xu);
  void tally_energy(int k, double e) { acc[NACC * k + AENERGY] += e; }
  void tally_max(int k, int which, double v);
  double frame_radius_sq_mean();    // mean squared radius of frame atoms (all ranks)
  double frame_mass_min();          // smallest frame atom mass (all ranks)

  const char *style_name() const { return style; }

 private:
  void parse_F(int iarg, int narg, char **arg);
  void evaluate_F();
  void assign_atoms();
  void check_frame_atoms();
  void remap_atoms(const std::vector<double> &fold);
  void compute_constraint();
  void reduce_outputs();
  void read_frame(const std::string &file);
  std::vector<double> fprev;    // F the atoms currently follow (identity at creation), nrve x 9
  int fconst_only;              // 1 if no entry of F is a variable
  int f_stale;                  // 1 if fbar must be re-evaluated from constant entries
  int callbacks_added;          // 1 once the per-atom callbacks are registered
};

}    // namespace LAMMPS_NS

#endif
