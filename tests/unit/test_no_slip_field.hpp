// A no-slip, divergence-free field on the unit cavity for near-wall operator tests: u = psi_y,
// v = -psi_x with psi = P(x) P(y), P(s) = s^2 (1 - s)^2. Its wall-normal curvature is not zero at
// the walls (u_yy = -12 P(x) at y = 0); P is a quartic, so P'''' = 24 and its fifth derivative vanishes.
#pragma once
#include <gfdmix/core/types.hpp>

namespace gfdmix::test {

// The k-th derivative of P.
inline double Pw(double s, int k)
{
  switch (k) {
  case 0: return s * s * (1 - s) * (1 - s);
  case 1: return 2 * s * (1 - s) * (1 - 2 * s);
  case 2: return 2 - 12 * s + 12 * s * s;
  case 3: return -12 + 24 * s;
  default: return 24;
  }
}
inline Point<2> NoSlip(const Point<2> &x) { return Point<2>(Pw(x[0], 0) * Pw(x[1], 1), -Pw(x[0], 1) * Pw(x[1], 0)); }
inline Point<2> NoSlipLaplacian(const Point<2> &x)
{
  return Point<2>(Pw(x[0], 2) * Pw(x[1], 1) + Pw(x[0], 0) * Pw(x[1], 3), -(Pw(x[0], 3) * Pw(x[1], 0) + Pw(x[0], 1) * Pw(x[1], 2)));
}
inline Point<2> NoSlipBiharmonic(const Point<2> &x)
{
  return Point<2>(24 * Pw(x[1], 1) + 2 * Pw(x[0], 2) * Pw(x[1], 3), -(24 * Pw(x[0], 1) + 2 * Pw(x[0], 3) * Pw(x[1], 2)));
}

} // namespace gfdmix::test
