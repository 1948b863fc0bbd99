// The passive quarter car: p = (m1 m2 k2 k1 c eps k3), x = (x_s v_s x_u v_u), u = (q q̇ q̈).
extern "C" void isd_reference_rhs(const double* p, const double* x, const double* u, double* dxdt) {
  const double m1 = p[0], m2 = p[1], k2 = p[2], k1 = p[3], c = p[4], eps = p[5], k3 = p[6];
  const double d = x[0] - x[2], v = x[1] - x[3];
  const double f = k1 * d + eps * k3 * d * d * d + c * v;  // the suspension's force on the wheel
  dxdt[0] = x[1];
  dxdt[1] = -f / m1;
  dxdt[2] = x[3];
  dxdt[3] = (f - k2 * (x[2] - u[0])) / m2;
}
extern "C" int isd_reference_n_states() { return 4; }
