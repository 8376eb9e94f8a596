/* -*- c++ -*- ----------------------------------------------------------
   rvelab: the frame file (doc/frame_file.md) parsed into plain data.
   No LAMMPS state is touched here; errors are thrown as FrameError with
   the file name and line number, and the fix turns them into error->all().
   Besides the layout, the frame is checked for what it claims: finite
   numbers, tags that fit this build's tagint, a closed and consistently
   oriented surface (parse), and, against the reference positions, facets
   of nonzero size enclosing the RVE's |V| and area vectors equal to the
   facets' (check_geometry).
------------------------------------------------------------------------- */

#ifndef RVELAB_RVE_FRAME_H
#define RVELAB_RVE_FRAME_H

#include "lmptype.h"

#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace RVEFrame {

using LAMMPS_NS::tagint;

class FrameError : public std::runtime_error {
 public:
  explicit FrameError(const std::string &msg) : std::runtime_error(msg) {}
};

struct RVE {
  double volume;       // reference volume |V| (area in 2D)
  double origin[3];    // point O about which F maps: x = O + F (X - O)
  tagint tag_lo;       // atoms with tag_lo <= tag <= tag_hi belong to this RVE
  tagint tag_hi;
  int line;            // line in the frame file, for error messages
};

struct Atom {
  tagint tag;
  int rve;            // 0-based RVE index
  double area[3];     // area vector A_q (zero when the file gives none)
  int line;           // line in the frame file, for error messages
};

struct Link {
  tagint minus, plus;    // x_plus - x_minus = F (X_plus - X_minus)
  int line;
};

struct Facet {
  int rve;           // 0-based RVE index
  int nvert;         // 3 (triangle, 3D) or 2 (segment, 2D)
  tagint vert[3];    // frame atom tags, counter-clockwise seen from outside
  int index[3];      // their positions in Frame::atoms
  int line;
};

// default relative tolerance of check_geometry() (fix keyword frame_tol);
// doc/rve_fix_common.rst, "Frame checks", says how it was chosen
constexpr double DEFAULT_TOL = 1.0e-6;
// a facet whose area (3D, relative to its longest edge squared) or length (2D,
// relative to its RVE's perimeter) is below this is degenerate
constexpr double DEGENERATE = 1.0e-12;

struct Frame {
  std::string file;
  int dimension = 3;
  bool has_area = false;    // the Frame Atoms lines give area vectors
  std::vector<RVE> rves;
  std::vector<Atom> atoms;
  std::vector<Link> links;
  std::vector<Facet> facets;
  std::unordered_map<tagint, int> index;    // frame atom tag -> position in atoms

  // parse the text of a frame file; file is only used in messages
  static Frame parse(const std::string &text, const std::string &file);
  // index of the RVE owning an atom tag, or -1
  int rve_of_tag(tagint tag) const;
  // the claims of the facets at the reference positions X (M x 3, indexed like
  // atoms): no degenerate facet, enclosed volume > 0 and equal to |V| within
  // the relative tolerance tol, area vectors (if given) equal to the facets'
  // within tol of the RVE's largest |A_q|. O(M + facets); throws FrameError
  void check_geometry(const std::vector<double> &X, double tol) const;
  // the claims of the links at X: no link twice (in either order), and every
  // link's X+ - X- one of its RVE's periodic translations, sum_i n_i t_i with
  // n_i in {-1, 0, 1}, within tol of the RVE's size |V|^(1/dim) or a quarter of
  // its closest frame atoms' distance; the t_i are the most frequent independent
  // link vectors of two links or more, spanning at least half of |V| when there
  // are dim of them.
  // O(M^2 + links x distinct vectors); throws FrameError
  // (translates false: only the first claim, for links that are not translates
  // by design, as after a free relaxation of a cluster's reference)
  void check_links(const std::vector<double> &X, double tol, bool translates = true) const;

 private:
  // every facet edge shared by exactly two facets in opposite directions (3D),
  // every vertex once start and once end of a segment (2D); called by parse
  void check_surface() const;
  [[noreturn]] void fail(int line, const std::string &msg) const;
};

}    // namespace RVEFrame

#endif
