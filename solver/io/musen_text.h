// MUSEN 1.74 text scene export and CMusen script, parsed into plain records (no mapping to
// bpmcal yet: solver/io/musen_import.cc does that). Format facts as in docs/musen.md.
// Internal to solver/io; every function is a pure function of its arguments (thread-safe).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "solver/model/vec3.h"

// Declares `lhs` from a StatusOr expression, or returns its status (the parsers' one idiom).
#define BPMCAL_ASSIGN(lhs, expr)                \
  auto lhs##_or = (expr);                       \
  if (!lhs##_or.ok()) return lhs##_or.status(); \
  auto lhs = *std::move(lhs##_or)

namespace bpmcal::musen {

// MUSEN object types (MUSENDefinitions.h).
inline constexpr int kSphere = 1, kSolidBond = 9, kLiquidBond = 13, kWall = 14;
// MUSEN property IDs (DefinesMDB.h) and their defaults.
inline constexpr int kDensity = 0, kYoungs = 7, kPoisson = 10;
inline constexpr int kRestitution = 200, kSliding = 201, kRolling = 202;
// MUSEN's default of a compound (0-15) or interaction (200-202) property.
inline double PropertyDefault(int id) {
  switch (id) {
    case kDensity:
      return 1000.0;
    case kYoungs:
      return 1e9;
    case kPoisson:
      return 0.2;
    case kRestitution:
      return 0.6;
    case kSliding:
      return 0.45;
    case kRolling:
      return 0.05;
    default:
      return 0.0;
  }
}

// INVALID_ARGUMENT "<path>:<line>: <why>".
absl::Status LineError(const std::string& path, int line, const std::string& why);

// One object line (key 0): a particle, bond or triangular wall; SI values as written.
struct Object {
  std::uint64_t id = 0;
  int type = 0, line = 0;
  std::vector<double> geom;
  std::string compound;
  double t0 = 0.0, t1 = 1e300;
  double td_time = 0.0;
  bool has_td = false;
  std::map<int, std::vector<double>> td;  // values of the earliest time point
};

// One motion interval of a geometry (record 26 or GEOMETRY_MOTION_TIME). Force-dependent
// intervals keep F_limit and the limit type in t_begin and t_end.
struct Interval {
  double t_begin = 0.0, t_end = 0.0;
  Vec3 v, center, omega;
  bool force_dependent = false;
};

// A geometry (records 25, 26, 27): its walls by object ID and its motion.
struct Geometry {
  std::string name, key;
  double mass = 0.0;
  bool free_axis = false, rot_centroid = false;
  int motion_type = 0, line = 0;
  std::vector<Interval> motion;
  std::vector<std::uint64_t> walls;
};

// A compound (record 32): property ID -> value; missing IDs take PropertyDefault.
struct Compound {
  std::string key, name;
  std::map<int, double> props;
  double Get(int id) const {
    auto it = props.find(id);
    return it == props.end() ? PropertyDefault(id) : it->second;
  }
};

// Everything a scene export holds that the import uses or reports.
struct Scene {
  std::vector<Object> objects;
  std::vector<Geometry> geometries;
  std::vector<Compound> compounds;
  std::map<std::pair<std::string, std::string>, std::map<int, double>> interactions;
  std::optional<std::vector<double>> domain, pbc;
  bool anisotropy = false, contact_radius = false;
  std::set<double> times;
  std::map<int, int> ignored_records;  // key -> count (34, 38, 39, 40, 41)
};

// The unordered pair key of two compounds.
std::pair<std::string, std::string> PairKey(const std::string& a, const std::string& b);

// Parses a scene export into `s`. INVALID_ARGUMENT "<path>:<line>: <reason>" for a malformed,
// truncated or unknown record.
absl::Status ParseSceneText(const std::string& text, const std::string& path, Scene& s);

// The run settings of a CMusen script's SIMULATOR job (unset = not given).
struct Script {
  bool present = false;
  std::string pp_model, pw_model, sb_model;
  std::vector<std::string> other_models;
  std::map<std::string, double> sb_params;
  std::optional<bool> connected_contact;
  std::optional<double> dt, end_time, saving_step;
  std::optional<Vec3> ext_accel;
  std::optional<std::vector<double>> domain;
  bool reset_bond_length = false;
  // Geometry (name, key or 0-based index) -> intervals, replacing the scene's motion.
  std::vector<std::pair<std::string, Interval>> motion;
  std::vector<std::tuple<std::string, std::string, std::string, double>> interaction_props;
};

// Reads the last SIMULATOR job of a CMusen script into `out` (out.present = true if any).
// Keys bpmcal cannot reproduce go to `unmapped`, output-only keys to `notes` (with path:line).
// INVALID_ARGUMENT "<path>:<line>: <reason>" for a missing or bad value.
absl::Status ParseScript(const std::string& text, const std::string& path, Script& out,
                         std::vector<std::string>& unmapped, std::vector<std::string>& notes);

}  // namespace bpmcal::musen
