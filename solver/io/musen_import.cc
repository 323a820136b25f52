// MUSEN text scene + CMusen script -> SimulationSpec. The format facts (keys, value counts,
// defaults) are those of MUSEN 1.74.2 as described in docs/musen.md; the mapping rules are
// stated there too, one table row per MUSEN setting.
#include "solver/io/musen_import.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/formats/spec_file.h"
#include "solver/io/musen_text.h"
#include "solver/model/vec3.h"
#include "solver/scenario/run.h"

namespace bpmcal {
namespace {

using musen::Compound;
using musen::Geometry;
using musen::Interval;
using musen::kDensity;
using musen::kLiquidBond;
using musen::kPoisson;
using musen::kRestitution;
using musen::kRolling;
using musen::kSliding;
using musen::kSolidBond;
using musen::kSphere;
using musen::kWall;
using musen::kYoungs;
using musen::LineError;
using musen::Object;
using musen::PairKey;
using musen::PropertyDefault;
using musen::Script;

v1::Vec3 ToProto(Vec3 v) {
  v1::Vec3 p;
  p.set_x(v.x);
  p.set_y(v.y);
  p.set_z(v.z);
  return p;
}

bool IsZero(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return x == 0.0; });
}

// Point-in-triangle test of a point already (nearly) in the triangle's plane.
bool InTriangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c, Vec3 n) {
  const double s1 = Dot(Cross(b - a, p - a), n), s2 = Dot(Cross(c - b, p - b), n),
               s3 = Dot(Cross(a - c, p - c), n);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

}  // namespace

absl::StatusOr<MusenImport> ImportMusen(const std::string& scene_text,
                                        const std::string& scene_path,
                                        const std::string& script_text,
                                        const std::string& script_path) {
  MusenImport r;
  musen::Scene s;
  if (auto st = musen::ParseSceneText(scene_text, scene_path, s); !st.ok()) return st;
  Script sc;
  if (!script_text.empty()) {
    if (auto st = musen::ParseScript(script_text, script_path, sc, r.unmapped, r.notes); !st.ok())
      return st;
  }
  const std::string& P = scene_path;
  auto unmapped = [&](const std::string& what) { r.unmapped.push_back(what); };
  auto note = [&](const std::string& what) { r.notes.push_back(what); };

  v1::Scene& scene = *r.spec.mutable_scene();
  v1::Scenario& scenario = *r.spec.mutable_scenario();

  // Objects by ID.
  std::map<std::uint64_t, const Object*> by_id;
  for (const Object& o : s.objects) {
    if (!by_id.emplace(o.id, &o).second) {
      return LineError(P, o.line, absl::StrCat("object ID ", o.id, " defined twice"));
    }
  }
  if (s.times.size() > 1) {
    note(absl::StrCat(P, ": ", s.times.size(), " time points; the state at t = ", *s.times.begin(),
                      " s is imported (MUSEN restarts every simulation from t = 0)"));
  }

  // Compounds: materials for particles and walls, the bond law for bonds.
  std::map<std::string, const Compound*> compound;
  for (const Compound& c : s.compounds) compound[c.key] = &c;
  std::map<std::string, std::uint32_t> material_index;
  auto material = [&](const Object& o) -> absl::StatusOr<std::uint32_t> {
    auto it = compound.find(o.compound);
    if (it == compound.end()) {
      return LineError(P, o.line,
                       absl::StrCat("object ", o.id, ": compound \"", o.compound,
                                    "\" is not defined by a record 32"));
    }
    auto [m, fresh] = material_index.emplace(o.compound, scene.materials_size());
    if (fresh) {
      v1::Material* mat = scene.add_materials();
      mat->set_name(o.compound);
      mat->set_youngs_modulus_pa(it->second->Get(kYoungs));
      mat->set_poisson_ratio(it->second->Get(kPoisson));
      mat->set_density_kg_m3(it->second->Get(kDensity));
    }
    return m->second;
  };
  auto activity = [&](const Object& o) {
    if (o.t0 > 0.0 || o.t1 < 1e300) {
      unmapped(
          absl::StrFormat("%s:%d: object %d active only in [%g, %g] s (bpmcal objects exist "
                          "for the whole run)",
                          P, o.line, o.id, o.t0, o.t1));
    }
  };

  // Particles.
  std::map<std::uint64_t, std::uint32_t> particle_index;
  std::map<std::string, int> particles_per_compound;
  bool any_quaternion = false, any_temperature = false, rc_differs = false;
  for (const Object& o : s.objects) {
    if (o.type != kSphere) continue;
    BPMCAL_ASSIGN(m, material(o));
    v1::Particle* p = scene.add_particles();
    particle_index[o.id] = scene.particles_size() - 1;
    ++particles_per_compound[o.compound];
    if (!(o.geom[0] > 0.0)) {
      return LineError(P, o.line, absl::StrCat("particle ", o.id, ": radius must be > 0"));
    }
    p->set_radius_m(o.geom[0]);
    if (o.geom[1] != 0.0 && o.geom[1] != o.geom[0]) rc_differs = true;
    p->set_material(m);
    auto vec = [&](int key) {
      auto it = o.td.find(key);
      return it == o.td.end() ? Vec3{} : Vec3{it->second[0], it->second[1], it->second[2]};
    };
    *p->mutable_position_m() = ToProto(vec(12));
    *p->mutable_velocity_m_s() = ToProto(vec(15));
    *p->mutable_angular_velocity_rad_s() = ToProto(vec(16));
    if (auto it = o.td.find(31); it != o.td.end()) {
      any_quaternion = any_quaternion || it->second != std::vector<double>{1, 0, 0, 0};
    }
    if (auto it = o.td.find(37); it != o.td.end() && !IsZero(it->second)) any_temperature = true;
    activity(o);
  }
  if (scene.particles_size() == 0) {
    return absl::InvalidArgumentError(absl::StrCat(P, ": no particle (object type 1)"));
  }
  if (rc_differs) {
    unmapped(absl::StrCat(P,
                          ": contact radius differs from the radius for some particles (MUSEN "
                          "searches contacts with rc; bpmcal has one radius)"));
  }
  if (any_quaternion) {
    note(absl::StrCat(P,
                      ": particle orientations (key 31) dropped: spheres without anisotropy, "
                      "MUSEN's CPU simulator does not use them either"));
  }
  if (any_temperature) note(absl::StrCat(P, ": particle temperatures dropped (no thermal model)"));

  // Bonds.
  std::set<std::string> bond_compounds;
  bool liquid = false, bond_history = false;
  for (const Object& o : s.objects) {
    if (o.type == kLiquidBond) liquid = true;
    if (o.type != kSolidBond) continue;
    v1::Bond* b = scene.add_bonds();
    for (int end = 0; end < 2; ++end) {
      const auto id = static_cast<std::uint64_t>(o.geom[end]);
      auto it = particle_index.find(id);
      if (it == particle_index.end()) {
        return LineError(P, o.line,
                         absl::StrCat("bond ", o.id, ": end ", id, " is not a particle"));
      }
      (end == 0 ? b->set_i(it->second) : b->set_j(it->second));
    }
    if (b->i() == b->j()) {
      return LineError(P, o.line, absl::StrCat("bond ", o.id, ": both ends are the same particle"));
    }
    if (!(o.geom[2] > 0.0)) {
      return LineError(P, o.line, absl::StrCat("bond ", o.id, ": diameter must be > 0"));
    }
    b->set_radius_m(0.5 * o.geom[2]);
    b->set_initial_length_m(sc.reset_bond_length ? 0.0 : o.geom[3]);
    if (!sc.reset_bond_length && !(o.geom[3] > 0.0)) {
      return LineError(P, o.line, absl::StrCat("bond ", o.id, ": initial length must be > 0"));
    }
    bond_compounds.insert(o.compound);
    for (int key : {45, 43}) {
      if (auto it = o.td.find(key); it != o.td.end() && !IsZero(it->second)) bond_history = true;
    }
    activity(o);
  }
  if (liquid) unmapped(absl::StrCat(P, ": liquid bonds (object type 13)"));
  if (bond_history) {
    unmapped(absl::StrCat(P,
                          ": bonds with an initial tangential overlap or torque (keys 45, 43); "
                          "bpmcal bonds start without shear or moment history"));
  }
  if (sc.reset_bond_length) note("RESET_INITIAL_BOND_LENGTH: L0 = centre distance at t = 0");

  // Bond law: E and nu of the bond compound, the normal law of ModelSBAerogel.
  if (scene.bonds_size() > 0) {
    if (bond_compounds.size() > 1) {
      unmapped(absl::StrCat(P, ": bonds of ", bond_compounds.size(), " compounds (",
                            absl::StrJoin(bond_compounds, ", "),
                            "); bpmcal has one bond law: the first is used"));
    }
    auto it = compound.find(*bond_compounds.begin());
    if (it == compound.end()) {
      return absl::InvalidArgumentError(absl::StrCat(
          P, ": bond compound \"", *bond_compounds.begin(), "\" is not defined by a record 32"));
    }
    v1::BondLaw* law = scene.mutable_bond_law();
    law->set_youngs_modulus_pa(it->second->Get(kYoungs));
    law->set_poisson_ratio(it->second->Get(kPoisson));
    std::string model = sc.sb_model;
    if (model.empty()) {
      if (sc.present) {
        unmapped("the scene has bonds but the script sets no MODEL_SB (MUSEN refuses to run)");
      } else {
        note("no script: bonds follow ModelSBAerogel with MUSEN's default parameters");
      }
      model = "ModelSBAerogel";
    }
    const std::string lower = absl::AsciiStrToLower(model);
    // ModelSBAerogel parameters and their defaults (ModelSBAerogel.cpp).
    const std::map<std::string, double> defaults = {
        {"PLASTIC_STRAIN_COMPR", 0.1},  {"PLASTIC_STRAIN_TENS", 0.05},
        {"SOFTNESS_RATIO_COMPR", -2.0}, {"SOFTNESS_RATIO_TENS", 0.0},
        {"BREAK_STRAIN_TENS", 0.5},     {"HARDNESS_RATIO_COMPR", 0.1},
        {"HARDNESS_RATIO_TENS", 0.1}};
    if (lower == "modelsbaerogel") {
      auto get = [&](const std::string& k) {
        auto p = sc.sb_params.find(k);
        return p == sc.sb_params.end() ? defaults.at(k) : p->second;
      };
      // MUSEN uses the absolute values of the strains (eps_c = -|v|, eps_t = |v|).
      law->set_yield_strain(std::fabs(get("PLASTIC_STRAIN_COMPR")));
      law->set_softening_ratio(get("SOFTNESS_RATIO_COMPR"));
      law->set_interlocking_ratio(get("HARDNESS_RATIO_COMPR"));
      law->set_tension_yield_strain(std::fabs(get("PLASTIC_STRAIN_TENS")));
      law->set_tension_softening_ratio(get("SOFTNESS_RATIO_TENS"));
      law->set_tension_interlocking_ratio(get("HARDNESS_RATIO_TENS"));
      law->set_break_strain(std::fabs(get("BREAK_STRAIN_TENS")));
      for (const auto& [k, v] : sc.sb_params) {
        if (!defaults.count(k))
          note(absl::StrCat("MODEL_SB_PARAMS ", k,
                            " is not a parameter of "
                            "ModelSBAerogel (MUSEN ignores it too)"));
      }
    } else if (lower == "modelsbelastic") {
      law->set_elastic_only(true);
      if (!sc.sb_params.empty()) note("MODEL_SB_PARAMS ignored: ModelSBElastic has none");
    } else {
      unmapped(absl::StrCat("bond model ", model,
                            " (bpmcal has ModelSBAerogel and ModelSBElastic); aerogel law used"));
    }
  }

  // Contact models.
  if (sc.present) {
    if (absl::AsciiStrToLower(sc.pp_model) != "modelpphertzmindlin") {
      unmapped(sc.pp_model.empty()
                   ? std::string("no MODEL_PP: MUSEN would run without particle contacts; "
                                 "bpmcal always has Hertz-Mindlin contacts")
                   : absl::StrCat("particle-particle model ", sc.pp_model,
                                  " (bpmcal has ModelPPHertzMindlin)"));
    }
    if (!sc.pw_model.empty() && absl::AsciiStrToLower(sc.pw_model) != "modelpwhertzmindlin") {
      unmapped(
          absl::StrCat("particle-wall model ", sc.pw_model, " (bpmcal has ModelPWHertzMindlin)"));
    }
    for (const std::string& m : sc.other_models) unmapped(absl::StrCat("model ", m));
  }

  // Interactions, with script overrides.
  for (const auto& [name, a, b, v] : sc.interaction_props) {
    int id = name == "RESTITUTION_COEFFICIENT" ? kRestitution
             : name == "SLIDING_FRICTION"      ? kSliding
             : name == "ROLLING_FRICTION"      ? kRolling
                                               : -1;
    if (id < 0) {
      unmapped(absl::StrCat("INTERACTION_PROPERTY ", name));
      continue;
    }
    s.interactions[PairKey(a, b)][id] = v;
  }
  auto law_of = [&](const std::string& a, const std::string& b) {
    v1::ContactLaw law;
    std::map<int, double> props;
    if (auto it = s.interactions.find(PairKey(a, b)); it != s.interactions.end())
      props = it->second;
    auto get = [&](int id) { return props.count(id) ? props[id] : PropertyDefault(id); };
    law.set_restitution(get(kRestitution));
    law.set_sliding_friction(get(kSliding));
    law.set_rolling_friction(get(kRolling));
    return law;
  };
  auto same = [](const v1::ContactLaw& x, const v1::ContactLaw& y) {
    return x.restitution() == y.restitution() && x.sliding_friction() == y.sliding_friction() &&
           x.rolling_friction() == y.rolling_friction();
  };
  auto describe = [](const v1::ContactLaw& l) {
    return absl::StrFormat("e %g, mu_s %g, mu_r %g", l.restitution(), l.sliding_friction(),
                           l.rolling_friction());
  };
  // Particle compounds, most numerous first (ties: order of the compound records).
  std::vector<std::string> pc;
  for (const Compound& c : s.compounds) {
    if (particles_per_compound.count(c.key)) pc.push_back(c.key);
  }
  std::stable_sort(pc.begin(), pc.end(), [&](const std::string& x, const std::string& y) {
    return particles_per_compound[x] > particles_per_compound[y];
  });
  // One law for all pairs: the pair of the most numerous compound; differing pairs are listed.
  auto one_law = [&](const std::vector<std::pair<std::string, std::string>>& pairs,
                     const std::string& what) {
    v1::ContactLaw first = law_of(pairs[0].first, pairs[0].second);
    std::vector<std::string> diff;
    for (const auto& [a, b] : pairs) {
      v1::ContactLaw l = law_of(a, b);
      if (!same(l, first)) diff.push_back(absl::StrCat(a, "-", b, " (", describe(l), ")"));
    }
    if (!diff.empty()) {
      unmapped(absl::StrCat(what, " interactions differ between compound pairs; bpmcal has one ",
                            what, " law: ", pairs[0].first, "-", pairs[0].second, " (",
                            describe(first), ") is used, not ", absl::StrJoin(diff, ", ")));
    }
    return first;
  };
  std::vector<std::pair<std::string, std::string>> pp;
  for (std::size_t x = 0; x < pc.size(); ++x) {
    for (std::size_t y = x; y < pc.size(); ++y) pp.emplace_back(pc[x], pc[y]);
  }
  *scene.mutable_particle_contact() = one_law(pp, "particle-particle");

  // Geometries -> planes.
  std::set<std::uint64_t> in_geometry;
  for (const Geometry& g : s.geometries) in_geometry.insert(g.walls.begin(), g.walls.end());
  std::vector<Geometry> geoms = s.geometries;
  for (const Object& o : s.objects) {  // loose walls never move: one fixed plate each
    if (o.type == kWall && !in_geometry.count(o.id)) {
      Geometry g;
      g.name = g.key = absl::StrCat("wall", o.id);
      g.line = o.line;
      g.walls.push_back(o.id);
      geoms.push_back(g);
    }
  }
  // Script motion replaces the stored one (first line per geometry), then adds intervals.
  std::set<std::size_t> replaced;
  for (const auto& [ref, in] : sc.motion) {
    std::size_t g = geoms.size();
    bool digits = !ref.empty() && std::all_of(ref.begin(), ref.end(), [](char ch) {
      return absl::ascii_isdigit(static_cast<unsigned char>(ch));
    });
    for (std::size_t k = 0; k < s.geometries.size(); ++k) {
      if (geoms[k].name == ref || geoms[k].key == ref) g = k;
    }
    std::uint32_t index = 0;
    if (g == geoms.size() && digits && absl::SimpleAtoi(ref, &index)) g = index;
    if (g >= s.geometries.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(script_path, ": GEOMETRY_MOTION_TIME: no geometry \"", ref, "\""));
    }
    if (replaced.insert(g).second) geoms[g].motion.clear();
    geoms[g].motion_type = 1;
    geoms[g].motion.push_back(in);
  }
  const double end_time = sc.end_time.value_or(0.0);
  std::vector<Vec3> centres;
  for (const v1::Particle& p : scene.particles())
    centres.push_back({p.position_m().x(), p.position_m().y(), p.position_m().z()});

  struct Plate {
    std::string name;
    std::uint32_t material;
    Vec3 point, normal, velocity;
    std::string wall_compound;
  };
  std::vector<Plate> plates;
  std::set<std::string> wall_compounds;
  for (const Geometry& g : geoms) {
    const std::string where = absl::StrCat(P, ":", g.line, ": geometry ", g.name);
    std::vector<std::array<Vec3, 3>> tri;
    std::set<std::string> cmps;
    const Object* first = nullptr;
    for (std::uint64_t id : g.walls) {
      auto it = by_id.find(id);
      if (it == by_id.end() || it->second->type != kWall) {
        return LineError(
            P, g.line,
            absl::StrCat("geometry ", g.name, ": object ", id, " is not a triangular wall"));
      }
      const Object& o = *it->second;
      if (!first) first = &o;
      auto v = o.td.find(44);
      if (v == o.td.end()) {
        return LineError(P, o.line, absl::StrCat("wall ", id, ": no vertices (key 44)"));
      }
      const std::vector<double>& c = v->second;
      tri.push_back({Vec3{c[0], c[1], c[2]}, Vec3{c[3], c[4], c[5]}, Vec3{c[6], c[7], c[8]}});
      cmps.insert(o.compound);
      activity(o);
    }
    if (tri.empty()) {
      note(absl::StrCat(where, ": no walls, skipped"));
      continue;
    }
    if (cmps.size() > 1) unmapped(absl::StrCat(where, ": walls of several compounds; first used"));
    BPMCAL_ASSIGN(m, material(*first));
    Vec3 n = Cross(tri[0][1] - tri[0][0], tri[0][2] - tri[0][0]);
    if (!(Norm(n) > 0.0)) return LineError(P, first->line, "degenerate triangle (zero area)");
    n = n / Norm(n);
    Vec3 lo = tri[0][0], hi = tri[0][0];
    for (const auto& t : tri) {
      for (const Vec3& p : t) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
    }
    const double tol = kMusenFlatTolerance * Norm(hi - lo);
    double worst = 0.0;
    for (const auto& t : tri) {
      for (const Vec3& p : t) worst = std::max(worst, std::fabs(Dot(p - tri[0][0], n)));
    }
    if (worst > tol) {
      unmapped(
          absl::StrFormat("%s: not flat (a vertex is %.3g m off the plane, tolerance %.3g m); "
                          "only flat plates map to planes; skipped",
                          where, worst, tol));
      continue;
    }
    // Side of the particles and lateral coverage (a finite plate becomes an infinite plane).
    int above = 0, below = 0, outside = 0;
    for (const Vec3& x : centres) {
      const double d = Dot(x - tri[0][0], n);
      (d >= 0.0 ? above : below)++;
      const Vec3 proj = x - d * n;
      bool inside = false;
      for (const auto& t : tri) inside = inside || InTriangle(proj, t[0], t[1], t[2], n);
      if (!inside) ++outside;
    }
    bool ok = true;
    if (above > 0 && below > 0) {
      unmapped(absl::StrCat(where, ": particles on both sides (", above, " and ", below,
                            "); a plane has one particle side"));
      ok = false;
    } else if (below > 0) {
      n = -1.0 * n;  // MUSEN's contact is two-sided: the orientation carries no meaning
      note(absl::StrCat(where, ": normal flipped towards the particles"));
    }
    if (outside > 0) {
      unmapped(absl::StrCat(where, ": finite plate, ", outside, " of ", centres.size(),
                            " particle centres project outside it (an infinite plane would "
                            "touch them)"));
      ok = false;
    }
    // Motion: one constant translation over the whole run, or none.
    Vec3 vel{};
    if (g.mass != 0.0 && g.free_axis) {
      unmapped(absl::StrCat(where, ": free motion (mass and free axes)"));
      ok = false;
    }
    if (g.motion_type >= 2) {
      unmapped(absl::StrCat(where, ": force-dependent motion"));
      ok = false;
    } else if (g.motion_type == 1 && !g.motion.empty()) {
      const Interval& in = g.motion[0];
      bool whole =
          g.motion.size() == 1 && in.t_begin <= 0.0 && (end_time <= 0.0 || in.t_end >= end_time);
      if (whole && end_time <= 0.0 && in.t_end < 1e30) {
        note(absl::StrCat(where, ": moves only until t = ", in.t_end,
                          " s; no END_TIME, so keep the run shorter"));
      }
      if (Norm(in.omega) > 0.0) {
        unmapped(absl::StrCat(where, ": rotation (omega ", in.omega.x, " ", in.omega.y, " ",
                              in.omega.z, " rad/s); bpmcal walls only translate"));
        ok = false;
      } else if (!whole) {
        unmapped(absl::StrCat(where, ": motion in ", g.motion.size(),
                              " interval(s) not covering "
                              "[0, END_TIME]; bpmcal walls move at one constant velocity"));
        ok = false;
      }
      vel = in.v;
    }
    if (!ok) continue;
    wall_compounds.insert(first->compound);
    plates.push_back({g.name, m, tri[0][0], n, vel, first->compound});
  }
  std::vector<std::pair<std::string, std::string>> pw;
  for (const std::string& a : pc) {
    for (const std::string& w : wall_compounds) pw.emplace_back(a, w);
  }
  if (!pw.empty()) *scene.mutable_wall_contact() = one_law(pw, "particle-wall");

  // Compaction: one moving plate along -z with normal -z, above a fixed plate with normal +z.
  int piston = -1, bottom = -1, moving = 0;
  for (std::size_t k = 0; k < plates.size(); ++k) {
    const Plate& p = plates[k];
    if (Norm(p.velocity) == 0.0) {
      if (p.normal.z > 1.0 - 1e-12 && (bottom < 0 || p.point.z > plates[bottom].point.z))
        bottom = static_cast<int>(k);
      continue;
    }
    ++moving;
    if (p.normal.z < -1.0 + 1e-12 && p.velocity.x == 0.0 && p.velocity.y == 0.0 &&
        p.velocity.z < 0.0)
      piston = static_cast<int>(k);
  }
  const bool compaction = moving == 1 && piston >= 0 && bottom >= 0;
  for (std::size_t k = 0; k < plates.size(); ++k) {
    const Plate& p = plates[k];
    v1::Wall* w = scene.add_walls();
    std::string name = p.name;
    if (compaction && static_cast<int>(k) == piston) name = "piston";
    if (compaction && static_cast<int>(k) == bottom) name = "bottom";
    w->set_name(name);
    w->set_material(p.material);
    *w->mutable_plane()->mutable_point_m() = ToProto(p.point);
    *w->mutable_plane()->mutable_normal() = ToProto(p.normal);
    if (Norm(p.velocity) > 0.0) *w->mutable_velocity_m_s() = ToProto(p.velocity);
    if (name != p.name) note(absl::StrCat("geometry ", p.name, " -> wall \"", name, "\""));
  }

  // Scene-level settings.
  scene.set_compatibility(v1::COMPATIBILITY_MUSEN);
  scene.set_bonded_contact(sc.connected_contact.value_or(true) ? v1::BONDED_CONTACT_ALWAYS
                                                               : v1::BONDED_CONTACT_NEVER);
  if (!sc.connected_contact) {
    note("CONNECTED_PP_CONTACT not given: YES (a scene fresh from a text import behaves so)");
  }
  const Vec3 g = sc.ext_accel.value_or(Vec3{0.0, 0.0, -9.81});
  *scene.mutable_gravity_m_s2() = ToProto(g);
  if (!sc.ext_accel) note("EXT_ACCEL not given: MUSEN's default 0 0 -9.81 m/s^2");
  std::optional<std::vector<double>> domain = sc.domain ? sc.domain : s.domain;
  if (domain) {
    const std::vector<double>& d = *domain;
    *scene.mutable_domain()->mutable_min_m() = ToProto({d[0], d[1], d[2]});
    *scene.mutable_domain()->mutable_max_m() = ToProto({d[3], d[4], d[5]});
    note("simulation domain: a particle leaving it stops the bpmcal run (MUSEN deactivates it)");
  }
  if (s.pbc && !s.pbc->empty() && (*s.pbc)[0] != 0.0) unmapped(P + ": periodic boundaries (28)");
  if (s.anisotropy) unmapped(P + ": particle anisotropy (29)");
  for (const auto& [key, count] : s.ignored_records) {
    note(absl::StrCat(P, ": ", count, " record(s) ", key,
                      key == 34   ? " (mixture)"
                      : key == 38 ? " (analysis volume)"
                                  : " (generator)",
                      " ignored: not used by MUSEN's simulator"));
  }

  // Scenario.
  scenario.set_name(absl::StrCat("imported from MUSEN ", scene_path));
  if (sc.dt) {
    scenario.set_time_step_s(*sc.dt);
  } else {
    scenario.set_time_step_s(RecommendedTimeStep(scene));
    note(absl::StrFormat("SIMULATION_STEP not given: bpmcal's recommended %.3g s",
                         scenario.time_step_s()));
  }
  if (compaction) {
    v1::Compaction* c = scenario.mutable_compaction();
    c->set_piston_velocity_m_s(-plates[piston].velocity.z);
    c->set_piston_material(plates[piston].material);
    if (sc.saving_step) c->set_sample_displacement_m(c->piston_velocity_m_s() * *sc.saving_step);
    if (end_time > 0.0) scenario.mutable_stop()->set_max_time_s(end_time);
  } else {
    if (end_time > 0.0) scenario.mutable_dynamic()->set_end_time_s(end_time);
    if (sc.saving_step) note("SAVING_STEP: dynamic runs record states only at output_times_s");
  }
  if (end_time <= 0.0) {
    note("END_TIME not given: set scenario.stop (or dynamic.end_time_s) before running");
  }
  return r;
}

absl::StatusOr<MusenImport> ImportMusenFiles(const std::string& scene_path,
                                             const std::string& script_path) {
  absl::StatusOr<std::string> scene = ReadFileToString(scene_path);
  if (!scene.ok()) return scene.status();
  std::string script;
  if (!script_path.empty()) {
    absl::StatusOr<std::string> s = ReadFileToString(script_path);
    if (!s.ok()) return s.status();
    script = *std::move(s);
    if (script.empty()) return absl::InvalidArgumentError(script_path + ": empty script");
  }
  return ImportMusen(*scene, scene_path, script, script_path);
}

}  // namespace bpmcal