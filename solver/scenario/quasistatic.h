// Quasi-static checks of a compaction and the checked speed-up (docs/validation.md):
// the inertial number, the kinetic-to-elastic energy ratio and the piston/bottom force
// imbalance over the curve (QuasiStaticReport), and scenario.speed_up (factor or auto).
//
// Sources of the criterion: GDR MiDi, "On dense granular flows", Eur. Phys. J. E 14, 341 (2004)
// and da Cruz, Emam, Prochnow, Roux, Chevoir, "Rheophysics of dense granular materials:
// discrete simulation of plane shear flows", Phys. Rev. E 72, 021309 (2005): with
// I = gamma_dot d sqrt(rho / p) the quasi-static (rate-independent) regime is I below ~1e-3;
// dense flow follows for 1e-3 < I < ~0.1. bpmcal's default guard is I <= 1e-3.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/backend/backend.h"
#include "solver/scenario/run.h"

namespace bpmcal {

// Defaults of scenario.speed_up (docs/validation.md).
inline constexpr double kDefaultMaxInertialNumber = 1e-3;
inline constexpr double kDefaultMaxKineticElasticRatio = 1e-2;
inline constexpr double kDefaultProbeFraction = 0.25;
// The report skips the start of the curve, where the piston force is tiny and p -> 0 makes
// I -> infinity whatever the speed: only samples with F >= kOnsetForceFraction x F_max count.
inline constexpr double kOnsetForceFraction = 0.05;

// I = strain_rate d sqrt(rho / p) [-]; all SI. +infinity when p <= 0.
double InertialNumber(double strain_rate_1_s, double diameter_m, double density_kg_m3,
                      double pressure_pa);

// The spec with the piston at `factor` x its velocity and the time-based settings (stop
// max_time_s, bond-stats and VTK intervals) divided by `factor`; speed_up cleared. factor > 0.
v1::SimulationSpec WithSpeedFactor(const v1::SimulationSpec& spec, double factor);

// The spec with every set stop rule (force, displacement, strain, time) times `fraction`
// (0 < fraction <= 1): a prefix of the same run.
v1::SimulationSpec WithStopFraction(const v1::SimulationSpec& spec, double fraction);

namespace internal {

// Collects the report of one compaction, one Sample per recorded curve point.
// Not thread-safe; lives inside one RunSimulation.
class QuasiStaticMonitor {
 public:
  // `scene` as prepared (explicit particles), height_m = H0 (bead or bed height) > 0.
  QuasiStaticMonitor(const v1::Scene& scene, const v1::Compaction& c, double height_m,
                     const v1::SpeedUp& guard);
  // `gap_m` = current piston-bottom distance; `p` the curve point just recorded.
  void Sample(const SceneReader& sys, const v1::CurvePoint& p, double gap_m);
  v1::QuasiStaticReport Report() const;

 private:
  struct Point {
    double force, inertial, ratio, imbalance;
  };
  v1::QuasiStaticReport base_;
  double velocity_ = 0.0;
  std::vector<Point> points_;
};

// RunSimulation of a spec with scenario.speed_up set (called by RunSimulation itself):
// resolves the factor (probing for auto), runs, and fills facts.speed_up.
absl::StatusOr<v1::SimulationResult> RunWithSpeedUp(const v1::SimulationSpec& spec,
                                                    const RunOptions& options);

}  // namespace internal
}  // namespace bpmcal
