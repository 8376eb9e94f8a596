/* -*- c++ -*- ----------------------------------------------------------
   rvelab: shared machinery of the boundary-frame constraints rve/linear,
   rve/periodic and rve/traction (doc/fix_rve_linear.rst).

   The fix group holds every atom of the RVE(s); the frame file names the
   frame atoms q and groups atoms into RVEs by tag range. Per atom the fix
   keeps its reference position X, an orientation quaternion (the rotation
   since the reference: integrated from omega for spheres, or the particle's
   own quaternion relative to its reference one, for atom styles that carry
   one, e.g. bpm/sphere ellipses) and its frame and RVE index; per RVE the deformation gradient F and the
   outputs. A derived class computes its constraint forces and names its
   penalty modes (for the stability guard and the default penalties).

   With 'enforce exact' (fix_rve_exact.cpp) the constraint is imposed by
   projection instead of a penalty: the frame atoms' forces are projected
   onto the constraint after every force evaluation (the removed part is the
   support force), and their positions and velocities after every position
   update (that only removes round-off: projected forces keep a linear
   constraint).

   Constraints that couple frame atoms (P, S) read the frame of all RVEs
   gathered on every rank by one reduction of O(M) numbers per step, so no
   partner atom has to be a ghost and the forces do not depend on the
   domain decomposition.
------------------------------------------------------------------------- */

#ifndef RVELAB_FIX_RVE_H
#define RVELAB_FIX_RVE_H

#include "atom.h"
#include "domain.h"
#include "fix.h"
#include "rve_frame.h"
#include "rve_math.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixRVE : public Fix {
 public:
  // columns of the per-atom state array (also the per-atom output, 1-based in docs)
  // RW..RZ: the particle's own reference quaternion (atom styles with one)
  enum { SX, SY, SZ, QW, QX, QY, QZ, FRAME, RVE, RW, RX, RY, RZ, NSTATE };
  static constexpr int NRESTART = FRAME;    // X and quaternion go to restart files, then RW..RZ
  // indices of the per-RVE output vector
  // OLAMBDA: the multiplier Lambda of S (a_q = Lambda A_q; 0 for D and P)
  enum { OSIGMA = 0, OPK1 = 9, OVOL = 18, ORESID = 19, OROT = 20, OENERGY = 21, OLAMBDA = 22,
         NOUT = 31 };

  FixRVE(class LAMMPS *, int, char **);
  ~FixRVE() override;
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void setup_pre_neighbor() override;
  void pre_neighbor() override;
  void min_pre_neighbor() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  // enforce exact (fix_rve_exact.cpp); post_integrate() also applies, for every fix, an F set
  // between runs that skip their setup
  void initial_integrate(int) override;
  void post_integrate() override;
  void final_integrate() override;
  void min_pre_force(int) override;
  bigint dof(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  double compute_array(int, int) override;
  int modify_param(int, char **) override;

  // library access (rve_library.cpp): F of RVEs first..first+n-1 (0-based) as
  // constants, n x 9 row-major; outputs of all RVEs, nrve x NOUT (collective)
  int rve_count() const { return nrve; }
  double smallest_det() const { return min_det; }
  void set_F_constant(int first, int n, const double *f);
  void copy_outputs(double *dst);
  // the penalty modes of the stability guard, omega^2 = eps * lambda (lambda with
  // the unit style's ftm2v), and the penalties (0 while still to be chosen at
  // the first run); collective
  struct ModeInfo {
    std::string name;
    double lambda;
    int rotational;
  };
  std::vector<ModeInfo> stability_modes(double &eps_f_now, double &eps_c_now);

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

  // deformation gradient of each RVE: each of the 9 entries a constant or an
  // equal-style variable
  struct FSpec {
    double value[9];         // constant entries
    std::string var[9];      // variable names ("" = constant)
    int index[9];            // variable indices, looked up in init()
    bool constant() const;
  };
  std::vector<FSpec> fspec;          // one per RVE
  std::vector<double> fbar;          // current F per RVE, nrve x 9 row-major
  std::vector<double> fbar_inv;      // inverse of fbar
  std::vector<double> fbar_qrot;     // unit quaternion of the polar rotation of fbar, nrve x 4

  double eps_f, eps_c;     // translational and rotational penalty
  double min_det;          // smallest det F accepted (keyword min_det)
  static constexpr double DEFAULT_MIN_DET = 1.0e-2;
  int eps_f_auto;          // 1 until eps_f is chosen from the timestep
  int eps_c_auto;          // 1 until eps_c is chosen from eps_f and the frame radii
  int remap_flag;          // 1: affine map of all RVE atoms when F changes between runs
  int inertia_flag;        // 1: include -sum m a (x) x in the stress
  int rotation_flag;       // 1: frame orientations are tracked and penalised
  int centroid_flag;       // 1: spring on the frame centroid, 0: none, -1: not offered
  int guard_warn;          // 1: an unstable penalty only warns

  // per-RVE sums of one step: support sum a (x) (x-O), energy, inertia sum f (x) (x-O)
  // and Lambda of S (rank 0's copy)
  enum { ASUP = 0, AENERGY = 9, AINERTIA = 10, ALAMBDA = 19, NACC = 28 };
  // per-RVE maxima, kept squared so the per-atom loops take no roots:
  // residual^2 and sin^2(theta/2) of the largest rotation
  enum { MRESID2 = 0, MROT2 = 1, NMAX = 2 };
  std::vector<double> acc, acc_all;    // nrve x NACC, local and reduced
  std::vector<double> mx, mx_all;      // nrve x NMAX, local and reduced
  std::vector<double> out;             // nrve x NOUT outputs
  int reduced;                         // 1 once outputs of this step are reduced
  int computed;                        // 1 once the constraint has been evaluated (a run began)

  // local indices of the owned frame atoms, rebuilt whenever atoms are exchanged
  // or sorted (pre_neighbor), so the per-step loops skip the bulk atoms
  std::vector<int> frame_local;      // local index i
  std::vector<int> frame_local_q;    // its 0-based frame index

  // frame atoms of all RVEs, indexed like frame.atoms, the same on every rank
  int nframe;                                // M
  std::vector<double> xframe, qframe;        // current unwrapped positions M x 3, orientations M x 4
  std::vector<double> gather_buf;            // this rank's share before the reduction
  std::vector<double> Xframe, mframe, rframe;    // reference positions, masses, radii
  std::vector<double> iframe;                    // moments of inertia (rve_inertia.h)
  std::vector<int> frame_rve;                // RVE of each frame atom (frame.atoms[q].rve)
  // constraint forces and torques of the frame atoms, M x 3 (P; S fills aframe
  // only for the outputs, D uses neither)
  std::vector<double> aframe, tframe;
  std::vector<double> centroid_k;            // centroid spring stiffness per RVE
  std::vector<double> centroid_mass;         // frame mass per RVE
  std::vector<double> centroid_ref;          // mass-weighted reference frame centroid, nrve x 3
  std::vector<double> centroid_xc, centroid_d;    // work space of centroid_offsets(), nrve x 3
  std::vector<double> centroid_scale;        // centroid_k m_q / frame mass, per frame atom

  // a penalty mode: omega^2 = eps * lambda (eps = eps_c if rotational, else eps_f)
  struct Mode {
    std::string name;
    double lambda;
    int rotational;
  };

  // what the derived constraint needs from the frame file, set before construct(),
  // which refuses a frame without it before the per-atom callbacks are registered
  enum { NEED_LINKS = 1, NEED_SURFACE = 2 };    // links; facets and area vectors
  int frame_needs = 0;

  // --- hooks for the derived constraints ---
  // parse the arguments and set up per-atom state; called by the derived constructor
  // (not by this one, so that the virtual parse_keyword() reaches the derived class),
  // as its last statement that can fail: it registers the per-atom callbacks
  void construct(int narg, char **arg);
  // extra keywords of the derived style, for the unknown-keyword message
  virtual const char *extra_keywords() const { return ""; }
  // parse a style-specific keyword at arg[iarg]; return the number of words used, 0 if unknown
  virtual int parse_keyword(int iarg, int narg, char **arg);
  // add constraint forces (and torques) on owned atoms; every step, so nothing else
  virtual void apply_constraint() = 0;
  // per-RVE support sums, penalty energy and maxima of the current configuration
  // (acc, mx; each rank its share), through the tally helpers below. Called only
  // when an output is requested, so steps without output do not pay for them.
  virtual void tally_outputs() = 0;
  // volume |v| of RVE k in the current configuration
  virtual double current_volume(int k);
  // the stiffest penalty modes, after gather_reference(); called in init()
  virtual void penalty_modes(std::vector<Mode> &modes) = 0;

  // --- exact enforcement (keyword enforce exact, fix_rve_exact.cpp) ---
  // The metric of the projections: masses in MD and in the damped-dynamics
  // minimisers (fire, quickmin), whose steps are v += dt f/m; unit weights in
  // the line-search minimisers, whose steps are sums of forces. The frame
  // centroid is held in MD only (pair forces have no net part, so a
  // minimiser does not move it).
  struct Metric {
    bool mass;        // weights m_q rather than 1
    bool centroid;    // hold the mass-weighted frame centroid at O + F (X_c - O)
  };
  int exact_flag = 0;
  std::vector<double> support;       // M x 3: reaction on the owned frame atoms since the last force evaluation
  std::vector<double> multiplier;    // nrve x 9: Lambda of S, summed like support (0 for D and P)
  std::vector<double> fbar_rate;     // dF/dt per RVE over the last step (F an equal-style variable)
  std::vector<double> fbar_last;     // F at the last position projection
  int reproject = 0;       // 1 after setup: fixes defined later may add forces in their own setup
  int later_forces = 0;    // 1 if fixes after this one add forces in post_force (projected again)
  int tally_reaction = 1;  // 1: the part a projection removes is the reaction (support, multiplier)
  Metric run_metric() const { return {true, centroid_flag == 1}; }
  Metric min_metric() const;
  double weight(int q, const Metric &m) const { return m.mass ? mframe[q] : 1.0; }
  // project the owned frame atoms' positions (and velocities, orientations and
  // angular velocities) onto the constraint at F, velocities at fbar_rate;
  // returns the largest displacement of an owned atom
  virtual double exact_positions(const Metric &m, bool velocities) = 0;
  // project the owned frame atoms' forces (and torques); add the removed part
  // to support (and multiplier)
  virtual void exact_forces(const Metric &m) = 0;
  // degrees of freedom the constraint removes from the atoms of group igroup (collective)
  virtual bigint exact_dof(int igroup) = 0;
  // store f_new as the force of frame atom q, f_new - f_old added to its support force
  // (unless the removed part is that of fixes after this one: tally_reaction 0)
  void replace_force(int q, double *f, const double *fnew)
  {
    double *s = &support[3 * q];
    if (tally_reaction)
      for (int c = 0; c < 3; c++) s[c] += fnew[c] - f[c];
    for (int c = 0; c < 3; c++) f[c] = fnew[c];
  }
  void project_later_forces();    // exact_forces() of what later fixes added, not tallied
  // the projections' per-group (P) or per-RVE (S) sums: each rank's share in exact_buf, summed over
  // ranks into exact_sum by sum_exact_buf(); exact_work for per-RVE results. Members, so the
  // per-step projections allocate nothing once sized.
  std::vector<double> exact_buf, exact_sum, exact_work;
  void sum_exact_buf();
  void tally_exact_support();    // support sums of the owned frame atoms
  void project_state(const Metric &m, bool velocities);    // exact_positions() and the ghosts' copies
  void begin_force_projection();    // a new force evaluation: supports start from zero
  void check_exact_order();         // integrators must come after this fix

  // helpers for apply_constraint() and tally_outputs()
  // post_force of a run step: the frame orientations have not yet been turned
  // by this step's omega; apply_constraint() turns each one (RVEMath::quat_advance
  // with omega, in 2D only its z component) in the same pass that reads it, so
  // the atom's data are loaded once (gather_current() for P, the force loop of D)
  // Done in post_force rather than post_integrate: omega is the same there (it
  // changes again only in final_integrate).
  int orientations_pending;
  double step_dt;    // the timestep of this post_force
  int own_orientation = 0;    // 1: the atoms carry their own quaternion (atom->quat)
  // bring the tracked orientation qi of local atom i to this step: the
  // particle's quaternion relative to its reference, or qi turned by omega
  // when a run step is pending (advance)
  void track_orientation(int i, double *qi, bool advance, bool planar, double dt) const
  {
    if (own_orientation) {
      RVEMath::quat_mul_conj(atom->quat[i], &state[i][RW], qi);
      return;
    }
    if (!advance) return;
    const double *om = atom->omega[i];
    const double w[3] = {planar ? 0.0 : om[0], planar ? 0.0 : om[1], om[2]};
    RVEMath::quat_advance(qi, w, dt);
  }
  // the image flags of an atom in the box itself (0 0 0)
  static constexpr imageint IMAGE0 =
      ((imageint) IMGMAX << IMG2BITS) | ((imageint) IMGMAX << IMGBITS) | IMGMAX;
  // unwrapped positions of local atoms, with the box read once per loop rather
  // than once per atom (the per-step loops over the frame atoms use it)
  struct Unwrapper {
    double *const *x;
    const imageint *image;
    Domain *domain;
    double prd[3];
    bool triclinic;
    void operator()(int i, double *xu) const
    {
      const double *xi = x[i];
      const imageint im = image[i];
      if (im == IMAGE0) {    // in the image of the box (always so in a shrink-wrapped box)
        xu[0] = xi[0];
        xu[1] = xi[1];
        xu[2] = xi[2];
        return;
      }
      if (triclinic) {
        domain->unmap(xi, im, xu);
        return;
      }
      xu[0] = xi[0] + prd[0] * (double) ((int) (im & IMGMASK) - IMGMAX);
      xu[1] = xi[1] + prd[1] * (double) ((int) (im >> IMGBITS & IMGMASK) - IMGMAX);
      xu[2] = xi[2] + prd[2] * (double) ((int) (im >> IMG2BITS) - IMGMAX);
    }
  };
  Unwrapper unwrapper() const
  {
    return {atom->x, atom->image, domain, {domain->xprd, domain->yprd, domain->zprd},
            domain->triclinic != 0};
  }
  // unwrapped position of local atom i
  void unwrapped(int i, double *xu) const { unwrapper()(i, xu); }
  // O + F (X - O) of local atom i
  void target_position(int i, double *xt) const
  {
    const int k = (int) state[i][RVE] - 1;
    const double *o = frame.rves[k].origin;
    const double d[3] = {state[i][SX] - o[0], state[i][SY] - o[1], state[i][SZ] - o[2]};
    RVEMath::matvec3(&fbar[9 * k], d, xt);
    for (int c = 0; c < 3; c++) xt[c] += o[c];
  }
  // counts the evaluations of F (and init()), so a derived class can keep
  // quantities that depend only on F and the reference and redo them only
  // when this changes
  long f_version;
  void tally_support(int k, const double *a, const double *xu);
  void tally_energy(int k, double e) { acc[NACC * k + AENERGY] += e; }
  void tally_max(int k, int which, double v);
  void gather_current(bool orientations);    // xframe (and qframe) from the owned frame atoms
  void centroid_offsets(std::vector<double> &d);    // x_c - O - F (X_c - O) per RVE
  void tally_centroid_energy();              // its energy
  // add aframe (tframe) and the centroid forces to the owned atoms; the
  // centroid spring holds each RVE's frame centroid at F X_c, its forces come
  // from centroid_d, which apply_constraint() sets first (centroid_offsets())
  void apply_frame_forces(bool torques);
  void tally_frame_support();                // sum (aframe + centroid forces) (x) (xframe - O)

 private:
  FSpec parse_F(int iarg, int narg, char **arg);
  void check_F(const double *f, int k);
  void evaluate_F();
  void gather_reference();
  void choose_penalties(const std::vector<Mode> &modes);
  void check_stability(const std::vector<Mode> &modes);
  void assign_atoms();
  void check_frame_atoms();
  void remap_atoms(const std::vector<double> &fold);
  bool take_new_F();
  void apply_F_between_runs();
  void compute_constraint();
  void reduce_outputs();
  void read_frame(const std::string &file);
  // the frame's facets, volumes and area vectors against the reference positions
  // (RVEFrame::Frame::check_geometry), once: at creation, or at the first init()
  // when a restart file may still replace the reference positions
  void check_frame_at_creation();
  void check_frame_needs();
  void check_frame_geometry(const std::vector<double> &X);
  double frame_tol = RVEFrame::DEFAULT_TOL;    // relative tolerance of the checks (keyword frame_tol)
  int links_translates = 1;    // links must be periodic translates (keyword links translates|any)
  int frame_checked = 0;                       // 1 once check_frame_geometry() has run
  std::vector<double> fprev;    // F the atoms currently follow (identity at creation), nrve x 9
  int f_variable;               // 1 if an entry of some RVE's F is a variable
  int f_stale;                  // 1 if fbar must be re-evaluated from constant entries
  int f_given;                  // 1 if the fix command gave F (it then wins over a restart)
  int callbacks_added;          // 1 once the per-atom callbacks are registered
  // the penalty modes of an earlier init(), reused while the gathered reference
  // (positions, masses, radii, moments: all they depend on) is unchanged
  std::vector<Mode> modes_cache;
  std::vector<double> modes_reference;
};

}    // namespace LAMMPS_NS

#endif
