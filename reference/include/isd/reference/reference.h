// isd/reference/reference.h — hand-written models of the seed paper's three quarter cars.
//
// Parameters (networks/*.isd order): m1 m2 k2 k1 [b] c eps k3. With x = x1 − x2 the suspension
// deflection, the spring force is F_s = k1 x + eps k3 x³, the damper force F_d = c (relative
// velocity), the tyre force F_t = k2 (x2 − q). Outputs: BA = ẍ1, SWS = x1 − x2, DTL = k2 (x2 − q).
//
//   passive      states x_sprung v_sprung x_unsprung v_unsprung
//                m1 ẍ1 = −F_s − c(v1 − v2),  m2 ẍ2 = F_s + c(v1 − v2) − F_t
//   parallel_isd same states; inerter b between the masses gives the inertance matrix
//                [[m1+b, −b], [−b, m2+b]] · [ẍ1, ẍ2] = [−F_s − F_d, F_s + F_d − F_t]
//   series_isd   states x_sprung v_sprung x_unsprung v_unsprung v_mid (mid: the massless node between
//                the inerter (sprung–mid) and the damper (mid–unsprung)); see reference.cpp.
#pragma once

#include "isd/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/// The reference model "passive", "parallel_isd" or "series_isd"; nullptr for any other name.
const isd_model* isd_reference_model(const char* name);

#ifdef __cplusplus
}
#endif
