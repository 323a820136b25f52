#include "tests/physics/physics_testing.h"

#include <cmath>
#include <cstdio>

#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "gtest/gtest.h"

namespace bpmcal::physics_testing {

v1::Vec3 ToProto(Vec3 v) {
  v1::Vec3 p;
  p.set_x(v.x);
  p.set_y(v.y);
  p.set_z(v.z);
  return p;
}

Vec3 FromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

std::uint32_t AddMaterial(v1::Scene* scene, const std::string& name, double youngs_modulus_pa,
                          double poisson_ratio, double density_kg_m3) {
  v1::Material* m = scene->add_materials();
  m->set_name(name);
  m->set_youngs_modulus_pa(youngs_modulus_pa);
  m->set_poisson_ratio(poisson_ratio);
  m->set_density_kg_m3(density_kg_m3);
  return static_cast<std::uint32_t>(scene->materials_size() - 1);
}

std::uint32_t AddParticle(v1::Scene* scene, Vec3 position_m, Vec3 velocity_m_s,
                          Vec3 angular_velocity_rad_s, double radius_m, std::uint32_t material) {
  v1::Particle* p = scene->add_particles();
  *p->mutable_position_m() = ToProto(position_m);
  *p->mutable_velocity_m_s() = ToProto(velocity_m_s);
  *p->mutable_angular_velocity_rad_s() = ToProto(angular_velocity_rad_s);
  p->set_radius_m(radius_m);
  p->set_material(material);
  return static_cast<std::uint32_t>(scene->particles_size() - 1);
}

std::uint32_t AddPlane(v1::Scene* scene, const std::string& name, Vec3 point_m, Vec3 normal,
                       std::uint32_t material) {
  v1::Wall* w = scene->add_walls();
  w->set_name(name);
  w->set_material(material);
  *w->mutable_plane()->mutable_point_m() = ToProto(point_m);
  *w->mutable_plane()->mutable_normal() = ToProto(normal);
  return static_cast<std::uint32_t>(scene->walls_size() - 1);
}

std::uint32_t AddBond(v1::Scene* scene, std::uint32_t i, std::uint32_t j, double radius_m,
                      double initial_length_m) {
  v1::Bond* b = scene->add_bonds();
  b->set_i(i);
  b->set_j(j);
  b->set_radius_m(radius_m);
  b->set_initial_length_m(initial_length_m);
  return static_cast<std::uint32_t>(scene->bonds_size() - 1);
}

void SetContactLaw(v1::ContactLaw* law, double restitution, double sliding_friction,
                   double rolling_friction) {
  law->set_restitution(restitution);
  law->set_sliding_friction(sliding_friction);
  law->set_rolling_friction(rolling_friction);
}

void SetTable2BondLaw(v1::BondLaw* law) {
  law->set_youngs_modulus_pa(4e6);
  law->set_poisson_ratio(0.2);
  law->set_yield_strain(0.0352);
  law->set_softening_ratio(-0.9);
  law->set_interlocking_ratio(30);
}

v1::SimulationSpec MakeDynamicSpec(const v1::Scene& scene, double dt_s, double end_time_s,
                                   const std::vector<double>& output_times_s,
                                   bool force_time_step) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = scene;
  v1::Scenario* s = spec.mutable_scenario();
  s->set_name("physics-validation");
  s->set_time_step_s(dt_s);
  s->set_force_time_step(force_time_step);
  v1::DynamicRun* d = s->mutable_dynamic();
  d->set_end_time_s(end_time_s);
  for (double t : output_times_s) d->add_output_times_s(t);
  return spec;
}

std::vector<double> StepAlignedTimes(double dt_s, std::uint64_t first_step, std::uint64_t stride,
                                     double t_end_s) {
  std::vector<double> times;
  for (std::uint64_t n = first_step;; n += stride) {
    const double t = (static_cast<double>(n) - 0.5) * dt_s;
    if (t > t_end_s) break;
    times.push_back(t);
  }
  return times;
}

double SphereMass(double radius_m, double density_kg_m3) {
  return 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m * density_kg_m3;
}

double SphereInertia(double mass_kg, double radius_m) {
  return 0.4 * mass_kg * radius_m * radius_m;
}

double EffectiveModulus(double e1_pa, double nu1, double e2_pa, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / e1_pa + (1.0 - nu2 * nu2) / e2_pa);
}

double Harmonic(double a, double b) { return 1.0 / (1.0 / a + 1.0 / b); }

HertzImpact ElasticHertzImpact(double m_eff_kg, double r_eff_m, double e_eff_pa, double v0_m_s) {
  HertzImpact h;
  const double sqrt_r = std::sqrt(r_eff_m);
  h.max_overlap_m = std::pow(15.0 * m_eff_kg * v0_m_s * v0_m_s / (16.0 * e_eff_pa * sqrt_r), 0.4);
  h.max_force_n = 4.0 / 3.0 * e_eff_pa * sqrt_r * std::pow(h.max_overlap_m, 1.5);
  h.contact_time_s =
      2.868 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_eff_pa * e_eff_pa * v0_m_s), 0.2);
  return h;
}

double HertzOverlap(double load_n, double e_eff_pa, double r_eff_m) {
  return std::pow(3.0 * load_n / (4.0 * e_eff_pa * std::sqrt(r_eff_m)), 2.0 / 3.0);
}

const v1::ParticleState* FindParticle(const v1::StateSample& sample, std::uint32_t index) {
  for (const v1::ParticleState& p : sample.particles()) {
    if (p.index() == index) return &p;
  }
  return nullptr;
}

Vec3 WallForce(const v1::StateSample& sample, const std::string& name) {
  for (const v1::WallForce& w : sample.walls()) {
    if (w.name() == name) return FromProto(w.force_n());
  }
  return {};
}

bool HasWall(const v1::StateSample& sample, const std::string& name) {
  for (const v1::WallForce& w : sample.walls()) {
    if (w.name() == name) return true;
  }
  return false;
}

void ReportMeasure(const std::string& what, double measured, double theory) {
  const double rel = theory != 0.0 ? (measured - theory) / theory : measured;
  std::printf("[measured] %s: measured = %.9g, theory = %.9g, rel. error = %.3e\n", what.c_str(),
              measured, theory, rel);
  ::testing::Test::RecordProperty(what + ".measured", std::to_string(measured));
  ::testing::Test::RecordProperty(what + ".rel_error", std::to_string(rel));
}

void ReportValue(const std::string& what, double measured) {
  std::printf("[measured] %s: %.9g\n", what.c_str(), measured);
  ::testing::Test::RecordProperty(what + ".measured", std::to_string(measured));
}

void ClearNondeterministicFacts(v1::SimulationResult* result) {
  v1::RunFacts* f = result->mutable_facts();
  f->clear_wall_time_s();
  f->clear_steps_per_s();
  f->clear_threads();
  f->clear_device();
}

std::string DeterministicBytes(const google::protobuf::Message& message) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream raw(&bytes);
    google::protobuf::io::CodedOutputStream out(&raw);
    out.SetSerializationDeterministic(true);
    message.SerializeToCodedStream(&out);
  }
  return bytes;
}

}  // namespace bpmcal::physics_testing
