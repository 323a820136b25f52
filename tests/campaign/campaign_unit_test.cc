// Unit tests of server/campaign: objective (R², RMSE, interpolation, replicate averaging,
// weights, penalty), fminsearch's initial simplex, parameter paths and spaces, spec
// validation, designs, point hashes and the replay property of the optimizer driver.
// Expected values are computed by hand in the comments.
#include <cmath>
#include <limits>
#include <map>

#include "gtest/gtest.h"
#include "server/campaign/engine.h"
#include "server/campaign/field_path.h"
#include "server/campaign/objective.h"
#include "server/campaign/optimizer.h"
#include "server/campaign/parameter_space.h"
#include "server/campaign/spec_check.h"

namespace bpmcal::server::campaign {
namespace {

TEST(Interpolate, LinearInsideHeldAtTheEnds) {
  const Curve c{{0, 1, 2}, {0, 10, 30}};
  EXPECT_DOUBLE_EQ(Interpolate(c, 0.5), 5);   // halfway 0..10
  EXPECT_DOUBLE_EQ(Interpolate(c, 1.5), 20);  // halfway 10..30
  EXPECT_DOUBLE_EQ(Interpolate(c, 1.0), 10);  // on a point
  EXPECT_DOUBLE_EQ(Interpolate(c, 3.0), 30);  // past the end: the last value
  EXPECT_DOUBLE_EQ(Interpolate(c, -1.0), 0);  // before the start: the first value
}

TEST(RSquared, HandComputed) {
  // y = 1,2,3 (mean 2, SS_tot = 1+0+1 = 2); s = 1,2,4 (SS_res = 1) -> R² = 1 - 1/2.
  absl::StatusOr<double> r2 = RSquared({1, 2, 3}, {1, 2, 4});
  ASSERT_TRUE(r2.ok());
  EXPECT_DOUBLE_EQ(*r2, 0.5);
  EXPECT_DOUBLE_EQ(*RSquared({1, 2, 3}, {1, 2, 3}), 1.0);
  EXPECT_FALSE(RSquared({2, 2}, {1, 1}).ok());  // no variance
  EXPECT_FALSE(RSquared({1, 2}, {1}).ok());     // mismatch
  EXPECT_FALSE(RSquared({}, {}).ok());
}

TEST(Rmse, HandComputed) { EXPECT_DOUBLE_EQ(*Rmse({1, 2, 3}, {1, 2, 4}), std::sqrt(1.0 / 3.0)); }

TEST(ExperimentTerm, PointsPastTheSimulatedEndCountWithItsLastValue) {
  // Experiment y = x at x = 0..3 (mean 1.5, SS_tot = 2.25+0.25+0.25+2.25 = 5). The simulation
  // ends at x = 2 (y = 2), so at x = 3 it counts 2: SS_res = 1 -> R² = 0.8, term 0.2.
  v1::ExperimentCurve e;
  for (double x : {0.0, 1.0, 2.0, 3.0}) {
    e.add_x(x);
    e.add_mean(x);
  }
  const Curve sim{{0, 1, 2}, {0, 1, 2}};
  v1::SimulatedCurve mean = AverageOnGrid({sim}, {0, 1, 2, 3});
  Term t = ExperimentTerm(v1::Objective(), e, &mean);
  EXPECT_FALSE(t.penalised);
  EXPECT_DOUBLE_EQ(t.r2, 0.8);
  EXPECT_DOUBLE_EQ(t.value, 1.0 - 0.8);
  v1::Objective rmse;
  rmse.set_kind(v1::OBJECTIVE_KIND_RMSE);
  EXPECT_DOUBLE_EQ(ExperimentTerm(rmse, e, &mean).value, std::sqrt(1.0 / 4.0));  // one miss of 1
}

TEST(AverageOnGrid, MeanAndPopulationStd) {
  // Replicates y = x and y = 3x at x = 1, 2: mean 2x, std |3x - x| / 2 = x.
  v1::SimulatedCurve m = AverageOnGrid({Curve{{0, 4}, {0, 4}}, Curve{{0, 4}, {0, 12}}}, {1, 2});
  ASSERT_EQ(m.mean_size(), 2);
  EXPECT_DOUBLE_EQ(m.mean(0), 2);
  EXPECT_DOUBLE_EQ(m.mean(1), 4);
  EXPECT_NEAR(m.std(0), 1, 1e-12);
  EXPECT_NEAR(m.std(1), 2, 1e-12);
}

TEST(WeightedSum, ZeroWeightMeansOne) {
  // 2 x 0.2 + 1 x 0.5 = 0.9
  EXPECT_DOUBLE_EQ(WeightedSum({Term{0.8, 0.2, false}, Term{0.5, 0.5, false}}, {2, 0}), 0.9);
}

TEST(Penalty, FailedOrUnscorableExperiments) {
  v1::ExperimentCurve e;
  e.add_x(0);
  e.add_x(1);
  e.add_mean(1);
  e.add_mean(2);
  Term failed = ExperimentTerm(v1::Objective(), e, nullptr);
  EXPECT_TRUE(failed.penalised);
  EXPECT_EQ(failed.value, kDefaultFailurePenalty);
  EXPECT_TRUE(std::isnan(failed.r2));
  v1::Objective custom;
  custom.set_failure_penalty(5);
  EXPECT_EQ(ExperimentTerm(custom, e, nullptr).value, 5);
  // An experiment without variance cannot be scored: penalty, not NaN.
  v1::ExperimentCurve flat;
  flat.add_x(0);
  flat.add_x(1);
  flat.add_mean(1);
  flat.add_mean(1);
  v1::SimulatedCurve s = AverageOnGrid({Curve{{0, 1}, {1, 1}}}, {0, 1});
  EXPECT_TRUE(ExperimentTerm(v1::Objective(), flat, &s).penalised);
  // Weighted: penalty 5 with weight 2 plus a perfect experiment = 10.
  EXPECT_DOUBLE_EQ(WeightedSum({ExperimentTerm(custom, e, nullptr), Term{1, 0, false}}, {2, 1}),
                   10);
}

TEST(FminsearchSimplex, StepsFollowTheRule) {
  // MATLAB fminsearch: vertex i = x0 with x0_i * 1.05, or 0.00025 where x0_i = 0.
  const std::vector<double> dx = FminsearchInitialStep({2, 0, -4});
  EXPECT_DOUBLE_EQ(dx[0], 0.1);
  EXPECT_DOUBLE_EQ(dx[1], 0.00025);
  EXPECT_DOUBLE_EQ(dx[2], -0.2);
}

TEST(FminsearchSimplex, NelderMeadEvaluatesFminsearchVerticesFirst) {
  const std::vector<double> x0 = {2, 0, 3};
  std::vector<std::vector<double>> seen;
  ObjectiveFn f = [&](const std::vector<double>& u) -> std::optional<double> {
    seen.push_back(u);
    if (seen.size() >= 4) return std::nullopt;  // the simplex is all we look at
    return (u[0] - 1) * (u[0] - 1) + u[1] * u[1] + u[2] * u[2];
  };
  Box box{x0, {-10, -10, -10}, {10, 10, 10}};
  absl::StatusOr<std::string> r = RunOptimizer(v1::Optimizer(), box, f);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, "stopped");
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0], x0);
  const std::vector<std::vector<double>> fminsearch = {
      {2 * 1.05, 0, 3}, {2, 0.00025, 3}, {2, 0, 3 * 1.05}};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(seen[i + 1][k], fminsearch[i][k]) << i << "," << k;
  }
}

TEST(Optimizer, NelderMeadFindsAQuadraticMinimum) {
  ObjectiveFn f = [](const std::vector<double>& u) -> std::optional<double> {
    return (u[0] - 3) * (u[0] - 3) + 2 * (u[1] + 1) * (u[1] + 1);
  };
  std::vector<double> best;
  double fbest = INFINITY;
  ObjectiveFn g = [&](const std::vector<double>& u) -> std::optional<double> {
    double v = *f(u);
    if (v < fbest) {
      fbest = v;
      best = u;
    }
    return v;
  };
  v1::Optimizer o;
  o.set_tol_x(1e-8);
  o.set_tol_fun(1e-12);
  ASSERT_TRUE(RunOptimizer(o, Box{{1, 1}, {-10, -10}, {10, 10}}, g).ok());
  EXPECT_NEAR(best[0], 3, 1e-3);
  EXPECT_NEAR(best[1], -1, 1e-3);
}

// The property resume-by-replay rests on: answering the first k calls from a record and
// computing the rest gives the very same sequence of points (bits) as one undisturbed run.
TEST(Optimizer, ReplayFromARecordFollowsTheSamePath) {
  auto quad = [](const std::vector<double>& u) {
    return std::pow(u[0] - 0.3, 2) + 5 * std::pow(u[1] - 0.7, 2) + 0.1 * u[0] * u[1];
  };
  for (v1::Algorithm a : {v1::ALGORITHM_NELDER_MEAD, v1::ALGORITHM_SBPLX, v1::ALGORITHM_BOBYQA,
                          v1::ALGORITHM_COBYLA, v1::ALGORITHM_MULTI_START}) {
    v1::Optimizer o;
    o.set_algorithm(a);
    o.set_samples(3);
    o.set_seed(7);
    const Box box{{0.5, 0.5}, {0, 0}, {1, 1}};
    std::vector<std::vector<double>> full;
    std::map<std::string, double> record;
    ASSERT_TRUE(RunOptimizer(o, box, [&](const std::vector<double>& u) -> std::optional<double> {
                  full.push_back(u);
                  if (full.size() > 60) return std::nullopt;
                  record[PointHash(u)] = quad(u);
                  return quad(u);
                }).ok());
    // Interrupted after 10 calls, then replayed: the record answers, the rest is computed.
    std::vector<std::vector<double>> replay;
    int computed = 0;
    ASSERT_TRUE(RunOptimizer(o, box, [&](const std::vector<double>& u) -> std::optional<double> {
                  replay.push_back(u);
                  if (replay.size() > 60) return std::nullopt;
                  if (replay.size() <= 10) return record.at(PointHash(u));
                  ++computed;
                  return quad(u);
                }).ok());
    EXPECT_EQ(replay, full) << v1::Algorithm_Name(a);
    EXPECT_GT(computed, 0);
  }
}

// Rounds (optimizer.h): the multi-start runs ask together, one point each per round, in the
// order of their starts; the first round is exactly the Latin-hypercube starts.
std::vector<std::vector<std::vector<double>>> MultiStartRounds(uint32_t samples,
                                                               uint32_t concurrency,
                                                               size_t max_calls) {
  auto quad = [](const std::vector<double>& u) {
    return std::pow(u[0] - 0.3, 2) + 5 * std::pow(u[1] - 0.7, 2) + 0.1 * u[0] * u[1];
  };
  v1::Optimizer o;
  o.set_algorithm(v1::ALGORITHM_MULTI_START);
  o.set_samples(samples);
  o.set_concurrency(concurrency);
  o.set_seed(11);
  o.set_tol_x(1e-3);
  o.set_tol_fun(1e-6);
  std::vector<std::vector<std::vector<double>>> rounds;
  size_t calls = 0;
  const BatchObjectiveFn batch = [&](const std::vector<std::vector<double>>& points) {
    rounds.push_back(points);
    std::vector<std::optional<double>> out;
    for (const auto& u : points) {
      if (++calls > max_calls) break;  // the rest of the round: nullopt
      out.push_back(quad(u));
    }
    out.resize(points.size());
    return out;
  };
  absl::StatusOr<std::string> r = RunOptimizer(o, Box{{0.5, 0.5}, {0, 0}, {1, 1}}, batch);
  EXPECT_TRUE(r.ok()) << r.status();
  return rounds;
}

TEST(ParallelRounds, MultiStartAsksAllStartsTogetherInTheirOrder) {
  const auto rounds = MultiStartRounds(4, 0, 100000);
  ASSERT_FALSE(rounds.empty());
  EXPECT_EQ(rounds[0], LatinHypercube({0, 0}, {1, 1}, 4, 11));
  // Four runs at once until the first converges; never more than four points in a round.
  EXPECT_EQ(rounds[1].size(), 4u);
  size_t total = 0;
  for (const auto& r : rounds) {
    EXPECT_LE(r.size(), 4u);
    EXPECT_GE(r.size(), 1u);
    total += r.size();
  }
  EXPECT_GT(total, 4 * 3u);  // each run went past its simplex
  // The rounds do not depend on how the threads were scheduled: the same bits every time.
  for (int k = 0; k < 20; ++k) EXPECT_EQ(MultiStartRounds(4, 0, 100000), rounds) << k;
}

TEST(ParallelRounds, MultiStartConcurrencyLimitsTheRunsAtOnce) {
  const auto rounds = MultiStartRounds(3, 2, 100000);
  const auto starts = LatinHypercube({0, 0}, {1, 1}, 3, 11);
  ASSERT_FALSE(rounds.empty());
  EXPECT_EQ(rounds[0], (std::vector<std::vector<double>>{starts[0], starts[1]}));
  // The third start begins once one of the first two has ended.
  bool third = false;
  for (const auto& r : rounds) {
    EXPECT_LE(r.size(), 2u);
    for (const auto& p : r) third = third || p == starts[2];
  }
  EXPECT_TRUE(third);
}

TEST(ParallelRounds, AStopEndsEveryRunWithoutFurtherCalls) {
  // The 6th point (in round 2, from the second start) is refused: the rest of that round is
  // nullopt, and no round follows.
  const auto rounds = MultiStartRounds(4, 0, 5);
  ASSERT_EQ(rounds.size(), 2u);
  EXPECT_EQ(rounds[1].size(), 4u);
}

TEST(ParallelRounds, DesignsAreEvaluatedInRoundsOfConcurrencyInDesignOrder) {
  v1::Optimizer o;
  o.set_algorithm(v1::ALGORITHM_LHS);
  o.set_samples(20);
  o.set_seed(3);
  for (uint32_t c : {0u, 1u, 8u, 50u}) {
    o.set_concurrency(c);
    std::vector<size_t> sizes;
    std::vector<std::vector<double>> all;
    ASSERT_TRUE(
        RunOptimizer(o, Box{{0.5}, {0}, {1}}, [&](const std::vector<std::vector<double>>& points) {
          sizes.push_back(points.size());
          all.insert(all.end(), points.begin(), points.end());
          return std::vector<std::optional<double>>(points.size(), 1.0);
        }).ok());
    EXPECT_EQ(all, LatinHypercube({0}, {1}, 20, 3)) << c;
    const size_t round = c == 0 ? 8 : c;  // 0 -> 8
    for (size_t k = 0; k + 1 < sizes.size(); ++k) EXPECT_EQ(sizes[k], round) << c;
    EXPECT_EQ(sizes.size(), (20 + round - 1) / round) << c;
  }
}

TEST(Designs, GridHasBothBoundsAndLastCoordinateFastest) {
  auto g = GridDesign({0, 10}, {1, 20}, 3);
  ASSERT_EQ(g.size(), 9u);
  EXPECT_EQ(g[0], (std::vector<double>{0, 10}));
  EXPECT_EQ(g[1], (std::vector<double>{0, 15}));
  EXPECT_EQ(g[8], (std::vector<double>{1, 20}));
}

TEST(Designs, LatinHypercubeOnePointPerStratumAndDeterministic) {
  auto a = LatinHypercube({0, -1}, {1, 1}, 8, 42);
  EXPECT_EQ(a, LatinHypercube({0, -1}, {1, 1}, 8, 42));
  EXPECT_NE(a, LatinHypercube({0, -1}, {1, 1}, 8, 43));
  for (int d = 0; d < 2; ++d) {
    std::vector<int> count(8, 0);
    for (const auto& p : a) {
      const double t = (p[d] - (d ? -1.0 : 0.0)) / (d ? 2.0 : 1.0);
      ASSERT_GE(t, 0);
      ASSERT_LT(t, 1);
      ++count[static_cast<int>(t * 8)];
    }
    for (int c : count) EXPECT_EQ(c, 1);
  }
}

TEST(PointHash, BitsNotValues) {
  EXPECT_EQ(PointHash({1.5, 2}), PointHash({1.5, 2}));
  EXPECT_NE(PointHash({0.0}), PointHash({-0.0}));
  EXPECT_NE(PointHash({1.0}), PointHash({std::nextafter(1.0, 2.0)}));
  EXPECT_NE(PointHash({1, 2}), PointHash({2, 1}));
  EXPECT_EQ(PointHash({}).size(), 64u);
}

TEST(FieldPath, SetsByPathWithReflection) {
  v1::SimulationSpec spec;
  spec.mutable_scene()->add_materials();
  spec.mutable_scene()->add_materials();
  ASSERT_TRUE(SetFloatingField(&spec, "scene.bond_law.youngs_modulus_pa", 4e6).ok());
  EXPECT_EQ(spec.scene().bond_law().youngs_modulus_pa(), 4e6);
  ASSERT_TRUE(SetFloatingField(&spec, "scene.bondLaw.yieldStrain", 0.0352).ok());  // JSON names
  EXPECT_EQ(spec.scene().bond_law().yield_strain(), 0.0352);
  ASSERT_TRUE(SetFloatingField(&spec, "scene.materials[1].poisson_ratio", 0.3).ok());
  EXPECT_EQ(spec.scene().materials(1).poisson_ratio(), 0.3);
  ASSERT_TRUE(SetFloatingField(&spec, "scene.bond_law.break_strain", 0.2).ok());  // optional
  EXPECT_TRUE(spec.scene().bond_law().has_break_strain());
  ASSERT_TRUE(SetIntegerField(&spec, "scene.agglomerate.seed", 17).ok());
  EXPECT_EQ(spec.scene().agglomerate().seed(), 17u);
}

TEST(FieldPath, ErrorsNameTheSegment) {
  v1::SimulationSpec spec;
  spec.mutable_scene()->add_materials();
  auto msg = [&](const std::string& path, FieldKind k = FieldKind::kFloating) {
    absl::Status s = CheckFieldPath(spec, path, k);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << path;
    return std::string(s.message());
  };
  EXPECT_NE(msg("scene.bond_law.nope").find("no field 'nope'"), std::string::npos);
  EXPECT_NE(msg("scene.materials[3].poisson_ratio").find("materials[3] does not exist"),
            std::string::npos);
  EXPECT_NE(msg("scene.materials.poisson_ratio").find("is repeated"), std::string::npos);
  EXPECT_NE(msg("scene.agglomerate.seed").find("not a floating-point"), std::string::npos);
  EXPECT_NE(msg("scene.bond_law.yield_strain", FieldKind::kInteger).find("not an integer"),
            std::string::npos);
  EXPECT_NE(msg("scene.bond_law").find("not a floating-point"), std::string::npos);  // a message
  EXPECT_FALSE(CheckFieldPath(spec, "", FieldKind::kFloating).ok());
  // A check leaves the message untouched.
  EXPECT_FALSE(spec.scene().has_bond_law());
}

v1::CampaignSpec GoodSpec() {
  v1::CampaignSpec spec;
  v1::Parameter* e = spec.add_parameters();
  e->set_name("E_b");
  e->set_path("scene.bond_law.youngs_modulus_pa");
  e->set_lower(1e5);
  e->set_upper(1e7);
  e->set_start(1e6);
  e->set_scale(v1::PARAMETER_SCALE_LOG);
  v1::Parameter* p = spec.add_parameters();
  p->set_name("E_p");
  p->set_path("scene.materials[0].youngs_modulus_pa");
  p->set_tied_to("E_b");
  v1::Parameter* mu = spec.add_parameters();
  mu->set_name("mu_s");
  mu->set_path("scene.particle_contact.sliding_friction");
  mu->set_fixed(true);
  mu->set_start(0.4);
  v1::CampaignExperiment* x = spec.add_experiments();
  x->mutable_experiment()->set_id("bead_3mm_s");
  for (int k = 0; k < 3; ++k) {
    x->mutable_experiment()->mutable_curve()->add_x(k * 1e-5);
    x->mutable_experiment()->mutable_curve()->add_mean(k * 0.1);
  }
  x->mutable_scenario()->mutable_scene()->add_materials();
  x->mutable_scenario()->mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(3e-3);
  return spec;
}

TEST(ParameterSpace, LogScaleTiesAndFixedValues) {
  absl::StatusOr<ParameterSpace> ps = ParameterSpace::Create(GoodSpec());
  ASSERT_TRUE(ps.ok()) << ps.status();
  ASSERT_EQ(ps->free_count(), 1u);
  EXPECT_DOUBLE_EQ(ps->start()[0], 6);  // log10(1e6)
  EXPECT_DOUBLE_EQ(ps->lower()[0], 5);
  EXPECT_DOUBLE_EQ(ps->upper()[0], 7);
  const std::vector<double> v = ps->Values({6.5});
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[0], std::pow(10.0, 6.5));
  EXPECT_EQ(v[1], v[0]);  // tied
  EXPECT_EQ(v[2], 0.4);   // fixed
  v1::SimulationSpec sim = GoodSpec().experiments(0).scenario();
  ASSERT_TRUE(ps->Apply(v, &sim).ok());
  EXPECT_EQ(sim.scene().bond_law().youngs_modulus_pa(), v[0]);
  EXPECT_EQ(sim.scene().materials(0).youngs_modulus_pa(), v[0]);
  EXPECT_EQ(sim.scene().particle_contact().sliding_friction(), 0.4);
}

TEST(Validation, GoodSpecPasses) { EXPECT_TRUE(ValidateCampaignSpec(GoodSpec()).ok()); }

TEST(Validation, BadSpecsNameTheField) {
  struct Case {
    std::function<void(v1::CampaignSpec*)> edit;
    std::string field;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {[](auto* s) { s->mutable_parameters(0)->set_path("scene.bond_law.youngs_modulus"); },
       "spec.parameters[0].path: "},
      {[](auto* s) { s->mutable_parameters(0)->set_upper(1e4); }, "spec.parameters[0].upper: "},
      {[&](auto* s) { s->mutable_parameters(0)->set_start(nan); }, "spec.parameters[0].start: "},
      {[&](auto* s) { s->mutable_parameters(0)->set_lower(nan); }, "spec.parameters[0].lower: "},
      {[](auto* s) { s->mutable_parameters(0)->set_start(2e7); }, "spec.parameters[0].start: "},
      {[](auto* s) { s->mutable_parameters(0)->set_lower(-1); }, "spec.parameters[0].lower: "},
      {[](auto* s) { s->mutable_parameters(1)->set_tied_to("E_x"); },
       "spec.parameters[1].tied_to: "},
      {[](auto* s) { s->mutable_parameters(1)->set_name("E_b"); }, "spec.parameters[1].name: "},
      {[](auto* s) { s->mutable_experiments(0)->mutable_experiment()->clear_curve(); },
       "spec.experiments[0].experiment.curve.x: "},
      {[](auto* s) {
         s->mutable_experiments(0)->mutable_experiment()->mutable_curve()->set_x(2, 0);
       },
       "spec.experiments[0].experiment.curve.x[2]: "},
      {[](auto* s) { s->mutable_experiments(0)->mutable_experiment()->set_id("a b"); },
       "spec.experiments[0].experiment.id: "},
      {[](auto* s) {
         s->mutable_experiments(0)->mutable_replicates()->set_seed_path("scene.agglomerate.seed");
       },
       "spec.experiments[0].replicates.seeds: "},
      {[](auto* s) { s->clear_experiments(); }, "spec.experiments: "},
      {[](auto* s) { s->mutable_optimizer()->set_algorithm(v1::ALGORITHM_GRID); },
       "spec.optimizer.grid_points: "},
  };
  for (const Case& c : cases) {
    v1::CampaignSpec spec = GoodSpec();
    c.edit(&spec);
    absl::Status s = ValidateCampaignSpec(spec);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_EQ(std::string(s.message()).rfind(c.field, 0), 0u) << s.message();
  }
}

TEST(BuildScenario, SeedsGoToTheSeedPath) {
  v1::CampaignSpec spec = GoodSpec();
  v1::Replicates* r = spec.mutable_experiments(0)->mutable_replicates();
  r->set_seed_path("scene.agglomerate.seed");
  r->add_seeds(11);
  r->add_seeds(12);
  ASSERT_TRUE(ValidateCampaignSpec(spec).ok());
  absl::StatusOr<ParameterSpace> ps = ParameterSpace::Create(spec);
  ASSERT_TRUE(ps.ok());
  EXPECT_EQ(ReplicateCount(spec.experiments(0)), 2);
  auto sim = BuildScenario(spec.experiments(0), *ps, ps->Values(ps->start()), 1);
  ASSERT_TRUE(sim.ok());
  EXPECT_EQ(sim->scene().agglomerate().seed(), 12u);
  EXPECT_EQ(MaxTrials(spec, 1), 200u);
}

}  // namespace
}  // namespace bpmcal::server::campaign
