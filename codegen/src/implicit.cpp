// The M-form route in emitted code (docs/codegen.md, "Implicit inertance blocks"): prepare()
// computes W = M(p)⁻¹ and det M of every implicit block into a local array `w`, before the
// conditions (det M is one of them) and the cache, whose entries read W like parameters.
#include "emit_internal.hpp"

#include <string>

namespace isd::codegen::detail {

void bind_implicit(const DerivedModel& dm, Bindings& params) {
  size_t n = 0;
  for (const isd::synth::ImplicitBlock& b : dm.implicit_blocks) {
    for (unsigned r = 0; r < b.inverse.rows(); ++r)
      for (unsigned c = r; c < b.inverse.cols(); ++c) params[b.inverse(r, c)] = "w[" + std::to_string(n++) + "]";
    params[b.det] = "w[" + std::to_string(n++) + "]";
  }
}

std::string implicit_prepare(const DerivedModel& dm, const Bindings& params) {
  if (dm.implicit_blocks.empty()) return "";
  size_t total = 0;
  for (const isd::synth::ImplicitBlock& b : dm.implicit_blocks) total += b.M.rows() * (b.M.rows() + 1) / 2 + 1;
  std::string s = "  double w[" + std::to_string(total) + "];\n";
  size_t offset = 0;
  for (const isd::synth::ImplicitBlock& b : dm.implicit_blocks) {
    const unsigned k = b.M.rows();
    const std::string K = std::to_string(k);
    s += "  {  // W = M^-1 and det M of the coupled inertance block " + std::to_string(k) +
         " nodes wide: L D L^T in place (lower triangle), then M^-1 column by column\n";
    s += "    constexpr int K = " + K + ";\n";
    s += "    double a[K * K] = {};\n";
    Block entries(params, "m");
    for (unsigned r = 0; r < k; ++r)
      for (unsigned c = 0; c <= r; ++c)
        if (!b.M(r, c).is_zero()) entries.assign("a[" + std::to_string(r * k + c) + "]", b.M(r, c));
    s += entries.code("    ");
    s += "    double det = 1.0;\n"
         "    for (int j = 0; j < K; ++j) {\n"
         "      for (int c = 0; c < j; ++c) {\n"
         "        double sum = a[j * K + c];\n"
         "        for (int t = 0; t < c; ++t) sum -= a[j * K + t] * a[c * K + t] * a[t * K + t];\n"
         "        a[j * K + c] = sum / a[c * K + c];\n"
         "      }\n"
         "      double sum = a[j * K + j];\n"
         "      for (int t = 0; t < j; ++t) sum -= a[j * K + t] * a[j * K + t] * a[t * K + t];\n"
         "      a[j * K + j] = sum;\n"
         "      det *= sum;\n"
         "    }\n"
         "    double inv[K * K];\n"
         "    for (int j = 0; j < K; ++j) {\n"
         "      double y[K];\n"
         "      for (int i = 0; i < K; ++i) {\n"
         "        double sum = i == j ? 1.0 : 0.0;\n"
         "        for (int t = 0; t < i; ++t) sum -= a[i * K + t] * y[t];\n"
         "        y[i] = sum;\n"
         "      }\n"
         "      for (int i = K - 1; i >= 0; --i) {\n"
         "        double sum = y[i] / a[i * K + i];\n"
         "        for (int t = i + 1; t < K; ++t) sum -= a[t * K + i] * inv[t * K + j];\n"
         "        inv[i * K + j] = sum;\n"
         "      }\n"
         "    }\n";
    s += "    int n = " + std::to_string(offset) + ";\n";
    s += "    for (int r = 0; r < K; ++r)\n"
         "      for (int c = r; c < K; ++c) w[n++] = inv[r * K + c];\n"
         "    w[n] = det;\n"
         "  }\n";
    offset += k * (k + 1) / 2 + 1;
  }
  return s;
}

}  // namespace isd::codegen::detail
