// BVH reading: a cursor over the text and the parser of HIERARCHY and MOTION.
#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "bvh_detail.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/bvh.hpp"

namespace kinema::io {
namespace {

using detail::writable_name;
using skeleton::Channel;
using skeleton::ChannelKind;
using skeleton::JointDesc;

constexpr double kDegToRad = detail::kBvhDegToRad;

// A cursor over the text that knows its line and the start of that line, for error locations.
class Cursor {
 public:
  Cursor(std::string_view text, std::string_view name)
      : begin_(text.data()), p_(text.data()), end_(text.data() + text.size()), name_(name) {
    line_start_ = p_;
    if (text.size() >= 3 && std::memcmp(p_, "\xEF\xBB\xBF", 3) == 0) p_ += 3;
  }

  core::Error error(std::string message) const { return error_at(p_, std::move(message)); }
  core::Error error_at(const char* at, std::string message) const {
    // Recompute the line of `at` when it lies before the current line start (rare: error paths).
    std::int64_t line = line_;
    const char* start = line_start_;
    if (at < line_start_) {
      line = 1 + std::count(begin_, at, '\n');
      start = at;
      while (start > begin_ && start[-1] != '\n') --start;
    }
    return core::parse_error(std::move(message), {std::string(name_), line,
                                                  static_cast<std::int64_t>(at - start) + 1, -1});
  }

  bool at_end() const { return p_ >= end_; }
  const char* position() const { return p_; }
  std::size_t remaining() const { return p_ < end_ ? static_cast<std::size_t>(end_ - p_) : 0; }

  // Skips spaces, tabs, CR and newlines.
  void skip_space() {
    while (p_ < end_) {
      const char c = *p_;
      if (c == '\n') {
        ++p_;
        ++line_;
        line_start_ = p_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++p_;
      } else {
        break;
      }
    }
  }
  // Skips spaces, tabs and CR on the current line.
  void skip_blank() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\f' || *p_ == '\v'))
      ++p_;
  }
  // The next whitespace-delimited token (empty at the end).
  std::string_view token() {
    skip_space();
    const char* s = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    return {s, static_cast<std::size_t>(p_ - s)};
  }
  // The rest of the line, trimmed.
  std::string_view rest_of_line() {
    skip_blank();
    const char* s = p_;
    while (p_ < end_ && *p_ != '\n') ++p_;
    const char* e = p_;
    while (e > s && is_space(e[-1])) --e;
    return {s, static_cast<std::size_t>(e - s)};
  }
  // Parses a number at the cursor (after blanks on the same line if `same_line`, else after any
  // whitespace). Returns false with `error` set when there is none.
  bool number(double& value, const char*& at, bool same_line) {
    if (same_line)
      skip_blank();
    else
      skip_space();
    at = p_;
    const char* s = p_;
    if (s < end_ && *s == '+') ++s;  // fast_float does not take a leading plus
    const auto result = fast_float::from_chars(s, end_, value);
    if (result.ec != std::errc() || (result.ptr < end_ && !is_space(*result.ptr)) ||
        !std::isfinite(value))
      return false;
    p_ = result.ptr;
    return true;
  }
  // True when the cursor is at a newline or the end (after blanks).
  bool at_line_end() {
    skip_blank();
    return p_ >= end_ || *p_ == '\n';
  }
  void next_line() {
    if (p_ < end_ && *p_ == '\n') {
      ++p_;
      ++line_;
      line_start_ = p_;
    }
  }
  // What sits at `at`, for messages: a word, "the end of the line" or "the end of the file".
  std::string found_at(const char* at) const {
    if (at >= end_) return "the end of the file";
    if (*at == '\n' || *at == '\r') return "the end of the line";
    return fmt::format("'{}'", word_at(at));
  }
  std::string_view word_at(const char* at) const {
    const char* e = at;
    while (e < end_ && !is_space(*e) && e - at < 32) ++e;
    return {at, static_cast<std::size_t>(e - at)};
  }

  static bool is_space(char c) { return detail::is_bvh_space(c); }

 private:
  const char* begin_;
  const char* p_;
  const char* end_;
  const char* line_start_;
  std::int64_t line_ = 1;
  std::string_view name_;
};

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::optional<Channel> channel_named(std::string_view word) {
  static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i) {
    if (iequals(word, kNames[i])) {
      return Channel{i < 3 ? ChannelKind::kTranslation : ChannelKind::kRotation,
                     math::Vec3::Unit(i % 3)};
    }
  }
  return std::nullopt;
}

class Parser {
 public:
  Parser(std::string_view text, std::string_view name, const BvhReadOptions& options)
      : c_(text, name), options_(options) {}

  core::Result<skeleton::Motion> run() {
    KINEMA_TRY(options_.validate());
    const char* at = nullptr;
    std::string_view word = next(at);
    if (word != "HIERARCHY")
      return c_.error_at(
          at, fmt::format("expected HIERARCHY at the start of a BVH file, found {}", shown(word)));
    word = next(at);
    if (word != "ROOT")
      return c_.error_at(at, fmt::format("expected ROOT after HIERARCHY, found {}", shown(word)));
    while (word == "ROOT") {
      KINEMA_TRY(joint_block(""));
      word = next(at);
    }
    if (word != "MOTION")
      return c_.error_at(
          at, fmt::format("expected ROOT or MOTION after a root's closing brace, found {}",
                          shown(word)));
    KINEMA_TRY(motion_header());
    auto built = skeleton::Skeleton::build(desc_);
    if (!built) return c_.error(built.error().message);
    skeleton::Motion motion{std::move(*built), frame_time_, frame_count_, {}};
    KINEMA_TRY(frames(motion));
    return motion;
  }

 private:
  static std::string shown(std::string_view word) {
    return word.empty() ? "the end of the file" : fmt::format("'{}'", word);
  }

  std::string_view next(const char*& at) {
    c_.skip_space();
    at = c_.position();
    return c_.token();
  }

  core::Result<void> expect(std::string_view what, std::string_view context) {
    const char* at = nullptr;
    const std::string_view word = next(at);
    if (word != what)
      return c_.error_at(at, fmt::format("expected '{}' {}, found {}", what, context, shown(word)));
    return core::ok();
  }

  core::Result<math::Vec3> offset(const std::string& joint) {
    KINEMA_TRY(expect("OFFSET", fmt::format("in joint '{}'", joint)));
    math::Vec3 v;
    for (int i = 0; i < 3; ++i) {
      const char* at = nullptr;
      if (!c_.number(v[i], at, true)) {
        return c_.error_at(at, fmt::format("OFFSET of joint '{}' needs three numbers; found {}",
                                           joint, c_.found_at(at)));
      }
    }
    return math::Vec3(v * options_.length_scale);
  }

  std::string unique_name(std::string base) {
    std::string name = base;
    for (int i = 2; names_.count(name) != 0; ++i) name = fmt::format("{}{}", base, i);
    names_.insert(name);
    return name;
  }

  // After ROOT or JOINT: name, '{', OFFSET, CHANNELS, children, '}'.
  core::Result<void> joint_block(const std::string& parent) {
    if (++depth_ > 1000) return c_.error("joints are nested more than 1000 deep");
    c_.skip_blank();
    const char* name_at = c_.position();
    std::string_view name = c_.rest_of_line();
    bool brace_taken = false;
    if (!name.empty() && name.back() == '{') {  // "JOINT Spine {"
      name.remove_suffix(1);
      while (!name.empty() && Cursor::is_space(name.back())) name.remove_suffix(1);
      brace_taken = true;
    }
    if (name.empty()) return c_.error_at(name_at, "a joint needs a name after ROOT or JOINT");
    if (!writable_name(name)) {
      return c_.error_at(name_at, name.find_first_of("{}") != std::string_view::npos
                                      ? fmt::format("the joint name '{}' contains a brace", name)
                                      : std::string("a joint name contains a control character"));
    }
    JointDesc joint;
    joint.name = std::string(name);
    if (names_.count(joint.name) != 0)
      return c_.error_at(name_at, fmt::format("a second joint is called '{}'", joint.name));
    names_.insert(joint.name);
    joint.parent = parent;
    if (!brace_taken) KINEMA_TRY(expect("{", fmt::format("after joint '{}'", joint.name)));
    auto off = offset(joint.name);
    if (!off) return off.error();
    joint.offset.translation = *off;
    skeleton::ChannelJoint channels;
    const char* at = nullptr;
    std::string_view word = next(at);
    if (word == "CHANNELS") {
      double count = 0;
      const char* count_at = nullptr;
      if (!c_.number(count, count_at, true) || count < 0 || count > 64 ||
          count != std::floor(count)) {
        return c_.error_at(
            count_at, fmt::format("CHANNELS of joint '{}' needs a count from 0 to 64", joint.name));
      }
      for (int i = 0; i < static_cast<int>(count); ++i) {
        const std::string_view channel_word = next(at);
        const auto channel = channel_named(channel_word);
        if (!channel) {
          return c_.error_at(at,
                             fmt::format("joint '{}' declares {} channels but {} is not a channel "
                                         "name (Xposition … Zrotation)",
                                         joint.name, static_cast<int>(count), shown(channel_word)));
        }
        channels.channels.push_back(*channel);
        factors_.push_back(channel->kind == ChannelKind::kRotation ? kDegToRad
                                                                   : options_.length_scale);
      }
      word = next(at);
    }
    if (options_.position_channels == BvhPositionChannels::kReplaceOffset) {
      for (const Channel& ch : channels.channels) {
        if (ch.kind == ChannelKind::kTranslation)
          joint.offset.translation -= joint.offset.translation.dot(ch.axis) * ch.axis;
      }
    }
    joint.articulation = channels;
    desc_.joints.push_back(std::move(joint));
    const std::string me = desc_.joints.back().name;
    while (true) {
      if (word == "}") break;
      if (word == "JOINT") {
        KINEMA_TRY(joint_block(me));
      } else if (word == "End") {
        KINEMA_TRY(expect("Site", "after 'End'"));
        KINEMA_TRY(expect("{", "after 'End Site'"));
        JointDesc site;
        site.name = unique_name(me + "_End");
        site.parent = me;
        site.is_site = true;
        auto site_offset = offset(site.name);
        if (!site_offset) return site_offset.error();
        site.offset.translation = *site_offset;
        KINEMA_TRY(expect("}", fmt::format("to close the End Site of joint '{}'", me)));
        desc_.joints.push_back(std::move(site));
      } else {
        return c_.error_at(
            at, fmt::format("expected JOINT, End Site or '}}' in joint '{}', found {}", me,
                            shown(word)));
      }
      word = next(at);
    }
    --depth_;
    return core::ok();
  }

  // The number after `label` ("Frames:", "Time:"), written "Frames: 12" or "Frames:12". Sets
  // `value` to −1 when it is missing or not a number; `at` to where it should be.
  core::Result<void> labelled_number(std::string_view label, std::string_view context,
                                     double& value, const char*& at) {
    const char* word_at = nullptr;
    const std::string_view word = next(word_at);
    if (word.starts_with(label) && word.size() > label.size()) {
      at = word.data() + label.size();
      const auto r = fast_float::from_chars(at, word.data() + word.size(), value);
      if (r.ec != std::errc() || r.ptr != word.data() + word.size()) value = -1;
      return core::ok();
    }
    if (word != label)
      return c_.error_at(word_at, fmt::format("expected {}, found {}", context, shown(word)));
    if (!c_.number(value, at, true)) value = -1;
    return core::ok();
  }

  core::Result<void> motion_header() {
    double frames = 0;
    const char* count_at = nullptr;
    KINEMA_TRY(labelled_number("Frames:", "'Frames:' after MOTION", frames, count_at));
    if (frames < 0 || frames != std::floor(frames) || frames > 1e8) {
      return c_.error_at(count_at, "Frames: needs a whole number of frames (0 to 100000000)");
    }
    frame_count_ = static_cast<std::size_t>(frames);
    KINEMA_TRY(expect("Frame", "after the frame count"));
    const char* time_at = nullptr;
    KINEMA_TRY(
        labelled_number("Time:", "'Frame Time:' after the frame count", frame_time_, time_at));
    if (!(frame_time_ > 0.0) || !std::isfinite(frame_time_)) {
      return c_.error_at(time_at, "Frame Time: needs a positive number of seconds");
    }
    if (!c_.at_line_end()) return c_.error("unexpected text after the frame time");
    c_.next_line();
    return core::ok();
  }

  core::Result<void> frames(skeleton::Motion& motion) {
    const std::size_t n = factors_.size();
    if (frame_count_ > 0 && n > 0 && frame_count_ > (std::size_t{1} << 31) / n) {
      return c_.error("the motion is too large (frames × channels above 2^31)");
    }
    // Memory follows the text, not the header's claim: every value but the last takes at least two
    // bytes ("0 "), so a truncated or lying Frames: count allocates no more than the file can fill,
    // and the reader then says where the frames ran out.
    motion.positions.reserve(std::min(frame_count_ * n, c_.remaining() / 2 + 1));
    const double* factor = factors_.data();
    for (std::size_t f = 0; f < frame_count_; ++f) {
      // Blank lines between frames are tolerated.
      while (true) {
        c_.skip_blank();
        if (c_.at_end() || *c_.position() != '\n') break;
        c_.next_line();
      }
      if (c_.at_end() && n > 0) {
        return c_.error(fmt::format(
            "the file ends after {} of the {} frames that Frames: announces (truncated?)", f,
            frame_count_));
      }
      motion.positions.resize((f + 1) * n);
      double* out = motion.positions.data() + f * n;
      for (std::size_t i = 0; i < n; ++i) {
        double value = 0;
        const char* at = nullptr;
        if (!c_.number(value, at, true)) {
          if (at >= c_.position() && (c_.at_end() || *at == '\n')) {
            return c_.error_at(
                at,
                fmt::format("frame {} has {} values; the hierarchy declares {} channels", f, i, n));
          }
          return c_.error_at(at, fmt::format("frame {}, channel {}: {} is not a number", f, i + 1,
                                             c_.found_at(at)));
        }
        out[i] = value * factor[i];
      }
      if (!c_.at_line_end()) {
        return c_.error(fmt::format(
            "frame {} has more values than the {} channels the hierarchy declares", f, n));
      }
      c_.next_line();
    }
    c_.skip_space();
    if (!c_.at_end()) {
      return c_.error(
          fmt::format("text after the last of the {} frames that Frames: announces", frame_count_));
    }
    return core::ok();
  }

  Cursor c_;
  BvhReadOptions options_;
  skeleton::SkeletonDesc desc_;
  std::set<std::string, std::less<>> names_;
  std::vector<double> factors_;
  std::size_t frame_count_ = 0;
  double frame_time_ = 0;
  int depth_ = 0;
};

}  // namespace

core::Result<void> BvhReadOptions::validate() const {
  if (!std::isfinite(length_scale) || !(length_scale > 0.0))
    return core::invalid_argument("the BVH length scale must be positive");
  return core::ok();
}

std::string_view to_string(BvhPositionChannels mode) noexcept {
  return mode == BvhPositionChannels::kReplaceOffset ? "replace" : "add";
}

core::Result<BvhPositionChannels> parse_bvh_position_channels(std::string_view name) {
  if (name == "add") return BvhPositionChannels::kAddToOffset;
  if (name == "replace") return BvhPositionChannels::kReplaceOffset;
  return core::parse_error(
      fmt::format("unknown position channel mode '{}'; use one of add, replace", name));
}

core::Result<skeleton::Motion> parse_bvh(std::string_view text, std::string_view name,
                                         const BvhReadOptions& options) {
  return Parser(text, name, options).run();
}

core::Result<skeleton::Motion> read_bvh(const std::filesystem::path& file,
                                        const BvhReadOptions& options) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_bvh(*text, file.string(), options);
}

}  // namespace kinema::io
