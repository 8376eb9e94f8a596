/* ----------------------------------------------------------------------
   rvelab: frame file parser (format in doc/frame_file.md)
------------------------------------------------------------------------- */

#include "rve_frame.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

using namespace RVEFrame;

namespace {

struct Line {
  int number;                        // 1-based line number in the file
  std::vector<std::string> words;    // whitespace-separated, comment stripped
};

const char *const SECTIONS[] = {"RVEs", "Frame Atoms", "Links", "Facets"};

std::string joined(const Line &l)
{
  std::string s;
  for (const auto &w : l.words) s += (s.empty() ? "" : " ") + w;
  return s;
}

bool is_section(const Line &l)
{
  const std::string s = joined(l);
  for (const char *name : SECTIONS)
    if (s == name) return true;
  return false;
}

class Parser {
 public:
  Parser(const std::string &file) : file(file) {}

  [[noreturn]] void fail(int line, const std::string &msg) const
  {
    throw FrameError("frame file " + file + " line " + std::to_string(line) + ": " + msg);
  }

  double number(const Line &l, size_t i, const char *what) const
  {
    const std::string &w = l.words[i];
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE)
      fail(l.number, std::string("expected a number for ") + what + ", got '" + w + "'");
    // strtod reads nan and inf: a frame quantity must be finite
    if (!std::isfinite(v))
      fail(l.number, std::string("expected a finite number for ") + what + ", got '" + w + "'");
    return v;
  }

  // an atom tag: an integer in 1..MAXTAGINT, never wrapped into this build's tagint
  tagint tag(const Line &l, size_t i, const char *what) const
  {
    const std::string &w = l.words[i];
    char *end = nullptr;
    errno = 0;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0')
      fail(l.number, std::string("expected an integer for ") + what + ", got '" + w + "'");
    if ((errno == ERANGE && v > 0) || v > (long long) MAXTAGINT)
      fail(l.number, std::string(what) + " " + w + " is beyond the largest atom tag of this LAMMPS "
                         "build, " + std::to_string((long long) MAXTAGINT) + " (" +
                         std::to_string(8 * sizeof(tagint)) + "-bit tagint)");
    if (v < 1) fail(l.number, std::string(what) + " must be >= 1, got " + w);
    return (tagint) v;
  }

  long long integer(const Line &l, size_t i, const char *what) const
  {
    const std::string &w = l.words[i];
    char *end = nullptr;
    errno = 0;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE)
      fail(l.number, std::string("expected an integer for ") + what + ", got '" + w + "'");
    return v;
  }

  std::string file;
};

}    // namespace

int Frame::rve_of_tag(tagint tag) const
{
  for (size_t k = 0; k < rves.size(); k++)
    if (tag >= rves[k].tag_lo && tag <= rves[k].tag_hi) return (int) k;
  return -1;
}

void Frame::fail(int line, const std::string &msg) const
{
  throw FrameError("frame file " + file + " line " + std::to_string(line) + ": " + msg);
}

Frame Frame::parse(const std::string &text, const std::string &file)
{
  Parser p(file);
  Frame fr;
  fr.file = file;

  // split into non-blank lines with comments removed
  std::vector<Line> lines;
  std::istringstream in(text);
  std::string raw;
  int number = 0;
  bool title_ok = false;
  while (std::getline(in, raw)) {
    number++;
    if (number == 1) {
      title_ok = raw.rfind("rvelab frame", 0) == 0;
      continue;
    }
    const auto hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    Line l{number, {}};
    std::istringstream ws(raw);
    std::string w;
    while (ws >> w) l.words.push_back(w);
    if (!l.words.empty()) lines.push_back(l);
  }
  if (!title_ok)
    p.fail(1, "first line must start with 'rvelab frame' (is this a frame file written by "
              "rvelab.frame?)");

  // header: "N keyword" lines up to the first section
  std::map<std::string, long long> count;
  size_t pos = 0;
  for (; pos < lines.size() && !is_section(lines[pos]); pos++) {
    const Line &l = lines[pos];
    if (l.words.size() < 2) p.fail(l.number, "expected a header line 'N keyword', got '" + joined(l) + "'");
    std::string key = l.words[1];
    for (size_t i = 2; i < l.words.size(); i++) key += " " + l.words[i];
    if (key != "dimension" && key != "rves" && key != "frame atoms" && key != "links" &&
        key != "facets")
      p.fail(l.number,
             "unknown header keyword '" + key +
                 "'; allowed: dimension, rves, frame atoms, links, facets");
    if (count.count(key)) p.fail(l.number, "header keyword '" + key + "' given twice");
    const long long n = p.integer(l, 0, key.c_str());
    if (n < 0) p.fail(l.number, "count for '" + key + "' must be >= 0, got " + l.words[0]);
    if (n > INT_MAX)
      p.fail(l.number, "count for '" + key + "' must be <= " + std::to_string(INT_MAX) + ", got " +
                           l.words[0]);
    count[key] = n;
  }
  const int hdr_end = pos < lines.size() ? lines[pos].number : number;
  fr.dimension = count.count("dimension") ? (int) count["dimension"] : 3;
  if (fr.dimension != 2 && fr.dimension != 3)
    p.fail(hdr_end, "dimension must be 2 or 3, got " + std::to_string(fr.dimension));
  if (!count.count("rves") || count["rves"] < 1)
    p.fail(hdr_end, "header must give 'N rves' with N >= 1");
  if (!count.count("frame atoms") || count["frame atoms"] < 1)
    p.fail(hdr_end, "header must give 'N frame atoms' with N >= 1");

  const std::map<std::string, std::string> key_of = {
      {"RVEs", "rves"}, {"Frame Atoms", "frame atoms"}, {"Links", "links"}, {"Facets", "facets"}};
  std::map<std::string, int> seen;
  std::map<std::string, std::vector<Line>> body;
  while (pos < lines.size()) {
    const Line &head = lines[pos];
    if (!is_section(head))
      p.fail(head.number, "'" + joined(head) + "' is neither a section name (RVEs, Frame Atoms, "
                          "Links, Facets) nor an entry: the section before has more entries "
                          "than its header count");
    const std::string name = joined(head);
    if (seen.count(name)) p.fail(head.number, "section '" + name + "' given twice");
    seen[name] = head.number;
    const std::string key = key_of.at(name);
    if (!count.count(key))
      p.fail(head.number, "section '" + name + "' present but the header gives no '" + key + "' count");
    const long long n = count[key];
    pos++;
    for (long long i = 0; i < n; i++, pos++) {
      if (pos >= lines.size() || is_section(lines[pos]))
        p.fail(pos < lines.size() ? lines[pos].number : number,
               "section '" + name + "' has " + std::to_string(i) + " entries, the header says " +
                   std::to_string(n));
      body[name].push_back(lines[pos]);
    }
  }
  for (const auto &kv : key_of)
    if (count.count(kv.second) && count[kv.second] > 0 && !seen.count(kv.first))
      p.fail(hdr_end, "header gives " + std::to_string(count[kv.second]) + " " + kv.second +
                          " but the section '" + kv.first + "' is missing");

  // RVEs: id volume ox oy oz tag_lo tag_hi
  const int nrve = (int) count["rves"];
  fr.rves.resize(nrve);
  std::vector<int> rve_line(nrve, 0);
  for (const Line &l : body["RVEs"]) {
    if (l.words.size() != 7)
      p.fail(l.number, "RVE entry needs 7 values 'id volume ox oy oz tag_lo tag_hi', got " +
                           std::to_string(l.words.size()));
    const long long id = p.integer(l, 0, "RVE id");
    if (id < 1 || id > nrve)
      p.fail(l.number, "RVE id must be in 1.." + std::to_string(nrve) + ", got " + l.words[0]);
    if (rve_line[id - 1]) p.fail(l.number, "RVE id " + l.words[0] + " given twice");
    rve_line[id - 1] = l.number;
    RVE &r = fr.rves[id - 1];
    r.line = l.number;
    r.volume = p.number(l, 1, "volume");
    if (!(r.volume > 0.0)) p.fail(l.number, "RVE volume must be > 0, got " + l.words[1]);
    for (int d = 0; d < 3; d++) r.origin[d] = p.number(l, 2 + d, "origin");
    r.tag_lo = p.tag(l, 5, "tag_lo");
    r.tag_hi = p.tag(l, 6, "tag_hi");
    if (r.tag_lo < 1 || r.tag_hi < r.tag_lo)
      p.fail(l.number, "RVE tag range must satisfy 1 <= tag_lo <= tag_hi, got " + l.words[5] +
                           " " + l.words[6]);
    if (fr.dimension == 2 && r.origin[2] != 0.0)
      p.fail(l.number, "2D RVE origin must have z = 0, got " + l.words[4]);
  }
  for (int a = 0; a < nrve; a++)
    for (int b = a + 1; b < nrve; b++)
      if (fr.rves[a].tag_lo <= fr.rves[b].tag_hi && fr.rves[b].tag_lo <= fr.rves[a].tag_hi)
        p.fail(rve_line[b], "tag range of RVE " + std::to_string(b + 1) + " overlaps RVE " +
                                std::to_string(a + 1));

  // Frame Atoms: tag rve [Ax Ay Az], all with area vectors or none
  int area_line = 0;
  for (const Line &l : body["Frame Atoms"]) {
    if (l.words.size() != 2 && l.words.size() != 5)
      p.fail(l.number, "frame atom entry needs 'tag rve' or 'tag rve Ax Ay Az', got " +
                           std::to_string(l.words.size()) + " values");
    if (!area_line) {
      area_line = l.number;
      fr.has_area = l.words.size() == 5;
    } else if (fr.has_area != (l.words.size() == 5)) {
      p.fail(l.number, std::string("frame atom entry ") + (fr.has_area ? "gives no" : "gives an") +
                           " area vector, the one at line " + std::to_string(area_line) +
                           (fr.has_area ? " does" : " does not") +
                           ": all Frame Atoms lines give 'tag rve Ax Ay Az' or all 'tag rve'");
    }
    Atom a{};
    a.tag = p.tag(l, 0, "tag");
    const long long k = p.integer(l, 1, "RVE id");
    if (k < 1 || k > nrve)
      p.fail(l.number, "RVE id must be in 1.." + std::to_string(nrve) + ", got " + l.words[1]);
    a.rve = (int) k - 1;
    for (int d = 0; d < 3; d++) a.area[d] = l.words.size() == 5 ? p.number(l, 2 + d, "area") : 0.0;
    if (fr.dimension == 2 && a.area[2] != 0.0)
      p.fail(l.number, "2D area vector must have Az = 0, got " + l.words[4]);
    a.line = l.number;
    const RVE &r = fr.rves[a.rve];
    if (a.tag < r.tag_lo || a.tag > r.tag_hi)
      p.fail(l.number, "tag " + l.words[0] + " is outside the tag range " +
                           std::to_string(r.tag_lo) + ".." + std::to_string(r.tag_hi) +
                           " of RVE " + l.words[1]);
    auto found = fr.index.find(a.tag);
    if (found != fr.index.end())
      p.fail(l.number, "duplicate frame atom tag " + l.words[0] + " (first given at line " +
                           std::to_string(fr.atoms[found->second].line) + ")");
    fr.index[a.tag] = (int) fr.atoms.size();
    fr.atoms.push_back(a);
  }

  // the tags of links and facets must be frame atoms of one RVE
  auto frame_atom = [&](const Line &l, size_t i) -> const Atom & {
    const tagint t = p.tag(l, i, "tag");
    auto it = fr.index.find(t);
    if (it == fr.index.end())
      p.fail(l.number, "tag " + l.words[i] + " is not a frame atom (not listed in Frame Atoms)");
    return fr.atoms[it->second];
  };

  for (const Line &l : body["Links"]) {
    if (l.words.size() != 2)
      p.fail(l.number, "link entry needs 2 values 'tag_minus tag_plus', got " +
                           std::to_string(l.words.size()));
    const Atom &m = frame_atom(l, 0);
    const Atom &q = frame_atom(l, 1);
    if (m.tag == q.tag) p.fail(l.number, "link joins tag " + l.words[0] + " to itself");
    if (m.rve != q.rve)
      p.fail(l.number, "link joins atoms of different RVEs (" + std::to_string(m.rve + 1) +
                           " and " + std::to_string(q.rve + 1) + ")");
    fr.links.push_back({m.tag, q.tag, l.number});
  }

  for (const Line &l : body["Facets"]) {
    const size_t nv = (size_t) fr.dimension;
    if (l.words.size() != nv + 1)
      p.fail(l.number, "facet entry in " + std::to_string(fr.dimension) + "D needs " +
                           std::to_string(nv + 1) + " values 'rve tag ...', got " +
                           std::to_string(l.words.size()));
    Facet f{};
    const long long k = p.integer(l, 0, "RVE id");
    if (k < 1 || k > nrve)
      p.fail(l.number, "RVE id must be in 1.." + std::to_string(nrve) + ", got " + l.words[0]);
    f.rve = (int) k - 1;
    f.nvert = (int) nv;
    f.line = l.number;
    for (size_t i = 0; i < nv; i++) {
      const Atom &a = frame_atom(l, i + 1);
      if (a.rve != f.rve)
        p.fail(l.number, "facet vertex " + l.words[i + 1] + " belongs to RVE " +
                             std::to_string(a.rve + 1) + ", not " + l.words[0]);
      f.vert[i] = a.tag;
      f.index[i] = (int) (&a - fr.atoms.data());
      for (size_t j = 0; j < i; j++)
        if (f.vert[j] == a.tag)
          p.fail(l.number, "facet repeats vertex tag " + l.words[i + 1] +
                               ": a degenerate facet (a " +
                               (nv == 3 ? "triangle needs 3" : "segment needs 2") +
                               " different frame atoms)");
    }
    fr.facets.push_back(f);
  }
  fr.check_surface();
  return fr;
}

/* ----------------------------------------------------------------------
   the facets close: in 3D every directed edge a->b once and its reverse
   b->a once (so every edge is shared by exactly two triangles traversed in
   opposite directions, which orients them consistently); in 2D every vertex
   starts one segment and ends one. O(F log F), facets in file order so the
   first offending line is named
------------------------------------------------------------------------- */

namespace {
struct Edge {
  int a, b;     // directed edge a -> b between frame atoms (indices in Frame::atoms)
  int facet;    // index in Frame::facets
  bool operator<(const Edge &o) const { return a < o.a || (a == o.a && b < o.b); }
};
}    // namespace

void Frame::check_surface() const
{
  if (facets.empty()) return;
  const auto tags = [&](const Facet &f) {
    std::string s;
    for (int i = 0; i < f.nvert; i++) s += (i ? " " : "") + std::to_string(f.vert[i]);
    return s;
  };
  const std::string rule = dimension == 3
      ? "every edge must be shared by exactly two facets, traversed in opposite directions "
        "(triangles counter-clockwise seen from outside)"
      : "every frame atom of the polygon must start exactly one segment and end exactly one "
        "(segments counter-clockwise seen from outside)";

  if (dimension == 2) {
    const int m = (int) atoms.size();
    // counts and the lines of the first two segments starting and ending at each atom
    std::vector<int> nstart(m, 0), nend(m, 0), start_line(2 * m, 0), end_line(2 * m, 0);
    for (const Facet &f : facets) {
      const int a = f.index[0], b = f.index[1];
      if (nstart[a] < 2) start_line[2 * a + nstart[a]] = f.line;
      if (nend[b] < 2) end_line[2 * b + nend[b]] = f.line;
      nstart[a]++, nend[b]++;
    }
    const auto other = [](const std::vector<int> &lines, int q, int line) {
      return std::to_string(lines[2 * q] == line ? lines[2 * q + 1] : lines[2 * q]);
    };
    // a reversed segment b->a of a loop leaves b starting two and a ending two
    for (const Facet &f : facets) {
      const int a = f.index[0], b = f.index[1];
      if (nstart[a] > 1 && nend[b] > 1)
        fail(f.line, "segment " + tags(f) + " of RVE " + std::to_string(f.rve + 1) +
                         " runs the wrong way round: tag " + std::to_string(f.vert[0]) +
                         " also starts the segment at line " + other(start_line, a, f.line) +
                         " and tag " + std::to_string(f.vert[1]) + " also ends the one at line " +
                         other(end_line, b, f.line) + "; " + rule);
    }
    for (const Facet &f : facets) {
      const int a = f.index[0], b = f.index[1];
      const std::string k = std::to_string(f.rve + 1);
      if (nstart[a] > 1 || nend[b] > 1) {
        const bool s = nstart[a] > 1;
        fail(f.line, "tag " + std::to_string(f.vert[s ? 0 : 1]) + (s ? " starts " : " ends ") +
                         std::to_string(s ? nstart[a] : nend[b]) + " segments of RVE " + k +
                         " (also the one at line " +
                         (s ? other(start_line, a, f.line) : other(end_line, b, f.line)) +
                         "): the polygon branches or is not consistently oriented; " + rule);
      }
      if (!nend[a] || !nstart[b]) {
        const bool s = !nend[a];
        int open = 0;
        for (int q = 0; q < m; q++) open += (nstart[q] != nend[q]);
        fail(f.line, "the frame polygon of RVE " + k + " is not closed: no segment " +
                         (s ? "ends at tag " + std::to_string(f.vert[0])
                            : "starts at tag " + std::to_string(f.vert[1])) +
                         " of segment " + tags(f) + " (" + std::to_string(open) +
                         " open ends in all); " + rule);
      }
    }
    return;
  }

  // directed edges a -> b by start atom (CSR), each list sorted by end atom
  const int m = (int) atoms.size();
  std::vector<int> first(m + 1, 0);
  for (const Facet &f : facets)
    for (int i = 0; i < 3; i++) first[f.index[i] + 1]++;
  for (int q = 0; q < m; q++) first[q + 1] += first[q];
  std::vector<Edge> out(3 * facets.size());    // a, b as frame atom indices
  std::vector<int> fill(first.begin(), first.end() - 1);
  for (size_t j = 0; j < facets.size(); j++)
    for (int i = 0; i < 3; i++) {
      const int a = facets[j].index[i], b = facets[j].index[(i + 1) % 3];
      out[fill[a]++] = {a, b, (int) j};
    }
  for (int q = 0; q < m; q++) std::sort(out.begin() + first[q], out.begin() + first[q + 1]);
  // the facets (other than skip) with the directed edge a -> b
  const auto with_edge = [&](int a, int b, int skip, std::vector<int> &found) {
    found.clear();
    const auto r =
        std::equal_range(out.begin() + first[a], out.begin() + first[a + 1], Edge{a, b, 0});
    for (auto it = r.first; it != r.second; ++it)
      if (it->facet != skip) found.push_back(it->facet);
  };

  // directed edges used twice: a flipped facet has all three, its neighbours one each
  std::vector<int> ndup(facets.size(), 0);
  bool dup = false;
  for (int q = 0; q < m; q++)
    for (int e = first[q], g; e < first[q + 1]; e = g) {
      for (g = e + 1; g < first[q + 1] && out[g].b == out[e].b;) g++;
      if (g - e == 1) continue;
      dup = true;
      for (int h = e; h < g; h++) ndup[out[h].facet]++;
    }
  std::vector<int> found;
  if (dup) {
    // the facet with most doubled edges, the first in the file among them
    size_t worst = 0;
    for (size_t j = 0; j < facets.size(); j++)
      if (ndup[j] > ndup[worst]) worst = j;
    const Facet &f = facets[worst];
    std::string others;
    for (int i = 0; i < 3; i++) {
      with_edge(f.index[i], f.index[(i + 1) % 3], (int) worst, found);
      if (!found.empty())
        others += (others.empty() ? "" : ", ") + std::to_string(facets[found.front()].line);
    }
    if (ndup[worst] == 3)
      fail(f.line, "facet " + tags(f) + " of RVE " + std::to_string(f.rve + 1) +
                       " runs the wrong way round (or is given twice): each of its edges is "
                       "traversed in the same direction by another facet (lines " + others +
                       "); " + rule);
    fail(f.line, "an edge of facet " + tags(f) + " of RVE " + std::to_string(f.rve + 1) +
                     " is traversed in the same direction by the facet at line " + others +
                     ": the surface is not consistently oriented or not a surface; " + rule);
  }

  // every directed edge needs its reverse; the first facet in the file with an open edge is named
  int open = 0, first_open = -1, open_edge = 0;
  for (size_t j = 0; j < facets.size(); j++)
    for (int i = 0; i < 3; i++) {
      with_edge(facets[j].index[(i + 1) % 3], facets[j].index[i], -1, found);
      if (!found.empty()) continue;
      if (!open++) first_open = (int) j, open_edge = i;
    }
  if (open) {
    const Facet &f = facets[first_open];
    fail(f.line, "the frame surface of RVE " + std::to_string(f.rve + 1) + " is not closed: edge " +
                     std::to_string(f.vert[open_edge]) + "-" +
                     std::to_string(f.vert[(open_edge + 1) % 3]) + " of facet " + tags(f) +
                     " belongs to no other facet (" + std::to_string(open) +
                     " open edges in all, e.g. facets missing); " + rule);
  }
}

/* ----------------------------------------------------------------------
   the facets at the reference positions: nonzero size, positive enclosed
   volume equal to |V|, area vectors equal to the facets' (thesis 4.47-4.48,
   rvelab.builders.surface.area_vectors: 1/3 of a triangle's area normal at
   each vertex, 1/2 of a segment's outward normal at each end)
------------------------------------------------------------------------- */

namespace {
// coefficients n of v = sum_i n_i t_i in the least-squares sense (b <= 3 basis vectors t)
void coefficients(const std::vector<std::array<double, 3>> &t, const double *v, double *n)
{
  const size_t b = t.size();
  double G[3][3] = {}, r[3] = {};
  for (size_t i = 0; i < b; i++) {
    for (size_t j = 0; j < b; j++)
      for (int c = 0; c < 3; c++) G[i][j] += t[i][c] * t[j][c];
    for (int c = 0; c < 3; c++) r[i] += t[i][c] * v[c];
  }
  // Gaussian elimination with partial pivoting on the b x b normal equations
  for (size_t i = 0; i < b; i++) {
    size_t piv = i;
    for (size_t j = i + 1; j < b; j++)
      if (std::fabs(G[j][i]) > std::fabs(G[piv][i])) piv = j;
    std::swap(G[i], G[piv]);
    std::swap(r[i], r[piv]);
    for (size_t j = i + 1; j < b; j++) {
      const double f = G[j][i] / G[i][i];
      for (size_t k = i; k < b; k++) G[j][k] -= f * G[i][k];
      r[j] -= f * r[i];
    }
  }
  for (size_t i = b; i-- > 0;) {
    double s = r[i];
    for (size_t k = i + 1; k < b; k++) s -= G[i][k] * n[k];
    n[i] = s / G[i][i];
  }
}

// whether u is independent of the vectors t (not nearly in their span)
bool independent(const std::vector<std::array<double, 3>> &t, const double *u)
{
  const auto norm = [](const double *a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); };
  if (t.empty()) return norm(u) > 0.0;
  double n[3] = {};
  coefficients(t, u, n);
  double rest[3] = {u[0], u[1], u[2]};
  for (size_t i = 0; i < t.size(); i++)
    for (int c = 0; c < 3; c++) rest[c] -= n[i] * t[i][c];
  return norm(rest) > 1.0e-3 * norm(u);
}

// a number and a vector (2 or 3 components) as the frame messages write them
std::string num(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return std::string(buf);
}

std::string vector_text(const double *v, int dimension)
{
  return "(" + num(v[0]) + " " + num(v[1]) + (dimension == 3 ? " " + num(v[2]) : "") + ")";
}
}    // namespace

void Frame::check_links(const std::vector<double> &X, double tol, bool translates) const
{
  if (links.empty()) return;
  const auto vec = [&](const double *v) { return vector_text(v, dimension); };
  std::map<std::pair<tagint, tagint>, int> seen;
  for (const Link &l : links) {
    const auto key = std::minmax(l.minus, l.plus);
    const auto got = seen.emplace(std::make_pair(key.first, key.second), l.line);
    if (!got.second)
      fail(l.line, "link " + std::to_string(l.minus) + " " + std::to_string(l.plus) +
                       " is given twice (first at line " + std::to_string(got.first->second) +
                       "); every periodic pair is linked once");
  }
  if (!translates) return;
  for (int k = 0; k < (int) rves.size(); k++) {
    // within frame_tol of the RVE's size, or a quarter of its closest two frame atoms' distance:
    // a re-referenced frame (after a free relaxation) has links 0.7 % of its size off exact
    // translates, and a link to any other atom than the partner is off by at least that distance
    const double size = std::pow(rves[k].volume, 1.0 / dimension);
    double closest2 = INFINITY;
    for (size_t a = 0; a < atoms.size(); a++) {
      if (atoms[a].rve != k) continue;
      for (size_t b = a + 1; b < atoms.size(); b++) {
        if (atoms[b].rve != k) continue;
        double r2 = 0.0;
        for (int c = 0; c < 3; c++) r2 += (X[3 * b + c] - X[3 * a + c]) * (X[3 * b + c] - X[3 * a + c]);
        if (r2 > 0.0) closest2 = std::min(closest2, r2);
      }
    }
    const double near = std::max(tol * size, std::isfinite(closest2) ? 0.25 * std::sqrt(closest2) : 0.0);
    // the distinct link vectors X+ - X- of RVE k, with how many links have each
    struct Kind {
      std::array<double, 3> v;
      int count;
    };
    std::vector<Kind> kinds;
    std::vector<std::pair<const Link *, std::array<double, 3>>> mine;
    for (const Link &l : links) {
      const int m = index.at(l.minus), p = index.at(l.plus);
      if (atoms[m].rve != k) continue;
      std::array<double, 3> v{};
      for (int c = 0; c < 3; c++) v[c] = X[3 * p + c] - X[3 * m + c];
      mine.push_back({&l, v});
      auto same = std::find_if(kinds.begin(), kinds.end(), [&](const Kind &q) {
        return std::fabs(q.v[0] - v[0]) <= near && std::fabs(q.v[1] - v[1]) <= near &&
            std::fabs(q.v[2] - v[2]) <= near;
      });
      if (same == kinds.end()) kinds.push_back({v, 1});
      else same->count++;
    }
    if (mine.empty()) continue;
    // the periodic translations: the most frequent independent link vectors (of a tie, the shorter)
    // that two links or more have
    std::stable_sort(kinds.begin(), kinds.end(), [](const Kind &a, const Kind &b) {
      const double la = a.v[0] * a.v[0] + a.v[1] * a.v[1] + a.v[2] * a.v[2];
      const double lb = b.v[0] * b.v[0] + b.v[1] * b.v[1] + b.v[2] * b.v[2];
      return a.count != b.count ? a.count > b.count : la < lb;
    });
    // (a face's translation joins all its atoms to their images: a vector of one link alone is none)
    std::vector<std::array<double, 3>> t;
    for (const Kind &q : kinds)
      if ((int) t.size() < dimension && q.count >= 2 && independent(t, q.v.data())) t.push_back(q.v);
    std::string named = t.empty() ? "none: no link vector is shared by two links" : "";
    for (size_t i = 0; i < t.size(); i++) named += (i ? ", t" : "t") + std::to_string(i + 1) + " = " + vec(t[i].data());
    if ((int) t.size() == dimension) {
      const double det = dimension == 2
          ? t[0][0] * t[1][1] - t[0][1] * t[1][0]
          : t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1]) -
              t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0]) +
              t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]);
      // the periodic cell holds about the RVE (less where the frame encloses a void, a little more or
      // less after a free relaxation): half of it or less means the translations are not the cell's
      if (std::fabs(det) < 0.5 * rves[k].volume)
        fail(rves[k].line, "the periodic translations of RVE " + std::to_string(k + 1) +
                               "'s links (" + named + ", its most frequent link vectors X+ - X-) "
                               "span a cell of " + (dimension == 2 ? "area " : "volume ") +
                               num(std::fabs(det)) + ", less than half its |V| = " + num(rves[k].volume) +
                               ": links must join periodic images across the RVE");
    }
    for (const auto &lv : mine) {
      const Link &l = *lv.first;
      const double *v = lv.second.data();
      double n[3] = {}, fit[3] = {};
      coefficients(t, v, n);
      bool ok = true, zero = true;
      for (size_t i = 0; i < t.size(); i++) {
        const double r = std::round(n[i]);
        ok = ok && std::fabs(r) <= 1.0;
        zero = zero && r == 0.0;
        for (int c = 0; c < 3; c++) fit[c] += r * t[i][c];
      }
      for (int c = 0; c < 3; c++) ok = ok && std::fabs(v[c] - fit[c]) <= near;
      if (ok && !zero) continue;
      fail(l.line, "link " + std::to_string(l.minus) + " " + std::to_string(l.plus) + ": X+ - X- = " +
                       vec(v) + " is " + (ok ? "zero: the two atoms sit at one place" :
                       "no periodic translation of RVE " + std::to_string(k + 1) + " (" + named +
                       ", and their sums and differences, within " + num(near) + ")") +
                       "; a link joins a frame atom to its periodic image");
    }
  }
}

void Frame::check_geometry(const std::vector<double> &X, double tol) const
{
  if (facets.empty()) return;
  const int nrve = (int) rves.size(), m = (int) atoms.size();
  const auto vec = [&](const double *v) { return vector_text(v, dimension); };

  // facet sizes; in 2D relative to the RVE's perimeter
  std::vector<double> perimeter(nrve, 0.0), vol(nrve, 0.0), calc(3 * (size_t) m, 0.0);
  std::vector<int> nfacet(nrve, 0);
  for (size_t j = 0; j < facets.size(); j++) {
    const Facet &f = facets[j];
    const int *vidx = f.index;
    nfacet[f.rve]++;
    if (dimension == 2) {
      const double *a = &X[3 * vidx[0]], *b = &X[3 * vidx[1]];
      perimeter[f.rve] += std::hypot(b[0] - a[0], b[1] - a[1]);
    }
  }

  for (size_t j = 0; j < facets.size(); j++) {
    const Facet &f = facets[j];
    const int *vidx = f.index;
    const double *o = rves[f.rve].origin;
    double p[3][3];
    for (int i = 0; i < f.nvert; i++)
      for (int c = 0; c < 3; c++) p[i][c] = X[3 * vidx[i] + c] - o[c];
    if (dimension == 2) {
      const double d[2] = {p[1][0] - p[0][0], p[1][1] - p[0][1]};
      const double len = std::hypot(d[0], d[1]);
      if (!(len > DEGENERATE * perimeter[f.rve]))
        fail(f.line, "segment " + std::to_string(f.vert[0]) + " " + std::to_string(f.vert[1]) +
                         " of RVE " + std::to_string(f.rve + 1) + " has length " + num(len) +
                         " at the reference positions: a degenerate facet (its two frame atoms "
                         "sit at one place)");
      vol[f.rve] += 0.5 * (p[0][0] * p[1][1] - p[0][1] * p[1][0]);
      // outward normal (dy, -dx) of a counter-clockwise segment, half at each end
      for (int i = 0; i < 2; i++) {
        calc[3 * vidx[i]] += 0.5 * d[1];
        calc[3 * vidx[i] + 1] -= 0.5 * d[0];
      }
      continue;
    }
    double e1[3], e2[3], e3[3];
    for (int c = 0; c < 3; c++) {
      e1[c] = p[1][c] - p[0][c];
      e2[c] = p[2][c] - p[0][c];
      e3[c] = p[2][c] - p[1][c];
    }
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    const double n2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    const auto sq = [](const double *v) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; };
    const double lmax2 = std::max(sq(e1), std::max(sq(e2), sq(e3)));
    // |n| = 2 area <= lmax^2 sqrt(3)/2; degenerate when the triangle is flat to round-off
    if (!(n2 > DEGENERATE * DEGENERATE * lmax2 * lmax2))
      fail(f.line, "triangle " + std::to_string(f.vert[0]) + " " + std::to_string(f.vert[1]) + " " +
                       std::to_string(f.vert[2]) + " of RVE " + std::to_string(f.rve + 1) +
                       " has area " + num(0.5 * std::sqrt(n2)) + " (longest edge " +
                       num(std::sqrt(lmax2)) + ") at the reference positions: a degenerate "
                       "facet (its frame atoms are collinear or coincide)");
    vol[f.rve] += (p[0][0] * n[0] + p[0][1] * n[1] + p[0][2] * n[2]) / 6.0;
    for (int i = 0; i < 3; i++)
      for (int c = 0; c < 3; c++) calc[3 * vidx[i] + c] += n[c] / 6.0;
  }

  const std::string what = dimension == 3 ? "volume" : "area";
  for (int k = 0; k < nrve; k++) {
    if (!nfacet[k]) continue;
    const RVE &r = rves[k];
    if (!(vol[k] > 0.0))
      fail(r.line, "the facets of RVE " + std::to_string(k + 1) + " enclose " + what + " " +
                       num(vol[k]) + " <= 0 at the reference positions: they are oriented "
                       "inward; facets must run counter-clockwise seen from outside "
                       "(outward normals)");
    const double rel = std::fabs(r.volume - vol[k]) / vol[k];
    if (!(rel <= tol))
      fail(r.line, "RVE " + std::to_string(k + 1) + " gives |V| = " + num(r.volume) +
                       " but its facets enclose " + what + " " + num(vol[k]) +
                       " at the reference positions (relative difference " + num(rel) +
                       ", allowed frame_tol = " + num(tol) + "). |V| must be the " + what +
                       " the facets enclose where the fix is defined (for other reference "
                       "positions rvelab.builders.surface.rereferenced recomputes it); keyword "
                       "frame_tol loosens the check");
  }

  if (!has_area) return;
  std::vector<double> amax(nrve, 0.0);
  for (int q = 0; q < m; q++) {
    const double *c = &calc[3 * q];
    amax[atoms[q].rve] =
        std::max(amax[atoms[q].rve], std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]));
  }
  for (int q = 0; q < m; q++) {
    const Atom &a = atoms[q];
    if (!nfacet[a.rve]) continue;
    const double *c = &calc[3 * q];
    const double d[3] = {a.area[0] - c[0], a.area[1] - c[1], a.area[2] - c[2]};
    const double rel = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / amax[a.rve];
    if (!(rel <= tol))
      fail(a.line, "the area vector " + vec(a.area) + " of frame atom " + std::to_string(a.tag) +
                       " is not the one its facets give, " + vec(c) +
                       " at the reference positions (difference " + num(rel) +
                       " of the largest |A_q| of RVE " + std::to_string(a.rve + 1) +
                       ", allowed frame_tol = " + num(tol) + "): A_q is the sum of 1/" +
                       (dimension == 3 ? "3 of the area normals of its triangles"
                                       : "2 of the outward normals of its segments") +
                       " (rvelab.builders.surface.area_vectors); keyword frame_tol loosens "
                       "the check");
  }
}
