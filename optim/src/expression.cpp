// The stack machine of isd/optim/expression.h: value, forward-mode gradient, validation, builders.
#include "isd/optim/expression.h"

#include <cmath>
#include <stdexcept>

namespace isd::optim {

namespace {

// Apply a one-operand function; also its derivative in *d (when not null).
double unary(ExprOp op, double a, double* d) {
  double v = NAN, dv = NAN;
  switch (op) {
    case ExprOp::Exp:
      v = std::exp(a), dv = v;
      break;
    case ExprOp::Log:
      v = std::log(a), dv = 1.0 / a;
      break;
    case ExprOp::Sin:
      v = std::sin(a), dv = std::cos(a);
      break;
    case ExprOp::Cos:
      v = std::cos(a), dv = -std::sin(a);
      break;
    case ExprOp::Tanh:
      v = std::tanh(a), dv = 1.0 - v * v;
      break;
    case ExprOp::Atan:
      v = std::atan(a), dv = 1.0 / (1.0 + a * a);
      break;
    case ExprOp::Sqrt:
      v = std::sqrt(a), dv = 0.5 / v;
      break;
    case ExprOp::Abs:
      v = std::fabs(a), dv = a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0;
      break;
    default:
      break;
  }
  if (d != nullptr) *d = dv;
  return v;
}

bool is_unary(ExprOp op) { return op >= ExprOp::Exp; }

}  // namespace

void ExprProgram::validate(int n_slots) const {
  long depth = 0;
  for (const ExprInstr& in : code) {
    switch (in.op) {
      case ExprOp::Number:
        ++depth;
        break;
      case ExprOp::Load:
        if (in.arg < 0 || in.arg >= n_slots) throw std::invalid_argument("expression program: slot out of range");
        ++depth;
        break;
      case ExprOp::Add:
      case ExprOp::Mul:
        if (in.arg < 1 || in.arg > depth) throw std::invalid_argument("expression program: bad operand count");
        depth -= in.arg - 1;
        break;
      case ExprOp::Pow:
      case ExprOp::Div:
        if (depth < 2) throw std::invalid_argument("expression program: power and quotient need two operands");
        --depth;
        break;
      default:
        if (!is_unary(in.op) || depth < 1) throw std::invalid_argument("expression program: bad function");
    }
  }
  if (depth != 1) throw std::invalid_argument("expression program does not leave exactly one value");
}

double ExprProgram::eval(const double* slots, int n_slots) const {
  std::vector<double> st;
  st.reserve(code.size());
  for (const ExprInstr& in : code) {
    switch (in.op) {
      case ExprOp::Number:
        st.push_back(in.value);
        break;
      case ExprOp::Load:
        if (in.arg < 0 || in.arg >= n_slots) return NAN;
        st.push_back(slots[in.arg]);
        break;
      case ExprOp::Add:
      case ExprOp::Mul: {
        if (in.arg < 1 || static_cast<size_t>(in.arg) > st.size()) return NAN;
        const size_t base = st.size() - static_cast<size_t>(in.arg);
        double acc = st[base];
        for (size_t k = base + 1; k < st.size(); ++k) acc = in.op == ExprOp::Add ? acc + st[k] : acc * st[k];
        st.resize(base);
        st.push_back(acc);
        break;
      }
      case ExprOp::Pow:
      case ExprOp::Div: {
        if (st.size() < 2) return NAN;
        const double e = st.back();
        st.pop_back();
        st.back() = in.op == ExprOp::Pow ? std::pow(st.back(), e) : st.back() / e;
        break;
      }
      default:
        if (st.empty() || !is_unary(in.op)) return NAN;
        st.back() = unary(in.op, st.back(), nullptr);
    }
  }
  return st.size() == 1 ? st[0] : NAN;
}

double ExprProgram::eval_gradient(const double* slots, int n_slots, std::vector<double>& grad) const {
  const size_t n = static_cast<size_t>(std::max(n_slots, 0));
  std::vector<double> st;
  std::vector<std::vector<double>> gs;  // gradient of each stack entry
  grad.assign(n, NAN);
  for (const ExprInstr& in : code) {
    switch (in.op) {
      case ExprOp::Number:
        st.push_back(in.value);
        gs.emplace_back(n, 0.0);
        break;
      case ExprOp::Load:
        if (in.arg < 0 || in.arg >= n_slots) return NAN;
        st.push_back(slots[in.arg]);
        gs.emplace_back(n, 0.0);
        gs.back()[static_cast<size_t>(in.arg)] = 1.0;
        break;
      case ExprOp::Add:
      case ExprOp::Mul: {
        if (in.arg < 1 || static_cast<size_t>(in.arg) > st.size()) return NAN;
        const size_t base = st.size() - static_cast<size_t>(in.arg);
        double v = st[base];
        std::vector<double> g = gs[base];
        for (size_t k = base + 1; k < st.size(); ++k) {
          for (size_t i = 0; i < n; ++i) g[i] = in.op == ExprOp::Add ? g[i] + gs[k][i] : g[i] * st[k] + v * gs[k][i];
          v = in.op == ExprOp::Add ? v + st[k] : v * st[k];
        }
        st.resize(base);
        gs.resize(base);
        st.push_back(v);
        gs.push_back(std::move(g));
        break;
      }
      case ExprOp::Div: {
        if (st.size() < 2) return NAN;
        const double q = st.back(), a = st[st.size() - 2];
        const std::vector<double> gq = gs.back();
        st.pop_back();
        gs.pop_back();
        for (size_t i = 0; i < n; ++i) gs.back()[i] = (gs.back()[i] * q - a * gq[i]) / (q * q);
        st.back() = a / q;
        break;
      }
      case ExprOp::Pow: {
        if (st.size() < 2) return NAN;
        const double e = st.back(), b = st[st.size() - 2];
        const std::vector<double> ge = gs.back();
        st.pop_back();
        gs.pop_back();
        const double v = std::pow(b, e);
        // d(b^e) = e·b^(e−1)·db + b^e·log(b)·de; the second term only where e varies.
        const double db = e == 0.0 ? 0.0 : e * std::pow(b, e - 1.0);
        bool e_varies = false;
        for (double x : ge) e_varies = e_varies || x != 0.0;
        const double de = e_varies ? v * std::log(b) : 0.0;
        for (size_t i = 0; i < n; ++i) gs.back()[i] = db * gs.back()[i] + (e_varies ? de * ge[i] : 0.0);
        st.back() = v;
        break;
      }
      default: {
        if (st.empty() || !is_unary(in.op)) return NAN;
        double d = 0.0;
        st.back() = unary(in.op, st.back(), &d);
        for (double& x : gs.back()) x *= d;
      }
    }
  }
  if (st.size() != 1) return NAN;
  grad = gs[0];
  return st[0];
}

std::vector<double> CompiledExpr::slots(const std::vector<double>& params, const std::vector<double>& rms,
                                        const std::vector<double>& baseline,
                                        const std::vector<std::vector<double>>& input_variance,
                                        const std::vector<std::pair<int, std::vector<double>>>& hinf,
                                        const std::vector<std::vector<double>>& time_domain) const {
  std::vector<double> s(refs.size(), NAN);
  for (size_t i = 0; i < refs.size(); ++i) {
    const ExprRef& r = refs[i];
    const int k = r.index;
    if (r.time_domain()) {
      const size_t m = r.kind == ExprRef::Peak ? 0 : r.kind == ExprRef::Vdv ? 1 : 2;
      if (m < time_domain.size() && k >= 0 && static_cast<size_t>(k) < time_domain[m].size())
        s[i] = time_domain[m][static_cast<size_t>(k)];
      continue;
    }
    if (r.kind == ExprRef::Hinf) {
      const int channel = r.inputs.empty() ? -1 : r.inputs.front();
      for (const auto& [c, values] : hinf)
        if (c == channel && k >= 0 && static_cast<size_t>(k) < values.size()) s[i] = values[static_cast<size_t>(k)];
      continue;
    }
    if (r.kind == ExprRef::Rms && !r.inputs.empty()) {
      // Independent inputs: their variances add, so the RMS due to some of them is √Σ.
      double var = 0.0;
      for (int c : r.inputs) {
        const bool have = c >= 0 && static_cast<size_t>(c) < input_variance.size() && k >= 0 &&
                          static_cast<size_t>(k) < input_variance[static_cast<size_t>(c)].size();
        var += have ? input_variance[static_cast<size_t>(c)][static_cast<size_t>(k)] : NAN;
      }
      s[i] = std::sqrt(var);
      continue;
    }
    const auto& from = r.kind == ExprRef::Param ? params : r.kind == ExprRef::Rms ? rms : baseline;
    if (k >= 0 && static_cast<size_t>(k) < from.size()) s[i] = from[static_cast<size_t>(k)];
  }
  return s;
}

bool CompiledExpr::uses_time_domain() const {
  for (const ExprRef& r : refs)
    if (r.time_domain()) return true;
  return false;
}

const char* ref_function(ExprRef::Kind kind) {
  switch (kind) {
    case ExprRef::Rms:
      return "rms";
    case ExprRef::Baseline:
      return "baseline";
    case ExprRef::Hinf:
      return "hinf";
    case ExprRef::Peak:
      return "peak";
    case ExprRef::Vdv:
      return "vdv";
    case ExprRef::MeanSquare:
      return "mean_square";
    case ExprRef::Param:
      break;
  }
  return "";
}

bool CompiledExpr::splits_inputs() const {
  for (const ExprRef& r : refs)
    if (r.kind == ExprRef::Rms && !r.inputs.empty()) return true;
  return false;
}

double CompiledExpr::eval(const std::vector<double>& s) const {
  return value.eval(s.data(), static_cast<int>(s.size()));
}

double CompiledExpr::eval_gradient(const std::vector<double>& s, std::vector<double>& grad) const {
  const int n = static_cast<int>(s.size());
  if (d.empty()) return value.eval_gradient(s.data(), n, grad);
  grad.assign(s.size(), NAN);
  for (size_t i = 0; i < d.size() && i < s.size(); ++i) grad[i] = d[i].eval(s.data(), n);
  return value.eval(s.data(), n);
}

void CompiledExpr::validate() const {
  const int n = static_cast<int>(refs.size());
  value.validate(n);
  if (!d.empty() && d.size() != refs.size())
    throw std::invalid_argument("expression '" + text + "': one derivative program per slot expected");
  for (const auto& p : d) p.validate(n);
}

namespace {

// Append b's program to a's, with b's slots renumbered into a's (refs merged by kind, index and inputs).
void append(CompiledExpr& a, const CompiledExpr& b) {
  std::vector<int> map(b.refs.size());
  for (size_t j = 0; j < b.refs.size(); ++j) {
    int at = -1;
    for (size_t i = 0; i < a.refs.size(); ++i)
      if (a.refs[i].kind == b.refs[j].kind && a.refs[i].index == b.refs[j].index &&
          a.refs[i].inputs == b.refs[j].inputs)
        at = static_cast<int>(i);
    if (at < 0) {
      at = static_cast<int>(a.refs.size());
      a.refs.push_back(b.refs[j]);
    }
    map[j] = at;
  }
  for (ExprInstr in : b.value.code) {
    if (in.op == ExprOp::Load) in.arg = map[static_cast<size_t>(in.arg)];
    a.value.code.push_back(in);
  }
}

}  // namespace

CompiledExpr expr_number(double v, const std::string& text) {
  CompiledExpr e;
  e.text = text;
  e.value.code.push_back({ExprOp::Number, 0, v});
  return e;
}

CompiledExpr expr_ref(const ExprRef& ref) {
  CompiledExpr e;
  e.text = ref.kind == ExprRef::Param ? ref.name : std::string(ref_function(ref.kind)) + "(" + ref.name + ")";
  e.refs.push_back(ref);
  e.value.code.push_back({ExprOp::Load, 0, 0.0});
  return e;
}

CompiledExpr expr_linear(const std::vector<double>& c, const std::vector<CompiledExpr>& a, const std::string& text) {
  if (c.size() != a.size() || a.empty()) throw std::invalid_argument("expr_linear: need as many coefficients as terms");
  CompiledExpr e;
  e.text = text;
  for (size_t i = 0; i < a.size(); ++i) {
    e.value.code.push_back({ExprOp::Number, 0, c[i]});
    append(e, a[i]);
    e.value.code.push_back({ExprOp::Mul, 2, 0.0});
  }
  e.value.code.push_back({ExprOp::Add, static_cast<int>(a.size()), 0.0});
  return e;
}

CompiledExpr expr_mul_pow(const CompiledExpr& a, const CompiledExpr& b, double p, const std::string& text) {
  CompiledExpr e;
  e.text = text;
  append(e, a);
  append(e, b);
  e.value.code.push_back({ExprOp::Number, 0, p});
  e.value.code.push_back({ExprOp::Pow, 0, 0.0});
  e.value.code.push_back({ExprOp::Mul, 2, 0.0});
  return e;
}

}  // namespace isd::optim
