// The flat tape of isd/synth/tape.h: GiNaC expressions → three-address instructions, evaluated
// with or without forward-mode derivatives.
#include "isd/synth/tape.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace isd::synth {
namespace {

using GiNaC::ex;

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  // splitmix64 of the running value and the next word: content only, no addresses.
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  h += 0x9e3779b97f4a7c15ULL;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}

std::uint64_t bits_of(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

double sign_of(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : v); }

}  // namespace

// A value with its sign outside: the register holds |value| up to the sign `neg`.
struct TapeRef {
  int reg;
  bool neg;
};

class TapeBuilder {
 public:
  TapeBuilder(Tape& t, const std::vector<GiNaC::symbol>& vars) : t_(t) {
    t_.n_vars_ = vars.size();
    for (size_t i = 0; i < vars.size(); ++i) {
      var_index_.emplace(vars[i], static_cast<int>(i));
      hash_.push_back(mix(1, i));
    }
  }

  int output(const ex& e) {
    const TapeRef r = from_ex(e);
    return materialise(r);
  }

 private:
  using Op = Tape::Op;

  int intern(Op op, int a, int b, double c = 0) {
    const auto key = std::make_tuple(static_cast<int>(op), a, b, bits_of(c));
    auto it = interned_.find(key);
    if (it != interned_.end()) return it->second;
    const int reg = static_cast<int>(t_.n_vars_ + t_.code_.size());
    t_.code_.push_back(Tape::Instr{op, a, b, c});
    std::uint64_t h = mix(static_cast<std::uint64_t>(op) + 16, op == Op::Const ? bits_of(c) : hash_[a]);
    if (op != Op::Const) h = mix(h, hash_[b]);
    hash_.push_back(h);
    interned_.emplace(key, reg);
    return reg;
  }
  int constant(double v) { return intern(Op::Const, 0, 0, v); }
  int unary(Op op, int a) { return intern(op, a, a); }
  int materialise(TapeRef r) { return r.neg ? unary(Op::Neg, r.reg) : r.reg; }

  // Operands in the order of their content hash (ties: the same register, so any order).
  void order(std::vector<TapeRef>& v) const {
    std::sort(v.begin(), v.end(), [&](const TapeRef& x, const TapeRef& y) {
      const std::uint64_t hx = hash_[x.reg], hy = hash_[y.reg];
      if (hx != hy) return hx < hy;
      return x.neg < y.neg;
    });
  }

  TapeRef sum(std::vector<TapeRef> terms) {
    order(terms);
    const bool flip = terms.front().neg;  // orient: the first term positive, the sign outside
    int acc = terms.front().reg;
    for (size_t i = 1; i < terms.size(); ++i)
      acc = intern((terms[i].neg != flip) ? Op::Sub : Op::Add, acc, terms[i].reg);
    return {acc, flip};
  }

  int product_of(std::vector<TapeRef>& factors, bool& neg) {
    order(factors);
    int acc = -1;
    for (const TapeRef& f : factors) {
      neg = neg != f.neg;
      acc = acc < 0 ? f.reg : intern(Op::Mul, acc, f.reg);
    }
    return acc;
  }

  TapeRef power_int(TapeRef base, long n) {  // n ≥ 1, by repeated squaring
    if (n == 1) return base;
    if (n % 2 == 0) {
      const TapeRef half = power_int(base, n / 2);
      return {intern(Op::Mul, half.reg, half.reg), false};
    }
    const TapeRef rest = power_int(base, n - 1);
    return {intern(Op::Mul, rest.reg, base.reg), base.neg};
  }

  TapeRef from_ex(const ex& e) {
    auto it = memo_.find(e);
    if (it != memo_.end()) return it->second;
    const TapeRef r = translate(e);
    memo_.emplace(e, r);
    return r;
  }

  TapeRef number(const GiNaC::numeric& n) {
    if (!n.is_real()) throw std::invalid_argument("tape: a complex number has no real value");
    const double v = n.to_double();
    return {constant(std::fabs(v)), std::signbit(v)};
  }

  TapeRef translate(const ex& e) {
    using namespace GiNaC;
    if (is_exactly_a<numeric>(e)) return number(ex_to<numeric>(e));
    if (is_exactly_a<symbol>(e)) {
      auto it = var_index_.find(e);
      if (it == var_index_.end())
        throw std::invalid_argument("tape: the expression uses the symbol '" + ex_to<symbol>(e).get_name() +
                                    "', which is not one of its variables");
      return {it->second, false};
    }
    if (is_a<GiNaC::constant>(e)) {
      const ex v = e.evalf();
      if (!is_exactly_a<numeric>(v)) throw std::invalid_argument("tape: a constant without a numeric value");
      return number(ex_to<numeric>(v));
    }
    if (is_exactly_a<add>(e)) {
      std::vector<TapeRef> terms;
      for (size_t i = 0; i < e.nops(); ++i) terms.push_back(from_ex(e.op(i)));
      return sum(std::move(terms));
    }
    if (is_exactly_a<mul>(e)) {
      std::vector<TapeRef> num, den;
      numeric coeff(1);
      for (size_t i = 0; i < e.nops(); ++i) {
        const ex& f = e.op(i);
        if (is_exactly_a<numeric>(f)) {
          coeff *= ex_to<numeric>(f);
        } else if (is_exactly_a<power>(f) && is_exactly_a<numeric>(f.op(1)) && ex_to<numeric>(f.op(1)).is_integer() &&
                   ex_to<numeric>(f.op(1)).is_negative()) {
          den.push_back(power_int(from_ex(f.op(0)), -ex_to<numeric>(f.op(1)).to_long()));
        } else {
          num.push_back(from_ex(f));
        }
      }
      bool neg = false;
      if (coeff.is_equal(numeric(-1)) && !num.empty())
        neg = true;  // −x·y: the sign outside, no multiplication by −1
      else if (!coeff.is_equal(numeric(1)) || num.empty())
        num.push_back(number(coeff));
      int top = product_of(num, neg);
      if (!den.empty()) top = intern(Op::Div, top, product_of(den, neg));
      return {top, neg};
    }
    if (is_exactly_a<power>(e)) {
      const ex& base = e.op(0);
      const ex& expo = e.op(1);
      if (is_exactly_a<numeric>(expo)) {
        const numeric& n = ex_to<numeric>(expo);
        if (n.is_integer() && n.is_positive()) return power_int(from_ex(base), n.to_long());
        if (n.is_integer() && n.is_negative()) {
          const TapeRef d = power_int(from_ex(base), -n.to_long());
          return {intern(Op::Div, constant(1.0), d.reg), d.neg};
        }
        if ((n * 2).is_equal(numeric(1))) return {unary(Op::Sqrt, materialise(from_ex(base))), false};
        if ((n * 2).is_equal(numeric(-1)))
          return {intern(Op::Div, constant(1.0), unary(Op::Sqrt, materialise(from_ex(base)))), false};
      }
      return {intern(Op::Pow, materialise(from_ex(base)), materialise(from_ex(expo))), false};
    }
    if (is_a<function>(e)) {
      const std::string name = ex_to<function>(e).get_name();
      std::vector<int> args;
      for (size_t i = 0; i < e.nops(); ++i) args.push_back(materialise(from_ex(e.op(i))));
      static const std::map<std::string, Op> unary_ops = {
          {"exp", Op::Exp},     {"log", Op::Log},      {"sin", Op::Sin},     {"cos", Op::Cos},     {"tan", Op::Tan},
          {"asin", Op::Asin},   {"acos", Op::Acos},    {"atan", Op::Atan},   {"sinh", Op::Sinh},   {"cosh", Op::Cosh},
          {"tanh", Op::Tanh},   {"asinh", Op::Asinh},  {"acosh", Op::Acosh}, {"atanh", Op::Atanh}, {"abs", Op::Abs},
          {"isd_abs", Op::Abs}, {"isd_sign", Op::Sign}};
      static const std::map<std::string, Op> binary_ops = {
          {"atan2", Op::Atan2}, {"isd_min", Op::Min}, {"isd_max", Op::Max}};
      if (args.size() == 1) {
        auto u = unary_ops.find(name);
        if (u != unary_ops.end()) return {unary(u->second, args[0]), false};
      }
      if (args.size() == 2) {
        auto b = binary_ops.find(name);
        if (b != binary_ops.end()) return {intern(b->second, args[0], args[1]), false};
      }
      throw std::invalid_argument("tape: the function '" + name + "' with " + std::to_string(args.size()) +
                                  " argument(s) has no numeric form");
    }
    throw std::invalid_argument("tape: cannot evaluate the expression kind '" +
                                std::string(ex_to<basic>(e).class_name()) + "'");
  }

  Tape& t_;
  std::map<ex, int, GiNaC::ex_is_less> var_index_;
  std::map<ex, TapeRef, GiNaC::ex_is_less> memo_;
  std::map<std::tuple<int, int, int, std::uint64_t>, int> interned_;

 public:
  std::vector<std::uint64_t> hash_;  // per register: a hash of its content
};

Tape::Tape(const std::vector<GiNaC::ex>& exprs, const std::vector<GiNaC::symbol>& vars) {
  TapeBuilder b(*this, vars);
  digest_ = mix(0, vars.size());
  for (const ex& e : exprs) {
    const bool zero = e.is_zero();
    outputs_.push_back(b.output(e));
    zero_.push_back(zero ? 1 : 0);
    digest_ = mix(digest_, b.hash_[static_cast<size_t>(outputs_.back())]);
  }
}

namespace {

inline double apply(Tape::Op op, double a, double b, double c) {
  using Op = Tape::Op;
  switch (op) {
    case Op::Const:
      return c;
    case Op::Add:
      return a + b;
    case Op::Sub:
      return a - b;
    case Op::Mul:
      return a * b;
    case Op::Div:
      return a / b;
    case Op::Neg:
      return -a;
    case Op::Pow:
      return std::pow(a, b);
    case Op::Sqrt:
      return std::sqrt(a);
    case Op::Exp:
      return std::exp(a);
    case Op::Log:
      return std::log(a);
    case Op::Sin:
      return std::sin(a);
    case Op::Cos:
      return std::cos(a);
    case Op::Tan:
      return std::tan(a);
    case Op::Asin:
      return std::asin(a);
    case Op::Acos:
      return std::acos(a);
    case Op::Atan:
      return std::atan(a);
    case Op::Sinh:
      return std::sinh(a);
    case Op::Cosh:
      return std::cosh(a);
    case Op::Tanh:
      return std::tanh(a);
    case Op::Asinh:
      return std::asinh(a);
    case Op::Acosh:
      return std::acosh(a);
    case Op::Atanh:
      return std::atanh(a);
    case Op::Abs:
      return std::fabs(a);
    case Op::Sign:
      return sign_of(a);
    case Op::Atan2:
      return std::atan2(a, b);
    case Op::Min:
      return std::fmin(a, b);
    case Op::Max:
      return std::fmax(a, b);
  }
  return 0.0;
}

}  // namespace

void Tape::eval(const double* v, double* out, double* work) const {
  std::copy(v, v + n_vars_, work);
  double* r = work + n_vars_;
  for (size_t k = 0; k < code_.size(); ++k) {
    const Instr& in = code_[k];
    r[k] = apply(in.op, work[in.a], work[in.b], in.c);
  }
  for (size_t i = 0; i < outputs_.size(); ++i) out[i] = work[outputs_[i]];
}

void Tape::eval_derivatives(const double* v, const int* wrt, size_t n_wrt, double* out, double* dout,
                            double* work) const {
  using O = Op;
  const size_t nreg = work_size();
  double* val = work;
  double* tan = work + nreg;  // tan[reg·n_wrt + k]
  std::copy(v, v + n_vars_, val);
  std::fill(tan, tan + n_vars_ * n_wrt, 0.0);
  for (size_t k = 0; k < n_wrt; ++k) tan[static_cast<size_t>(wrt[k]) * n_wrt + k] = 1.0;
  for (size_t j = 0; j < code_.size(); ++j) {
    const Instr& in = code_[j];
    const size_t reg = n_vars_ + j;
    const double a = val[in.a], b = val[in.b];
    const double r = apply(in.op, a, b, in.c);
    val[reg] = r;
    double* t = tan + reg * n_wrt;
    const double* ta = tan + static_cast<size_t>(in.a) * n_wrt;
    const double* tb = tan + static_cast<size_t>(in.b) * n_wrt;
    // Each instruction's tangent: t = ga·ta + gb·tb (the partial derivatives ga, gb at a, b).
    double ga = 0.0, gb = 0.0;
    switch (in.op) {
      case O::Const:
        break;
      case O::Add:
        ga = 1.0, gb = 1.0;
        break;
      case O::Sub:
        ga = 1.0, gb = -1.0;
        break;
      case O::Mul:
        ga = b, gb = a;
        break;
      case O::Div:
        ga = 1.0 / b, gb = -r / b;
        break;
      case O::Neg:
        ga = -1.0;
        break;
      case O::Pow:
        ga = b * std::pow(a, b - 1.0);
        gb = (a > 0.0) ? r * std::log(a) : 0.0;
        break;
      case O::Sqrt:
        ga = 0.5 / r;
        break;
      case O::Exp:
        ga = r;
        break;
      case O::Log:
        ga = 1.0 / a;
        break;
      case O::Sin:
        ga = std::cos(a);
        break;
      case O::Cos:
        ga = -std::sin(a);
        break;
      case O::Tan:
        ga = 1.0 + r * r;
        break;
      case O::Asin:
        ga = 1.0 / std::sqrt(1.0 - a * a);
        break;
      case O::Acos:
        ga = -1.0 / std::sqrt(1.0 - a * a);
        break;
      case O::Atan:
        ga = 1.0 / (1.0 + a * a);
        break;
      case O::Sinh:
        ga = std::cosh(a);
        break;
      case O::Cosh:
        ga = std::sinh(a);
        break;
      case O::Tanh:
        ga = 1.0 - r * r;
        break;
      case O::Asinh:
        ga = 1.0 / std::sqrt(a * a + 1.0);
        break;
      case O::Acosh:
        ga = 1.0 / std::sqrt(a * a - 1.0);
        break;
      case O::Atanh:
        ga = 1.0 / (1.0 - a * a);
        break;
      case O::Abs:
        ga = sign_of(a);
        break;
      case O::Sign:
        break;
      case O::Atan2: {
        const double d = a * a + b * b;
        ga = b / d, gb = -a / d;
        break;
      }
      case O::Min:
      case O::Max: {
        const double s = sign_of(a - b);
        const double first = in.op == O::Max ? (1.0 + s) / 2.0 : (1.0 - s) / 2.0;
        ga = first, gb = 1.0 - first;
        break;
      }
    }
    if (in.op == O::Const || in.op == O::Sign) {
      std::fill(t, t + n_wrt, 0.0);
    } else if (in.a == in.b && gb == 0.0) {
      for (size_t k = 0; k < n_wrt; ++k) t[k] = ga * ta[k];
    } else {
      for (size_t k = 0; k < n_wrt; ++k) t[k] = ga * ta[k] + gb * tb[k];
    }
  }
  for (size_t i = 0; i < outputs_.size(); ++i) {
    out[i] = val[outputs_[i]];
    const double* t = tan + static_cast<size_t>(outputs_[i]) * n_wrt;
    std::copy(t, t + n_wrt, dout + i * n_wrt);
  }
}

}  // namespace isd::synth
