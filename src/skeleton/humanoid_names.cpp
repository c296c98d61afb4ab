// What a joint's name says about its role: normalised words, the side and the body part.
#include <algorithm>
#include <cctype>
#include <initializer_list>

#include "humanoid_detail.hpp"

namespace kinema::skeleton::detail {
namespace {

bool is_lower(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }
bool is_upper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
bool is_alnum(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}
bool contains_any(std::string_view text, std::initializer_list<std::string_view> parts) {
  return std::any_of(parts.begin(), parts.end(),
                     [&](std::string_view p) { return contains(text, p); });
}

// Words that only say where a joint comes from (exporters' prefixes) or that it is a joint.
bool is_noise(std::string_view w) {
  for (std::string_view n : {"mixamorig", "cc", "base", "bip", "def", "org", "mch", "jnt", "joint",
                             "bone", "rl", "sk", "bn", "j", "b", "mixamo", "ue", "rig"})
    if (w == n) return true;
  return std::all_of(w.begin(), w.end(), is_digit);
}

// The part a side-free, digit-free compound word names (e.g. "upleg", "lowerback").
void read_part(std::string_view w, bool sided, NameReading& r) {
  const auto set = [&](Part p, int s) {
    auto& v = r.strength[static_cast<std::size_t>(p)];
    v = static_cast<std::uint8_t>(std::max<int>(v, s));
  };
  // Helpers that rotate no segment of their own: twist and share bones, soft tissue, the face.
  if (contains_any(w, {"twist", "share", "roll", "helper", "breast", "eye", "jaw", "teeth",
                       "tongue", "facial", "rib", "nub", "pole", "target", "ctrl", "adjust"}))
    return;
  if (contains(w, "toe") &&
      contains_any(w, {"big", "pinky", "index", "mid", "ring", "little", "thumb"}))
    return;  // the toes one by one, not the toe segment
  if (contains(w, "thumb")) return;
  if (contains_any(w, {"index", "middle", "mid", "ring", "pinky", "little", "finger"})) {
    if (sided) set(Part::kFinger, 2);
    return;
  }
  if (!sided) {
    if (contains(w, "head") && contains_any(w, {"top", "end"})) return set(Part::kHeadTop, 2);
    if (contains(w, "head")) return set(Part::kHead, 2);
    if (contains(w, "neck")) return set(Part::kNeck, 2);
    if (contains_any(w, {"chest", "thorax", "torso", "upperback"})) return set(Part::kChest, 2);
    if (contains_any(w, {"spine", "back", "abdomen", "waist", "lumbar"}))
      return set(Part::kSpine, 2);
    if (contains_any(w, {"pelvis", "hips"})) return set(Part::kPelvis, 2);
    if (w == "hip") return set(Part::kPelvis, 1);
    return;
  }
  if (contains(w, "toe")) return set(Part::kToe, 2);
  if (contains_any(w, {"foot", "ankle", "talus"})) return set(Part::kAnkle, 2);
  if (contains_any(w, {"calcn", "heel"})) return set(Part::kAnkle, 1);
  if (contains_any(w, {"hand", "wrist", "carpal"})) return set(Part::kWrist, 2);
  if (contains_any(w, {"forearm", "lowerarm", "elbow", "ulna", "radius"}))
    return set(Part::kElbow, 2);
  if (contains_any(w, {"clavicle", "collar", "clav"})) return set(Part::kClavicle, 2);
  if (contains_any(w, {"upperarm", "uparm", "humerus", "shldr"})) return set(Part::kShoulder, 2);
  if (contains(w, "shoulder")) {
    set(Part::kShoulder, 1);
    return set(Part::kClavicle, 1);
  }
  if (contains(w, "arm")) return set(Part::kShoulder, 2);
  if (contains_any(w, {"upleg", "upperleg", "thigh", "femur"})) return set(Part::kHip, 2);
  if (contains_any(w, {"lowerleg", "calf", "shin", "knee", "tibia", "leg"}))
    return set(Part::kKnee, 2);
  if (contains(w, "hip")) return set(Part::kHip, 1);
}

// True when `w` starts with a limb word: "hand" in "lhand" (a side glued to it), but not "owerleg".
bool starts_with_limb_word(std::string_view w) {
  for (std::string_view stem :
       {"hand",   "thigh",    "shin",     "foot",     "toe",      "shldr", "shoulder",
        "collar", "clavicle", "forearm",  "uparm",    "upperarm", "arm",   "leg",
        "upleg",  "hip",      "knee",     "ankle",    "elbow",    "wrist", "finger",
        "thumb",  "index",    "mid",      "ring",     "pinky",    "calf",  "femur",
        "tibia",  "humerus",  "lowerarm", "lowerleg", "upperleg"})
    if (w.starts_with(stem)) return true;
  return false;
}

}  // namespace

std::vector<std::string> name_words(std::string_view name) {
  if (const auto cut = name.find_last_of(":|"); cut != std::string_view::npos)
    name = name.substr(cut + 1);
  std::vector<std::string> words;
  std::string word;
  const auto flush = [&] {
    if (!word.empty()) words.push_back(word);
    word.clear();
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (!is_alnum(c)) {
      flush();
      continue;
    }
    if (!word.empty()) {
      const char p = name[i - 1];
      const bool next_lower = i + 1 < name.size() && is_lower(name[i + 1]);
      if ((is_lower(p) && is_upper(c)) || (is_digit(p) != is_digit(c)) ||
          (is_upper(p) && is_upper(c) && next_lower))
        flush();
    }
    word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  return words;
}

NameReading read_name(std::string_view name) {
  NameReading r;
  int left = 0, right = 0;
  std::string rest;
  for (std::string w : name_words(name)) {
    if (w == "l" || w == "left") {
      ++left;
      continue;
    }
    if (w == "r" || w == "right") {
      ++right;
      continue;
    }
    if (is_noise(w)) continue;
    // Sides glued to a word: "leftupleg", "lhand", "rshldr" (but not "lowerback" or "ring").
    if (w.starts_with("left") && w.size() > 4) {
      ++left;
      w = w.substr(4);
    } else if (w.starts_with("right") && w.size() > 5) {
      ++right;
      w = w.substr(5);
    } else if ((w[0] == 'l' || w[0] == 'r') && w.size() > 2 &&
               starts_with_limb_word(std::string_view(w).substr(1))) {
      ++(w[0] == 'l' ? left : right);
      w = w.substr(1);
    }
    rest += w;
  }
  if (left > 0 && right == 0) r.side = Side::kLeft;
  if (right > 0 && left == 0) r.side = Side::kRight;
  if (left > 0 && right > 0) return r;  // says both sides: trust neither
  read_part(rest, r.side != Side::kNone, r);
  return r;
}

Part part_of(HumanoidRole role) noexcept {
  static constexpr std::array<Part, kHumanoidRoleCount> parts = {
      Part::kPelvis,   Part::kSpine,    Part::kChest,    Part::kNeck,  Part::kHead,
      Part::kHeadTop,  Part::kClavicle, Part::kShoulder, Part::kElbow, Part::kWrist,
      Part::kFinger,   Part::kHip,      Part::kKnee,     Part::kAnkle, Part::kToe,
      Part::kClavicle, Part::kShoulder, Part::kElbow,    Part::kWrist, Part::kFinger,
      Part::kHip,      Part::kKnee,     Part::kAnkle,    Part::kToe};
  return parts[static_cast<std::size_t>(role)];
}

Side side_of(HumanoidRole role) noexcept {
  const auto i = static_cast<std::size_t>(role);
  if (i < static_cast<std::size_t>(HumanoidRole::kLeftClavicle)) return Side::kNone;
  return i < static_cast<std::size_t>(HumanoidRole::kRightClavicle) ? Side::kLeft : Side::kRight;
}

bool role_for(Part part, Side side, HumanoidRole& role) noexcept {
  for (HumanoidRole r : humanoid_roles()) {
    if (part_of(r) == part && side_of(r) == side) {
      role = r;
      return true;
    }
  }
  return false;
}

}  // namespace kinema::skeleton::detail
