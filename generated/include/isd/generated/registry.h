/* isd/generated/registry.h — the models compiled into isd (the checked-in copies in generated/). */
#ifndef ISD_GENERATED_REGISTRY_H
#define ISD_GENERATED_REGISTRY_H

#include "isd/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The built-in model table of the shipped network `name` ("passive", "parallel_isd", "series_isd"),
 * or NULL for any other name. */
const isd_model* isd_generated_model(const char* name);

#ifdef __cplusplus
}
#endif

#endif /* ISD_GENERATED_REGISTRY_H */
