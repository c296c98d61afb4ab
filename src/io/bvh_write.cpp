// BVH writing: the channels each joint takes, exact degrees, and the text.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "bvh_detail.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/bvh.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::writable_name;
using skeleton::Channel;
using skeleton::ChannelKind;
using skeleton::JointDesc;

constexpr double kDegToRad = detail::kBvhDegToRad;

struct WriteChannel {
  int axis;     // 0, 1, 2
  double sign;  // −1 for a negative axis
  bool rotation;
};

core::Result<std::vector<WriteChannel>> write_channels(const JointDesc& joint) {
  const auto unsupported = [&](std::string why) {
    return core::make_error(ErrorCode::kUnsupported,
                            fmt::format("joint '{}' {}; BVH cannot store it", joint.name, why));
  };
  if (!writable_name(joint.name)) {
    return unsupported(
        "has a name that is empty, has braces or control characters, or starts or ends with a "
        "space");
  }
  if (!joint.offset.rotation.vec().isZero(0.0)) return unsupported("has a rotated rest offset");
  if (joint.placement != skeleton::ArticulationPlacement::kAfterOffset)
    return unsupported("turns about its parent's origin");
  std::vector<Channel> channels;
  if (const auto* c = std::get_if<skeleton::ChannelJoint>(&joint.articulation))
    channels = c->channels;
  else if (const auto* r = std::get_if<skeleton::RevoluteJoint>(&joint.articulation))
    channels = {Channel::rotation(r->axis)};
  else if (const auto* p = std::get_if<skeleton::PrismaticJoint>(&joint.articulation))
    channels = {Channel::translation(p->axis)};
  else if (!std::holds_alternative<skeleton::FixedJoint>(joint.articulation))
    return unsupported("is a ball or free joint");
  std::vector<WriteChannel> out;
  for (const Channel& ch : channels) {
    int axis = 0;
    ch.axis.cwiseAbs().maxCoeff(&axis);
    if (std::abs(std::abs(ch.axis[axis]) - 1.0) > 1e-12)
      return unsupported("has a channel about a non-coordinate axis");
    out.push_back({axis, ch.axis[axis] > 0 ? 1.0 : -1.0, ch.kind == ChannelKind::kRotation});
  }
  return out;
}

// Degrees d whose reading d·(π/180) gives exactly `radians`.
double exact_degrees(double radians) {
  double d = radians / kDegToRad;
  if (d * kDegToRad == radians) return d;
  double up = d;
  double down = d;
  for (int i = 0; i < 4; ++i) {
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
    if (up * kDegToRad == radians) return up;
    if (down * kDegToRad == radians) return down;
  }
  return d;
}

class Writer {
 public:
  explicit Writer(const BvhWriteOptions& options) : options_(options) {}

  void number(std::string& out, double v) const {
    if (v == 0.0) v = 0.0;  // no "-0"
    if (options_.lossless)
      fmt::format_to(std::back_inserter(out), "{}", v);
    else
      fmt::format_to(std::back_inserter(out), "{:.{}f}", v, options_.decimals);
  }

 private:
  BvhWriteOptions options_;
};

}  // namespace

core::Result<void> BvhWriteOptions::validate() const {
  if (decimals < 0 || decimals > 17)
    return core::invalid_argument("BVH decimals must be between 0 and 17");
  return core::ok();
}

core::Result<std::string> format_bvh(const skeleton::Motion& motion,
                                     const BvhWriteOptions& options) {
  KINEMA_TRY(options.validate());
  const skeleton::Skeleton& s = motion.skeleton;
  std::vector<std::vector<WriteChannel>> channels(s.joint_count());
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    auto c = write_channels(s.joint(skeleton::JointId{static_cast<std::int32_t>(k)}));
    if (!c) return c.error();
    channels[k] = std::move(*c);
  }
  const Writer w(options);
  std::string out = "HIERARCHY\n";
  static constexpr const char* kChannelNames[2][3] = {{"Xposition", "Yposition", "Zposition"},
                                                      {"Xrotation", "Yrotation", "Zrotation"}};
  // Hierarchy: preorder with explicit closing braces.
  std::vector<std::size_t> open;
  const auto close_to = [&](int depth) {
    while (static_cast<int>(open.size()) > depth) {
      out.append(open.size() - 1, '\t');
      out += "}\n";
      open.pop_back();
    }
  };
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    const skeleton::JointId j{static_cast<std::int32_t>(k)};
    const JointDesc& joint = s.joint(j);
    close_to(s.depth(j));
    const std::string indent(open.size(), '\t');
    if (joint.is_site) {
      out += indent + "End Site\n" + indent + "{\n" + indent + "\tOFFSET";
    } else {
      out += indent + (s.parent(j).valid() ? "JOINT " : "ROOT ") + joint.name + "\n" + indent +
             "{\n" + indent + "\tOFFSET";
    }
    for (int i = 0; i < 3; ++i) {
      out += ' ';
      w.number(out, joint.offset.translation[i]);
    }
    out += '\n';
    if (!joint.is_site) {
      fmt::format_to(std::back_inserter(out), "{}\tCHANNELS {}", indent, channels[k].size());
      for (const WriteChannel& c : channels[k])
        fmt::format_to(std::back_inserter(out), " {}", kChannelNames[c.rotation ? 1 : 0][c.axis]);
      out += '\n';
    }
    open.push_back(k);
  }
  close_to(0);
  fmt::format_to(std::back_inserter(out), "MOTION\nFrames: {}\nFrame Time: {}\n",
                 motion.frame_count, motion.frame_time);
  std::vector<double> sign;
  std::vector<bool> rotation;
  for (const auto& joint_channels : channels) {
    for (const WriteChannel& c : joint_channels) {
      sign.push_back(c.sign);
      rotation.push_back(c.rotation);
    }
  }
  const std::size_t n = s.position_count();
  KINEMA_ASSERT(sign.size() == n, "format_bvh: channel count mismatch");
  out.reserve(out.size() + motion.frame_count * n * 12);
  for (std::size_t f = 0; f < motion.frame_count; ++f) {
    const auto q = motion.frame(f);
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) out += ' ';
      const double v = sign[i] * q[i];
      w.number(out, rotation[i] ? (options.lossless ? exact_degrees(v) : v / kDegToRad) : v);
    }
    out += '\n';
  }
  return out;
}

core::Result<void> write_bvh(const std::filesystem::path& file, const skeleton::Motion& motion,
                             const BvhWriteOptions& options) {
  auto text = format_bvh(motion, options);
  if (!text) return text.error();
  return core::write_file_atomic(file, *text);
}

}  // namespace kinema::io
