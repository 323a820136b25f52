#include "solver/scenario/quasistatic.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "absl/strings/str_cat.h"

namespace bpmcal {

double InertialNumber(double strain_rate_1_s, double diameter_m, double density_kg_m3,
                      double pressure_pa) {
  if (!(pressure_pa > 0.0)) return std::numeric_limits<double>::infinity();
  return std::fabs(strain_rate_1_s) * diameter_m * std::sqrt(density_kg_m3 / pressure_pa);
}

v1::SimulationSpec WithSpeedFactor(const v1::SimulationSpec& spec, double factor) {
  v1::SimulationSpec out = spec;
  v1::Scenario* sc = out.mutable_scenario();
  sc->clear_speed_up();
  if (sc->has_compaction()) {
    v1::Compaction* c = sc->mutable_compaction();
    c->set_piston_velocity_m_s(c->piston_velocity_m_s() * factor);
  }
  v1::StopRules* st = sc->mutable_stop();
  st->set_max_time_s(st->max_time_s() / factor);
  v1::Outputs* o = sc->mutable_outputs();
  o->set_bond_stats_interval_s(o->bond_stats_interval_s() / factor);
  o->set_vtk_interval_s(o->vtk_interval_s() / factor);
  return out;
}

v1::SimulationSpec WithStopFraction(const v1::SimulationSpec& spec, double fraction) {
  v1::SimulationSpec out = spec;
  v1::StopRules* st = out.mutable_scenario()->mutable_stop();
  st->set_max_force_n(st->max_force_n() * fraction);
  st->set_max_displacement_m(st->max_displacement_m() * fraction);
  st->set_max_strain(st->max_strain() * fraction);
  st->set_max_time_s(st->max_time_s() * fraction);
  return out;
}

namespace internal {

QuasiStaticMonitor::QuasiStaticMonitor(const v1::Scene& scene, const v1::Compaction& c,
                                       double height_m, const v1::SpeedUp& guard)
    : velocity_(c.piston_velocity_m_s()) {
  double diameter = 0.0, mass = 0.0, volume = 0.0;
  for (const v1::Particle& p : scene.particles()) {
    const double r = p.radius_m();
    const double v = (4.0 / 3.0) * M_PI * r * r * r;
    diameter += 2.0 * r;
    volume += v;
    mass += v * scene.materials(p.material()).density_kg_m3();
  }
  const int n = std::max(1, scene.particles_size());
  base_.set_mean_diameter_m(diameter / n);
  base_.set_density_kg_m3(volume > 0.0 ? mass / volume : 0.0);
  const double d_die = c.die_diameter_m();
  base_.set_area_m2(d_die > 0.0 ? 0.25 * M_PI * d_die * d_die
                                : M_PI * 0.25 * height_m * height_m);  // bead: pi (H0/2)^2
  base_.set_onset_force_fraction(kOnsetForceFraction);
  base_.set_max_inertial_number(guard.max_inertial_number() > 0.0 ? guard.max_inertial_number()
                                                                  : kDefaultMaxInertialNumber);
  base_.set_max_kinetic_elastic_ratio(guard.max_kinetic_elastic_ratio() > 0.0
                                          ? guard.max_kinetic_elastic_ratio()
                                          : kDefaultMaxKineticElasticRatio);
}

void QuasiStaticMonitor::Sample(const SceneReader& sys, const v1::CurvePoint& p, double gap_m) {
  const double inf = std::numeric_limits<double>::infinity();
  const double f = p.piston_force_n(), fb = p.bottom_force_n();
  const double rate = gap_m > 0.0 ? velocity_ / gap_m : inf;
  const SystemEnergies e = sys.Energies();
  Point pt;
  pt.force = f;
  pt.inertial =
      InertialNumber(rate, base_.mean_diameter_m(), base_.density_kg_m3(), f / base_.area_m2());
  pt.ratio = e.elastic() > 0.0 ? e.kinetic / e.elastic() : inf;
  const double scale = std::max(std::fabs(f), std::fabs(fb));
  pt.imbalance = scale > 0.0 ? std::fabs(f - fb) / scale : 0.0;
  points_.push_back(pt);
}

v1::QuasiStaticReport QuasiStaticMonitor::Report() const {
  v1::QuasiStaticReport r = base_;
  double f_max = 0.0;
  for (const Point& p : points_) f_max = std::max(f_max, p.force);
  const Point* last = nullptr;
  std::uint32_t count = 0;
  double i_max = 0.0, k_max = 0.0, b_max = 0.0;
  for (const Point& p : points_) {
    if (!(f_max > 0.0) || p.force < kOnsetForceFraction * f_max) continue;
    ++count;
    last = &p;
    i_max = std::max(i_max, p.inertial);
    k_max = std::max(k_max, p.ratio);
    b_max = std::max(b_max, p.imbalance);
  }
  r.set_samples(count);
  if (last != nullptr) {
    r.set_inertial_number_max(i_max);
    r.set_inertial_number_end(last->inertial);
    r.set_kinetic_elastic_ratio_max(k_max);
    r.set_kinetic_elastic_ratio_end(last->ratio);
    r.set_force_imbalance_max(b_max);
    r.set_force_imbalance_end(last->imbalance);
  }
  r.set_quasi_static(count > 0 && i_max <= r.max_inertial_number() &&
                     k_max <= r.max_kinetic_elastic_ratio());
  return r;
}

namespace {

// Sets the thresholds of `su` (where given) and judges the report with them.
void Judge(const v1::SpeedUp& su, v1::QuasiStaticReport* qs) {
  if (su.max_inertial_number() > 0.0) qs->set_max_inertial_number(su.max_inertial_number());
  if (su.max_kinetic_elastic_ratio() > 0.0)
    qs->set_max_kinetic_elastic_ratio(su.max_kinetic_elastic_ratio());
  qs->set_quasi_static(qs->samples() > 0 &&
                       qs->inertial_number_max() <= qs->max_inertial_number() &&
                       qs->kinetic_elastic_ratio_max() <= qs->max_kinetic_elastic_ratio());
}

}  // namespace

absl::StatusOr<v1::SimulationResult> RunWithSpeedUp(const v1::SimulationSpec& spec,
                                                    const RunOptions& options) {
  const v1::SpeedUp& su = spec.scenario().speed_up();
  if (!spec.scenario().has_compaction()) {
    return absl::InvalidArgumentError("scenario.speed_up: only a compaction can be sped up");
  }
  if (!(su.factor() >= 0.0) || !std::isfinite(su.factor())) {
    return absl::InvalidArgumentError("scenario.speed_up.factor: must be > 0 (0 = 1)");
  }
  if (!(su.max_inertial_number() >= 0.0) || !(su.max_kinetic_elastic_ratio() >= 0.0)) {
    return absl::InvalidArgumentError("scenario.speed_up: guard thresholds must be >= 0");
  }
  if (!(su.probe_fraction() >= 0.0 && su.probe_fraction() <= 1.0)) {
    return absl::InvalidArgumentError("scenario.speed_up.probe_fraction: must be in (0, 1]");
  }
  v1::SpeedUpFacts facts;
  facts.set_auto_(su.auto_());
  facts.set_experimental_velocity_m_s(spec.scenario().compaction().piston_velocity_m_s());
  double factor = su.factor() > 0.0 ? su.factor() : 1.0;
  if (su.auto_()) {
    std::vector<double> candidates(su.candidates().begin(), su.candidates().end());
    if (candidates.empty()) candidates = {1000, 300, 100, 30, 10, 3};
    for (double c : candidates) {
      if (!(c > 0.0) || !std::isfinite(c)) {
        return absl::InvalidArgumentError("scenario.speed_up.candidates: each must be > 0");
      }
    }
    std::sort(candidates.begin(), candidates.end(), std::greater<double>());
    const double q = su.probe_fraction() > 0.0 ? su.probe_fraction() : kDefaultProbeFraction;
    factor = 1.0;  // none passing: the experimental speed
    for (double c : candidates) {
      if (c <= 1.0) break;
      absl::StatusOr<v1::SimulationResult> probe =
          RunSimulation(WithSpeedFactor(WithStopFraction(spec, q), c), options);
      if (!probe.ok() && probe.status().code() == absl::StatusCode::kCancelled) {
        return probe.status();
      }
      const double inf = std::numeric_limits<double>::infinity();
      // A probe that fails (e.g. diverges at an absurd speed) fails the guard.
      v1::QuasiStaticReport* rep = probe.ok() ? probe->mutable_quasi_static() : nullptr;
      if (rep) Judge(su, rep);
      facts.add_probed_factors(c);
      facts.add_probed_inertial_number(rep && rep->samples() ? rep->inertial_number_max() : inf);
      facts.add_probed_kinetic_elastic_ratio(
          rep && rep->samples() ? rep->kinetic_elastic_ratio_max() : inf);
      if (rep && rep->quasi_static()) {
        factor = c;
        break;
      }
    }
  }
  v1::SimulationSpec run = WithSpeedFactor(spec, factor);
  absl::StatusOr<v1::SimulationResult> result = RunSimulation(run, options);
  if (!result.ok()) return result.status();
  // The run itself had speed_up cleared (default guard): judge with the scenario's thresholds.
  Judge(su, result->mutable_quasi_static());
  facts.set_factor(factor);
  facts.set_piston_velocity_m_s(run.scenario().compaction().piston_velocity_m_s());
  *result->mutable_facts()->mutable_speed_up() = facts;
  return result;
}

}  // namespace internal
}  // namespace bpmcal
