// Kinematics of the contact point shared by the contact law and both backends (physics.md §2.1).
// Host/device (BPMCAL_HD), no allocation, no std::.
#pragma once

#include "solver/model/hd.h"
#include "solver/model/real.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Arm from the centre of i to the contact point: a_i = −(r_i − ξ_n/2) n, with n the unit
// normal from j to i and ξ_n the overlap [m]. For j: ContactArm(r_j, ξ_n, −n) = (r_j − ξ_n/2) n.
// T = double or a SIMD pack (real.h).
template <class T>
BPMCAL_HD BPMCAL_INLINE V3<T> ContactArmT(T r, T overlap, V3<T> n) {
  return -(r - 0.5 * overlap) * n;
}
BPMCAL_HD BPMCAL_INLINE Vec3 ContactArm(double r, double overlap, Vec3 n) {
  return ContactArmT<double>(r, overlap, n);
}

// Velocity of the material point of a body at arm `a` from its centre: v + ω × a [m/s].
template <class T>
BPMCAL_HD BPMCAL_INLINE V3<T> PointVelocityT(V3<T> v, V3<T> w, V3<T> a) {
  return v + Cross(w, a);
}
BPMCAL_HD BPMCAL_INLINE Vec3 PointVelocity(Vec3 v, Vec3 w, Vec3 a) {
  return PointVelocityT<double>(v, w, a);
}

}  // namespace bpmcal
