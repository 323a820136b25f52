// CSV tables and SI records: delimiters, header mapping, units, repetition column, and every
// refusal with its file, line and reason.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/experiment/csv.h"
#include "common/experiment/records.h"

namespace bpmcal::experiment {
namespace {

using ::testing::ElementsAre;

TEST(CsvTest, DetectsTheDelimiterFromTheHeader) {
  auto comma = ParseCsv("Time,Distance,Force\n1,2,3\n", "a.csv");
  ASSERT_TRUE(comma.ok()) << comma.status();
  EXPECT_EQ(comma->delimiter, ',');
  EXPECT_THAT(comma->header, ElementsAre("Time", "Distance", "Force"));
  // A semicolon file whose numbers use decimal commas: the header has no comma, two ';'.
  auto semi = ParseCsv("\xEF\xBB\xBF Time ; \"Distance\";Force\r\n\r\n0,5;1,25;3\r\n", "b.csv");
  ASSERT_TRUE(semi.ok()) << semi.status();
  EXPECT_EQ(semi->delimiter, ';');
  EXPECT_THAT(semi->header, ElementsAre("Time", "Distance", "Force"));
  ASSERT_EQ(semi->rows.size(), 1u);
  EXPECT_EQ(semi->rows[0].line, 3);  // the blank line 2 is skipped but counted
  auto d = NumberField(*semi, semi->rows[0], 1, "b.csv");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(*d, 1.25);
}

TEST(CsvTest, ColumnsMatchCaseInsensitively) {
  auto t = ParseCsv("time,DISTANCE, force \n", "a.csv");
  ASSERT_TRUE(t.ok());
  auto c = FindColumn(*t, " Force", "a.csv");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c, 2);
}

absl::Status ReadError(absl::string_view text, const v1::ExperimentSource& source = {}) {
  auto r = ReadRecords(text, "a.csv", source);
  return r.ok() ? absl::OkStatus() : r.status();
}

TEST(RecordsTest, RefusesMissingColumnNamingItAndTheHeaderLine) {
  absl::Status s = ReadError("\nTime,Dist,Force\n0,0,0\n");
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_EQ(s.message(), "a.csv:2: missing column \"Distance\" (columns: Time, Dist, Force)");
  v1::ExperimentSource src;
  src.set_repetition_column("Run");
  EXPECT_EQ(ReadError("Time,Distance,Force\n0,0,0\n", src).message(),
            "a.csv:1: missing column \"Run\" (columns: Time, Distance, Force)");
}

TEST(RecordsTest, RefusesFilesWithoutData) {
  EXPECT_EQ(ReadError("").message(), "a.csv:1: no header line (empty file)");
  EXPECT_EQ(ReadError("\n\n").message(), "a.csv:3: no header line (empty file)");
  EXPECT_EQ(ReadError("Time,Distance,Force\n").message(), "a.csv:2: no data rows after the header");
}

TEST(RecordsTest, RefusesNonNumericAndMissingFields) {
  EXPECT_EQ(ReadError("Time,Distance,Force\n0,0,0\n0.1,abc,1\n").message(),
            "a.csv:3: column \"Distance\": not a number: \"abc\"");
  EXPECT_EQ(ReadError("Time,Distance,Force\n0,0,0\n0.1,0.1\n").message(),
            "a.csv:3: column \"Force\": missing field");
  EXPECT_EQ(ReadError("Time,Distance,Force\n0,0,nan\n").message(),
            "a.csv:2: column \"Force\": not a number: \"nan\"");
  // A decimal comma is not accepted in a comma-separated file: "1,5" is two fields there.
  EXPECT_EQ(ReadError("Time,Distance,Force\n0,0,1.5x\n").message(),
            "a.csv:2: column \"Force\": not a number: \"1.5x\"");
}

TEST(RecordsTest, RefusesADecreasingDistance) {
  EXPECT_EQ(ReadError("Time,Distance,Force\n0,0,0\n0.1,0.2,1\n0.2,0.2,1\n0.3,0.1,2\n").message(),
            "a.csv:5: distance not increasing: 0.1 after 0.2 on line 4");
}

TEST(RecordsTest, ConvertsGramsForceAndLengthUnitsToSi) {
  v1::ExperimentSource src;
  src.set_force_unit(v1::FORCE_UNIT_GRAM_FORCE);
  src.set_distance_unit(v1::LENGTH_UNIT_MICROMETRE);
  auto r = ReadRecords("Time,Distance,Force\n0,0,0\n0.5,250,1000\n", "a.csv", src);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->size(), 1u);
  // 1 gf = 9.80665e-3 N exactly by definition; 1 um = 1e-6 m.
  EXPECT_THAT((*r)[0].force_n, ElementsAre(0.0, 1000 * 9.80665e-3));
  EXPECT_THAT((*r)[0].distance_m, ElementsAre(0.0, 250 * 1e-6));
  EXPECT_THAT((*r)[0].time_s, ElementsAre(0.0, 0.5));
  EXPECT_THAT((*r)[0].lines, ElementsAre(2, 3));
  EXPECT_EQ((*r)[0].source, "a.csv");
}

TEST(RecordsTest, SplitsARepetitionColumnInOrderOfFirstAppearance) {
  v1::ExperimentSource src;
  src.set_repetition_column("rep");
  src.set_time_column("t");
  src.set_distance_column("d");
  src.set_force_column("f");
  // Distance restarts with each repetition: only within one repetition must it not decrease.
  auto r = ReadRecords("rep;t;d;f\n2;0;0;0\n2;1;0,5;1\n1;0;0;0\n1;1;1;2\n2;2;1;3\n", "b.csv", src);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].source, "b.csv [rep=2]");
  EXPECT_THAT((*r)[0].distance_m, ElementsAre(0.0, 0.5e-3, 1e-3));
  EXPECT_THAT((*r)[0].force_n, ElementsAre(0.0, 1.0, 3.0));
  EXPECT_THAT((*r)[0].lines, ElementsAre(2, 3, 6));
  EXPECT_EQ((*r)[1].source, "b.csv [rep=1]");
  EXPECT_THAT((*r)[1].distance_m, ElementsAre(0.0, 1e-3));
  // A decrease within one repetition is still refused, naming it.
  EXPECT_EQ(ReadError("rep,t,d,f\n1,0,1,0\n2,0,0,0\n1,1,0.5,1\n", src).message(),
            "a.csv:4: distance not increasing: 0.5 after 1 on line 2 (rep=1)");
}

}  // namespace
}  // namespace bpmcal::experiment
