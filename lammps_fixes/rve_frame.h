/* -*- c++ -*- ----------------------------------------------------------
   rvelab: the frame file (doc/frame_file.md) parsed into plain data.
   No LAMMPS state is touched here; errors are thrown as FrameError with
   the file name and line number, and the fix turns them into error->all().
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
  int line;
};

struct Frame {
  std::string file;
  int dimension = 3;
  std::vector<RVE> rves;
  std::vector<Atom> atoms;
  std::vector<Link> links;
  std::vector<Facet> facets;
  std::unordered_map<tagint, int> index;    // frame atom tag -> position in atoms

  // parse the text of a frame file; file is only used in messages
  static Frame parse(const std::string &text, const std::string &file);
  // index of the RVE owning an atom tag, or -1
  int rve_of_tag(tagint tag) const;
};

}    // namespace RVEFrame

#endif
