// Unit tests of server/campaign/bed_configs.h and the bed parts of spec_check.h: the seeds of
// a bed experiment's configurations, their recipes, the checks of the block (field named), the
// default compaction scene, and the compaction job naming its bed.
#include <fstream>
#include <sstream>

#include "common/formats/bed_file.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "server/campaign/bed_configs.h"
#include "server/campaign/parameter_space.h"
#include "server/campaign/spec_check.h"

namespace bpmcal::server::campaign {
namespace {

v1::BedSpec Bed8() {
  std::ifstream in(std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/beds/bed8.json");
  std::stringstream text;
  text << in.rdbuf();
  v1::BedSpec spec;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text.str(), &spec).ok());
  return spec;
}

// One bed experiment, 3 configurations, E_b free; the compaction scene is the recipe's base.
v1::CampaignSpec BedSpecCampaign() {
  v1::CampaignSpec spec;
  v1::Parameter* e = spec.add_parameters();
  e->set_name("E_b");
  e->set_path("scene.bond_law.youngs_modulus_pa");
  e->set_lower(1e6);
  e->set_upper(1e7);
  e->set_start(4e6);
  v1::CampaignExperiment* x = spec.add_experiments();
  x->mutable_experiment()->set_id("bed");
  x->mutable_experiment()->set_kind(v1::EXPERIMENT_KIND_BED);
  for (int k = 1; k <= 3; ++k) {
    x->mutable_experiment()->mutable_curve()->add_x(0.01 * k);
    x->mutable_experiment()->mutable_curve()->add_mean(1000.0 * k * k);
  }
  *x->mutable_beds()->mutable_spec() = Bed8();
  x->mutable_beds()->set_count(3);
  v1::Scenario* sc = x->mutable_scenario()->mutable_scenario();
  sc->set_time_step_s(8e-7);
  sc->mutable_compaction()->set_piston_velocity_m_s(0.05);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_stop()->set_max_strain(0.2);
  FillBedScenes(&spec);
  return spec;
}

TEST(BedSeeds, CountCountsUpFromTheRecipeSeedOrTheListIsTaken) {
  v1::BedConfigurations b;
  b.mutable_spec()->set_seed(7);
  b.set_count(3);
  EXPECT_EQ(BedSeeds(b), (std::vector<uint64_t>{7, 8, 9}));
  b.add_seeds(42);
  b.add_seeds(5);
  b.add_seeds(9);
  EXPECT_EQ(BedSeeds(b), (std::vector<uint64_t>{42, 5, 9}));
  // The recipe of configuration 1 is the spec with seed 5 and nothing else changed.
  *b.mutable_spec() = Bed8();
  const v1::BedSpec r = BedRecipe(b, 1);
  EXPECT_EQ(r.seed(), 5u);
  v1::BedSpec same = Bed8();
  same.set_seed(5);
  EXPECT_EQ(BedSpecHash(r), BedSpecHash(same));
  EXPECT_NE(BedSpecHash(r), BedSpecHash(BedRecipe(b, 0)));  // another seed, another bed
}

TEST(BedExperiment, GoodSpecPassesAndTheSceneIsTheRecipesBaseWithGravity) {
  const v1::CampaignSpec spec = BedSpecCampaign();
  EXPECT_TRUE(ValidateCampaignSpec(spec).ok()) << ValidateCampaignSpec(spec);
  const v1::Scene& scene = spec.experiments(0).scenario().scene();
  EXPECT_EQ(scene.materials_size(), 2);
  EXPECT_EQ(scene.bond_law().youngs_modulus_pa(), 4e6);
  EXPECT_EQ(scene.gravity_m_s2().z(), -9.81);  // bed8.json: gravity_m_s2 0 -> 9.81
  EXPECT_EQ(ReplicateCount(spec.experiments(0)), 3);
}

TEST(BedExperiment, TheCompactionJobNamesItsBedAndCarriesTheTrialsParameters) {
  const v1::CampaignSpec spec = BedSpecCampaign();
  absl::StatusOr<ParameterSpace> ps = ParameterSpace::Create(spec);
  ASSERT_TRUE(ps.ok()) << ps.status();
  const std::string bed(64, 'a');
  auto sim = BuildScenario(spec.experiments(0), *ps, {5e6}, 2, bed);
  ASSERT_TRUE(sim.ok()) << sim.status();
  EXPECT_EQ(sim->bed_sha256(), bed);
  EXPECT_EQ(sim->scene().bond_law().youngs_modulus_pa(), 5e6);
  EXPECT_EQ(sim->scene().particles_size(), 0);  // the worker merges the bed
  EXPECT_FALSE(sim->has_bed_prepare());
}

TEST(BedExperiment, BadBlocksNameTheField) {
  struct Case {
    std::function<void(v1::CampaignExperiment*)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](auto* x) { x->mutable_beds()->set_count(0); }, "spec.experiments[0].beds.count: "},
      {[](auto* x) { x->mutable_beds()->set_count(1001); }, "spec.experiments[0].beds.count: "},
      {[](auto* x) {
         x->mutable_beds()->add_seeds(1);
         x->mutable_beds()->add_seeds(2);
       },
       "spec.experiments[0].beds.count: 3 configurations but 2 seeds"},
      {[](auto* x) {
         x->mutable_beds()->set_count(0);
         x->mutable_beds()->add_seeds(4);
         x->mutable_beds()->add_seeds(4);
       },
       "spec.experiments[0].beds.seeds[1]: seed 4 is used twice"},
      {[](auto* x) { x->mutable_beds()->mutable_spec()->set_seed(~uint64_t{0}); },
       "spec.experiments[0].beds.spec.seed: "},
      {[](auto* x) { x->mutable_experiment()->set_kind(v1::EXPERIMENT_KIND_SINGLE_BEAD); },
       "spec.experiments[0].experiment.kind: "},
      {[](auto* x) {
         x->mutable_replicates()->set_seed_path("scene.agglomerate.seed");
         x->mutable_replicates()->add_seeds(1);
       },
       "spec.experiments[0].replicates: "},
      {[](auto* x) { x->mutable_beds()->mutable_spec()->set_bead_count(0); },
       "spec.experiments[0].beds.spec.bead_count: "},
      {[](auto* x) { x->mutable_beds()->mutable_spec()->set_die_diameter_m(0.003); },
       "spec.experiments[0].beds.spec.die_diameter_m: "},
      {[](auto* x) {
         x->mutable_beds()->mutable_spec()->mutable_base()->mutable_materials(0)->set_poisson_ratio(
             0.7);
       },
       "spec.experiments[0].beds.spec.base.materials[0].poisson_ratio: "},
      {[](auto* x) { x->mutable_scenario()->mutable_scene()->mutable_materials()->RemoveLast(); },
       "spec.experiments[0].scenario.scene.materials: the bed's die_material 1"},
  };
  for (const Case& c : cases) {
    v1::CampaignSpec spec = BedSpecCampaign();
    c.edit(spec.mutable_experiments(0));
    absl::Status s = ValidateCampaignSpec(spec);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.field << " " << s;
    EXPECT_EQ(std::string(s.message()).rfind(c.field, 0), 0u) << s.message();
  }
}

}  // namespace
}  // namespace bpmcal::server::campaign
