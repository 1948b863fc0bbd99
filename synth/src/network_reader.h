// synth/src/network_reader.h — the reader of one network file (internal; docs/network-format.md).
//
// A file is read in two passes. The first (network.cpp) reads every statement's head: names, nodes
// and where each expression lies, so that expressions may name parameters, nodes and elements
// declared further down. The second (network_check.cpp) parses the expressions and checks values and
// structure. A `use` statement needs its part before the first pass can go on (the file's
// expressions may name the part's nodes, elements and parameters): advance() then stops and hands
// the request to the composition's work-list (network_compose.cpp), which reads the part with a
// reader of its own and gives it back with accept_part(). No reader ever calls another, so the depth
// of `use` nesting costs heap, not stack.
#pragma once

#include "isd/synth/network.h"

#include "expression.h"
#include "units.h"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace isd::synth::detail {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// Whether `s` is a name: `[A-Za-z_][A-Za-z0-9_]*` (network.cpp).
bool valid_name(const std::string& s);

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
  PendingExpr() = default;
  PendingExpr(Piece t, int l, detail::ExprContext c = detail::ExprContext::Coefficient)
      : text(std::move(t)), line(l), context(c) {}
  Piece text;
  int line = 0;
  detail::ExprContext context = detail::ExprContext::Coefficient;
  std::optional<detail::Unit> unit;  ///< a trailing SI unit split off `text` (units.h)
  int unit_column = 0;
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
  std::optional<PendingExpr> weight;  ///< `weight = W` (context Admittance: rational in s)
};

struct PendingProblem {
  std::string keyword;
  Piece text;
  int line = 0;
};

/// What a `use` statement asks for, once its head is read and its file found.
struct PartRequest {
  std::string path;       ///< the part's file, as resolved (relative to the using file)
  std::string canonical;  ///< its comparison key (canonical_path())
  SourceLoc file_loc;     ///< where FILE is written
};

/// The inputs of network_inputs.cpp: the Input of every `road` and `force` statement; one `input`
/// statement (its text after the keyword, starting at `column`; table files relative to
/// `base_dir`); the slots of the inputs and their cross-checks (one quantity per node, `same`).
void shorthand_inputs(Network& net);
void read_input_statement(Network& net, const std::string& text, int column, const std::string& file, int line,
                          const std::string& base_dir);
void resolve_inputs(Network& net);
/// The numerator and denominator of a rational H(s) (an input's shaping filter, an output's weight)
/// at `at_values`, ascending coefficients, den monic. Throws Error at `at` ("WHAT is …") when H is
/// not rational in s, zero, improper (then "(IMPROPER_NOTE)") or not Hurwitz ("(UNSTABLE_NOTE)").
void rational_filter(const GiNaC::ex& h, const GiNaC::symbol& s, const GiNaC::exmap& at_values, const SourceLoc& at,
                     const std::string& what, const std::string& improper_note, const std::string& unstable_note,
                     std::vector<double>& num, std::vector<double>& den);

class FileReader {
 public:
  /// `text` without a byte-order mark; `file` is the name used in messages.
  FileReader(std::string text, const std::string& file);

  /// Reads statements until the end of the first pass (returns nullopt) or until a `use` statement
  /// needs its part (returns the request; call accept_part() with the part, then advance() again).
  std::optional<PartRequest> advance();
  /// Flattens the part the last request asked for into this file's network (`use` continued).
  void accept_part(Network part);
  /// The second pass and the whole-file checks; the reader is spent afterwards.
  Network finish();

  /// The pending `use`: its NAME and where the statement stands (for "in part … used here" notes).
  const std::string& use_name() const { return use_.name.text; }
  const SourceLoc& use_loc() const { return use_.at; }
  const std::string& use_file() const { return use_.file.text; }
  const std::string& file() const { return net_.file; }

  [[noreturn]] void fail(int line, int col, const std::string& message) const;

 private:
  /// A `use` whose part is being read.
  struct PendingUse {
    Piece name, file, a, b;
    int line = 0;
    SourceLoc at;  ///< the statement
    std::vector<std::pair<Piece, Piece>> values;
  };

  void check_encoding() const;
  void first_pass();
  void statement(LineCursor& cur, int line, bool seen_any);
  Piece need_name(LineCursor& cur, const std::string& kw, const std::string& what, bool stop_at_equals = false);
  void end_of_statement(LineCursor& cur, const std::string& kw);
  void need_equals(LineCursor& cur, const std::string& kw);
  Piece need_expr(LineCursor& cur, const std::string& kw, const std::string& what);
  void param(LineCursor& cur, int line);
  void road(LineCursor& cur, int line);
  void force(LineCursor& cur, int line);
  void note_node(const Piece& node);
  void element(LineCursor& cur, int line, const Piece& kw);
  void lever(LineCursor& cur, int line, const Piece& kw);
  std::map<std::string, PendingExpr> keyed(LineCursor& cur, int line, const std::string& kw,
                                           const std::vector<std::string>& required,
                                           const std::vector<std::string>& allowed);
  void body(LineCursor& cur, int line, const Piece& kw);
  void point(LineCursor& cur, int line, const Piece& kw);
  void output(LineCursor& cur, int line);
  void port(LineCursor& cur, const Piece& kw);
  Piece prefix_name(LineCursor& cur, int line, const Piece& kw);
  void slot(LineCursor& cur, int line, const Piece& kw);
  void use(LineCursor& cur, int line, const Piece& kw);
  void finish_structure();
  void check_coefficient(const Element& e, const PendingElement& pe);
  ExprEnv plain_env(const PendingExpr& pe, const std::map<std::string, GiNaC::symbol>& params) const;
  GiNaC::ex parse(const PendingExpr& pe);
  double number(const PendingExpr& pe);
  /// Splits a trailing unit off `pe` (units.h); a malformed one fails at its column.
  void take_unit(PendingExpr& pe) const;
  /// The value of `pe` with its unit applied (exact: units are powers of ten).
  GiNaC::ex parse_with_unit(const PendingExpr& pe);
  /// Fails unless a unit given with `pe` (or the unit of the bare parameter it is) is `want`.
  void check_dimension(const PendingExpr& pe, const GiNaC::ex& value, const detail::Dimension& want,
                       const std::string& what);
  /// The unit each parameter's value or bounds were given in, by parameter symbol.
  std::map<std::string, std::pair<detail::Dimension, SourceLoc>> param_dims_;
  void second_pass();
  double at_defaults(const GiNaC::ex& e, const PendingExpr& pe, const std::string& what);
  void delay(RoadInput& r, const PendingExpr& pe);
  void intensity(ForceInput& f, const PendingExpr& pe);
  void check_ratio(Lever& lv, const PendingLever& pl);
  /// The weight W of output `o` (docs/weightings.md): a named weighting, or a proper rational
  /// function of s, stable at the defaults (network_weights.cpp).
  void weight(Output& o, const PendingExpr& pe);
  static std::string show(double d);
  void set_part_defaults(Network& part);

  std::string text_;
  Network net_;
  size_t pos_ = 0;  ///< the first pass's position in text_, and its line
  int line_ = 0;
  bool any_ = false;  ///< a statement has been read
  bool done_ = false;
  std::optional<PartRequest> request_;
  PendingUse use_;
  SourceLoc port_a_loc_, port_b_loc_;
  std::map<std::string, int> prefix_line_;
  std::vector<PendingParam> pending_params_;
  std::vector<PendingElement> pending_elements_;
  std::vector<PendingProblem> pending_problem_;
  std::vector<PendingOutput> pending_outputs_;
  std::vector<PendingLever> pending_levers_;
  std::vector<PendingBody> pending_bodies_;
  std::vector<PendingPoint> pending_points_;
  std::vector<std::pair<Piece, int>> pending_inputs_;  ///< `input` statements: the text after the keyword, line
  std::map<std::string, int> body_axes_, point_line_;
  std::vector<std::pair<size_t, PendingExpr>> pending_delays_, pending_intensities_;
  std::vector<std::pair<std::string, SourceLoc>> masses_at_;
  std::map<std::string, GiNaC::symbol> param_table_;
  std::set<std::string> node_set_;
  std::map<std::string, int> param_line_, element_line_, output_line_;
  GiNaC::exmap defaults_;
};

}  // namespace isd::synth::detail
