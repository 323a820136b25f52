#include "common/experiment/records.h"

#include <map>

#include "absl/strings/str_cat.h"
#include "common/experiment/csv.h"

namespace bpmcal::experiment {
namespace {

// Conversion factors to SI. 1 gf = 9.80665e-3 N (standard gravity, CGPM 1901).
double ForceToNewton(v1::ForceUnit unit) {
  return unit == v1::FORCE_UNIT_GRAM_FORCE ? 9.80665e-3 : 1.0;
}
double LengthToMetre(v1::LengthUnit unit) {
  switch (unit) {
    case v1::LENGTH_UNIT_METRE:
      return 1.0;
    case v1::LENGTH_UNIT_MICROMETRE:
      return 1e-6;
    default:
      return 1e-3;  // millimetre, the Texture Analyzer's default
  }
}

std::string OrDefault(const std::string& name, const char* fallback) {
  return name.empty() ? fallback : name;
}

}  // namespace

absl::StatusOr<std::vector<RawRecord>> ReadRecords(absl::string_view text, absl::string_view file,
                                                   const v1::ExperimentSource& source) {
  if (!source.delimiter().empty() && source.delimiter() != "," && source.delimiter() != ";") {
    return absl::InvalidArgumentError(absl::StrCat(
        file, ": source.delimiter must be \",\" or \";\", not \"", source.delimiter(), "\""));
  }
  absl::StatusOr<CsvTable> table =
      ParseCsv(text, file, source.delimiter().empty() ? '\0' : source.delimiter()[0]);
  if (!table.ok()) return table.status();
  absl::StatusOr<int> t = FindColumn(*table, OrDefault(source.time_column(), "Time"), file);
  if (!t.ok()) return t.status();
  absl::StatusOr<int> d = FindColumn(*table, OrDefault(source.distance_column(), "Distance"), file);
  if (!d.ok()) return d.status();
  absl::StatusOr<int> f = FindColumn(*table, OrDefault(source.force_column(), "Force"), file);
  if (!f.ok()) return f.status();
  int rep = -1;
  if (!source.repetition_column().empty()) {
    absl::StatusOr<int> r = FindColumn(*table, source.repetition_column(), file);
    if (!r.ok()) return r.status();
    rep = *r;
  }
  if (table->rows.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ":", table->header_line + 1, ": no data rows after the header"));
  }
  const double to_n = ForceToNewton(source.force_unit());
  const double to_m = LengthToMetre(source.distance_unit());
  std::vector<RawRecord> records;
  std::map<std::string, size_t> by_value;  // repetition value -> index in records
  for (const CsvRow& row : table->rows) {
    std::string value;
    if (rep >= 0) {
      if (rep >= static_cast<int>(row.fields.size()) || row.fields[rep].empty()) {
        return absl::InvalidArgumentError(absl::StrCat(file, ":", row.line, ": column \"",
                                                       table->header[rep], "\": missing field"));
      }
      value = row.fields[rep];
    }
    auto [it, added] = by_value.emplace(value, records.size());
    if (added) {
      records.emplace_back();
      records.back().source = rep < 0
                                  ? std::string(file)
                                  : absl::StrCat(file, " [", table->header[rep], "=", value, "]");
    }
    RawRecord& r = records[it->second];
    absl::StatusOr<double> time = NumberField(*table, row, *t, file);
    if (!time.ok()) return time.status();
    absl::StatusOr<double> dist = NumberField(*table, row, *d, file);
    if (!dist.ok()) return dist.status();
    absl::StatusOr<double> force = NumberField(*table, row, *f, file);
    if (!force.ok()) return force.status();
    const double distance_m = *dist * to_m;
    if (!r.distance_m.empty() && distance_m < r.distance_m.back()) {
      return absl::InvalidArgumentError(
          absl::StrCat(file, ":", row.line, ": distance not increasing: ", row.fields[*d],
                       " after ", r.distance_m.back() / to_m, " on line ", r.lines.back(),
                       rep < 0 ? "" : absl::StrCat(" (", table->header[rep], "=", value, ")")));
    }
    r.lines.push_back(row.line);
    r.time_s.push_back(*time);
    r.distance_m.push_back(distance_m);
    r.force_n.push_back(*force * to_n);
  }
  return records;
}

}  // namespace bpmcal::experiment
