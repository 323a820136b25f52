// Geometry and kinematics of a touching pair, written once for both backends (physics.md §2.1,
// §2.4): sphere–sphere overlap, plane and cylinder wall overlap, and the ContactKinematics the
// contact law takes. Host/device (BPMCAL_HD), no allocation, no std::.
#pragma once

#include "solver/model/aerogel_law.h"  // BondState values
#include "solver/model/contact.h"
#include "solver/model/hd.h"
#include "solver/model/law_rules.h"
#include "solver/model/real.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Sphere pair with d = x_i − x_j and rs = r_i + r_j [m]: touching when |d| < rs. Written as
// NOT(|d|² ≥ rs²) over T (double, or a SIMD pack: a lane mask), so the test is the same one in
// the scalar and pack paths.
template <class T>
BPMCAL_HD BPMCAL_INLINE auto SpheresTouchT(V3<T> d, T rs) {
  return Not(Norm2(d) >= rs * rs);
}
// Where touching: *n = unit normal from j to i, *overlap = ξ_n = rs − |d| > 0 [m] (garbage
// for a pair that does not touch; a pack computes every lane).
template <class T>
BPMCAL_HD BPMCAL_INLINE void SphereNormalOverlapT(V3<T> d, T rs, V3<T>* n, T* overlap) {
  const T dist = Sqrt(Norm2(d));
  *n = d / dist;
  *overlap = rs - dist;
}

// Sphere pair: true when touching (|x_i − x_j| < r_i + r_j); then *n = unit normal from j to i
// and *overlap = ξ_n = r_i + r_j − |x_i − x_j| > 0 [m]. Untouched outputs when false.
BPMCAL_HD BPMCAL_INLINE bool SpherePairOverlap(Vec3 x_i, Vec3 x_j, double r_i, double r_j, Vec3* n,
                                               double* overlap) {
  const Vec3 d = x_i - x_j;
  const double rs = r_i + r_j;
  if (!SpheresTouchT<double>(d, rs)) return false;
  SphereNormalOverlapT<double>(d, rs, n, overlap);
  return true;
}

// Reference point of a plane translating with `velocity` from `point0` at t = 0, at time t [s].
BPMCAL_HD BPMCAL_INLINE Vec3 WallPointAt(Vec3 point0, Vec3 velocity, double t) {
  return point0 + t * velocity;
}

// Signed overlap ξ = r − h of a sphere (centre x, radius r) with a plane through `point` with
// unit normal `normal` towards the particles, h = n·(x − p) [m]; > 0 means touching.
// kOneSided: *contact_normal = normal, a centre pushed past the plane feels a growing force.
// kTwoSided (MUSEN's plates): the distance |h| from either side, ξ = r − |h|, the normal
// pointing at the particle's side.
BPMCAL_HD BPMCAL_INLINE double PlaneOverlap(WallSideRule rule, Vec3 point, Vec3 normal, Vec3 x,
                                            double r, Vec3* contact_normal) {
  const double h = Dot(x - point, normal);
  if (rule == WallSideRule::kTwoSided && h < 0.0) {
    *contact_normal = -normal;
    return r + h;
  }
  *contact_normal = normal;
  return r - h;
}

// Overlap ξ = r + ρ − R of a sphere inside a vertical (axis z) cylinder of radius R through
// `axis_point` (x, y used), ρ the radial distance of the centre from the axis [m]; > 0 means
// touching. *contact_normal points from the wall towards the axis, −ρ̂ (+x on the axis).
BPMCAL_HD BPMCAL_INLINE double CylinderOverlap(Vec3 axis_point, double radius, Vec3 x, double r,
                                               Vec3* contact_normal) {
  const double dx = x.x - axis_point.x, dy = x.y - axis_point.y;
  const double rho = sqrt(dx * dx + dy * dy);
  *contact_normal = rho > 0.0 ? Vec3{-dx / rho, -dy / rho, 0.0} : Vec3{1.0, 0.0, 0.0};
  return r + rho - radius;
}

// Effective radius r* = r_i r_j/(r_i + r_j) [m] and mass m* = m_i m_j/(m_i + m_j) [kg] of a
// sphere pair (constant per pair: the CPU backend computes them once per neighbour build).
BPMCAL_HD BPMCAL_INLINE double EffectiveRadius(double r_i, double r_j) {
  return r_i * r_j / (r_i + r_j);
}
BPMCAL_HD BPMCAL_INLINE double EffectiveMass(double m_i, double m_j) {
  return m_i * m_j / (m_i + m_j);
}

// Kinematics of a touching sphere pair (n, overlap from SpherePairOverlap): r* and m* above.
BPMCAL_HD BPMCAL_INLINE ContactKinematics PairKinematics(Vec3 n, double overlap, double r_i,
                                                         double r_j, double m_i, double m_j,
                                                         Vec3 v_i, Vec3 w_i, Vec3 v_j, Vec3 w_j) {
  ContactKinematics c;
  c.n = n;
  c.overlap = overlap;
  c.r_i = r_i;
  c.r_j = r_j;
  c.r_eff = EffectiveRadius(r_i, r_j);
  c.m_eff = EffectiveMass(m_i, m_j);
  c.v_i = v_i;
  c.w_i = w_i;
  c.v_j = v_j;
  c.w_j = w_j;
  return c;
}

// Kinematics of a sphere touching a wall: r_j = 0, r* = r_i, m* = m_i; the wall moves with
// `wall_velocity` (zero for a cylinder) and does not spin.
BPMCAL_HD BPMCAL_INLINE ContactKinematics WallKinematics(Vec3 n, double overlap, double r_i,
                                                         double m_i, Vec3 v_i, Vec3 w_i,
                                                         Vec3 wall_velocity) {
  ContactKinematics c;
  c.n = n;
  c.overlap = overlap;
  c.r_i = r_i;
  c.r_j = 0.0;
  c.r_eff = r_i;
  c.m_eff = m_i;
  c.v_i = v_i;
  c.w_i = w_i;
  c.v_j = wall_velocity;
  return c;
}

// Whether a bond in `state` (BondState value) suppresses the contact of its pair
// (bonded_contact, physics.md §2.1). Bond states only move towards less blocking
// (intact -> quasi-broken -> removed), which the neighbour lists rely on.
BPMCAL_HD BPMCAL_INLINE bool BondBlocksContact(BondedContactRule rule, int state) {
  switch (rule) {
    case BondedContactRule::kAfterYield:
      return state == kBondIntact;
    case BondedContactRule::kNever:
      return state != kBondRemoved;
    case BondedContactRule::kAlways:
      return false;
  }
  return false;
}

}  // namespace bpmcal
