// A pack of 4 doubles (GCC/Clang vector extension) with the functions of model/real.h, so the
// model laws (written once over a real type T) run on 4 bonds at a time. Every operation is
// the IEEE operation of each lane (no FMA: -ffp-contract=off), so a lane gives the same bits
// as the scalar law. CPU only (never seen by nvcc).
#pragma once

#include <cmath>
#include <cstring>

namespace bpmcal {

typedef double D4Raw __attribute__((vector_size(32)));
typedef long long M4Raw __attribute__((vector_size(32)));

struct D4 {
  D4Raw v;
  D4() = default;
  D4(double s) : v{s, s, s, s} {}  // NOLINT: broadcast, as a scalar literal in a law
  explicit D4(D4Raw r) : v(r) {}
  static D4 Load(const double* p) {
    D4 r;
    std::memcpy(&r.v, p, sizeof(r.v));
    return r;
  }
  void Store(double* p) const { std::memcpy(p, &v, sizeof(v)); }
};
struct M4 {
  M4Raw v;
};

inline D4 operator+(D4 a, D4 b) { return D4(a.v + b.v); }
inline D4 operator-(D4 a, D4 b) { return D4(a.v - b.v); }
inline D4 operator*(D4 a, D4 b) { return D4(a.v * b.v); }
inline D4 operator/(D4 a, D4 b) { return D4(a.v / b.v); }
inline D4 operator-(D4 a) { return D4(-a.v); }
inline D4 operator+(double a, D4 b) { return D4(a + b.v); }
inline D4 operator+(D4 a, double b) { return D4(a.v + b); }
inline D4 operator-(double a, D4 b) { return D4(a - b.v); }
inline D4 operator-(D4 a, double b) { return D4(a.v - b); }
inline D4 operator*(double a, D4 b) { return D4(a * b.v); }
inline D4 operator*(D4 a, double b) { return D4(a.v * b); }
inline D4 operator/(double a, D4 b) { return D4(a / b.v); }
inline M4 operator<(D4 a, D4 b) { return M4{a.v < b.v}; }
inline M4 operator>(D4 a, D4 b) { return M4{a.v > b.v}; }
inline M4 operator<=(D4 a, D4 b) { return M4{a.v <= b.v}; }
inline M4 operator>=(D4 a, D4 b) { return M4{a.v >= b.v}; }
inline M4 operator==(D4 a, D4 b) { return M4{a.v == b.v}; }
inline M4 operator<(D4 a, double b) { return M4{a.v < b}; }
inline M4 operator>(D4 a, double b) { return M4{a.v > b}; }
inline M4 operator<=(D4 a, double b) { return M4{a.v <= b}; }
inline M4 operator>=(D4 a, double b) { return M4{a.v >= b}; }
inline M4 operator==(D4 a, double b) { return M4{a.v == b}; }

inline D4 Select(M4 c, D4 a, D4 b) { return D4(c.v ? a.v : b.v); }
inline M4 And(M4 a, M4 b) { return M4{a.v & b.v}; }
inline M4 Or(M4 a, M4 b) { return M4{a.v | b.v}; }
inline M4 Not(M4 a) { return M4{~a.v}; }
inline D4 Sqrt(D4 a) {
  return D4(D4Raw{std::sqrt(a.v[0]), std::sqrt(a.v[1]), std::sqrt(a.v[2]), std::sqrt(a.v[3])});
}

}  // namespace bpmcal
