#pragma once
// Small vector helpers of the engine's hot loops (private to sim/src).
namespace crushlab::sim {

inline void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

}  // namespace crushlab::sim
