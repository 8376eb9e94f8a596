/* ----------------------------------------------------------------------
   rvelab: frame file parser (format in doc/frame_file.md)
------------------------------------------------------------------------- */

#include "rve_frame.h"

#include <cerrno>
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
    return v;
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
    r.volume = p.number(l, 1, "volume");
    if (!(r.volume > 0.0)) p.fail(l.number, "RVE volume must be > 0, got " + l.words[1]);
    for (int d = 0; d < 3; d++) r.origin[d] = p.number(l, 2 + d, "origin");
    r.tag_lo = (tagint) p.integer(l, 5, "tag_lo");
    r.tag_hi = (tagint) p.integer(l, 6, "tag_hi");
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

  // Frame Atoms: tag rve [Ax Ay Az]
  for (const Line &l : body["Frame Atoms"]) {
    if (l.words.size() != 2 && l.words.size() != 5)
      p.fail(l.number, "frame atom entry needs 'tag rve' or 'tag rve Ax Ay Az', got " +
                           std::to_string(l.words.size()) + " values");
    Atom a{};
    a.tag = (tagint) p.integer(l, 0, "tag");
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
    const tagint t = (tagint) p.integer(l, i, "tag");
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
    }
    fr.facets.push_back(f);
  }
  return fr;
}
