/* isd/generated/registry.h — the models compiled into isd (the checked-in copies in generated/). */
#ifndef ISD_GENERATED_REGISTRY_H
#define ISD_GENERATED_REGISTRY_H

#include "isd/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The built-in model table of the shipped network `name` (one of isd_generated_names()), or NULL for
 * any other name. */
const isd_model* isd_generated_model(const char* name);

/* The names of the built-in networks, comma-separated ("passive, parallel_isd, series_isd"): the list
 * ISD_SHIPPED_NETWORKS of the top-level CMakeLists.txt, written once. */
const char* isd_generated_names(void);

#ifdef __cplusplus
}
#endif

#endif /* ISD_GENERATED_REGISTRY_H */
