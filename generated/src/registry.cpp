// Hand-written: maps a shipped network's name to its checked-in generated table.
#include "isd/generated/registry.h"

#include <cstring>

#ifdef ISD_GENERATED_BOOTSTRAP
// generated/ is being rewritten from scratch (see generated/CMakeLists.txt): nothing is built in.
extern "C" const isd_model* isd_generated_model(const char* name) {
  (void)name;
  return nullptr;
}
#else
#include "parallel_isd.h"
#include "passive.h"
#include "series_isd.h"

extern "C" const isd_model* isd_generated_model(const char* name) {
  if (name == nullptr) return nullptr;
  using Entry = const isd_model* (*)(void);
  static const struct {
    const char* name;
    Entry entry;
  } models[] = {{"passive", isd_model_passive}, {"parallel_isd", isd_model_parallel_isd}, {"series_isd", isd_model_series_isd}};
  for (const auto& m : models)
    if (std::strcmp(name, m.name) == 0) return m.entry();
  return nullptr;
}
#endif
