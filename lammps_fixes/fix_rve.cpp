/* ----------------------------------------------------------------------
   rvelab: shared machinery of the rve boundary-frame fixes
------------------------------------------------------------------------- */

#include "fix_rve.h"

#include "rve_inertia.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"
#include "variable.h"

#include "rve_math.h"
#include "rve_spectrum.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

using namespace LAMMPS_NS;
using namespace FixConst;
using namespace RVEMath;

static const char *const FNAME[9] = {"F11", "F12", "F13", "F21", "F22",
                                     "F23", "F31", "F32", "F33"};

// Domain::small, the margin a shrink-wrapped boundary keeps beyond the atoms, is
// SMALL times the box length when the box was made (read_data, or read_restart
// from the box of the file). A restarted instance would otherwise get it from
// the box at the restart, not from the one the run started with: its boxes, and
// with them the neighbour and sort bins, would then differ in the last bits, and
// so would the order of the pair force sums. It is protected; a derived class
// may name it, and the pointer to member reaches it.
namespace {
struct ShrinkMargin : public Domain {
  static double (Domain::*member())[3] { return &ShrinkMargin::small; }
};
}    // namespace

// the global restart list starts with this marker (older files start with nrve >= 1)
static constexpr double RESTART_FORMAT_2 = -2.0;

/* ---------------------------------------------------------------------- */

FixRVE::FixRVE(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), nrve(0), dim(domain->dimension), state(nullptr), eps_f(0.0),
    eps_c(0.0), min_det(DEFAULT_MIN_DET), eps_f_auto(1), eps_c_auto(1), remap_flag(1),
    inertia_flag(0), rotation_flag(0), centroid_flag(-1), guard_warn(0), reduced(0), computed(0),
    nframe(0), orientations_pending(0), step_dt(0.0), f_version(0), f_variable(0), f_stale(1),
    f_given(0), callbacks_added(0)
{
  // a new F applied between runs moves the atoms: apply_F_between_runs() asks for new lists
  force_reneighbor = 1;
  next_reneighbor = -1;
}

bool FixRVE::FSpec::constant() const
{
  for (const auto &v : var)
    if (!v.empty()) return false;
  return true;
}

/* ----------------------------------------------------------------------
   parse all arguments, read the frame file and initialise per-atom state
------------------------------------------------------------------------- */

void FixRVE::construct(int narg, char **arg)
{
  if (narg < 5) utils::missing_cmd_args(FLERR, std::string("fix ") + style, error);

  std::string file;
  FSpec fall;
  identity3(fall.value);
  for (int j = 0; j < 9; j++) fall.index[j] = -1;
  int iarg = 3;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (key == "frame") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " frame", error);
      file = arg[iarg + 1];
      iarg += 2;
    } else if (key == "F") {
      if (iarg + 10 > narg)
        error->all(FLERR, "Fix {} ({}): keyword F needs 9 values f11 f12 f13 f21 f22 f23 f31 f32 "
                   "f33, got {}", id, style, narg - iarg - 1);
      fall = parse_F(iarg + 1, narg, arg);
      f_given = 1;
      iarg += 10;
    } else if (key == "penalty") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " penalty", error);
      eps_f = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(eps_f > 0.0))
        error->all(FLERR, "Fix {} ({}): penalty eps_f must be > 0, got {}", id, style, arg[iarg + 1]);
      eps_f_auto = 0;
      iarg += 2;
      if (iarg < narg && utils::is_double(arg[iarg])) {
        eps_c = utils::numeric(FLERR, arg[iarg], false, lmp);
        if (!(eps_c >= 0.0))
          error->all(FLERR, "Fix {} ({}): penalty eps_c must be >= 0, got {}", id, style, arg[iarg]);
        eps_c_auto = 0;
        iarg++;
      }
    } else if (key == "min_det") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " min_det", error);
      min_det = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(min_det >= 0.0))
        error->all(FLERR, "Fix {} ({}): min_det must be >= 0, got {}", id, style, arg[iarg + 1]);
      iarg += 2;
    } else if (key == "remap") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " remap", error);
      remap_flag = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (key == "inertia") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " inertia", error);
      inertia_flag = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (key == "stability") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " stability", error);
      const std::string v = arg[iarg + 1];
      if (v != "error" && v != "warn")
        error->all(FLERR, "Fix {} ({}): stability must be error or warn, got '{}'", id, style, v);
      guard_warn = (v == "warn");
      iarg += 2;
    } else if (key == "frame_tol") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " frame_tol", error);
      frame_tol = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(frame_tol > 0.0))
        error->all(FLERR, "Fix {} ({}): frame_tol must be > 0, got {}", id, style, arg[iarg + 1]);
      iarg += 2;
    } else if (key == "links") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " links", error);
      const std::string v = arg[iarg + 1];
      if (v != "translates" && v != "any")
        error->all(FLERR, "Fix {} ({}): links must be translates or any, got '{}'", id, style, v);
      links_translates = (v == "translates");
      iarg += 2;
    } else if (key == "enforce") {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " enforce", error);
      const std::string v = arg[iarg + 1];
      if (v != "penalty" && v != "exact")
        error->all(FLERR, "Fix {} ({}): enforce must be penalty or exact, got '{}'", id, style, v);
      exact_flag = (v == "exact");
      iarg += 2;
    } else if (key == "centroid" && centroid_flag >= 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, std::string("fix ") + style + " centroid", error);
      centroid_flag = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else {
      const int used = parse_keyword(iarg, narg, arg);
      if (used == 0)
        error->all(FLERR, "Fix {} ({}): unknown keyword '{}'; allowed: frame, F, penalty, min_det, "
                   "remap, inertia, stability, frame_tol, links, enforce{}{}", id, style, key,
                   centroid_flag >= 0 ? ", centroid" : "", extra_keywords());
      iarg += used;
    }
  }
  if (file.empty()) error->all(FLERR, "Fix {} ({}): the keyword 'frame FILE' is required", id, style);
  if (exact_flag && !(eps_f_auto && eps_c_auto))
    error->all(FLERR, "Fix {} ({}): 'enforce exact' imposes the constraint without a penalty; drop "
               "the keyword penalty (or use 'enforce penalty')", id, style);

  read_frame(file);
  nrve = (int) frame.rves.size();
  nframe = (int) frame.atoms.size();
  frame_rve.resize(nframe);
  for (int q = 0; q < nframe; q++) frame_rve[q] = frame.atoms[q].rve;
  fspec.assign(nrve, fall);
  f_variable = !fall.constant();
  if (!f_variable) check_F(fall.value, -1);

  fbar.assign(9 * nrve, 0.0);
  fbar_inv.assign(9 * nrve, 0.0);
  fbar_qrot.assign(4 * nrve, 0.0);
  fprev.assign(9 * nrve, 0.0);
  for (int k = 0; k < nrve; k++) identity3(&fprev[9 * k]);
  acc.assign(NACC * nrve, 0.0);
  acc_all.assign(NACC * nrve, 0.0);
  mx.assign(NMAX * nrve, 0.0);
  mx_all.assign(NMAX * nrve, 0.0);
  out.assign(NOUT * nrve, 0.0);
  xframe.assign(3 * nframe, 0.0);
  qframe.assign(4 * nframe, 0.0);
  aframe.assign(3 * nframe, 0.0);
  tframe.assign(3 * nframe, 0.0);
  centroid_k.assign(nrve, 0.0);
  centroid_mass.assign(nrve, 0.0);
  centroid_ref.assign(3 * nrve, 0.0);
  centroid_xc.assign(3 * nrve, 0.0);
  centroid_d.assign(3 * nrve, 0.0);
  centroid_scale.assign(nframe, 0.0);
  support.assign(3 * nframe, 0.0);
  multiplier.assign(9 * nrve, 0.0);
  fbar_rate.assign(9 * nrve, 0.0);
  fbar_last.assign(9 * nrve, 0.0);
  dof_flag = exact_flag;

  // outputs: scalar = penalty energy, vector = outputs of RVE 1, array = one row per RVE
  scalar_flag = 1;
  extscalar = 1;
  vector_flag = 1;
  size_vector = NOUT;
  extvector = -1;
  extlist = new int[NOUT];
  for (int j = 0; j < NOUT; j++) extlist[j] = 0;
  extlist[OENERGY] = 1;
  array_flag = 1;
  size_array_rows = nrve;
  size_array_cols = NOUT;
  extarray = 0;
  global_freq = 1;
  energy_global_flag = 1;
  peratom_flag = 1;
  size_peratom_cols = NSTATE;
  peratom_freq = 1;
  restart_global = 1;
  restart_peratom = 1;

  FixRVE::grow_arrays(atom->nmax);
  own_orientation = atom->quat_flag;
  assign_atoms();
  check_frame_atoms();
  check_frame_at_creation();
  // last: once registered, a callback must not outlive a constructor that throws
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  callbacks_added = 1;
}

/* ---------------------------------------------------------------------- */

FixRVE::~FixRVE()
{
  if (callbacks_added) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(state);
}

/* ---------------------------------------------------------------------- */

int FixRVE::setmask()
{
  int mask = POST_FORCE | MIN_POST_FORCE | PRE_EXCHANGE | MIN_PRE_EXCHANGE | PRE_NEIGHBOR |
      MIN_PRE_NEIGHBOR | POST_INTEGRATE;
  if (exact_flag) mask |= INITIAL_INTEGRATE | FINAL_INTEGRATE | MIN_PRE_FORCE;
  return mask;
}

/* ----------------------------------------------------------------------
   default: no style-specific keywords
------------------------------------------------------------------------- */

int FixRVE::parse_keyword(int, int, char **)
{
  return 0;
}

/* ----------------------------------------------------------------------
   the 9 entries of F: numbers or v_name equal-style variables
------------------------------------------------------------------------- */

FixRVE::FSpec FixRVE::parse_F(int iarg, int narg, char **arg)
{
  if (iarg + 9 > narg)
    error->all(FLERR, "Fix {} ({}): F needs 9 values f11 f12 f13 f21 f22 f23 f31 f32 f33, got {}",
               id, style, narg - iarg);
  FSpec spec;
  for (int j = 0; j < 9; j++) {
    const std::string word = arg[iarg + j];
    if (!utils::strmatch(word, "^v_") && !utils::is_double(word))
      error->all(FLERR, "Fix {} ({}): F needs 9 values f11 f12 f13 f21 f22 f23 f31 f32 f33 "
                 "(numbers or v_name), but {} is '{}'", id, style, FNAME[j], word);
    if (utils::strmatch(word, "^v_")) {
      spec.var[j] = word.substr(2);
      spec.value[j] = 0.0;
    } else {
      spec.value[j] = utils::numeric(FLERR, word, false, lmp);
    }
    spec.index[j] = -1;
  }
  if (dim == 2) {
    const int planar[5] = {2, 5, 6, 7, 8};
    for (int j : planar) {
      const double want = (j == 8) ? 1.0 : 0.0;
      if (!spec.var[j].empty() || spec.value[j] != want)
        error->all(FLERR, "Fix {} ({}): in 2D {} must be {} , got {}", id, style, FNAME[j], want,
                   arg[iarg + j]);
    }
  }
  return spec;
}

/* ----------------------------------------------------------------------
   a deformation gradient must have det F > 0, must not be near-singular
   (det F >= min_det), and must be planar in 2D; k is the 0-based RVE, -1 if
   the same F goes to all
------------------------------------------------------------------------- */

void FixRVE::check_F(const double *f, int k)
{
  const std::string which = (k < 0 || nrve == 1) ? std::string() : fmt::format(" of RVE {}", k + 1);
  const std::string fstr = fmt::format("F = [{} {} {}; {} {} {}; {} {} {}]", f[0], f[1], f[2], f[3],
                                       f[4], f[5], f[6], f[7], f[8]);
  const double d = det3(f);
  if (!(d > 0.0))
    error->all(FLERR, "Fix {} ({}): det F{} must be > 0, got {} ({})", id, style, which, d, fstr);
  if (d < min_det) {
    const std::string rves = k >= 0 ? fmt::format("RVE {}", k + 1)
        : nrve == 1                 ? std::string("RVE 1")
                                    : fmt::format("RVEs 1..{} (the same F for all)", nrve);
    error->all(FLERR, "Fix {} ({}): {}: det F = {:.6g} is below min_det = {:g} ({}); an F this "
               "close to singular collapses the RVE to {:.3g} of its volume. Allowed: det F >= "
               "min_det (keyword min_det, default {:g}; min_det 0 accepts every det F > 0)", id,
               style, rves, d, min_det, fstr, d, DEFAULT_MIN_DET);
  }
  if (dim == 2 && (f[2] != 0.0 || f[5] != 0.0 || f[6] != 0.0 || f[7] != 0.0 || f[8] != 1.0))
    error->all(FLERR, "Fix {} ({}): in 2D F13, F23, F31, F32 of F{} must be 0 and F33 = 1, got "
               "{} {} {} {} {}", id, style, which, f[2], f[5], f[6], f[7], f[8]);
}

/* ----------------------------------------------------------------------
   rank 0 reads the file, every rank parses the same text
------------------------------------------------------------------------- */

void FixRVE::read_frame(const std::string &file)
{
  std::string text;
  int ok = 1;
  std::string why;
  if (comm->me == 0) {
    std::ifstream in(file);
    if (!in) {
      ok = 0;
      why = utils::getsyserror();
    } else {
      std::stringstream ss;
      ss << in.rdbuf();
      text = ss.str();
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
  if (!ok) error->one(FLERR, "Fix {} ({}): cannot open frame file '{}': {}", id, style, file, why);
  long long n = (long long) text.size();
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, world);
  text.resize(n);
  MPI_Bcast(&text[0], (int) n, MPI_CHAR, 0, world);

  try {
    frame = RVEFrame::Frame::parse(text, file);
  } catch (RVEFrame::FrameError &e) {
    error->all(FLERR, "Fix {} ({}): {}", id, style, e.what());
  }
  if (frame.dimension != dim)
    error->all(FLERR, "Fix {} ({}): frame file {} is for dimension {}, the simulation has {}", id,
               style, file, frame.dimension, dim);
}

/* ----------------------------------------------------------------------
   reference positions, frame and RVE index of every owned atom
------------------------------------------------------------------------- */

void FixRVE::assign_atoms()
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  tagint orphan = 0;
  for (int i = 0; i < nlocal; i++) {
    set_arrays(i);
    if (!(mask[i] & groupbit)) continue;
    unwrapped(i, state[i]);
    if (own_orientation)
      for (int c = 0; c < 4; c++) state[i][RW + c] = atom->quat[i][c];
    const int k = frame.rve_of_tag(tag[i]);
    if (k < 0) {
      if (!orphan) orphan = tag[i];
      continue;
    }
    state[i][RVE] = k + 1;
    auto it = frame.index.find(tag[i]);
    if (it != frame.index.end()) state[i][FRAME] = it->second + 1;
  }
  tagint orphan_all = 0;
  MPI_Allreduce(&orphan, &orphan_all, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  if (orphan_all)
    error->all(FLERR, "Fix {} ({}): atom {} of group {} is in no RVE's tag range of frame file {}; "
               "the group must hold only RVE atoms", id, style, orphan_all, group->names[igroup],
               frame.file);
}

/* ----------------------------------------------------------------------
   every frame atom must exist and belong to the fix group
------------------------------------------------------------------------- */

void FixRVE::check_frame_atoms()
{
  const int m = (int) frame.atoms.size();
  std::vector<int> found(m, 0), ingroup(m, 0), found_all(m), ingroup_all(m);
  for (int i = 0; i < atom->nlocal; i++) {
    auto it = frame.index.find(atom->tag[i]);
    if (it == frame.index.end()) continue;
    found[it->second] = 1;
    if (atom->mask[i] & groupbit) ingroup[it->second] = 1;
  }
  MPI_Allreduce(found.data(), found_all.data(), m, MPI_INT, MPI_SUM, world);
  MPI_Allreduce(ingroup.data(), ingroup_all.data(), m, MPI_INT, MPI_SUM, world);
  for (int q = 0; q < m; q++) {
    const auto &a = frame.atoms[q];
    if (!found_all[q])
      error->all(FLERR, "Fix {} ({}): frame file {} line {}: atom tag {} does not exist", id, style,
                 frame.file, a.line, a.tag);
    if (!ingroup_all[q])
      error->all(FLERR, "Fix {} ({}): frame file {} line {}: atom tag {} is not in fix group {}", id,
                 style, frame.file, a.line, a.tag, group->names[igroup]);
  }
}

/* ----------------------------------------------------------------------
   the reference positions are the current ones unless a restart file read
   before this fix still holds per-atom fix data (maybe this fix's, restored
   once the constructor returns): then the check waits for the first init()
------------------------------------------------------------------------- */

void FixRVE::check_frame_at_creation()
{
  check_frame_needs();
  if ((frame.facets.empty() && frame.links.empty()) || modify->nfix_restart_peratom > 0) return;
  std::vector<double> buf(3 * nframe, 0.0), X(3 * nframe);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || state[i][FRAME] <= 0.0) continue;
    double *b = &buf[3 * ((int) state[i][FRAME] - 1)];
    for (int c = 0; c < 3; c++) b[c] = state[i][SX + c];
  }
  MPI_Allreduce(buf.data(), X.data(), 3 * nframe, MPI_DOUBLE, MPI_SUM, world);
  check_frame_geometry(X);
}

// the links (P) or the closed surface and its area vectors (S) of every RVE
void FixRVE::check_frame_needs()
{
  std::vector<int> nlinks(nrve, 0), nfacets(nrve, 0);
  for (const auto &l : frame.links) nlinks[frame.atoms[frame.index.at(l.minus)].rve]++;
  for (const auto &f : frame.facets) nfacets[f.rve]++;
  for (int k = 0; k < nrve; k++) {
    const int line = frame.rves[k].line;
    if ((frame_needs & NEED_LINKS) && !nlinks[k])
      error->all(FLERR, "Fix {} ({}): frame file {} line {}: RVE {} has no links; the periodic "
                 "constraint needs 'tag_minus tag_plus' pairs in a Links section", id, style,
                 frame.file, line, k + 1);
    if ((frame_needs & NEED_SURFACE) && !nfacets[k])
      error->all(FLERR, "Fix {} ({}): frame file {} line {}: RVE {} has no facets; the traction "
                 "constraint needs a closed frame surface for every RVE: a Facets section of {} "
                 "through its frame atoms, counter-clockwise seen from outside, enclosing its |V| "
                 "(the current volume is the one the surface encloses), and the area vectors of "
                 "those facets ('tag rve Ax Ay Az' frame atom lines); rvelab.builders.surface "
                 "computes both", id, style, frame.file, line, k + 1,
                 dim == 3 ? "triangles 'rve tag tag tag'" : "segments 'rve tag tag'");
  }
  if ((frame_needs & NEED_SURFACE) && !frame.has_area)
    error->all(FLERR, "Fix {} ({}): frame file {} line {}: the frame atoms have no area vectors; "
               "the traction constraint needs 'tag rve Ax Ay Az' frame atom lines (the area vectors "
               "of its facets, rvelab.builders.surface.area_vectors)", id, style, frame.file,
               frame.atoms.front().line);
}

// X: reference positions of the frame atoms, M x 3, the same on every rank
void FixRVE::check_frame_geometry(const std::vector<double> &X)
{
  try {
    frame.check_geometry(X, frame_tol);
    frame.check_links(X, frame_tol, links_translates);
  } catch (RVEFrame::FrameError &e) {
    error->all(FLERR, "Fix {} ({}): {}", id, style, e.what());
  }
  frame_checked = 1;
}

/* ---------------------------------------------------------------------- */

void FixRVE::init()
{
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix {} ({}) does not support run_style respa", id, style);

  for (int k = 0; k < nrve; k++)
    for (int j = 0; j < 9; j++) {
      FSpec &sp = fspec[k];
      if (sp.var[j].empty()) continue;
      sp.index[j] = input->variable->find(sp.var[j].c_str());
      if (sp.index[j] < 0)
        error->all(FLERR, "Fix {} ({}): variable {} for {} does not exist", id, style, sp.var[j],
                   FNAME[j]);
      if (!input->variable->equalstyle(sp.index[j]))
        error->all(FLERR, "Fix {} ({}): variable {} for {} must be equal-style", id, style,
                   sp.var[j], FNAME[j]);
    }

  if (rotation_flag && !(atom->omega_flag && atom->torque_flag))
    error->all(FLERR, "Fix {} ({}): rotation constraint needs an atom style with omega and torque "
               "(atom_style sphere); use 'rotate free' otherwise", id, style);

  gather_reference();
  if (!frame_checked) check_frame_geometry(Xframe);
  if (exact_flag) {
    // no penalty, so no penalty mode to choose or to guard
    check_exact_order();
    f_version++;
    return;
  }
  // the spectrum is solved again only if what it depends on changed
  std::vector<double> reference = Xframe;
  for (const auto *v : {&mframe, &rframe, &iframe}) reference.insert(reference.end(), v->begin(), v->end());
  if (modes_reference.empty() || reference != modes_reference) {
    modes_cache.clear();
    penalty_modes(modes_cache);
    modes_reference = reference;
  }
  choose_penalties(modes_cache);
  f_version++;    // the reference was gathered anew
  // the minimizer takes no time steps: only runs are guarded
  if (update->whichflag == 1) check_stability(modes_cache);
}

/* ----------------------------------------------------------------------
   default penalties put the stiffest mode at omega dt = 0.5. They are chosen
   once, then kept (and written to restart files) so a changed timestep does
   not silently change the constraint. The centroid spring gets the
   frequency of the stiffest translational mode, so it adds no new limit.
   Frequencies carry the unit style's force-to-acceleration factor ftm2v
   (1 in lj units, 1/1.0364e-4 in metal units).
------------------------------------------------------------------------- */

void FixRVE::choose_penalties(const std::vector<Mode> &modes)
{
  double lam_f = 0.0, lam_c = 0.0;
  std::string name_f, name_c;
  for (const Mode &m : modes) {
    if (m.rotational && m.lambda > lam_c) lam_c = m.lambda, name_c = m.name;
    if (!m.rotational && m.lambda > lam_f) lam_f = m.lambda, name_f = m.name;
  }
  const double w2 = (0.5 / update->dt) * (0.5 / update->dt) / force->ftm2v;
  if (eps_f_auto && lam_f > 0.0) {
    eps_f = w2 / lam_f;
    eps_f_auto = 0;
    if (comm->me == 0)
      utils::logmesg(lmp, "Fix {} ({}): penalty eps_f = {:.8g} (omega dt = 0.5 for the {} mode, "
                     "dt {:.6g})\n", id, style, eps_f, name_f, update->dt);
  }
  if (rotation_flag && eps_c_auto && lam_c > 0.0) {
    eps_c = w2 / lam_c;
    eps_c_auto = 0;
    if (comm->me == 0)
      utils::logmesg(lmp, "Fix {} ({}): rotational penalty eps_c = {:.8g} (omega dt = 0.5 for the "
                     "{} mode)\n", id, style, eps_c, name_c);
  }
  for (int k = 0; k < nrve; k++) centroid_k[k] = centroid_mass[k] * eps_f * lam_f;
  for (int q = 0; q < nframe; q++) {
    const int k = frame.atoms[q].rve;
    centroid_scale[q] = centroid_k[k] * mframe[q] / centroid_mass[k];
  }
}

/* ----------------------------------------------------------------------
   explicit integration of a penalty mode is stable only if omega dt < 2
------------------------------------------------------------------------- */

void FixRVE::check_stability(const std::vector<Mode> &modes)
{
  const double dt = update->dt;
  std::string unstable;
  for (Mode m : modes) {
    m.lambda *= force->ftm2v;    // omega^2 = eps lambda ftm2v
    const double eps = m.rotational ? eps_c : eps_f;
    const double wdt = std::sqrt(eps * m.lambda) * dt;
    if (!(wdt >= 2.0)) continue;
    const char *name = m.rotational ? "eps_c" : "eps_f";
    unstable += fmt::format("; {} mode omega*dt = {:.6g} >= 2 ({} = {:.8g}): the largest stable {} "
                            "is {:.8g} for this dt, the largest stable dt {:.8g} for this {}",
                            m.name, wdt, name, eps, name, 4.0 / (m.lambda * dt * dt),
                            2.0 / std::sqrt(eps * m.lambda), name);
  }
  if (unstable.empty()) return;
  const std::string msg = fmt::format("Fix {} ({}): penalty unstable for timestep {:.8g}{}", id,
                                      style, dt, unstable);
  if (!guard_warn) error->all(FLERR, msg + " (keyword 'stability warn' only warns)");
  if (comm->me == 0) error->warning(FLERR, msg);
}

/* ----------------------------------------------------------------------
   reference positions, masses and radii of all frame atoms on every rank;
   frame mass and mass-weighted reference centroid of each RVE
------------------------------------------------------------------------- */

void FixRVE::gather_reference()
{
  const int w = 6;
  std::vector<double> buf(w * nframe, 0.0), all(w * nframe);
  double *const *ab = RVEInertia::semi_axes(atom);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || state[i][FRAME] <= 0.0) continue;
    double *b = &buf[w * ((int) state[i][FRAME] - 1)];
    for (int c = 0; c < 3; c++) b[c] = state[i][SX + c];
    b[3] = atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
    b[4] = atom->radius ? atom->radius[i] : 0.0;
    b[5] = b[4] > 0.0 ? RVEInertia::moment(b[3], b[4], ab, i) : 0.0;
  }
  MPI_Allreduce(buf.data(), all.data(), w * nframe, MPI_DOUBLE, MPI_SUM, world);
  Xframe.assign(3 * nframe, 0.0);
  mframe.assign(nframe, 0.0);
  rframe.assign(nframe, 0.0);
  iframe.assign(nframe, 0.0);
  std::fill(centroid_mass.begin(), centroid_mass.end(), 0.0);
  std::fill(centroid_ref.begin(), centroid_ref.end(), 0.0);
  for (int q = 0; q < nframe; q++) {
    for (int c = 0; c < 3; c++) Xframe[3 * q + c] = all[w * q + c];
    mframe[q] = all[w * q + 3];
    rframe[q] = all[w * q + 4];
    iframe[q] = all[w * q + 5];
    const int k = frame.atoms[q].rve;
    centroid_mass[k] += mframe[q];
    for (int c = 0; c < 3; c++) centroid_ref[3 * k + c] += mframe[q] * Xframe[3 * q + c];
  }
  for (int k = 0; k < nrve; k++)
    for (int c = 0; c < 3; c++) centroid_ref[3 * k + c] /= centroid_mass[k];
}

/* ----------------------------------------------------------------------
   current unwrapped positions (and orientations) of all frame atoms
------------------------------------------------------------------------- */

void FixRVE::gather_current(bool orientations)
{
  // one rank owns every frame atom: fill the copies directly
  const bool serial = comm->nprocs == 1;
  double *x = xframe.data(), *q = qframe.data();
  if (!serial) {
    gather_buf.assign((orientations ? 7 : 3) * nframe, 0.0);
    x = gather_buf.data();
    q = x + 3 * nframe;
  }
  const Unwrapper unwrap = unwrapper();
  const int n = (int) frame_local.size();
  const int *local = frame_local.data(), *index = frame_local_q.data();
  double *const *st = state;
  double *const *omega = atom->omega;
  double *const *quat = atom->quat;
  const bool advance = orientations_pending, planar = (dim == 2), own = own_orientation;
  const double dt = step_dt;
  for (int j = 0; j < n; j++) {
    const int i = local[j], m = index[j];
    unwrap(i, &x[3 * m]);
    if (!orientations && !advance && !own) continue;
    double *qi = st[i] + QW, qn[4];
    if (own) {
      quat_mul_conj(quat[i], st[i] + RW, qn);
    } else if (advance) {
      const double *om = omega[i];
      const double w[3] = {planar ? 0.0 : om[0], planar ? 0.0 : om[1], om[2]};
      quat_advance(qi, w, dt, qn);
    } else {
      qn[0] = qi[0], qn[1] = qi[1], qn[2] = qi[2], qn[3] = qi[3];
    }
    // both copies stored from registers
    qi[0] = qn[0], qi[1] = qn[1], qi[2] = qn[2], qi[3] = qn[3];
    if (orientations) {
      double *qm = &q[4 * m];
      qm[0] = qn[0], qm[1] = qn[1], qm[2] = qn[2], qm[3] = qn[3];
    }
  }
  if (serial) return;
  MPI_Allreduce(x, xframe.data(), 3 * nframe, MPI_DOUBLE, MPI_SUM, world);
  if (orientations) MPI_Allreduce(q, qframe.data(), 4 * nframe, MPI_DOUBLE, MPI_SUM, world);
}

/* ----------------------------------------------------------------------
   spring c = kappa/2 |xc - O - F (Xc - O)|^2 on the mass-weighted frame
   centroid xc of each RVE. P and S leave rigid translation free; this holds
   it without touching the other modes: in mass-weighted coordinates the
   uniform translation is a null vector of the link and traction operators.
------------------------------------------------------------------------- */

void FixRVE::centroid_offsets(std::vector<double> &d)
{
  std::vector<double> &xc = centroid_xc;
  std::fill(xc.begin(), xc.end(), 0.0);
  const double *xf = xframe.data(), *mf = mframe.data();
  if (nrve == 1) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int q = 0; q < nframe; q++) {
      s0 += mf[q] * xf[3 * q];
      s1 += mf[q] * xf[3 * q + 1];
      s2 += mf[q] * xf[3 * q + 2];
    }
    xc[0] = s0, xc[1] = s1, xc[2] = s2;
  } else {
    for (int q = 0; q < nframe; q++) {
      const int k = frame_rve[q];
      for (int c = 0; c < 3; c++) xc[3 * k + c] += mf[q] * xf[3 * q + c];
    }
  }
  d.assign(3 * nrve, 0.0);
  for (int k = 0; k < nrve; k++) {
    const double *o = frame.rves[k].origin;
    double rel[3], t[3];
    for (int c = 0; c < 3; c++) rel[c] = centroid_ref[3 * k + c] - o[c];
    matvec3(&fbar[9 * k], rel, t);
    for (int c = 0; c < dim; c++) d[3 * k + c] = xc[3 * k + c] / centroid_mass[k] - o[c] - t[c];
  }
}

void FixRVE::tally_centroid_energy()
{
  if (centroid_flag != 1) return;
  centroid_offsets(centroid_d);
  for (int k = 0; k < nrve; k++) {
    const double *dk = &centroid_d[3 * k];
    tally_energy(k, 0.5 * centroid_k[k] * (dk[0] * dk[0] + dk[1] * dk[1] + dk[2] * dk[2]));
  }
}

/* ----------------------------------------------------------------------
   add the gathered constraint forces aframe (and torques tframe) and the
   centroid spring's forces (from centroid_d, which apply_constraint() set by
   centroid_offsets()) to the owned frame atoms, in one pass
------------------------------------------------------------------------- */

void FixRVE::apply_frame_forces(bool torques)
{
  double *const *f = atom->f;
  double *const *torque = atom->torque;
  const int n = (int) frame_local.size();
  const int *local = frame_local.data(), *index = frame_local_q.data(), *rve = frame_rve.data();
  const double *af = aframe.data(), *tf = tframe.data();
  const double *cd = centroid_d.data(), *scale = centroid_scale.data();
  const bool planar = (dim == 2), centroid = (centroid_flag == 1);
  for (int j = 0; j < n; j++) {
    const int i = local[j], q = index[j];
    const double *a = &af[3 * q];
    double *fi = f[i];
    if (centroid) {
      const double s = scale[q], *d = &cd[3 * rve[q]];
      fi[0] += a[0] - s * d[0];
      fi[1] += a[1] - s * d[1];
      fi[2] += a[2] - s * d[2];
    } else {
      fi[0] += a[0];
      fi[1] += a[1];
      fi[2] += a[2];
    }
    if (torques) {
      const double *t = &tf[3 * q];
      double *ti = torque[i];
      if (!planar) {
        ti[0] += t[0];
        ti[1] += t[1];
      }
      ti[2] += t[2];
    }
  }
}

// support sums of aframe plus the centroid forces over all frame atoms
void FixRVE::tally_frame_support()
{
  const bool centroid = (centroid_flag == 1);
  for (int q = 0; q < nframe; q++) {
    const int k = frame_rve[q];
    double a[3] = {aframe[3 * q], aframe[3 * q + 1], aframe[3 * q + 2]};
    if (centroid)
      for (int c = 0; c < 3; c++) a[c] -= centroid_scale[q] * centroid_d[3 * k + c];
    tally_support(k, a, &xframe[3 * q]);
  }
}

/* ----------------------------------------------------------------------
   F from its constants and variables; the atoms mapped from the F they
   followed (remap yes). Returns true if they were moved
------------------------------------------------------------------------- */

bool FixRVE::take_new_F()
{
  evaluate_F();
  bool changed = false;
  for (int j = 0; j < 9 * nrve; j++)
    if (fbar[j] != fprev[j]) changed = true;
  if (remap_flag && changed) remap_atoms(fprev);
  fprev = fbar;
  return remap_flag && changed;
}

/* ----------------------------------------------------------------------
   a run that continues the last one (run N pre no) has no setup and so no
   setup_pre_exchange(): a constant F set since the last step (library
   set_F, fix_modify F) is applied after the first position update instead
   (the step itself used the forces at the old positions, as Verlet must),
   mapping the atoms the same way; the neighbor lists are then rebuilt
   before this step's forces if the atoms moved too far for them
------------------------------------------------------------------------- */

void FixRVE::apply_F_between_runs()
{
  // Neighbor's distance check sees the moved atoms if it runs at this step; else ask for lists
  if (take_new_F() && !(neighbor->dist_check && neighbor->delay == 0 && neighbor->every == 1))
    next_reneighbor = update->ntimestep;
  if (!exact_flag) return;
  // the new F is a jump, not a rate: the velocities get none of it
  fbar_last = fbar;
  std::fill(fbar_rate.begin(), fbar_rate.end(), 0.0);
}

/* ----------------------------------------------------------------------
   before the first neighbor build of a run: remap atoms if F changed
------------------------------------------------------------------------- */

void FixRVE::setup_pre_exchange()
{
  take_new_F();
  if (!exact_flag) return;
  // onto the constraint before the first forces (frame_local is rebuilt once
  // more after the exchange)
  fbar_last = fbar;
  std::fill(fbar_rate.begin(), fbar_rate.end(), 0.0);
  pre_neighbor();
  const bool run = update->whichflag == 1;
  const Metric m = run ? run_metric() : min_metric();
  exact_positions(m, run || m.mass);
}

/* ----------------------------------------------------------------------
   after exchange and sort: which local atoms are frame atoms
------------------------------------------------------------------------- */

void FixRVE::setup_pre_neighbor()
{
  pre_neighbor();
}

void FixRVE::min_pre_neighbor()
{
  pre_neighbor();
}

void FixRVE::pre_neighbor()
{
  frame_local.clear();
  frame_local_q.clear();
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && state[i][FRAME] > 0.0) {
      frame_local.push_back(i);
      frame_local_q.push_back((int) state[i][FRAME] - 1);
    }
}

/* ---------------------------------------------------------------------- */

void FixRVE::setup(int)
{
  compute_constraint();
  if (!exact_flag) return;
  exact_forces(run_metric());
  reproject = later_forces;
}

void FixRVE::min_setup(int)
{
  compute_constraint();
  if (exact_flag) exact_forces(min_metric());
}

// exact: the forces are projected here (their reaction is the support force) and again in
// final_integrate(), once fixes after this one have added theirs
void FixRVE::post_force(int)
{
  orientations_pending = rotation_flag && !exact_flag;
  step_dt = update->dt;
  compute_constraint();
  orientations_pending = 0;
  if (exact_flag) exact_forces(run_metric());
}

void FixRVE::min_post_force(int)
{
  compute_constraint();
  if (exact_flag) exact_forces(min_metric());
}



/* ----------------------------------------------------------------------
   F of every RVE from constants and equal-style variables
------------------------------------------------------------------------- */

void FixRVE::evaluate_F()
{
  if (f_variable) modify->clearstep_compute();
  for (int k = 0; k < nrve; k++) {
    const FSpec &sp = fspec[k];
    double *fk = &fbar[9 * k];
    for (int j = 0; j < 9; j++)
      fk[j] = sp.var[j].empty() ? sp.value[j] : input->variable->compute_equal(sp.index[j]);
    check_F(fk, k);
    invert3(fk, &fbar_inv[9 * k]);
    polar_quaternion(fk, dim, &fbar_qrot[4 * k]);
  }
  if (f_variable) modify->addstep_compute(update->ntimestep + 1);
  f_stale = 0;
  f_version++;
}

/* ----------------------------------------------------------------------
   affine map x <- O + F fold^-1 (x - O) of all RVE atoms; tracked frame
   orientations turn with the rotation of that map
------------------------------------------------------------------------- */

void FixRVE::remap_atoms(const std::vector<double> &fold)
{
  std::vector<double> map(9 * nrve), qmap(4 * nrve);
  for (int k = 0; k < nrve; k++) {
    double inv[9];
    invert3(&fold[9 * k], inv);
    matmul3(&fbar[9 * k], inv, &map[9 * k]);
    polar_quaternion(&map[9 * k], dim, &qmap[4 * k]);
  }

  double **x = atom->x;
  imageint *image = atom->image;
  const int *mask = atom->mask;
  const imageint image0 = IMAGE0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit) || state[i][RVE] <= 0.0) continue;
    const int k = (int) state[i][RVE] - 1;
    const double *o = frame.rves[k].origin;
    double xu[3], d[3], y[3];
    unwrapped(i, xu);
    for (int c = 0; c < 3; c++) d[c] = xu[c] - o[c];
    matvec3(&map[9 * k], d, y);
    for (int c = 0; c < 3; c++) x[i][c] = o[c] + y[c];
    if (dim == 2) x[i][2] = xu[2];
    image[i] = image0;
    domain->remap(x[i], image[i]);
    if (own_orientation) {
      // every particle turns with the map; the tracked rotation follows
      double qn[4];
      quat_mul(&qmap[4 * k], atom->quat[i], qn);
      const double norm = 1.0 / std::sqrt(qn[0] * qn[0] + qn[1] * qn[1] + qn[2] * qn[2] + qn[3] * qn[3]);
      for (int c = 0; c < 4; c++) atom->quat[i][c] = qn[c] * norm;
      quat_mul_conj(atom->quat[i], &state[i][RW], &state[i][QW]);
    } else if (rotation_flag && state[i][FRAME] > 0.0) {
      double qn[4];
      quat_mul(&qmap[4 * k], &state[i][QW], qn);
      for (int c = 0; c < 4; c++) state[i][QW + c] = qn[c];
    }
  }
}

/* ----------------------------------------------------------------------
   one evaluation of the constraint: F, forces, per-RVE local sums
------------------------------------------------------------------------- */

void FixRVE::compute_constraint()
{
  if (f_variable || f_stale) evaluate_F();
  fprev = fbar;
  if (exact_flag)
    begin_force_projection();
  else
    apply_constraint();
  computed = 1;
  reduced = 0;
}

/* ----------------------------------------------------------------------
   sum the per-RVE outputs over ranks, once per step and only on request
------------------------------------------------------------------------- */

void FixRVE::reduce_outputs()
{
  if (reduced) return;

  // before the first run nothing has been evaluated yet (no reference data, no
  // F): report zeros with the reference volume rather than read unset arrays
  if (!computed) {
    std::fill(out.begin(), out.end(), 0.0);
    for (int k = 0; k < nrve; k++) out[NOUT * k + OVOL] = frame.rves[k].volume;
    return;
  }
  std::fill(acc.begin(), acc.end(), 0.0);
  std::fill(mx.begin(), mx.end(), 0.0);
  tally_outputs();
  if (inertia_flag) {
    double **f = atom->f;
    const int *mask = atom->mask;
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(mask[i] & groupbit) || state[i][RVE] <= 0.0) continue;
      const int k = (int) state[i][RVE] - 1;
      const double *o = frame.rves[k].origin;
      double xu[3];
      unwrapped(i, xu);
      double *s = &acc[NACC * k + AINERTIA];
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) s[3 * a + b] += f[i][a] * (xu[b] - o[b]);
    }
  }
  if (comm->me == 0)
    for (int k = 0; k < nrve; k++)
      for (int j = 0; j < 9; j++) acc[NACC * k + ALAMBDA + j] = multiplier[9 * k + j];
  MPI_Allreduce(acc.data(), acc_all.data(), NACC * nrve, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(mx.data(), mx_all.data(), NMAX * nrve, MPI_DOUBLE, MPI_MAX, world);

  for (int k = 0; k < nrve; k++) {
    const double *s = &acc_all[NACC * k];
    double *o = &out[NOUT * k];
    const double vol = current_volume(k);
    for (int c = 0; c < 9; c++) {
      double w = s[ASUP + c];
      if (inertia_flag) w -= s[AINERTIA + c];
      o[OSIGMA + c] = w / vol;
    }
    // first Piola-Kirchhoff P = J sigma F^-T with J = |v| / |V|, the volume ratio sigma
    // is divided by: det F for D and P; for S the frame's enclosed volume, so that
    // P = sum a_q (x) F^-1 (x_q - O) / |V| equals S's multiplier Lambda (a_q = Lambda A_q)
    const double *finv = &fbar_inv[9 * k];
    const double jac = vol / frame.rves[k].volume;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        double p = 0.0;
        for (int c = 0; c < 3; c++) p += o[OSIGMA + 3 * a + c] * finv[3 * b + c];
        o[OPK1 + 3 * a + b] = jac * p;
      }
    o[OVOL] = vol;
    o[ORESID] = std::sqrt(mx_all[NMAX * k + MRESID2]);
    o[OROT] = rotation_angle(mx_all[NMAX * k + MROT2]);
    o[OENERGY] = s[AENERGY];
    for (int j = 0; j < 9; j++) o[OLAMBDA + j] = s[ALAMBDA + j];
  }
  reduced = 1;
}

/* ---------------------------------------------------------------------- */

double FixRVE::current_volume(int k)
{
  return det3(&fbar[9 * k]) * frame.rves[k].volume;
}

double FixRVE::compute_scalar()
{
  reduce_outputs();
  double e = 0.0;
  for (int k = 0; k < nrve; k++) e += out[NOUT * k + OENERGY];
  return e;
}

double FixRVE::compute_vector(int n)
{
  reduce_outputs();
  return out[n];
}

double FixRVE::compute_array(int i, int j)
{
  reduce_outputs();
  return out[NOUT * i + j];
}

/* ----------------------------------------------------------------------
   fix_modify ID F [k] f11 ... f33: F of all RVEs or of RVE k (1-based)
------------------------------------------------------------------------- */

int FixRVE::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "F") != 0) return 0;
  int first = 0, last = nrve - 1, iarg = 1;
  if (narg == 11) {
    const int k = utils::inumeric(FLERR, arg[1], false, lmp);
    if (k < 1 || k > nrve)
      error->all(FLERR, "Fix {} ({}): fix_modify F: RVE index must be in 1..{}, got {}", id, style,
                 nrve, arg[1]);
    first = last = k - 1;
    iarg = 2;
  } else if (narg != 10) {
    error->all(FLERR, "Fix {} ({}): fix_modify F needs [k] f11 f12 f13 f21 f22 f23 f31 f32 f33 "
               "(9 values, optionally after an RVE index 1..{}), got {} values", id, style, nrve,
               narg - 1);
  }
  const FSpec spec = parse_F(iarg, narg, arg);
  if (spec.constant()) check_F(spec.value, first == last ? first : -1);
  for (int k = first; k <= last; k++) fspec[k] = spec;
  f_variable = 0;
  for (const FSpec &sp : fspec)
    if (!sp.constant()) f_variable = 1;
  f_stale = 1;
  return iarg + 9;
}

/* ----------------------------------------------------------------------
   library access: constant F for n RVEs from first (0-based), n x 9
------------------------------------------------------------------------- */

void FixRVE::set_F_constant(int first, int n, const double *f)
{
  if (first < 0 || n < 0 || first + n > nrve)
    error->all(FLERR, "Fix {} ({}): F for RVEs {}..{} requested, the fix has RVEs 1..{}", id, style,
               first + 1, first + n, nrve);
  for (int k = 0; k < n; k++) check_F(&f[9 * k], first + k);
  for (int k = 0; k < n; k++) {
    FSpec &sp = fspec[first + k];
    for (int j = 0; j < 9; j++) {
      sp.value[j] = f[9 * k + j];
      sp.var[j].clear();
      sp.index[j] = -1;
    }
  }
  f_variable = 0;
  for (const FSpec &sp : fspec)
    if (!sp.constant()) f_variable = 1;
  f_stale = 1;
}

/* ----------------------------------------------------------------------
   library access: the guard's penalty modes (omega^2 = eps lambda, lambda
   with ftm2v) and the current penalties, 0 while still to be chosen
------------------------------------------------------------------------- */

std::vector<FixRVE::ModeInfo> FixRVE::stability_modes(double &eps_f_now, double &eps_c_now)
{
  eps_f_now = eps_c_now = 0.0;
  if (exact_flag) return {};    // no penalty, no penalty mode
  gather_reference();
  std::vector<Mode> modes;
  penalty_modes(modes);
  std::vector<ModeInfo> out;
  for (const Mode &m : modes) out.push_back({m.name, m.lambda * force->ftm2v, m.rotational});
  eps_f_now = eps_f_auto ? 0.0 : eps_f;
  eps_c_now = (rotation_flag && !eps_c_auto) ? eps_c : 0.0;
  return out;
}

/* ----------------------------------------------------------------------
   library access: outputs of all RVEs, nrve x NOUT (collective)
------------------------------------------------------------------------- */

void FixRVE::copy_outputs(double *dst)
{
  reduce_outputs();
  std::memcpy(dst, out.data(), sizeof(double) * out.size());
}

/* ----------------------------------------------------------------------
   helpers for the derived constraints
------------------------------------------------------------------------- */

void FixRVE::tally_support(int k, const double *a, const double *xu)
{
  const double *o = frame.rves[k].origin;
  double *s = &acc[NACC * k + ASUP];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) s[3 * r + c] += a[r] * (xu[c] - o[c]);
}

void FixRVE::tally_max(int k, int which, double v)
{
  double &m = mx[NMAX * k + which];
  if (v > m) m = v;
}

/* ----------------------------------------------------------------------
   global restart state: penalties, the F the atoms follow, and the constant
   F of each RVE (set by fix_modify or the library; variables are not stored)
------------------------------------------------------------------------- */

void FixRVE::write_restart(FILE *fp)
{
  const double *small = domain->*ShrinkMargin::member();
  std::vector<double> list = {RESTART_FORMAT_2, small[0], small[1], small[2],
                              (double) nrve, eps_f, eps_c, (double) eps_f_auto, (double) eps_c_auto};
  list.insert(list.end(), fprev.begin(), fprev.end());
  for (int k = 0; k < nrve; k++) {
    list.push_back(fspec[k].constant() ? 1.0 : 0.0);
    list.insert(list.end(), fspec[k].value, fspec[k].value + 9);
  }
  if (comm->me == 0) {
    const int size = (int) (list.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list.data(), sizeof(double), list.size(), fp);
  }
}

void FixRVE::restart(char *buf)
{
  const auto *list = (const double *) buf;
  if (list[0] == RESTART_FORMAT_2) {
    // the shrink-wrap margin of the run that wrote the file (see ShrinkMargin)
    double *small = domain->*ShrinkMargin::member();
    for (int c = 0; c < 3; c++) small[c] = list[1 + c];
    list += 4;
  }
  const int n = (int) list[0];
  if (n != nrve)
    error->all(FLERR, "Fix {} ({}): restart file holds {} RVEs, frame file {} has {}", id, style, n,
               nrve, frame.file);
  // penalties given in the new fix command win over those stored
  if (eps_f_auto && list[3] == 0.0) {
    eps_f = list[1];
    eps_f_auto = 0;
  }
  if (eps_c_auto && list[4] == 0.0) {
    eps_c = list[2];
    eps_c_auto = 0;
  }
  fprev.assign(list + 5, list + 5 + 9 * nrve);
  // an F given in the new fix command wins over the stored one
  if (f_given) return;
  const double *stored = list + 5 + 9 * nrve;
  for (int k = 0; k < nrve; k++, stored += 10) {
    if (stored[0] == 0.0) continue;
    for (int j = 0; j < 9; j++) {
      fspec[k].value[j] = stored[1 + j];
      fspec[k].var[j].clear();
    }
  }
  f_variable = 0;
  for (const FSpec &sp : fspec)
    if (!sp.constant()) f_variable = 1;
  f_stale = 1;
}

/* ----------------------------------------------------------------------
   per-atom state: allocation, copies, migration and restart
------------------------------------------------------------------------- */

void FixRVE::grow_arrays(int nmax)
{
  memory->grow(state, nmax, NSTATE, "fix_rve:state");
  array_atom = state;
}

void FixRVE::copy_arrays(int i, int j, int)
{
  for (int c = 0; c < NSTATE; c++) state[j][c] = state[i][c];
}

void FixRVE::set_arrays(int i)
{
  for (int c = 0; c < NSTATE; c++) state[i][c] = 0.0;
  state[i][QW] = state[i][RW] = 1.0;
}

int FixRVE::pack_exchange(int i, double *buf)
{
  for (int c = 0; c < NSTATE; c++) buf[c] = state[i][c];
  return NSTATE;
}

int FixRVE::unpack_exchange(int nlocal, double *buf)
{
  for (int c = 0; c < NSTATE; c++) state[nlocal][c] = buf[c];
  return NSTATE;
}

int FixRVE::pack_restart(int i, double *buf)
{
  buf[0] = NRESTART + 5;
  for (int c = 0; c < NRESTART; c++) buf[c + 1] = state[i][c];
  for (int c = 0; c < 4; c++) buf[NRESTART + 1 + c] = state[i][RW + c];
  return NRESTART + 5;
}

// frame and RVE index come from the frame file of the new fix command; the
// reference position and orientation come from the restart file
void FixRVE::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  const int n = static_cast<int>(extra[nlocal][m++]);
  for (int c = 0; c < NRESTART; c++) state[nlocal][c] = extra[nlocal][m++];
  // files written before the reference quaternion was stored have none: identity
  for (int c = 0; c < 4; c++) state[nlocal][RW + c] = (n == NRESTART + 5) ? extra[nlocal][m++] : (c == 0);
}

int FixRVE::size_restart(int)
{
  return NRESTART + 5;
}

int FixRVE::maxsize_restart()
{
  return NRESTART + 5;
}

double FixRVE::memory_usage()
{
  return (double) atom->nmax * NSTATE * sizeof(double) +
      (double) (acc.size() * 2 + out.size() + fbar.size() * 3) * sizeof(double);
}
