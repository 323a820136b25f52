// The bed file (common/formats/bed_file.h): bit-identical round trip, refusal of truncated and
// corrupted files with a clear error, the spec hash, and MergeBed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/formats/bed_file.h"
#include "common/formats/sha256.h"
#include "common/formats/spec_file.h"
#include "common/formats/validate.h"
#include "google/protobuf/util/message_differencer.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal {
namespace {

using ::testing::HasSubstr;

const std::string kBed = std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/beds/bed8.bpmbed";

std::string FixtureBytes() {
  absl::StatusOr<std::string> b = ReadFileToString(kBed);
  EXPECT_TRUE(b.ok()) << b.status();
  return b.ok() ? *b : std::string();
}

TEST(BedFile, RoundTripIsBitIdentical) {
  const std::string bytes = FixtureBytes();
  absl::StatusOr<v1::Bed> bed = ParseBedFile(bytes, "fixture");
  ASSERT_TRUE(bed.ok()) << bed.status();
  EXPECT_EQ(bed->facts().beads(), 8u);
  EXPECT_EQ(bed->scene().particles_size(), 112);
  EXPECT_EQ(SerializeBedFile(*bed), bytes);  // parse + serialize reproduces every byte
  test_util::TempDir dir;
  const std::string path = dir.path() + "/copy.bpmbed";
  ASSERT_TRUE(SaveBedFile(*bed, path).ok());
  absl::StatusOr<v1::Bed> again = LoadBedFile(path);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*bed, *again));
  // Doubles by their bits, not by value alone.
  for (int i = 0; i < bed->scene().particles_size(); ++i) {
    const double a = bed->scene().particles(i).position_m().z();
    const double b = again->scene().particles(i).position_m().z();
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
  }
  EXPECT_EQ(*ReadFileToString(path), bytes);
}

TEST(BedFile, TruncatedFilesAreRefused) {
  const std::string bytes = FixtureBytes();
  for (std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{51}, std::size_t{83},
                        std::size_t{84}, bytes.size() / 2, bytes.size() - 33, bytes.size() - 1}) {
    absl::StatusOr<v1::Bed> bed = ParseBedFile(bytes.substr(0, n), "cut.bpmbed");
    ASSERT_FALSE(bed.ok()) << n;
    EXPECT_EQ(bed.status().code(), absl::StatusCode::kDataLoss) << n;
    EXPECT_THAT(bed.status().message(), HasSubstr("cut.bpmbed: truncated")) << n;
  }
  absl::StatusOr<v1::Bed> longer = ParseBedFile(bytes + "x", "long.bpmbed");
  ASSERT_FALSE(longer.ok());
  EXPECT_THAT(longer.status().message(), HasSubstr("trailing bytes"));
}

TEST(BedFile, CorruptedFilesAreRefused) {
  const std::string bytes = FixtureBytes();
  // Any single flipped byte anywhere is refused (every 13th byte, and the last).
  for (std::size_t at = 0; at < bytes.size(); at += (at + 13 < bytes.size() ? 13 : 1)) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x20);
    absl::StatusOr<v1::Bed> bed = ParseBedFile(bad, "bad.bpmbed");
    ASSERT_FALSE(bed.ok()) << "byte " << at;
    EXPECT_EQ(bed.status().code(), absl::StatusCode::kDataLoss) << "byte " << at;
    if (at + 13 >= bytes.size() && at + 1 == bytes.size()) break;
  }
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_THAT(ParseBedFile(magic, "m").status().message(), HasSubstr("not a bed file"));
  std::string version = bytes;
  version[8] = 2;
  EXPECT_THAT(ParseBedFile(version, "v").status().message(),
              HasSubstr("version 2 is not supported"));
  std::string payload = bytes;
  payload[200] = static_cast<char>(payload[200] ^ 1);
  EXPECT_THAT(ParseBedFile(payload, "p").status().message(), HasSubstr("checksum mismatch"));
}

TEST(BedFile, SpecHashNamesTheRecipe) {
  absl::StatusOr<v1::Bed> bed = ParseBedFile(FixtureBytes(), "fixture");
  ASSERT_TRUE(bed.ok());
  v1::BedSpec spec = bed->spec();
  const std::string h = BedSpecHash(spec);
  EXPECT_EQ(h.size(), 64u);
  EXPECT_EQ(BedSpecHash(spec), h);
  spec.set_seed(spec.seed() + 1);
  EXPECT_NE(BedSpecHash(spec), h);
  // SHA-256 of "abc" (FIPS 180-2, appendix B.1).
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(BedFile, MergeBedGivesTheCompactionItsParticlesDieAndHeight) {
  absl::StatusOr<v1::Bed> bed = ParseBedFile(FixtureBytes(), "fixture");
  ASSERT_TRUE(bed.ok());
  absl::StatusOr<std::string> text =
      ReadFileToString(std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/beds/compact8.json");
  ASSERT_TRUE(text.ok());
  v1::SimulationSpec spec;
  ASSERT_TRUE(ParseJson(*text, "", &spec).ok());
  EXPECT_FALSE(ValidateSpec(spec).ok());  // no particles of its own
  absl::StatusOr<v1::SimulationSpec> merged = MergeBed(spec, *bed, "abc");
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_TRUE(ValidateSpec(*merged).ok()) << ValidateSpec(*merged);
  EXPECT_EQ(merged->scene().particles_size(), 112);
  EXPECT_EQ(merged->scene().walls_size(), 2);
  EXPECT_EQ(merged->scenario().compaction().die_diameter_m(), 0.008);
  EXPECT_EQ(merged->scenario().compaction().bed_height_m(), bed->facts().height_max_m());
  EXPECT_EQ(merged->bed_sha256(), "abc");
  // A scene with its own particles cannot take a bed.
  absl::StatusOr<v1::SimulationSpec> twice = MergeBed(*merged, *bed, "abc");
  ASSERT_FALSE(twice.ok());
  EXPECT_THAT(twice.status().message(), HasSubstr("holds only materials and laws"));
}

TEST(BedSpecValidation, NamesTheField) {
  absl::StatusOr<v1::Bed> bed = ParseBedFile(FixtureBytes(), "fixture");
  ASSERT_TRUE(bed.ok());
  EXPECT_TRUE(ValidateBedSpec(bed->spec()).ok());
  v1::BedSpec s = bed->spec();
  s.set_die_diameter_m(0.003);
  EXPECT_THAT(ValidateBedSpec(s).message(), HasSubstr("bed.die_diameter_m: must exceed"));
  s = bed->spec();
  s.set_bead_count(0);
  EXPECT_THAT(ValidateBedSpec(s).message(), HasSubstr("bed.bead_count"));
  s = bed->spec();
  s.set_generation_height_m(0.004);
  EXPECT_THAT(ValidateBedSpec(s).message(), HasSubstr("bed.generation_height_m: too low"));
  s = bed->spec();
  s.mutable_base()->mutable_bond_law()->set_youngs_modulus_pa(-1);
  EXPECT_THAT(ValidateBedSpec(s).message(), HasSubstr("bed.base.bond_law.youngs_modulus_pa"));
  s = bed->spec();
  s.set_die_material(7);
  EXPECT_THAT(ValidateBedSpec(s).message(), HasSubstr("bed.die_material"));
  s = bed->spec();
  s.mutable_bead()->set_particle_radius_m(0.01);
  EXPECT_THAT(ValidateBedSpec(s).message(), HasSubstr("bed.bead.particle_radius_m"));
}

// Every shipped bed example (examples/*/bed.json) is a valid recipe, states a die diameter, and
// its compact.json is a compaction whose scene takes a bed.
TEST(BedExamples, EveryShippedBedValidates) {
  int found = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(BPMCAL_SOURCE_DIR) + "/examples")) {
    const std::string dir = entry.path().string();
    if (!std::filesystem::exists(dir + "/bed.json")) continue;
    ++found;
    v1::BedSpec bed;
    ASSERT_TRUE(ParseJson(*ReadFileToString(dir + "/bed.json"), "bed.", &bed).ok()) << dir;
    EXPECT_TRUE(ValidateBedSpec(bed).ok()) << dir << ": " << ValidateBedSpec(bed);
    EXPECT_GT(bed.die_diameter_m(), 0.0) << dir;
    v1::SimulationSpec compact;
    ASSERT_TRUE(ParseJson(*ReadFileToString(dir + "/compact.json"), "", &compact).ok()) << dir;
    EXPECT_TRUE(compact.scenario().has_compaction()) << dir;
    EXPECT_EQ(compact.scene().particles_size(), 0) << dir;
  }
  EXPECT_GE(found, 3);  // bed-100, bed-125, bed-150
}

}  // namespace
}  // namespace bpmcal
