#include "solver/io/musen_text.h"

#include <algorithm>
#include <cmath>

#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace bpmcal::musen {

absl::Status LineError(const std::string& path, int line, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(path, ":", line, ": ", why));
}

std::pair<std::string, std::string> PairKey(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

namespace {

// Values that follow a time-dependent object key (ExportAsText.cpp); 10, 11, 17 are legacy.
int TdCount(int key) {
  switch (key) {
    case 16:
    case 12:
    case 20:
    case 42:
    case 15:
    case 45:
    case 10:
    case 11:
    case 17:
      return 3;
    case 18:
    case 37:
    case 43:
      return 1;
    case 31:
      return 4;
    case 36:
    case 44:
      return 9;
    default:
      return -1;
  }
}

// Tokens of one line with typed reads that fail with "<path>:<line>: <reason>".
class Cursor {
 public:
  Cursor(std::vector<std::string> tokens, const std::string& path, int line)
      : tok_(std::move(tokens)), path_(path), line_(line) {}
  bool done() const { return pos_ >= tok_.size(); }
  std::size_t left() const { return tok_.size() - pos_; }
  const std::string& peek() const { return tok_[pos_]; }
  absl::Status Error(const std::string& why) const { return LineError(path_, line_, why); }
  absl::StatusOr<std::string> Str(const std::string& what) {
    if (done()) return Error(absl::StrCat("truncated: ", what, " missing"));
    return tok_[pos_++];
  }
  absl::StatusOr<double> Num(const std::string& what) {
    if (done()) return Error(absl::StrCat("truncated: ", what, " missing"));
    double v;
    if (!absl::SimpleAtod(tok_[pos_], &v) || !std::isfinite(v)) {
      return Error(absl::StrCat(what, ": \"", tok_[pos_], "\" is not a finite number"));
    }
    ++pos_;
    return v;
  }
  absl::Status Nums(const std::string& what, int n, std::vector<double>* out) {
    for (int k = 0; k < n; ++k) {
      absl::StatusOr<double> v = Num(absl::StrCat(what, " value ", k + 1, " of ", n));
      if (!v.ok()) return v.status();
      out->push_back(*v);
    }
    return absl::OkStatus();
  }
  // A non-negative integer (MUSEN reads IDs and counts as doubles and truncates).
  absl::StatusOr<std::uint64_t> Index(const std::string& what) {
    absl::StatusOr<double> v = Num(what);
    if (!v.ok()) return v.status();
    if (*v < 0.0 || *v > 4e9) return Error(absl::StrCat(what, ": ", *v, " is not a valid index"));
    return static_cast<std::uint64_t>(*v);
  }
  int line() const { return line_; }

 private:
  std::vector<std::string> tok_;
  std::size_t pos_ = 0;
  const std::string& path_;
  int line_;
};

std::vector<std::string> Tokens(absl::string_view line) {
  return absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
}

absl::Status ParseObject(Cursor& c, Scene& s) {
  Object o;
  o.line = c.line();
  c.Str("key").IgnoreError();
  BPMCAL_ASSIGN(id, c.Index("object ID"));
  o.id = id;
  // MUSEN refuses an object line that does not continue "1 TYPE 5 GEOMETRY".
  BPMCAL_ASSIGN(k1, c.Str("key 1 (type)"));
  if (k1 != "1") return c.Error(absl::StrCat("object ", id, ": expected key 1 (type), got ", k1));
  BPMCAL_ASSIGN(type, c.Index("object type"));
  o.type = static_cast<int>(type);
  int geom_values;
  switch (o.type) {
    case kSphere:
      geom_values = 2;
      break;
    case kSolidBond:
    case kLiquidBond:
      geom_values = 4;
      break;
    case kWall:
      geom_values = 0;
      break;
    default:
      return c.Error(absl::StrCat("object ", id, ": unknown object type ", o.type));
  }
  BPMCAL_ASSIGN(k5, c.Str("key 5 (geometry)"));
  if (k5 != "5") return c.Error(absl::StrCat("object ", id, ": expected key 5, got ", k5));
  if (auto st = c.Nums(absl::StrCat("object ", id, " geometry (key 5)"), geom_values, &o.geom);
      !st.ok())
    return st;
  bool in_td = false;
  while (!c.done()) {
    BPMCAL_ASSIGN(key_text, c.Str("key"));
    int key;
    if (!absl::SimpleAtoi(key_text, &key)) {
      return c.Error(absl::StrCat("object ", id, ": \"", key_text, "\" is not a key"));
    }
    if (key == 23) {
      BPMCAL_ASSIGN(cmp, c.Str("compound key"));
      o.compound = cmp == "Undefined" ? "" : cmp;
    } else if (key == 24) {
      BPMCAL_ASSIGN(t0, c.Num("activity start"));
      BPMCAL_ASSIGN(t1, c.Num("activity end"));
      o.t0 = t0;
      o.t1 = t1;
    } else if (key == 2) {
      BPMCAL_ASSIGN(t, c.Num("time point"));
      s.times.insert(t);
      in_td = !o.has_td || t < o.td_time;  // keep the earliest time point's values
      if (in_td) {
        o.td.clear();
        o.td_time = t;
        o.has_td = true;
      }
    } else if (TdCount(key) > 0) {
      if (!o.has_td) return c.Error(absl::StrCat("object ", id, ": key ", key, " before key 2"));
      std::vector<double> v;
      if (auto st = c.Nums(absl::StrCat("object ", id, " key ", key), TdCount(key), &v); !st.ok())
        return st;
      if (in_td) o.td[key] = std::move(v);
    } else {
      return c.Error(absl::StrCat("object ", id, ": unknown key ", key));
    }
  }
  s.objects.push_back(std::move(o));
  return absl::OkStatus();
}

absl::Status ParseMotion(Cursor& c, Geometry& g) {
  BPMCAL_ASSIGN(type, c.Index("motion type"));
  BPMCAL_ASSIGN(n, c.Index("interval count"));
  if (type > 3) return c.Error(absl::StrCat("unknown motion type ", type));
  g.motion_type = static_cast<int>(type);
  g.motion.clear();
  for (std::uint64_t k = 0; k < n; ++k) {
    std::vector<double> v;
    if (auto st = c.Nums(absl::StrCat("motion interval ", k + 1), 11, &v); !st.ok()) return st;
    Interval in;
    in.force_dependent = type >= 2;
    in.t_begin = v[0];  // time-dependent: t_begin, t_end; force-dependent: F_limit, limit type
    in.t_end = v[1];
    in.v = {v[2], v[3], v[4]};
    in.center = {v[5], v[6], v[7]};  // text order: v, centre, omega
    in.omega = {v[8], v[9], v[10]};
    g.motion.push_back(in);
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ParseSceneText(const std::string& text, const std::string& path, Scene& s) {
  int line_no = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    std::vector<std::string> tok = Tokens(line);
    if (tok.empty()) continue;
    Cursor c(tok, path, line_no);
    int key;
    if (!absl::SimpleAtoi(tok[0], &key)) return c.Error("a record must start with an integer key");
    const std::size_t values = tok.size() - 1;
    auto need = [&](std::size_t n) -> absl::Status {
      if (values < n) {
        return c.Error(
            absl::StrCat("truncated: record ", key, " needs ", n, " values, has ", values));
      }
      return absl::OkStatus();
    };
    switch (key) {
      case 0:
        if (auto st = ParseObject(c, s); !st.ok()) return st;
        continue;
      case 22:
      case 28: {
        if (auto st = need(key == 22 ? 6 : 10); !st.ok()) return st;
        c.Str("key").IgnoreError();
        std::vector<double> v;
        if (auto st = c.Nums(absl::StrCat("record ", key), key == 22 ? 6 : 10, &v); !st.ok())
          return st;
        (key == 22 ? s.domain : s.pbc) = v;
        break;
      }
      case 29:
      case 30: {
        c.Str("key").IgnoreError();
        BPMCAL_ASSIGN(flag, c.Num(absl::StrCat("record ", key, " flag")));
        (key == 29 ? s.anisotropy : s.contact_radius) = flag != 0.0;
        break;
      }
      case 25: {
        if (auto st = need(7); !st.ok()) return st;
        Geometry g;
        g.line = line_no;
        g.name = tok[1];
        g.key = tok[2];
        c.Str("key").IgnoreError();
        c.Str("name").IgnoreError();
        c.Str("key").IgnoreError();
        std::vector<double> v;
        if (auto st = c.Nums("geometry (25)", 5, &v); !st.ok()) return st;
        g.mass = v[0];
        g.free_axis = v[1] != 0.0 || v[2] != 0.0 || v[3] != 0.0;
        g.rot_centroid = v[4] != 0.0;
        s.geometries.push_back(std::move(g));
        break;
      }
      case 26:
      case 27: {
        if (s.geometries.empty()) {
          return c.Error(absl::StrCat("record ", key, " before any geometry record 25"));
        }
        Geometry& g = s.geometries.back();
        c.Str("key").IgnoreError();
        if (key == 26) {
          if (auto st = ParseMotion(c, g); !st.ok()) return st;
        } else {
          BPMCAL_ASSIGN(n, c.Index("wall count"));
          for (std::uint64_t k = 0; k < n; ++k) {
            BPMCAL_ASSIGN(id, c.Index(absl::StrCat("wall ID ", k + 1, " of ", n)));
            g.walls.push_back(id);
          }
        }
        break;
      }
      case 32:
      case 33: {
        if (auto st = need(2); !st.ok()) return st;
        c.Str("key").IgnoreError();
        const std::string a = *c.Str("key"), b = *c.Str(key == 32 ? "name" : "key");
        std::map<int, double> props;
        while (!c.done()) {
          BPMCAL_ASSIGN(id, c.Index("property ID"));
          BPMCAL_ASSIGN(v, c.Num(absl::StrCat("property ", id)));
          props[static_cast<int>(id)] = v;
        }
        if (key == 32) {
          s.compounds.push_back({a, b, std::move(props)});
        } else {
          s.interactions[PairKey(a, b)] = std::move(props);
        }
        break;
      }
      case 34:
      case 38:
      case 39:
      case 40:
      case 41:
        ++s.ignored_records[key];
        continue;
      default:
        return c.Error(absl::StrCat("unknown record key ", key));
    }
    if (!c.done()) {
      return c.Error(absl::StrCat("record ", key, ": unexpected extra value \"", c.peek(), "\""));
    }
  }
  return absl::OkStatus();
}

namespace {

bool Truthy(const std::string& v) {
  const std::string u = absl::AsciiStrToUpper(v);
  return u == "YES" || u == "1" || u == "TRUE" || u == "ON";
}

// Reads the jobs of a CMusen script; the last SIMULATOR job (SIMULATOR is the default
// component) gives the run settings.

}  // namespace

absl::Status ParseScript(const std::string& text, const std::string& path, Script& out,
                         std::vector<std::string>& unmapped, std::vector<std::string>& notes) {
  std::vector<std::vector<std::pair<int, std::vector<std::string>>>> jobs(1);
  int line_no = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    std::vector<std::string> tok = Tokens(line);
    if (tok.empty()) continue;
    tok[0] = absl::AsciiStrToUpper(tok[0]);
    if (tok[0] == "JOB" || tok[0] == "NEW_JOB") {
      if (!jobs.back().empty()) jobs.emplace_back();
      continue;
    }
    jobs.back().emplace_back(line_no, std::move(tok));
  }
  int sim_jobs = 0;
  const std::vector<std::pair<int, std::vector<std::string>>>* sim = nullptr;
  for (const auto& job : jobs) {
    if (job.empty()) continue;
    std::string component = "SIMULATOR";
    for (const auto& [n, tok] : job) {
      if (tok[0] == "COMPONENT" && tok.size() > 1) component = absl::AsciiStrToUpper(tok[1]);
    }
    if (component == "SIMULATOR" || component == "3") {
      ++sim_jobs;
      sim = &job;
    }
  }
  if (sim == nullptr) {
    notes.push_back(absl::StrCat(path, ": no SIMULATOR job; run settings from defaults"));
    return absl::OkStatus();
  }
  if (sim_jobs > 1) {
    unmapped.push_back(
        absl::StrCat(path, ": ", sim_jobs, " SIMULATOR jobs; only the last one is imported"));
  }
  out.present = true;
  for (const auto& [n, tok] : *sim) {
    Cursor c(tok, path, n);
    const std::string key = *c.Str("key");
    auto num = [&](const std::string& what) { return c.Num(absl::StrCat(key, " ", what)); };
    auto model_of = [&](const std::string& name) {
      std::string lower = absl::AsciiStrToLower(name);
      if (absl::StartsWith(lower, "modelpp")) return std::string("PP");
      if (absl::StartsWith(lower, "modelpw")) return std::string("PW");
      if (absl::StartsWith(lower, "modelsb")) return std::string("SB");
      return std::string("other");
    };
    auto set_model = [&](const std::string& kind, const std::string& name) {
      if (kind == "PP")
        out.pp_model = name;
      else if (kind == "PW")
        out.pw_model = name;
      else if (kind == "SB")
        out.sb_model = name;
      else
        out.other_models.push_back(name);
    };
    auto read_params = [&]() -> absl::Status {
      while (c.left() >= 2) {
        const std::string k = absl::AsciiStrToUpper(*c.Str("parameter"));
        BPMCAL_ASSIGN(v, c.Num(k));
        out.sb_params[k] = v;
      }
      if (!c.done()) return c.Error(absl::StrCat(key, ": parameter ", c.peek(), " has no value"));
      return absl::OkStatus();
    };
    if (key == "SOURCE_FILE" || key == "RESULT_FILE" || key == "COMPONENT") continue;
    if (key == "MODEL_PP" || key == "MODEL_PW" || key == "MODEL_SB" || key == "MODEL_LB" ||
        key == "MODEL_EF" || key == "MODEL") {
      BPMCAL_ASSIGN(name, c.Str("model name"));
      set_model(key == "MODEL" ? model_of(name) : key.substr(6), name);
    } else if (key == "MODEL_SB_PARAMS") {
      if (auto st = read_params(); !st.ok()) return st;
    } else if (key == "MODEL_PARAMS") {
      BPMCAL_ASSIGN(name, c.Str("model name"));
      if (model_of(name) == "SB") {
        if (auto st = read_params(); !st.ok()) return st;
      } else {
        unmapped.push_back(absl::StrCat(path, ":", n, ": MODEL_PARAMS of ", name,
                                        " (only the bond model has parameters bpmcal maps)"));
        while (!c.done()) c.Str("").IgnoreError();
      }
    } else if (key == "MODEL_PP_PARAMS" || key == "MODEL_PW_PARAMS" || key == "MODEL_LB_PARAMS" ||
               key == "MODEL_EF_PARAMS") {
      unmapped.push_back(absl::StrCat(path, ":", n, ": ", key, " (no equivalent)"));
      while (!c.done()) c.Str("").IgnoreError();
    } else if (key == "CONNECTED_PP_CONTACT") {
      BPMCAL_ASSIGN(v, c.Str("YES/NO"));
      out.connected_contact = Truthy(v);
    } else if (key == "SIMULATION_STEP" || key == "END_TIME" || key == "SAVING_STEP") {
      BPMCAL_ASSIGN(v, num("value"));
      if (!(v > 0.0)) return c.Error(absl::StrCat(key, ": must be > 0"));
      (key == "SIMULATION_STEP" ? out.dt : key == "END_TIME" ? out.end_time : out.saving_step) = v;
    } else if (key == "EXT_ACCEL") {
      std::vector<double> v;
      if (auto st = c.Nums(key, 3, &v); !st.ok()) return st;
      out.ext_accel = Vec3{v[0], v[1], v[2]};
    } else if (key == "SIMULATION_DOMAIN") {
      std::vector<double> v;
      if (auto st = c.Nums(key, 6, &v); !st.ok()) return st;
      out.domain = v;
    } else if (key == "GEOMETRY_MOTION_TIME") {
      BPMCAL_ASSIGN(g, c.Str("geometry"));
      std::vector<double> v;
      if (auto st = c.Nums(key, 11, &v); !st.ok()) return st;
      Interval in;
      in.t_begin = v[0];
      in.t_end = v[1];
      in.v = {v[2], v[3], v[4]};
      in.omega = {v[5], v[6], v[7]};  // script order: v, omega, centre
      in.center = {v[8], v[9], v[10]};
      out.motion.emplace_back(g, in);
    } else if (key == "INTERACTION_PROPERTY") {
      BPMCAL_ASSIGN(name, c.Str("property name"));
      BPMCAL_ASSIGN(a, c.Str("compound 1"));
      BPMCAL_ASSIGN(b, c.Str("compound 2"));
      BPMCAL_ASSIGN(v, num("value"));
      out.interaction_props.emplace_back(absl::AsciiStrToUpper(name), a, b, v);
    } else if (key == "RESET_INITIAL_BOND_LENGTH") {
      out.reset_bond_length = !c.done() && Truthy(*c.Str(""));
    } else if (key == "VARIABLE_TIME_STEP" || key == "ANISOTROPY" || key == "DIFF_CONTACT_RADIUS") {
      if (!c.done() && Truthy(*c.Str(""))) {
        unmapped.push_back(absl::StrCat(path, ":", n, ": ", key, " YES (no equivalent)"));
      }
    } else if (key == "PBC_FLAGS") {
      bool any = false;
      while (!c.done()) any = Truthy(*c.Str("")) || any;
      if (any) unmapped.push_back(absl::StrCat(path, ":", n, ": periodic boundaries (PBC_FLAGS)"));
    } else if (key == "SIMULATOR_TYPE" || key == "VERLET_AUTO" || key == "VERLET_COEF" ||
               key == "VERLET_MAX_CELLS" || key == "MAX_PART_MOVE" || key == "STEP_INC_FACTOR" ||
               key == "MONITOR" || key == "SAVE_COLLISIONS" || key == "PBC_DOMAIN" ||
               absl::StartsWith(key, "SELECTIVE_SAVING") || absl::StartsWith(key, "TEXT_EXPORT") ||
               key == "TIME_INTERVAL" || absl::StartsWith(key, "PACK_GEN") ||
               absl::StartsWith(key, "BOND_GEN") || key == "MIXTURE_PROPERTY") {
      notes.push_back(absl::StrCat(path, ":", n, ": ", key,
                                   " ignored (no effect on bpmcal's physics; see docs/musen.md)"));
      continue;
    } else {
      // GEOMETRY_MOTION_FORCE, *_FACTOR, STOP_CRITERION, LIMIT_PARTICLE_VELOCITY,
      // MATERIAL_PROPERTY and any key bpmcal does not know.
      unmapped.push_back(absl::StrCat(path, ":", n, ": ", absl::StrJoin(tok, " ")));
      continue;
    }
    if (!c.done()) {
      return c.Error(absl::StrCat(key, ": unexpected extra value \"", c.peek(), "\""));
    }
  }
  return absl::OkStatus();
}

}  // namespace bpmcal::musen
