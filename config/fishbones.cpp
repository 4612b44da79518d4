// The "fishbones" list of resample_blends (fishbones.h).
#include "config/fishbones.h"

#include <cmath>

namespace meshprep::config {

using nlohmann::json;

namespace {

const std::vector<std::string>& keys() {
  static const std::vector<std::string> k = {"spine", "radius", "profile", "profile_radius"};
  return k;
}

bool read_number(const json& v, const std::string& at, double& out, Diagnostics& diag) {
  if (!v.is_number()) {
    diag.error(at, "must be a number, not " + type_name(v));
    return false;
  }
  out = v.get<double>();
  return true;
}

}  // namespace

namespace {

// "profile": {"radius": r} in `o` (at pointer) spelled out; other objects are reported.
void spell_out(json& o, const std::string& pointer, Diagnostics& diag) {
  const auto it = o.find("profile");
  if (it == o.end() || !it->is_object()) return;
  const std::string at = pointer + "/profile";
  const auto r = it->find("radius");
  if (it->size() != 1 || r == it->end()) {
    diag.error(at, "a profile object is {\"radius\": r}; else one of 'keep', 'sharp', 'chamfer', 'radius'");
    o.erase("profile");
    return;
  }
  if (o.contains("profile_radius")) {
    diag.error(at, "gives the radius twice (profile_radius too)");
    o.erase("profile");
    return;
  }
  const json radius = *r;
  o["profile"] = "radius";
  o["profile_radius"] = radius;
}

}  // namespace

json profile_objects_spelled_out(const json& stage, const std::string& pointer, Diagnostics& diag) {
  json out = stage;
  if (!out.is_object()) return out;
  spell_out(out, pointer, diag);
  if (auto fb = out.find("fishbones"); fb != out.end() && fb->is_array())
    for (std::size_t i = 0; i < fb->size(); ++i)
      if ((*fb)[i].is_object()) spell_out((*fb)[i], pointer + "/fishbones/" + std::to_string(i), diag);
  return out;
}

json profile_schema(const json& choice) {
  return {{"description", choice.value("description", "") + "; or {\"radius\": r}, the same as profile radius with profile_radius r"},
          {"default", choice.value("default", json("keep"))},
          {"oneOf", json::array({{{"type", "string"}, {"enum", choice.value("enum", json::array())}},
                                 {{"type", "object"},
                                  {"additionalProperties", false},
                                  {"required", {"radius"}},
                                  {"properties", {{"radius", {{"type", "number"}, {"exclusiveMinimum", 0}}}}}}})}};
}

void read_fishbones(const json& value, const std::string& pointer, std::vector<ManualFishbone>& out, Diagnostics& diag) {
  if (!value.is_array()) {
    diag.error(pointer, "must be an array of fishbones, not " + type_name(value));
    return;
  }
  if (value.size() > ManualFishbone::kMaxCount) {
    diag.error(pointer, "has more than " + std::to_string(ManualFishbone::kMaxCount) + " fishbones");
    return;
  }
  for (std::size_t i = 0; i < value.size(); ++i) {
    const json& o = value[i];
    const std::string at = pointer + "/" + std::to_string(i);
    if (!o.is_object()) {
      diag.error(at, "a fishbone must be an object {\"spine\": [[x, y, z], ...], \"radius\": r}, not " + type_name(o));
      continue;
    }
    const std::size_t before = diag.items().size();
    ManualFishbone fb;
    for (auto it = o.begin(); it != o.end(); ++it) {
      const std::string where = at + "/" + it.key();
      if (it.key() == "spine") {
        if (!it->is_array()) {
          diag.error(where, "must be an array of [x, y, z] points, not " + type_name(*it));
          continue;
        }
        if (it->size() > ManualFishbone::kMaxPoints) {  // before reading them one by one
          diag.error(where, "has more than " + std::to_string(ManualFishbone::kMaxPoints) + " points");
          continue;
        }
        for (std::size_t k = 0; k < it->size(); ++k) {
          const json& p = (*it)[k];
          if (!p.is_array() || p.size() != 3) {
            diag.error(where + "/" + std::to_string(k), "must be a point [x, y, z]");
            continue;
          }
          Vec3 x;
          bool ok = true;
          for (int c = 0; c < 3; ++c) ok = read_number(p[static_cast<std::size_t>(c)], where + "/" + std::to_string(k) + "/" + std::to_string(c), x[c], diag) && ok;
          if (ok) fb.spine.push_back(x);
        }
      } else if (it.key() == "radius") {
        read_number(*it, where, fb.radius, diag);
      } else if (it.key() == "profile_radius") {
        read_number(*it, where, fb.profile_radius, diag);
      } else if (it.key() == "profile") {  // {"radius": r} was spelled out before
        if (!it->is_string()) diag.error(where, "must be a string, not " + type_name(*it));
        else fb.profile = it->get<std::string>();
      } else {
        diag.unknown_key(where, it.key(), keys());
      }
    }
    if (o.find("spine") == o.end()) diag.error(at, "missing required key 'spine'");
    if (o.find("radius") == o.end()) diag.error(at, "missing required key 'radius'");
    if (diag.items().size() != before) continue;
    if (const auto [field, why] = fb.violation(); !field.empty()) {
      diag.error(at + "/" + field, why);
      continue;
    }
    out.push_back(std::move(fb));
  }
}

json fishbones_schema() {
  const json point = {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}};
  return {{"type", "array"},
          {"description",
           "blends the job lists (detection missed them, or they are to get another profile): the rolling ball's centre line "
           "and radius; faces at that distance (within 25%) facing the line form the blend, detected blends it overlaps give "
           "way, and its ribs are fitted along the line"},
          {"default", json::array()},
          {"items",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", {"spine", "radius"}},
            {"properties",
             {{"spine", {{"type", "array"}, {"items", point}, {"minItems", 2},
                         {"description", "the blend's axis (the rolling ball's centre line); first == last: closed [input units]"}}},
              {"radius", {{"type", "number"}, {"exclusiveMinimum", 0}, {"description", "the blend's radius [input units]"}}},
              {"profile", {{"type", "string"}, {"enum", {"keep", "sharp", "chamfer", "radius"}},
                           {"description", "its own profile (default: the stage's)"}}},
              {"profile_radius", {{"type", "number"}, {"minimum", 0},
                                  {"description", "its new radius for profile radius (0: the stage's) [input units]"}}}}}}}};
}

}  // namespace meshprep::config
