// synth/src/network.cpp — the network-file reader (docs/network-format.md).
//
// Two passes: the first reads every statement's head (names, nodes, where each expression lies), so
// that expressions may name parameters, nodes and elements declared further down; the second parses
// the expressions. The whole text is checked for NUL bytes and invalid UTF-8 first, and every step is
// linear in the length of the text.
#include "isd/synth/network.h"

#include "isd/support/files.h"

#include "admittance_element.h"
#include "bodies.h"
#include "compose_internal.h"
#include "expression.h"
#include "isd/synth/compose.h"
#include "isd/synth/problem.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace isd::synth {
namespace {

std::string format_error(const SourceLoc& loc, const std::string& message) {
  if (loc.line > 0) {
    return loc.file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column) + ": error: " + message;
  }
  return loc.file + ": error: " + message;
}

}  // namespace

Error::Error(SourceLoc loc, const std::string& message)
    : std::runtime_error(format_error(loc, message)), loc_(std::move(loc)), message_(message) {}

const Param* Network::find_param(const std::string& n) const {
  for (const Param& p : params)
    if (p.name == n) return &p;
  return nullptr;
}

const Element* Network::find_element(const std::string& n) const {
  for (const Element& e : elements)
    if (e.name == n) return &e;
  return nullptr;
}

const char* element_kind_name(ElementKind k) {
  switch (k) {
    case ElementKind::Mass:
      return "mass";
    case ElementKind::Spring:
      return "spring";
    case ElementKind::Damper:
      return "damper";
    case ElementKind::Inerter:
      return "inerter";
    case ElementKind::Admittance:
      return "admittance";
  }
  return "element";
}

bool Network::has_node(const std::string& n) const { return std::find(nodes.begin(), nodes.end(), n) != nodes.end(); }

bool Network::is_road_node(const std::string& n) const {
  return std::any_of(roads.begin(), roads.end(), [&](const RoadInput& r) { return r.node == n; }) ||
         (!road_node.empty() && n == road_node);
}

std::vector<std::string> Network::tracks() const {
  std::vector<std::string> out;
  for (const RoadInput& r : roads)
    if (std::find(out.begin(), out.end(), r.track) == out.end()) out.push_back(r.track);
  return out;
}

bool Network::several_inputs() const {
  return roads.size() > 1 || !forces.empty() || (!roads.empty() && roads[0].delay);
}

std::vector<std::string> Network::design_variables() const {
  std::vector<std::string> out;
  for (const Param& p : params)
    if (p.lo && p.hi) out.push_back(p.name);
  return out;
}

GiNaC::exmap Network::defaults() const {
  GiNaC::exmap m;
  for (const Param& p : params) m[p.symbol] = GiNaC::numeric(p.value);
  return m;
}

namespace {

/// Position of the first NUL byte or invalid UTF-8 sequence, or npos.
size_t first_bad_byte(const std::string& t) {
  const size_t n = t.size();
  size_t i = 0;
  while (i < n) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    if (c == 0) return i;
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t len = 0;
    unsigned min = 0;
    unsigned cp = 0;
    if ((c & 0xe0) == 0xc0) {
      len = 2, min = 0x80, cp = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      len = 3, min = 0x800, cp = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      len = 4, min = 0x10000, cp = c & 0x07;
    } else {
      return i;
    }
    if (i + len > n) return i;
    for (size_t k = 1; k < len; ++k) {
      const unsigned char d = static_cast<unsigned char>(t[i + k]);
      if ((d & 0xc0) != 0x80) return i;
      cp = (cp << 6) | (d & 0x3f);
    }
    // Overlong forms, UTF-16 surrogates and code points above U+10FFFF are not UTF-8.
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return i;
    i += len;
  }
  return std::string::npos;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

bool valid_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

/// A piece of a line with its 1-based column.
struct Piece {
  std::string text;
  int column = 0;
};

/// Reads one (comment-stripped) line from left to right.
class LineCursor {
 public:
  LineCursor(const std::string& file, int line, std::string text) : file_(file), line_(line), text_(std::move(text)) {
    while (!text_.empty() && is_space(text_.back())) text_.pop_back();
  }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  int column() const { return static_cast<int>(pos_) + 1; }
  /// The next white-space separated word (empty at the end of the line).
  Piece word() {
    skip_space();
    Piece p{"", column()};
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    p.text = text_.substr(start, pos_ - start);
    return p;
  }
  /// A name: stops at '=' too, so that `k=EXPR` reads like `k = EXPR`.
  Piece name() {
    skip_space();
    Piece p{"", column()};
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '=') ++pos_;
    p.text = text_.substr(start, pos_ - start);
    return p;
  }
  /// Everything left on the line.
  Piece rest() {
    skip_space();
    Piece p{text_.substr(pos_), column()};
    pos_ = text_.size();
    return p;
  }
  bool accept(char c) {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  [[noreturn]] void fail(int col, const std::string& message) const {
    throw Error(SourceLoc{file_, line_, col}, message);
  }
  SourceLoc loc(int col) const { return SourceLoc{file_, line_, col}; }

 private:
  std::string file_;
  int line_;
  std::string text_;
  size_t pos_ = 0;
};

/// An expression waiting for the second pass.
struct PendingExpr {
  Piece text;
  int line = 0;
  detail::ExprContext context = detail::ExprContext::Coefficient;
};

struct PendingParam {
  size_t index;
  PendingExpr value;
  std::optional<PendingExpr> lo, hi;
};

struct PendingElement {
  size_t index;
  PendingExpr expr;
  bool law = false;  ///< F = ... rather than a coefficient
};

struct PendingLever {
  size_t index;
  PendingExpr ratio;
};

struct PendingBody {
  size_t index;
  PendingExpr m, iy;
  std::optional<PendingExpr> ix;
};

struct PendingPoint {
  size_t index;
  PendingExpr x;
  std::optional<PendingExpr> y;
};

struct PendingOutput {
  size_t index;
  PendingExpr expr;
};

const char* usage(const std::string& kw) {
  if (kw == "network") return "network NAME";
  if (kw == "param") return "param NAME = VALUE [LO, HI]";
  if (kw == "mass") return "mass NAME NODE EXPR";
  if (kw == "spring") return "spring NAME A B k = EXPR  or  spring NAME A B F = EXPR";
  if (kw == "damper") return "damper NAME A B c = EXPR  or  damper NAME A B F = EXPR";
  if (kw == "inerter") return "inerter NAME A B b = EXPR";
  if (kw == "lever") return "lever NAME A B C D ratio = EXPR";
  if (kw == "admittance") return "admittance NAME A B Y = EXPR";
  if (kw == "road") return "road NODE [delay = EXPR] [track = NAME]";
  if (kw == "force") return "force NAME NODE intensity = EXPR";
  if (kw == "objective") return "objective NAME = EXPR";
  if (kw == "constraint") return "constraint EXPR <= EXPR  or  constraint EXPR >= EXPR";
  if (kw == "baseline") return "baseline FILE";
  if (kw == "port") return "port A B";
  if (kw == "use") return "use NAME FILE A B [PARAM = NUMBER ...]";
  if (kw == "slot") return "slot NAME A B";
  if (kw == "body") return "body NAME m = EXPR Iy = EXPR [Ix = EXPR]";
  if (kw == "point") return "point NODE BODY x = EXPR [y = EXPR]";
  return "output NAME = EXPR";
}

/// Every statement keyword, in the order the "unknown statement" message lists them.
const char* const kStatements[] = {"network", "param",     "mass",       "spring",   "damper", "inerter", "admittance",
                                   "lever",   "body",      "point",      "road",     "port",   "use",     "slot",
                                   "output",  "objective", "constraint", "baseline", "force"};

/// "network, param, …, constraint or baseline".
std::string statement_list() {
  std::string out;
  const size_t n = std::size(kStatements);
  for (size_t i = 0; i < n; ++i) out += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string(kStatements[i]);
  return out;
}

class FileReader {
 public:
  FileReader(const std::string& text, const std::string& file, detail::IncludeChain& chain)
      : text_(text), chain_(chain) {
    net_.file = file;
  }

  Network run() {
    net_.sources.push_back(SourceText{net_.file, text_});
    check_encoding();
    first_pass();
    second_pass();  // expression errors first: they are on earlier lines than most structural ones
    finish_structure();
    return std::move(net_);
  }

 private:
  [[noreturn]] void fail(int line, int col, const std::string& message) const {
    throw Error(SourceLoc{net_.file, line, col}, message);
  }

  void check_encoding() const {
    const size_t bad = first_bad_byte(text_);
    if (bad == std::string::npos) return;
    const auto before = text_.begin() + static_cast<std::ptrdiff_t>(bad);
    const int line = 1 + static_cast<int>(std::count(text_.begin(), before, '\n'));
    const size_t nl = bad == 0 ? std::string::npos : text_.rfind('\n', bad - 1);
    const size_t start = nl == std::string::npos ? 0 : nl + 1;
    const unsigned char c = static_cast<unsigned char>(text_[bad]);
    fail(line, static_cast<int>(bad - start) + 1,
         c == 0 ? "NUL byte in the file (is it a text file?)" : "invalid UTF-8 byte (is it a text file?)");
  }

  void first_pass() {
    size_t pos = 0;
    int line = 0;
    bool any = false;
    while (pos <= text_.size()) {
      size_t end = text_.find('\n', pos);
      if (end == std::string::npos) end = text_.size();
      ++line;
      std::string content = text_.substr(pos, end - pos);
      const size_t hash = content.find('#');
      if (hash != std::string::npos) content.resize(hash);
      LineCursor cur(net_.file, line, content);
      if (!cur.at_end()) {
        statement(cur, line, any);
        any = true;
      }
      if (end == text_.size()) break;
      pos = end + 1;
    }
    if (!any) fail(1, 1, "empty network file (expected 'network NAME')");
  }

  void statement(LineCursor& cur, int line, bool seen_any) {
    const Piece kw = cur.word();
    static const std::set<std::string> known(std::begin(kStatements), std::end(kStatements));
    if (!known.count(kw.text)) {
      // Not a network file (any file a `use` names could be, /etc/shadow included): its content is
      // never quoted back.
      if (!seen_any)
        cur.fail(kw.column,
                 "not a network file: expected 'network NAME' as the first statement, found a word that is no "
                 "statement");
      cur.fail(kw.column, "unknown statement '" + kw.text + "' (expected " + statement_list() + ")");
    }
    if (!seen_any && kw.text != "network")
      cur.fail(kw.column, "expected 'network NAME' as the first statement, found '" + kw.text + "'");
    if (kw.text == "network") {
      if (seen_any)
        cur.fail(kw.column,
                 "a second 'network' statement (the first is at line " + std::to_string(net_.loc.line) + ")");
      const Piece name = need_name(cur, kw.text, "NAME");
      end_of_statement(cur, kw.text);
      net_.name = name.text;
      net_.loc = cur.loc(kw.column);
    } else if (kw.text == "param") {
      param(cur, line);
    } else if (kw.text == "road") {
      road(cur, line);
    } else if (kw.text == "force") {
      force(cur, line);
    } else if (kw.text == "output") {
      output(cur, line);
    } else if (kw.text == "lever") {
      lever(cur, line, kw);
    } else if (kw.text == "body") {
      body(cur, line, kw);
    } else if (kw.text == "point") {
      point(cur, line, kw);
    } else if (kw.text == "port") {
      port(cur, kw);
    } else if (kw.text == "use") {
      use(cur, line, kw);
    } else if (kw.text == "slot") {
      slot(cur, line, kw);
    } else if (kw.text == "objective" || kw.text == "constraint") {
      // Parsed in the second pass (they name outputs): synth/problem.cpp.
      pending_problem_.push_back({kw.text, need_expr(cur, kw.text, "EXPR"), line});
    } else if (kw.text == "baseline") {
      const Piece file = cur.word();
      if (file.text.empty()) cur.fail(file.column, "'baseline' is missing FILE (expected 'baseline FILE')");
      end_of_statement(cur, kw.text);
      if (!net_.baseline_file.empty())
        cur.fail(kw.column,
                 "a second 'baseline' statement (the first is at line " + std::to_string(net_.baseline_loc.line) + ")");
      net_.baseline_file = file.text;
      net_.baseline_loc = cur.loc(file.column);
    } else {
      element(cur, line, kw);
    }
  }

  Piece need_name(LineCursor& cur, const std::string& kw, const std::string& what, bool stop_at_equals = false) {
    const Piece p = stop_at_equals ? cur.name() : cur.word();
    if (p.text.empty()) cur.fail(p.column, "'" + kw + "' is missing " + what + " (expected '" + usage(kw) + "')");
    if (!valid_name(p.text))
      cur.fail(p.column,
               "invalid name '" + p.text + "' (names are letters, digits and '_', not starting with a digit)");
    return p;
  }

  void end_of_statement(LineCursor& cur, const std::string& kw) {
    if (cur.at_end()) return;
    const Piece extra = cur.word();
    cur.fail(extra.column, "unexpected '" + extra.text + "' after '" + usage(kw) + "'");
  }

  void need_equals(LineCursor& cur, const std::string& kw) {
    cur.skip_space();
    const int col = cur.column();
    if (!cur.accept('=')) {
      if (cur.at_end()) cur.fail(col, "'" + kw + "' is missing '=' (expected '" + usage(kw) + "')");
      cur.fail(col, "expected '=' (expected '" + std::string(usage(kw)) + "')");
    }
  }

  Piece need_expr(LineCursor& cur, const std::string& kw, const std::string& what) {
    const Piece e = cur.rest();
    if (e.text.empty()) cur.fail(e.column, "'" + kw + "' is missing " + what + " (expected '" + usage(kw) + "')");
    return e;
  }

  void param(LineCursor& cur, int line) {
    const Piece name = need_name(cur, "param", "NAME", true);
    if (detail::is_reserved_name(name.text))
      cur.fail(name.column, "'" + name.text + "' is reserved and cannot name a parameter");
    if (auto it = param_line_.find(name.text); it != param_line_.end())
      cur.fail(name.column,
               "duplicate parameter '" + name.text + "' (first defined at line " + std::to_string(it->second) + ")");
    param_line_.emplace(name.text, line);
    need_equals(cur, "param");
    Piece rest = need_expr(cur, "param", "VALUE");
    PendingParam pp{net_.params.size(), {}, {}, {}};
    const size_t open = rest.text.find('[');
    if (open == std::string::npos) {
      if (const size_t close = rest.text.find(']'); close != std::string::npos)
        cur.fail(rest.column + static_cast<int>(close), "']' without '[' (expected '[LO, HI]')");
      pp.value = {rest, line, detail::ExprContext::Number};
    } else {
      Piece value{rest.text.substr(0, open), rest.column};
      if (value.text.find_first_not_of(" \t\r\f\v") == std::string::npos)
        cur.fail(rest.column, "'param' is missing VALUE (expected '" + std::string(usage("param")) + "')");
      const size_t close = rest.text.find(']', open);
      if (close == std::string::npos)
        cur.fail(rest.column + static_cast<int>(rest.text.size()), "expected ']' to close the bounds");
      if (close + 1 != rest.text.size())
        cur.fail(rest.column + static_cast<int>(close + 1 + rest.text.substr(close + 1).find_first_not_of(" \t\r\f\v")),
                 "unexpected text after the bounds '[LO, HI]'");
      const std::string inside = rest.text.substr(open + 1, close - open - 1);
      // The comma that separates LO from HI is the one outside parentheses.
      size_t comma = std::string::npos;
      int depth = 0;
      for (size_t i = 0; i < inside.size(); ++i) {
        if (inside[i] == '(') ++depth;
        if (inside[i] == ')') --depth;
        if (inside[i] == ',' && depth == 0) {
          comma = i;
          break;
        }
      }
      const int inside_col = rest.column + static_cast<int>(open) + 1;
      if (comma == std::string::npos)
        cur.fail(inside_col, "expected '[LO, HI]': bounds are two numbers separated by ','");
      Piece lo{inside.substr(0, comma), inside_col};
      Piece hi{inside.substr(comma + 1), inside_col + static_cast<int>(comma) + 1};
      for (Piece* p : {&lo, &hi}) {
        const size_t first = p->text.find_first_not_of(" \t\r\f\v");
        if (first == std::string::npos)
          cur.fail(p == &lo ? inside_col : hi.column,
                   std::string("missing ") + (p == &lo ? "LO" : "HI") + " in '[LO, HI]'");
        p->column += static_cast<int>(first);
        p->text = p->text.substr(first);
      }
      pp.value = {value, line, detail::ExprContext::Number};
      pp.lo = PendingExpr{lo, line, detail::ExprContext::Number};
      pp.hi = PendingExpr{hi, line, detail::ExprContext::Number};
    }
    Param p;
    p.name = name.text;
    p.symbol = GiNaC::symbol(name.text);
    p.loc = cur.loc(name.column);
    net_.params.push_back(std::move(p));
    pending_params_.push_back(std::move(pp));
  }

  // `road NODE [delay = EXPR] [track = NAME]`, the two clauses in either order.
  void road(LineCursor& cur, int line) {
    const Piece node = need_name(cur, "road", "NODE");
    if (node.text == "ground") cur.fail(node.column, "the road cannot be 'ground' (ground is fixed)");
    for (const RoadInput& r : net_.roads)
      if (r.node == node.text)
        cur.fail(node.column, "duplicate road node '" + node.text + "' (a 'road' statement at line " +
                                  std::to_string(r.loc.line) + " names it already)");
    RoadInput r;
    r.node = node.text;
    r.track = kDefaultTrack;
    r.loc = cur.loc(node.column);
    bool have_delay = false, have_track = false;
    while (!cur.at_end()) {
      const Piece key = cur.name();
      if (key.text == "track" && !have_track) {
        need_equals(cur, "road");
        const Piece t = need_name(cur, "road", "the track NAME");
        r.track = t.text;
        have_track = true;
      } else if (key.text == "delay" && !have_delay) {
        need_equals(cur, "road");
        // The delay runs to the end of the line or to a following `track =`.
        Piece rest = need_expr(cur, "road", "the delay EXPR");
        size_t at = std::string::npos;
        for (size_t i = rest.text.find("track"); i != std::string::npos; i = rest.text.find("track", i + 1)) {
          const bool word_start = i == 0 || is_space(rest.text[i - 1]);
          const size_t after = rest.text.find_first_not_of(" \t\r\f\v", i + 5);
          if (word_start && after != std::string::npos && rest.text[after] == '=') {
            at = i;
            break;
          }
        }
        Piece expr{rest.text.substr(0, at), rest.column};
        while (!expr.text.empty() && is_space(expr.text.back())) expr.text.pop_back();
        if (expr.text.empty())
          cur.fail(rest.column, "'road' is missing the delay EXPR (expected '" + std::string(usage("road")) + "')");
        pending_delays_.push_back({net_.roads.size(), {expr, line, detail::ExprContext::Coefficient}});
        r.delay_loc = cur.loc(rest.column);
        have_delay = true;
        if (at != std::string::npos) {
          LineCursor tail(net_.file, line,
                          std::string(static_cast<size_t>(rest.column - 1) + at, ' ') + rest.text.substr(at));
          (void)tail.name();
          need_equals(tail, "road");
          const Piece t = need_name(tail, "road", "the track NAME");
          r.track = t.text;
          have_track = true;
          end_of_statement(tail, "road");
        }
      } else if (key.text == "delay" || key.text == "track") {
        cur.fail(key.column, "a second '" + key.text + "' in 'road'");
      } else {
        cur.fail(key.column, "unexpected '" + key.text + "' in 'road' (expected '" + std::string(usage("road")) + "')");
      }
    }
    if (net_.roads.empty()) {
      net_.road_node = r.node;
      net_.road_loc = r.loc;
    }
    net_.roads.push_back(std::move(r));
  }

  // `force NAME NODE intensity = EXPR`.
  void force(LineCursor& cur, int line) {
    const Piece name = need_name(cur, "force", "NAME");
    for (const ForceInput& f : net_.forces)
      if (f.name == name.text)
        cur.fail(name.column,
                 "duplicate force '" + name.text + "' (first defined at line " + std::to_string(f.loc.line) + ")");
    const Piece node = need_name(cur, "force", "NODE");
    if (node.text == "ground") cur.fail(node.column, "a force cannot act on 'ground' (ground is fixed)");
    const Piece key = cur.name();
    if (key.text != "intensity")
      cur.fail(key.column, "expected 'intensity =' (expected '" + std::string(usage("force")) + "')");
    need_equals(cur, "force");
    ForceInput f;
    f.name = name.text;
    f.node = node.text;
    f.loc = cur.loc(name.column);
    f.node_loc = cur.loc(node.column);
    const Piece expr = need_expr(cur, "force", "EXPR");
    f.intensity_loc = cur.loc(expr.column);
    pending_intensities_.push_back({net_.forces.size(), {expr, line, detail::ExprContext::Coefficient}});
    net_.forces.push_back(std::move(f));
  }

  void note_node(const Piece& node) {
    if (node_set_.insert(node.text).second) net_.nodes.push_back(node.text);
  }

  void element(LineCursor& cur, int line, const Piece& kw) {
    const Piece name = need_name(cur, kw.text, "NAME");
    if (auto it = element_line_.find(name.text); it != element_line_.end())
      cur.fail(name.column,
               "duplicate element '" + name.text + "' (first defined at line " + std::to_string(it->second) + ")");
    element_line_.emplace(name.text, line);
    Element e;
    e.name = name.text;
    e.loc = cur.loc(kw.column);
    PendingElement pe{net_.elements.size(), {}, false};
    if (kw.text == "mass") {
      e.kind = ElementKind::Mass;
      const Piece node = need_name(cur, kw.text, "NODE");
      e.a = node.text;
      e.a_loc = SourceLoc{net_.file, line, node.column};
      masses_at_.push_back({node.text, SourceLoc{net_.file, line, node.column}});
      note_node(node);
      pe.expr = {need_expr(cur, kw.text, "EXPR"), line, detail::ExprContext::Coefficient};
    } else {
      e.kind = kw.text == "spring"    ? ElementKind::Spring
               : kw.text == "damper"  ? ElementKind::Damper
               : kw.text == "inerter" ? ElementKind::Inerter
                                      : ElementKind::Admittance;
      const Piece a = need_name(cur, kw.text, "A");
      const Piece b = need_name(cur, kw.text, "B", true);
      if (a.text == b.text) cur.fail(b.column, "element '" + name.text + "' connects node '" + a.text + "' to itself");
      e.a = a.text;
      e.b = b.text;
      note_node(a);
      note_node(b);
      e.a_loc = cur.loc(a.column);
      e.b_loc = cur.loc(b.column);
      const Piece which = cur.name();
      const char* coef = e.kind == ElementKind::Spring    ? "k"
                         : e.kind == ElementKind::Damper  ? "c"
                         : e.kind == ElementKind::Inerter ? "b"
                                                          : "Y";
      const bool law_allowed = e.kind == ElementKind::Spring || e.kind == ElementKind::Damper;
      if (which.text.empty())
        cur.fail(which.column, "'" + kw.text + "' is missing its law (expected '" + usage(kw.text) + "')");
      if (which.text == "F" && law_allowed) {
        pe.law = true;
      } else if (which.text != coef) {
        cur.fail(which.column, "expected '" + std::string(coef) + " =" + (law_allowed ? "' or 'F =" : "") +
                                   "', found '" + which.text + "' (expected '" + usage(kw.text) + "')");
      }
      need_equals(cur, kw.text);
      const detail::ExprContext ctx = e.kind == ElementKind::Admittance ? detail::ExprContext::Admittance
                                      : !pe.law                         ? detail::ExprContext::Coefficient
                                      : e.kind == ElementKind::Spring   ? detail::ExprContext::SpringLaw
                                                                        : detail::ExprContext::DamperLaw;
      pe.expr = {need_expr(cur, kw.text, "EXPR"), line, ctx};
    }
    net_.elements.push_back(std::move(e));
    pending_elements_.push_back(std::move(pe));
  }

  // `lever NAME A B C D ratio = EXPR`. Its name shares the elements' name space (force(NAME) is the
  // C–D side force); its nodes are introduced like elements' nodes.
  void lever(LineCursor& cur, int line, const Piece& kw) {
    const Piece name = need_name(cur, kw.text, "NAME");
    if (auto it = element_line_.find(name.text); it != element_line_.end())
      cur.fail(name.column,
               "duplicate element '" + name.text + "' (first defined at line " + std::to_string(it->second) + ")");
    element_line_.emplace(name.text, line);
    Lever lv;
    lv.name = name.text;
    lv.loc = cur.loc(kw.column);
    std::string* nodes[] = {&lv.a, &lv.b, &lv.c, &lv.d};
    SourceLoc* locs[] = {&lv.a_loc, &lv.b_loc, &lv.c_loc, &lv.d_loc};
    const char* what[] = {"A", "B", "C", "D"};
    // Each side joins two different nodes, and the sides are different pairs (else the lever only
    // says (1 ∓ n)·(x_A − x_B) = 0). A node on both sides is fine: a rocker pivoted on the body has
    // B = D = the body.
    for (int k = 0; k < 4; ++k) {
      const Piece node = need_name(cur, kw.text, what[k]);
      const bool same_side = (k == 1 || k == 3) && *nodes[k - 1] == node.text;
      const bool same_pair = k == 3 && ((lv.a == lv.c && lv.b == node.text) || (lv.b == lv.c && lv.a == node.text));
      if (same_side || same_pair)
        cur.fail(node.column, "lever '" + name.text + "' is connected to itself: " +
                                  (same_side ? "node '" + node.text + "' is both its " + what[k - 1] + " and its " +
                                                   what[k] + " (each side of a lever joins two different nodes)"
                                             : std::string("its C–D side joins the same nodes as its A–B side")));
      *nodes[k] = node.text;
      *locs[k] = cur.loc(node.column);
      note_node(node);
    }
    const Piece which = cur.name();
    if (which.text.empty())
      cur.fail(which.column, "'lever' is missing its ratio (expected '" + std::string(usage("lever")) + "')");
    if (which.text != "ratio")
      cur.fail(which.column,
               "expected 'ratio =', found '" + which.text + "' (expected '" + std::string(usage("lever")) + "')");
    need_equals(cur, kw.text);
    pending_levers_.push_back(
        {net_.levers.size(), {need_expr(cur, kw.text, "EXPR"), line, detail::ExprContext::Coefficient}});
    net_.levers.push_back(std::move(lv));
  }

  /// The `KEY = EXPR` pairs of a body or point statement, by key; `required` must be there, at most
  /// `allowed` may be, each once and not empty.
  std::map<std::string, PendingExpr> keyed(LineCursor& cur, int line, const std::string& kw,
                                           const std::vector<std::string>& required,
                                           const std::vector<std::string>& allowed) {
    const Piece rest = cur.rest();
    const std::string use = usage(kw);
    if (rest.text.empty())
      cur.fail(rest.column, "'" + kw + "' is missing '" + required.front() + " = EXPR' (expected '" + use + "')");
    std::map<std::string, PendingExpr> out;
    for (const detail::KeyedExpr& k : detail::split_keyed(rest.text, rest.column, cur.loc(rest.column), use)) {
      if (std::find(allowed.begin(), allowed.end(), k.key) == allowed.end())
        cur.fail(k.key_column, "unexpected '" + k.key + " =' (expected '" + use + "')");
      if (out.count(k.key)) cur.fail(k.key_column, "'" + k.key + " =' is given twice");
      if (k.value.empty()) cur.fail(k.value_column, "'" + k.key + " =' is missing its EXPR (expected '" + use + "')");
      out[k.key] = PendingExpr{{k.value, k.value_column}, line, detail::ExprContext::Coefficient};
    }
    for (const std::string& r : required)
      if (!out.count(r))
        cur.fail(rest.column + static_cast<int>(rest.text.size()),
                 "'" + kw + "' is missing '" + r + " = EXPR' (expected '" + use + "')");
    return out;
  }

  // `body NAME m = EXPR Iy = EXPR [Ix = EXPR]`: its name shares the elements' name space.
  void body(LineCursor& cur, int line, const Piece& kw) {
    const Piece name = need_name(cur, kw.text, "NAME");
    if (auto it = element_line_.find(name.text); it != element_line_.end())
      cur.fail(name.column, "duplicate name '" + name.text + "' (an element, lever or body of that name is at line " +
                                std::to_string(it->second) + ")");
    element_line_.emplace(name.text, line);
    auto kv = keyed(cur, line, kw.text, {"m", "Iy"}, {"m", "Iy", "Ix"});
    Body b;
    b.name = name.text;
    b.loc = cur.loc(kw.column);
    b.name_loc = cur.loc(name.column);
    PendingBody pb{net_.bodies.size(), kv.at("m"), kv.at("Iy"), std::nullopt};
    if (kv.count("Ix")) pb.ix = kv.at("Ix");
    body_axes_[b.name] = pb.ix ? 3 : 2;
    net_.bodies.push_back(std::move(b));
    pending_bodies_.push_back(std::move(pb));
  }

  // `point NODE BODY x = EXPR [y = EXPR]`: introduces NODE; the body is checked at the end.
  void point(LineCursor& cur, int line, const Piece& kw) {
    const Piece node = need_name(cur, kw.text, "NODE");
    const Piece body = need_name(cur, kw.text, "BODY");
    if (auto it = point_line_.find(node.text); it != point_line_.end())
      cur.fail(node.column, "node '" + node.text + "' is already a point of a body (at line " +
                                std::to_string(it->second) + "); a node is on one body only, once");
    point_line_.emplace(node.text, line);
    auto kv = keyed(cur, line, kw.text, {"x"}, {"x", "y"});
    BodyPoint p;
    p.node = node.text;
    p.body = body.text;
    p.loc = cur.loc(kw.column);
    p.node_loc = cur.loc(node.column);
    p.body_loc = cur.loc(body.column);
    PendingPoint pp{net_.points.size(), kv.at("x"), std::nullopt};
    if (kv.count("y")) pp.y = kv.at("y");
    note_node(node);
    net_.points.push_back(std::move(p));
    pending_points_.push_back(std::move(pp));
  }

  // A ratio must be a real number at the defaults and not zero: a lever of ratio 0 locks C to D and
  // leaves A–B free, which is no lever. A negative ratio is a rocker whose C–D side moves against A–B.
  void check_ratio(Lever& lv, const PendingLever& pl) {
    const int line = pl.ratio.line, col = pl.ratio.text.column;
    lv.ratio = parse(pl.ratio);
    lv.ratio_loc = SourceLoc{net_.file, line, col};
    GiNaC::ex value;
    try {
      value = lv.ratio.subs(defaults_, GiNaC::subs_options::no_pattern).evalf();
    } catch (const std::exception& ex) {
      fail(line, col, "cannot evaluate the ratio of lever '" + lv.name + "' at the parameters' defaults: " + ex.what());
    }
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real())
      fail(line, col, "the ratio of lever '" + lv.name + "' is not a real number at the parameters' defaults");
    if (value.is_zero())
      fail(line, col,
           "lever '" + lv.name + "' has ratio 0 at the parameters' defaults; a lever's ratio must not be zero");
  }

  void output(LineCursor& cur, int line) {
    const Piece name = need_name(cur, "output", "NAME", true);
    if (auto it = output_line_.find(name.text); it != output_line_.end())
      cur.fail(name.column,
               "duplicate output '" + name.text + "' (first defined at line " + std::to_string(it->second) + ")");
    output_line_.emplace(name.text, line);
    need_equals(cur, "output");
    PendingOutput po{net_.outputs.size(), {need_expr(cur, "output", "EXPR"), line, detail::ExprContext::Output}};
    Output o;
    o.name = name.text;
    o.loc = cur.loc(name.column);
    net_.outputs.push_back(std::move(o));
    pending_outputs_.push_back(std::move(po));
  }

  // `port A B`: the file is a one-port between A and B (checked against the nodes at the end).
  void port(LineCursor& cur, const Piece& kw) {
    const Piece a = need_name(cur, kw.text, "A");
    const Piece b = need_name(cur, kw.text, "B");
    end_of_statement(cur, kw.text);
    if (!net_.port_a.empty())
      cur.fail(kw.column,
               "a second 'port' statement (the first is at line " + std::to_string(net_.port_loc.line) + ")");
    if (a.text == b.text) cur.fail(b.column, "the port's two nodes must differ (both are '" + a.text + "')");
    net_.port_a = a.text;
    net_.port_b = b.text;
    net_.port_loc = cur.loc(kw.column);
    port_a_loc_ = cur.loc(a.column);
    port_b_loc_ = cur.loc(b.column);
  }

  // The name of a `use` or `slot`: the prefix of everything it brings, so unique among them.
  Piece prefix_name(LineCursor& cur, int line, const Piece& kw) {
    const Piece name = need_name(cur, kw.text, "NAME");
    if (auto it = prefix_line_.find(name.text); it != prefix_line_.end())
      cur.fail(name.column, "duplicate name '" + name.text + "' (a 'use' or 'slot' of that name is at line " +
                                std::to_string(it->second) + ")");
    prefix_line_.emplace(name.text, line);
    return name;
  }

  // `slot NAME A B`: an empty one-port, filled later (compose.h fill_slot, --fill).
  void slot(LineCursor& cur, int line, const Piece& kw) {
    const Piece name = prefix_name(cur, line, kw);
    const Piece a = need_name(cur, kw.text, "A");
    const Piece b = need_name(cur, kw.text, "B");
    end_of_statement(cur, kw.text);
    if (a.text == b.text) cur.fail(b.column, "slot '" + name.text + "' connects node '" + a.text + "' to itself");
    note_node(a);
    note_node(b);
    net_.slots.push_back(Slot{name.text, a.text, b.text, cur.loc(kw.column)});
  }

  // `use NAME FILE A B k = 25000 c = 1800`: those parameters of the part take these defaults here.
  // A number only (the part's parameters are its own; the host's are not in scope), inside the
  // parameter's bounds when it has them, and each named once.
  void set_part_defaults(LineCursor& cur, Network& part, const std::string& use_name,
                         const std::vector<std::pair<Piece, Piece>>& values) {
    std::set<std::string> seen;
    for (const auto& [pname, v] : values) {
      if (!seen.insert(pname.text).second) cur.fail(pname.column, "'" + pname.text + "' is given twice");
      // A named copy: C++17 lambdas may not capture a structured binding (clang refuses it).
      const std::string& wanted = pname.text;
      auto it = std::find_if(part.params.begin(), part.params.end(), [&](const Param& p) { return p.name == wanted; });
      if (it == part.params.end()) {
        std::string names;
        for (const auto& p : part.params) names += (names.empty() ? "" : ", ") + p.name;
        cur.fail(pname.column, "part '" + use_name + "' (" + part.file + ") has no parameter '" + pname.text +
                                   "' (it has: " + (names.empty() ? "none" : names) + ")");
      }
      char* end = nullptr;
      const double value = std::strtod(v.text.c_str(), &end);
      if (end == v.text.c_str() || *end != '\0' || !std::isfinite(value))
        cur.fail(v.column, "'" + v.text + "' is not a number (a part's parameter takes a NUMBER here)");
      if (it->lo && (value < *it->lo || value > *it->hi))
        cur.fail(v.column, pname.text + " = " + v.text + " is outside the bounds [" + show(*it->lo) + ", " +
                               show(*it->hi) + "] the part gives it");
      it->value = value;
    }
  }

  // `use NAME FILE A B`: the part is read (recursively) and flattened here, in the first pass, so
  // that the expressions of this file may name its nodes, elements and parameters (NAME.x).
  void use(LineCursor& cur, int line, const Piece& kw) {
    const Piece name = prefix_name(cur, line, kw);
    const Piece file = cur.word();
    if (file.text.empty())
      cur.fail(file.column, "'use' is missing FILE (expected '" + std::string(usage("use")) + "')");
    const Piece a = need_name(cur, kw.text, "A");
    const Piece b = need_name(cur, kw.text, "B");
    // PARAM = NUMBER pairs: the part's parameter defaults for this use (a vehicle's own strut values).
    std::vector<std::pair<Piece, Piece>> values;
    while (!cur.at_end()) {
      const Piece pname = cur.name();
      if (pname.text.empty())
        cur.fail(pname.column, std::string("expected PARAM = NUMBER (expected '") + usage(kw.text) + "')");
      need_equals(cur, kw.text);
      const Piece v = cur.word();
      if (v.text.empty()) cur.fail(v.column, "'use' is missing the NUMBER of '" + pname.text + " ='");
      values.emplace_back(pname, v);
    }
    if (a.text == b.text) cur.fail(b.column, "'use " + name.text + "' connects node '" + a.text + "' to itself");
    std::string searched;
    const std::string path =
        resolve_part(file.text, std::filesystem::path(net_.file).parent_path().string(), &searched);
    if (path.empty())
      cur.fail(file.column, "no part file '" + file.text + "' (a path relative to this file, or a shipped part in " +
                                "parts/); looked for:" + searched);
    const std::string canonical = detail::canonical_path(path);
    const auto& chain = chain_.canonical;
    if (const auto it = std::find(chain.begin(), chain.end(), canonical); it != chain.end()) {
      std::string cycle;
      for (size_t i = static_cast<size_t>(it - chain.begin()); i < chain.size(); ++i) cycle += chain_.shown[i] + " -> ";
      cur.fail(file.column, "cycle of 'use': " + cycle + path);
    }
    const SourceLoc at = cur.loc(kw.column);
    std::string text;
    try {
      text = read_network_file(path);
    } catch (const Error& e) {
      cur.fail(file.column, "cannot read the part '" + file.text + "': " + path + ": " + e.message());
    }
    Network part;
    chain_.canonical.push_back(canonical);
    chain_.shown.push_back(path);
    try {
      part = detail::parse_network_in(text, path, chain_);
    } catch (const Error& e) {
      chain_.canonical.pop_back();
      chain_.shown.pop_back();
      // The part's own location first; where it is used follows, as a compiler's "included from".
      throw Error(e.loc(), e.message() + "\n" + at.file + ":" + std::to_string(at.line) + ":" +
                               std::to_string(at.column) + ": note: in part '" + name.text + "' used here");
    }
    chain_.canonical.pop_back();
    chain_.shown.pop_back();
    set_part_defaults(cur, part, name.text, values);
    note_node(a);
    note_node(b);
    const size_t first_element = net_.elements.size();
    insert_part(net_, name.text, part, a.text, b.text, at);
    for (const std::string& n : net_.nodes) node_set_.insert(n);
    for (size_t i = first_element; i < net_.elements.size(); ++i) {
      const Element& e = net_.elements[i];
      element_line_.emplace(e.name, line);
      if (e.kind == ElementKind::Mass) masses_at_.push_back({e.a, e.a_loc});
    }
  }

  // Checks that need the whole file: the road (or the port), masses on fixed nodes, bodies.
  void finish_structure() {
    detail::check_body_structure(net_);
    if (!net_.port_a.empty()) {
      for (const auto& [n, loc] : {std::pair{net_.port_a, port_a_loc_}, std::pair{net_.port_b, port_b_loc_}})
        if (!node_set_.count(n))
          fail(loc.line, loc.column,
               "port node '" + n + "' is not a node of the network (no element, 'use' or 'slot' names it)");
    }
    // A one-port (`port A B`) needs no road: isd derive prints its admittance, `use` puts it in a vehicle.
    if (net_.road_node.empty() && net_.port_a.empty())
      fail(net_.loc.line, net_.loc.column,
           "network '" + net_.name + "' has no 'road' statement (name the node the road drives: 'road NODE')");
    if (!net_.road_node.empty() && !node_set_.count(net_.road_node))
      fail(net_.road_loc.line, net_.road_loc.column,
           "unknown node '" + net_.road_node + "' in 'road' (nodes are introduced by elements)");
    for (const RoadInput& r : net_.roads)
      if (!node_set_.count(r.node))
        throw Error(r.loc, "unknown node '" + r.node + "' in 'road' (nodes are introduced by elements)");
    for (const ForceInput& f : net_.forces) {
      if (!node_set_.count(f.node))
        throw Error(f.node_loc, "unknown node '" + f.node + "' in 'force' (nodes are introduced by elements)");
      if (net_.is_road_node(f.node))
        throw Error(f.node_loc, "a force cannot act on the road node '" + f.node + "' (its motion is prescribed)");
    }
    for (const auto& [node, loc] : masses_at_) {  // loc: in this file, or in a part's
      if (node == "ground") throw Error(loc, "a mass cannot sit on 'ground' (ground is fixed)");
      if (net_.is_road_node(node))
        throw Error(loc, "a mass cannot sit on the road node '" + node + "' (its motion is prescribed)");
    }
  }

  // A coefficient (mass, k, c, b) at the parameters' defaults: masses must be positive, the others
  // must not be negative; a negative stiffness, damping or inertance is not a passive element.
  void check_coefficient(const Element& e, const PendingElement& pe) {
    const int line = pe.expr.line, col = pe.expr.text.column;
    GiNaC::ex value;
    try {
      value = e.coefficient->subs(defaults_, GiNaC::subs_options::no_pattern).evalf();
    } catch (const std::exception& ex) {
      fail(line, col, "cannot evaluate the coefficient of '" + e.name + "' at the parameters' defaults: " + ex.what());
    }
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real())
      fail(line, col, "the coefficient of '" + e.name + "' is not a real number at the parameters' defaults");
    // Signs from the exact value: a double conversion would flush a tiny negative number to 0.
    const GiNaC::numeric n = GiNaC::ex_to<GiNaC::numeric>(value);
    if (e.kind == ElementKind::Mass) {
      if (!n.is_positive())
        fail(line, col,
             "mass '" + e.name + "' is " + show(n.to_double()) +
                 " at the parameters' defaults; a mass must be positive");
      return;
    }
    const char* what = e.kind == ElementKind::Spring   ? "stiffness k"
                       : e.kind == ElementKind::Damper ? "damping c"
                                                       : "inertance b";
    if (n.is_negative())
      fail(line, col,
           std::string(element_kind_name(e.kind)) + " '" + e.name + "' has " + what + " = " + show(n.to_double()) +
               " at the parameters' defaults; it must not be negative");
  }

  GiNaC::ex parse(const PendingExpr& pe) {
    detail::ExprEnv env;
    env.context = pe.context;
    env.file = net_.file;
    env.line = pe.line;
    env.column = pe.text.column;
    env.params = &param_table_;
    env.x = &net_.x;
    env.v = &net_.v;
    env.s = &net_.s;
    env.is_node = [this](const std::string& n) { return n == "ground" || node_set_.count(n) > 0; };
    env.is_element = [this](const std::string& n) { return element_line_.count(n) > 0 && !body_axes_.count(n); };
    env.body_axes = [this](const std::string& n) {
      const auto it = body_axes_.find(n);
      return it == body_axes_.end() ? 0 : it->second;
    };
    env.observables = &net_.observables;
    return detail::parse_expression(pe.text.text, env);
  }

  double number(const PendingExpr& pe) {
    const GiNaC::ex e = parse(pe).evalf();
    if (!GiNaC::is_a<GiNaC::numeric>(e) || !GiNaC::ex_to<GiNaC::numeric>(e).is_real())
      fail(pe.line, pe.text.column, "not a real number");
    const double d = GiNaC::ex_to<GiNaC::numeric>(e).to_double();
    if (!std::isfinite(d)) fail(pe.line, pe.text.column, "number out of range");
    // A parameter's value becomes a double and, in Network::defaults(), a GiNaC number again. CLN
    // flushes subnormal doubles to 0 one way and refuses them ("floating point underflow") the
    // other, so values below the smallest normal double are refused here, by name.
    if (!e.is_zero() && !(std::fabs(d) >= std::numeric_limits<double>::min()))
      fail(pe.line, pe.text.column,
           "number too small for a parameter value (non-zero values must be at least 2.2250738585072014e-308 in "
           "magnitude)");
    return d;
  }

  void second_pass() {
    for (const Param& p : net_.params) param_table_.emplace(p.name, p.symbol);
    for (const PendingParam& pp : pending_params_) {
      Param& p = net_.params[pp.index];
      p.value = number(pp.value);
      if (pp.lo) {
        const double lo = number(*pp.lo);
        const double hi = number(*pp.hi);
        if (lo > hi)
          fail(pp.lo->line, pp.lo->text.column,
               "lower bound " + show(lo) + " of '" + p.name + "' is above its upper bound " + show(hi));
        if (p.value < lo || p.value > hi)
          fail(pp.value.line, pp.value.text.column,
               "default " + show(p.value) + " of '" + p.name + "' is outside its bounds [" + show(lo) + ", " +
                   show(hi) + "]");
        p.lo = lo;
        p.hi = hi;
      }
    }
    for (const Param& p : net_.params) defaults_[p.symbol] = GiNaC::numeric(p.value);
    for (const PendingElement& pe : pending_elements_) {
      Element& e = net_.elements[pe.index];
      const GiNaC::ex value = parse(pe.expr);
      if (e.kind == ElementKind::Admittance) {
        // Y(s) itself is the law; its realisation is derive()'s (admittance_element.cpp).
        e.law = value;
        e.coefficient_loc = SourceLoc{net_.file, pe.expr.line, pe.expr.text.column};
        detail::check_admittance_law(e.name, e.law, net_.s, e.coefficient_loc);
      } else if (pe.law) {
        e.law = value;
      } else {
        e.coefficient = value;
        e.coefficient_loc = SourceLoc{net_.file, pe.expr.line, pe.expr.text.column};
        e.law = e.kind == ElementKind::Spring ? value * net_.x : e.kind == ElementKind::Damper ? value * net_.v : value;
        check_coefficient(e, pe);
      }
    }
    for (const PendingLever& pl : pending_levers_) check_ratio(net_.levers[pl.index], pl);
    for (const PendingBody& pb : pending_bodies_) {
      Body& b = net_.bodies[pb.index];
      b.m = parse(pb.m);
      b.m_loc = SourceLoc{net_.file, pb.m.line, pb.m.text.column};
      b.iy = parse(pb.iy);
      b.iy_loc = SourceLoc{net_.file, pb.iy.line, pb.iy.text.column};
      if (pb.ix) b.ix = parse(*pb.ix), b.ix_loc = SourceLoc{net_.file, pb.ix->line, pb.ix->text.column};
    }
    for (const PendingPoint& pp : pending_points_) {
      BodyPoint& p = net_.points[pp.index];
      p.x = parse(pp.x);
      p.y = pp.y ? parse(*pp.y) : GiNaC::ex(0);
    }
    detail::check_body_values(net_, defaults_);
    for (const auto& [k, pe] : pending_delays_) delay(net_.roads[k], pe);
    for (const auto& [k, pe] : pending_intensities_) intensity(net_.forces[k], pe);
    for (const PendingOutput& po : pending_outputs_) net_.outputs[po.index].expr = parse(po.expr);
    for (const PendingProblem& pp : pending_problem_)
      detail::parse_problem_statement(net_, pp.keyword, pp.text.text, pp.line, pp.text.column, param_table_);
  }

  /// A value of an input's expression at the defaults (and, for a delay, at the default speed of
  /// docs/road.md, 20 m/s), for the checks of delay() and intensity().
  double at_defaults(const GiNaC::ex& e, const PendingExpr& pe, const std::string& what) {
    GiNaC::ex value;
    try {
      value = e.subs(defaults_, GiNaC::subs_options::no_pattern).subs(net_.speed == 20).evalf();
    } catch (const std::exception& ex) {
      fail(pe.line, pe.text.column, "cannot evaluate " + what + " at the parameters' defaults: " + ex.what());
    }
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real())
      fail(pe.line, pe.text.column, what + " is not a real number at the parameters' defaults");
    return GiNaC::ex_to<GiNaC::numeric>(value).to_double();
  }

  // A delay may use `speed` (the vehicle speed); it must not be negative (a road cannot lead the
  // profile: the front wheel is the one with delay 0).
  void delay(RoadInput& r, const PendingExpr& pe) {
    if (param_table_.count("speed"))
      fail(pe.line, pe.text.column,
           "a parameter is named 'speed', which in a road's delay is the vehicle speed; rename the parameter");
    std::map<std::string, GiNaC::symbol> table = param_table_;
    table.emplace("speed", net_.speed);
    detail::ExprEnv env;
    env.context = pe.context;
    env.file = net_.file;
    env.line = pe.line;
    env.column = pe.text.column;
    env.params = &table;
    env.x = &net_.x;
    env.v = &net_.v;
    env.s = &net_.s;
    r.delay = detail::parse_expression(pe.text.text, env);
    const double d = at_defaults(*r.delay, pe, "the delay of road '" + r.node + "'");
    if (!(d >= 0) || !std::isfinite(d))
      fail(pe.line, pe.text.column,
           "the delay of road '" + r.node + "' is " + show(d) +
               " s at the parameters' defaults and speed 20 m/s; a delay must be finite and not negative");
  }

  void intensity(ForceInput& f, const PendingExpr& pe) {
    if (pe.text.text.find("speed") != std::string::npos && !param_table_.count("speed")) {
      // `speed` is the vehicle speed only in a road's delay; say so rather than "unknown name".
      for (size_t i = pe.text.text.find("speed"); i != std::string::npos; i = pe.text.text.find("speed", i + 1)) {
        const bool before =
            i == 0 || !(std::isalnum(static_cast<unsigned char>(pe.text.text[i - 1])) || pe.text.text[i - 1] == '_');
        const size_t e = i + 5;
        const bool after = e >= pe.text.text.size() ||
                           !(std::isalnum(static_cast<unsigned char>(pe.text.text[e])) || pe.text.text[e] == '_');
        if (before && after)
          fail(pe.line, pe.text.column + static_cast<int>(i),
               "'speed' (the vehicle speed) may be used only in a road's delay, not in the intensity of force '" +
                   f.name + "'");
      }
    }
    f.intensity = parse(pe);
    const double v = at_defaults(f.intensity, pe, "the intensity of force '" + f.name + "'");
    if (!(v > 0) || !std::isfinite(v))
      fail(pe.line, pe.text.column,
           "the intensity of force '" + f.name + "' is " + show(v) +
               " N²·s at the parameters' defaults; it must be positive and finite");
  }

  static std::string show(double d) {
    std::ostringstream o;
    o << d;
    return o.str();
  }

  const std::string& text_;
  detail::IncludeChain& chain_;
  Network net_;
  SourceLoc port_a_loc_, port_b_loc_;
  std::map<std::string, int> prefix_line_;
  std::vector<PendingParam> pending_params_;
  std::vector<PendingElement> pending_elements_;
  struct PendingProblem {
    std::string keyword;
    Piece text;
    int line = 0;
  };
  std::vector<PendingProblem> pending_problem_;
  std::vector<PendingOutput> pending_outputs_;
  std::vector<PendingLever> pending_levers_;
  std::vector<PendingBody> pending_bodies_;
  std::vector<PendingPoint> pending_points_;
  std::map<std::string, int> body_axes_, point_line_;
  std::vector<std::pair<size_t, PendingExpr>> pending_delays_, pending_intensities_;
  std::vector<std::pair<std::string, SourceLoc>> masses_at_;
  std::map<std::string, GiNaC::symbol> param_table_;
  std::set<std::string> node_set_;
  std::map<std::string, int> param_line_, element_line_, output_line_;
  GiNaC::exmap defaults_;
};

}  // namespace

namespace detail {

Network parse_network_in(const std::string& text, const std::string& file, IncludeChain& chain) {
  // A UTF-8 byte-order mark (what some Windows editors put first) is not part of the text: without
  // this, line 1 read as an unknown statement '\xEF\xBB\xBFnetwork'. Columns count from after it, as
  // an editor shows them.
  static const std::string kBom = "\xEF\xBB\xBF";
  if (text.compare(0, kBom.size(), kBom) == 0) return FileReader(text.substr(kBom.size()), file, chain).run();
  return FileReader(text, file, chain).run();
}

}  // namespace detail

Network parse_network(const std::string& text, const std::string& file) {
  detail::IncludeChain chain{{detail::canonical_path(file)}, {file}};
  return detail::parse_network_in(text, file, chain);
}

std::string read_network_file(const std::string& path) {
  // An ifstream opens a directory on POSIX and reads nothing: it would look like an empty file.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(SourceLoc{path, 0, 0}, "is a directory, not a network file");
  if (!std::filesystem::exists(path, ec)) throw Error(SourceLoc{path, 0, 0}, "cannot open the network file");
  try {
    // A regular file of at most 16 MiB: `isd rms /dev/zero` must not read until memory runs out.
    return support::read_input_file(path);
  } catch (const support::BadInputFile& e) {
    throw Error(SourceLoc{path, 0, 0}, e.what());
  }
}

Network parse_network_file(const std::string& path) { return parse_network(read_network_file(path), path); }

}  // namespace isd::synth
