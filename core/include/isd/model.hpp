// isd/model.hpp — a C++ handle on a compiled model (isd/model.h), plus a prepared parameter set.
#pragma once

#include "isd/model.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd {

/// A compiled model. Cheap to copy; keeps the shared object of a run-time compiled model loaded.
class Model {
 public:
  Model() = default;
  explicit Model(const isd_model* m, std::shared_ptr<void> keep_alive = {}) : m_(m), keep_(std::move(keep_alive)) {
    if (m_ == nullptr) throw std::invalid_argument("isd::Model: null model table");
    if (m_->abi_version != ISD_MODEL_ABI_VERSION)
      throw std::runtime_error("model '" + std::string(m_->name) + "' was built for model ABI " +
                               std::to_string(m_->abi_version) + ", this isd expects " +
                               std::to_string(ISD_MODEL_ABI_VERSION));
  }

  const isd_model& raw() const { return *m_; }
  const isd_model* operator->() const { return m_; }
  bool valid() const { return m_ != nullptr; }

  std::string name() const { return m_->name; }
  int n_states() const { return m_->n_states; }
  int n_params() const { return m_->n_params; }
  int n_outputs() const { return m_->n_outputs; }

  /// Index of a parameter / output by name, or -1.
  int param_index(const std::string& name) const {
    for (int i = 0; i < m_->n_params; ++i)
      if (name == m_->param_names[i]) return i;
    return -1;
  }
  int output_index(const std::string& name) const {
    for (int i = 0; i < m_->n_outputs; ++i)
      if (name == m_->output_names[i]) return i;
    return -1;
  }
  std::vector<double> defaults() const { return {m_->param_default, m_->param_default + m_->n_params}; }
  std::vector<std::string> output_names() const { return {m_->output_names, m_->output_names + m_->n_outputs}; }
  std::vector<std::string> param_names() const { return {m_->param_names, m_->param_names + m_->n_params}; }
  std::vector<std::string> state_names() const { return {m_->state_names, m_->state_names + m_->n_states}; }

 private:
  const isd_model* m_ = nullptr;
  std::shared_ptr<void> keep_;
};

/// A parameter set that has passed the model's admissibility check, with its cache filled.
struct Prepared {
  std::vector<double> p;
  std::vector<double> cache;
};

/// Thrown when a parameter set is not admissible for a model (prepare() returned a reason).
class InadmissibleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Run the model's prepare(); throws InadmissibleError with the model's reason.
inline Prepared prepare(const Model& model, const std::vector<double>& p) {
  if (static_cast<int>(p.size()) != model.n_params())
    throw std::invalid_argument("model '" + model.name() + "' takes " + std::to_string(model.n_params()) +
                                " parameters, got " + std::to_string(p.size()));
  Prepared out{p, std::vector<double>(static_cast<size_t>(model->n_cache > 0 ? model->n_cache : 1))};
  const int code = model->prepare(out.p.data(), out.cache.data());
  if (code != 0) {
    const std::string why = (code > 0 && code <= model->n_reasons) ? model->reasons[code - 1] : "unknown reason";
    throw InadmissibleError("design not admissible for '" + model.name() + "': " + why);
  }
  return out;
}

}  // namespace isd
