// SystemSpec: one scene fully resolved for a backend — every default applied once, SI units,
// flat arrays (structure of arrays, trivially copyable element types) that a CPU backend reads
// directly and a GPU backend copies to the device unchanged. Built from the protobuf in one
// place: the scene part by ResolveScene (common/formats/system_resolve.h), the run part (Δt,
// skin, domain, compaction plates) by BuildSystemSpec (solver/scenario/protocol.h). Backends
// never read the proto; the stability limit (common/formats/timestep.cc) reads this.
//
// Invariants a valid SystemSpec holds (ResolveScene establishes them; a backend may rely on
// them and need not re-check): every array of `particles` has particle_count() elements;
// material < materials.size(); radius, mass > 0; bonds i ≠ j < particle_count(), shape from
// MakeBondShape with l0 > 0, axis0 a unit vector from j to i; plane normals are unit vectors;
// pp_params has nm² entries [a nm + b], pw_params walls × nm entries [w nm + a].
//
// Host-only data structure (std::vector, std::string): not for device code; device code takes
// the raw arrays (data()) and the plain structs they hold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/law_rules.h"
#include "solver/model/system_spec_flags.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// One material's elastic and inertial constants [Pa, -, kg/m³].
struct MaterialProps {
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
  double density_kg_m3 = 0.0;
};

// Particles, structure of arrays. Index = particle number of the scene.
struct ParticleArrays {
  std::vector<Vec3> position;       // x at t = 0 [m]
  std::vector<Vec3> velocity;       // v at t = 0 [m/s] (prescribed: = prescribed_velocity)
  std::vector<Vec3> spin;           // ω at t = 0 [rad/s] (initial spin; prescribed: = prescribed)
  std::vector<double> radius;       // r [m]
  std::vector<double> mass;         // m = ρ (4/3) π r³ [kg]
  std::vector<double> inv_mass;     // 1/m [1/kg]
  std::vector<double> inv_inertia;  // 1/I, I = (2/5) m r² (solid sphere) [1/(kg m²)]
  std::vector<std::uint32_t> material;     // index into SystemSpec::materials
  std::vector<std::uint32_t> agglomerate;  // agglomerate id (beds); 0 for a single one
  std::vector<std::uint8_t> motion;        // ParticleMotionFlags
  std::vector<Vec3> prescribed_velocity;   // [m/s], used with kMotionPrescribedVelocity
  std::vector<Vec3> prescribed_spin;       // [rad/s], used with kMotionPrescribedSpin
  std::vector<Vec3> external_force;        // [N], used with kMotionExternalLoad
  std::vector<Vec3> external_moment;       // [N m], used with kMotionExternalLoad
  std::size_t size() const { return position.size(); }
  // Resizes every array to n (new elements zero / free).
  void Resize(std::size_t n);
};

// Bonds, structure of arrays. Index = bond number of the scene.
struct BondArraysSpec {
  std::vector<std::uint32_t> i, j;  // end particles
  std::vector<BondShape> shape;     // MakeBondShape(bond_params, r_b, L0, m_i m_j/(m_i+m_j))
  std::vector<Vec3> axis0;          // (x_i − x_j)/|x_i − x_j| at t = 0: the history's frame
  std::size_t size() const { return i.size(); }
};

// A wall. Planes translate with `velocity`; cylinders are fixed.
struct SpecWall {
  enum Kind : std::uint8_t { kPlane = 0, kCylinder = 1 };
  Kind kind = kPlane;
  std::string name;
  Vec3 point;           // plane: a point at t = 0 [m]; cylinder: a point on the axis (x, y used)
  Vec3 normal;          // plane: unit normal towards the particles
  Vec3 velocity;        // plane: translation velocity [m/s]
  double radius = 0.0;  // cylinder radius [m]
  std::uint32_t material = 0;
};

struct SystemSpec {
  ParticleArrays particles;
  BondArraysSpec bonds;
  std::vector<SpecWall> walls;
  std::vector<MaterialProps> materials;
  // Contact constants: particle–particle [a nm + b], particle–wall [w nm + a], nm =
  // materials.size(), from MakePairContactParams with `rules`.
  std::vector<ContactParams> pp_params, pw_params;
  BondParams bond_params;  // MakeBondParams: tension-side defaults applied
  LawRules rules;          // ResolveLawRules: nothing unspecified
  Vec3 gravity;            // [m/s²]
  // Run part (BuildSystemSpec; zero after ResolveScene alone).
  double time_step_s = 0.0;     // Δt > 0
  double skin_m = 0.0;          // Verlet skin s > 0 [m]
  Vec3 domain_min, domain_max;  // a particle centre outside this box is a divergence [m]

  std::size_t particle_count() const { return particles.size(); }
  std::size_t bond_count() const { return bonds.size(); }
  std::size_t material_count() const { return materials.size(); }
  // Index of the wall with this name, or -1.
  int FindWall(const std::string& name) const {
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (walls[w].name == name) return static_cast<int>(w);
    }
    return -1;
  }
};

inline void ParticleArrays::Resize(std::size_t n) {
  for (std::vector<Vec3>* a : {&position, &velocity, &spin, &prescribed_velocity, &prescribed_spin,
                               &external_force, &external_moment}) {
    a->resize(n);
  }
  for (std::vector<double>* a : {&radius, &mass, &inv_mass, &inv_inertia}) a->resize(n);
  material.resize(n);
  agglomerate.resize(n);
  motion.resize(n);
}

}  // namespace bpmcal
