// A 3-vector of doubles with the operations the model laws need. Plain aggregate
// (trivially copyable, 24 bytes) so that arrays of it move to a GPU unchanged.
#pragma once

#include <cmath>

#include "solver/model/hd.h"

namespace bpmcal {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

BPMCAL_HD BPMCAL_INLINE Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
BPMCAL_HD BPMCAL_INLINE Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
BPMCAL_HD BPMCAL_INLINE Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
BPMCAL_HD BPMCAL_INLINE Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
BPMCAL_HD BPMCAL_INLINE Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
BPMCAL_HD BPMCAL_INLINE Vec3 operator/(Vec3 a, double s) { return {a.x / s, a.y / s, a.z / s}; }
BPMCAL_HD BPMCAL_INLINE Vec3& operator+=(Vec3& a, Vec3 b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
BPMCAL_HD BPMCAL_INLINE Vec3& operator-=(Vec3& a, Vec3 b) {
  a.x -= b.x;
  a.y -= b.y;
  a.z -= b.z;
  return a;
}
BPMCAL_HD BPMCAL_INLINE double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
BPMCAL_HD BPMCAL_INLINE Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
BPMCAL_HD BPMCAL_INLINE double Norm2(Vec3 a) { return Dot(a, a); }
BPMCAL_HD BPMCAL_INLINE double Norm(Vec3 a) { return sqrt(Dot(a, a)); }

}  // namespace bpmcal
