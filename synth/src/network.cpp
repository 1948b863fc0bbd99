// synth/src/network.cpp — the network-file reader's first pass: every statement's head
// (network_reader.h, docs/network-format.md).
//
// The whole text is checked for NUL bytes and invalid UTF-8 first, and every step is linear in the
// length of the text. The expressions wait for the second pass (network_check.cpp); a `use` hands its
// part to the composition's work-list (network_compose.cpp).
#include "network_reader.h"

#include "bodies.h"
#include "compose_internal.h"
#include "isd/synth/compose.h"
#include "isd/support/nearest.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace isd::synth::detail {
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

}  // namespace

bool valid_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

namespace {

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
  if (kw == "input") return "input NAME NODE QUANTITY KIND [KEY = EXPR]...";
  if (kw == "objective") return "objective NAME = EXPR";
  if (kw == "constraint") return "constraint EXPR <= EXPR  or  constraint EXPR >= EXPR";
  if (kw == "baseline") return "baseline FILE";
  if (kw == "port") return "port A B";
  if (kw == "use") return "use NAME FILE A B [PARAM = NUMBER ...]";
  if (kw == "slot") return "slot NAME A B";
  if (kw == "body") return "body NAME m = EXPR Iy = EXPR [Ix = EXPR]";
  if (kw == "point") return "point NODE BODY x = EXPR [y = EXPR]";
  return "output NAME = EXPR [weight = W]";
}

/// Every statement keyword, in the order the "unknown statement" message lists them.
const char* const kStatements[] = {"network", "param",     "mass",       "spring",   "damper", "inerter", "admittance",
                                   "lever",   "body",      "point",      "road",     "port",   "use",     "slot",
                                   "output",  "objective", "constraint", "baseline", "force",  "input"};

/// "network, param, …, constraint or baseline".
std::string statement_list() {
  std::string out;
  const size_t n = std::size(kStatements);
  for (size_t i = 0; i < n; ++i) out += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string(kStatements[i]);
  return out;
}

}  // namespace

FileReader::FileReader(std::string text, const std::string& file) : text_(std::move(text)) {
  net_.file = file;
  net_.sources.push_back(SourceText{net_.file, text_});
  check_encoding();
}

void FileReader::fail(int line, int col, const std::string& message) const {
  throw Error(SourceLoc{net_.file, line, col}, message);
}

void FileReader::check_encoding() const {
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

std::optional<PartRequest> FileReader::advance() {
  if (request_) throw std::logic_error("FileReader::advance: the part of the last 'use' was not given");
  while (!done_) {
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    ++line_;
    std::string content = text_.substr(pos_, end - pos_);
    const size_t hash = content.find('#');
    if (hash != std::string::npos) content.resize(hash);
    if (end == text_.size())
      done_ = true;
    else
      pos_ = end + 1;
    LineCursor cur(net_.file, line_, content);
    if (!cur.at_end()) {
      statement(cur, line_, any_);
      any_ = true;
      if (request_) return request_;  // a `use`: its part first, then the rest of this file
    }
  }
  if (!any_) fail(1, 1, "empty network file (expected 'network NAME')");
  return std::nullopt;
}

void FileReader::statement(LineCursor& cur, int line, bool seen_any) {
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
      cur.fail(kw.column, "a second 'network' statement (the first is at line " + std::to_string(net_.loc.line) + ")");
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
  } else if (kw.text == "input") {
    // Read after the second pass (its keys name parameters): network_inputs.cpp.
    Piece rest = cur.rest();
    if (rest.text.empty())
      cur.fail(rest.column, "'input' is missing NAME (expected '" + std::string(usage("input")) + "')");
    pending_inputs_.push_back({rest, line});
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

Piece FileReader::need_name(LineCursor& cur, const std::string& kw, const std::string& what, bool stop_at_equals) {
  const Piece p = stop_at_equals ? cur.name() : cur.word();
  if (p.text.empty()) cur.fail(p.column, "'" + kw + "' is missing " + what + " (expected '" + usage(kw) + "')");
  if (!valid_name(p.text))
    cur.fail(p.column, "invalid name '" + p.text + "' (names are letters, digits and '_', not starting with a digit)");
  return p;
}

void FileReader::end_of_statement(LineCursor& cur, const std::string& kw) {
  if (cur.at_end()) return;
  const Piece extra = cur.word();
  cur.fail(extra.column, "unexpected '" + extra.text + "' after '" + usage(kw) + "'");
}

void FileReader::need_equals(LineCursor& cur, const std::string& kw) {
  cur.skip_space();
  const int col = cur.column();
  if (!cur.accept('=')) {
    if (cur.at_end()) cur.fail(col, "'" + kw + "' is missing '=' (expected '" + usage(kw) + "')");
    cur.fail(col, "expected '=' (expected '" + std::string(usage(kw)) + "')");
  }
}

Piece FileReader::need_expr(LineCursor& cur, const std::string& kw, const std::string& what) {
  const Piece e = cur.rest();
  if (e.text.empty()) cur.fail(e.column, "'" + kw + "' is missing " + what + " (expected '" + usage(kw) + "')");
  return e;
}

void FileReader::param(LineCursor& cur, int line) {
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
  take_unit(pp.value);
  if (pp.lo) take_unit(*pp.lo), take_unit(*pp.hi);
  Param p;
  p.name = name.text;
  p.symbol = GiNaC::symbol(name.text);
  p.loc = cur.loc(name.column);
  net_.params.push_back(std::move(p));
  pending_params_.push_back(std::move(pp));
}

// `road NODE [delay = EXPR] [track = NAME]`, the two clauses in either order.
void FileReader::road(LineCursor& cur, int line) {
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
void FileReader::force(LineCursor& cur, int line) {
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

void FileReader::note_node(const Piece& node) {
  if (node_set_.insert(node.text).second) net_.nodes.push_back(node.text);
}

void FileReader::element(LineCursor& cur, int line, const Piece& kw) {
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
    take_unit(pe.expr);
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
      cur.fail(which.column, "expected '" + std::string(coef) + " =" + (law_allowed ? "' or 'F =" : "") + "', found '" +
                                 which.text + "' (expected '" + usage(kw.text) + "')");
    }
    need_equals(cur, kw.text);
    const detail::ExprContext ctx = e.kind == ElementKind::Admittance ? detail::ExprContext::Admittance
                                    : !pe.law                         ? detail::ExprContext::Coefficient
                                    : e.kind == ElementKind::Spring   ? detail::ExprContext::SpringLaw
                                                                      : detail::ExprContext::DamperLaw;
    pe.expr = {need_expr(cur, kw.text, "EXPR"), line, ctx};
    if (ctx == detail::ExprContext::Coefficient) take_unit(pe.expr);
  }
  net_.elements.push_back(std::move(e));
  pending_elements_.push_back(std::move(pe));
}

// `lever NAME A B C D ratio = EXPR`. Its name shares the elements' name space (force(NAME) is the
// C–D side force); its nodes are introduced like elements' nodes.
void FileReader::lever(LineCursor& cur, int line, const Piece& kw) {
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
std::map<std::string, PendingExpr> FileReader::keyed(LineCursor& cur, int line, const std::string& kw,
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
void FileReader::body(LineCursor& cur, int line, const Piece& kw) {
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
void FileReader::point(LineCursor& cur, int line, const Piece& kw) {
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

void FileReader::output(LineCursor& cur, int line) {
  const Piece name = need_name(cur, "output", "NAME", true);
  if (auto it = output_line_.find(name.text); it != output_line_.end())
    cur.fail(name.column,
             "duplicate output '" + name.text + "' (first defined at line " + std::to_string(it->second) + ")");
  output_line_.emplace(name.text, line);
  need_equals(cur, "output");
  const Piece rest = need_expr(cur, "output", "EXPR");
  PendingOutput po{net_.outputs.size(), {rest, line, detail::ExprContext::Output}, std::nullopt};
  // `weight = W` after EXPR (expressions hold no '='): the word before the first '=' is its key.
  if (const size_t eq = rest.text.find('='); eq != std::string::npos) {
    size_t end = eq;
    while (end > 0 && detail::is_space(rest.text[end - 1])) --end;
    size_t start = end;
    while (start > 0 && (std::isalnum(static_cast<unsigned char>(rest.text[start - 1])) || rest.text[start - 1] == '_'))
      --start;
    const int key_column = rest.column + static_cast<int>(start);
    const std::string key = rest.text.substr(start, end - start);
    if (key != "weight")
      cur.fail(key.empty() ? rest.column + static_cast<int>(eq) : key_column,
               (key.empty() ? std::string("unexpected '='") : "unexpected '" + key + " ='") +
                   " in 'output' (expected '" + usage("output") + "')" +
                   (key.empty() ? "" : support::suggestion(key, {"weight"})));
    std::string expr = rest.text.substr(0, start);
    while (!expr.empty() && detail::is_space(expr.back())) expr.pop_back();
    if (expr.empty())
      cur.fail(rest.column, "'output' is missing EXPR (expected '" + std::string(usage("output")) + "')");
    size_t w = eq + 1;
    while (w < rest.text.size() && detail::is_space(rest.text[w])) ++w;
    if (w >= rest.text.size())
      cur.fail(rest.column + static_cast<int>(rest.text.size()),
               "'weight =' is missing W (a rational expression in s, or one of Wk Wd Wb Wc We Wf Wj Wm)");
    if (const size_t again = rest.text.find('=', w); again != std::string::npos)
      cur.fail(rest.column + static_cast<int>(again), "unexpected '=' (an output takes one 'weight = W')");
    po.expr.text.text = expr;
    po.weight = PendingExpr{Piece{rest.text.substr(w), rest.column + static_cast<int>(w)}, line,
                            detail::ExprContext::Admittance};
  }
  Output o;
  o.name = name.text;
  o.loc = cur.loc(name.column);
  net_.outputs.push_back(std::move(o));
  pending_outputs_.push_back(std::move(po));
}

// `port A B`: the file is a one-port between A and B (checked against the nodes at the end).
void FileReader::port(LineCursor& cur, const Piece& kw) {
  const Piece a = need_name(cur, kw.text, "A");
  const Piece b = need_name(cur, kw.text, "B");
  end_of_statement(cur, kw.text);
  if (!net_.port_a.empty())
    cur.fail(kw.column, "a second 'port' statement (the first is at line " + std::to_string(net_.port_loc.line) + ")");
  if (a.text == b.text) cur.fail(b.column, "the port's two nodes must differ (both are '" + a.text + "')");
  net_.port_a = a.text;
  net_.port_b = b.text;
  net_.port_loc = cur.loc(kw.column);
  port_a_loc_ = cur.loc(a.column);
  port_b_loc_ = cur.loc(b.column);
}

// The name of a `use` or `slot`: the prefix of everything it brings, so unique among them.
Piece FileReader::prefix_name(LineCursor& cur, int line, const Piece& kw) {
  const Piece name = need_name(cur, kw.text, "NAME");
  if (auto it = prefix_line_.find(name.text); it != prefix_line_.end())
    cur.fail(name.column, "duplicate name '" + name.text + "' (a 'use' or 'slot' of that name is at line " +
                              std::to_string(it->second) + ")");
  prefix_line_.emplace(name.text, line);
  return name;
}

// `slot NAME A B`: an empty one-port, filled later (compose.h fill_slot, --fill).
void FileReader::slot(LineCursor& cur, int line, const Piece& kw) {
  const Piece name = prefix_name(cur, line, kw);
  const Piece a = need_name(cur, kw.text, "A");
  const Piece b = need_name(cur, kw.text, "B");
  end_of_statement(cur, kw.text);
  if (a.text == b.text) cur.fail(b.column, "slot '" + name.text + "' connects node '" + a.text + "' to itself");
  note_node(a);
  note_node(b);
  net_.slots.push_back(Slot{name.text, a.text, b.text, cur.loc(kw.column)});
}

// `use NAME FILE A B`: the part is read and flattened before the first pass goes on (accept_part()),
// so that the expressions of this file may name its nodes, elements and parameters (NAME.x).
void FileReader::use(LineCursor& cur, int line, const Piece& kw) {
  const Piece name = prefix_name(cur, line, kw);
  const Piece file = cur.word();
  if (file.text.empty()) cur.fail(file.column, "'use' is missing FILE (expected '" + std::string(usage("use")) + "')");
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
  const std::string path = resolve_part(file.text, std::filesystem::path(net_.file).parent_path().string(), &searched);
  if (path.empty())
    cur.fail(file.column, "no part file '" + file.text + "' (a path relative to this file, or a shipped part in " +
                              "parts/); looked for:" + searched);
  // The part is read by the composition's work-list (network_compose.cpp), which checks for a cycle
  // and the limits, and hands it back to accept_part().
  use_ = PendingUse{name, file, a, b, line, cur.loc(kw.column), std::move(values)};
  request_ = PartRequest{path, canonical_path(path), cur.loc(file.column)};
}

}  // namespace isd::synth::detail
