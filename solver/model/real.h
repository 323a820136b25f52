// Scalar helpers through which the model laws are written once for every "real" type T:
// double (CPU scalar code, CUDA) and, in the CPU backend, a SIMD pack of doubles
// (backend/cpu/simd.h), which provides the same functions for its own types (found by
// argument-dependent lookup). Laws are branch-free: every branch is a Select, so a pack
// evaluates each lane exactly as the scalar code would (IEEE operations lane by lane, no
// FMA contraction), and the SIMD and scalar paths give the same bits.
#pragma once

#include <cmath>

#include "solver/model/hd.h"
#include "solver/model/vec3.h"

namespace bpmcal {

BPMCAL_HD BPMCAL_INLINE double Select(bool c, double a, double b) { return c ? a : b; }
BPMCAL_HD BPMCAL_INLINE double Sqrt(double a) { return sqrt(a); }
BPMCAL_HD BPMCAL_INLINE double Abs(double a) { return fabs(a); }
BPMCAL_HD BPMCAL_INLINE bool And(bool a, bool b) { return a && b; }
BPMCAL_HD BPMCAL_INLINE bool Or(bool a, bool b) { return a || b; }
BPMCAL_HD BPMCAL_INLINE bool Not(bool a) { return !a; }

// A 3-vector over T with the operations of vec3.h. For T = double it is Vec3 itself.
template <class T>
struct V3Generic {
  T x, y, z;
};
template <class T>
struct V3Of {
  using type = V3Generic<T>;
};
template <>
struct V3Of<double> {
  using type = Vec3;
};
template <class T>
using V3 = typename V3Of<T>::type;

template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> operator+(V3Generic<T> a, V3Generic<T> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> operator-(V3Generic<T> a, V3Generic<T> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> operator-(V3Generic<T> a) {
  return {-a.x, -a.y, -a.z};
}
template <class T, class S>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> operator*(S s, V3Generic<T> a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> operator/(V3Generic<T> a, T s) {
  return {a.x / s, a.y / s, a.z / s};
}
template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T>& operator+=(V3Generic<T>& a, V3Generic<T> b) {
  a = a + b;
  return a;
}
template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T>& operator-=(V3Generic<T>& a, V3Generic<T> b) {
  a = a - b;
  return a;
}
template <class T>
BPMCAL_HD BPMCAL_INLINE T Dot(V3Generic<T> a, V3Generic<T> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> Cross(V3Generic<T> a, V3Generic<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
BPMCAL_HD BPMCAL_INLINE T Norm2(V3Generic<T> a) {
  return Dot(a, a);
}
template <class M, class T>
BPMCAL_HD BPMCAL_INLINE V3Generic<T> Select(M c, V3Generic<T> a, V3Generic<T> b) {
  return {Select(c, a.x, b.x), Select(c, a.y, b.y), Select(c, a.z, b.z)};
}
BPMCAL_HD BPMCAL_INLINE Vec3 Select(bool c, Vec3 a, Vec3 b) { return c ? a : b; }

}  // namespace bpmcal
