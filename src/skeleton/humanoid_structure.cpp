// What the tree and one pose's geometry say about a humanoid's roles (skeleton/humanoid.hpp):
// the two limb pairs, the trunk between them, the segments inside each limb, the sides.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "humanoid_detail.hpp"

namespace kinema::skeleton::detail {
namespace {

using math::Vec3;

// A limb branch's length may differ between the sides by this fraction (real captures differ by
// a few per cent; a trunk branch and a leg branch by a third or more).
constexpr double kPairTolerance = 0.08;
// A branch is a limb when it is at least this fraction of the figure's size (the bounding box
// diagonal): legs are about 0.4 of it, arms 0.3, fingers, toes and faces below 0.08.
constexpr double kLimbFraction = 0.15;
// Joints closer than this fraction of the figure's size are at the same place (offset bones).
constexpr double kCoincidentFraction = 1e-3;

struct Tree {
  const Skeleton& sk;
  std::span<const Vec3> p;
  std::vector<std::vector<int>> children{};
  std::vector<double> length{};  // to the parent
  std::vector<double> reach{};   // longest path down the subtree
  double size = 0.0;
  double eps = 0.0;

  [[nodiscard]] int parent(int j) const {
    return sk.parent(JointId(static_cast<JointId::rep_type>(j))).valid()
               ? static_cast<int>(sk.parent(JointId(static_cast<JointId::rep_type>(j))).index())
               : -1;
  }
  [[nodiscard]] double branch(int c) const { return length[c] + reach[c]; }
  [[nodiscard]] bool is_site(int j) const {
    return sk.joint(JointId(static_cast<JointId::rep_type>(j))).is_site;
  }
  [[nodiscard]] bool is_ancestor(int a, int j) const {
    for (; j >= 0; j = parent(j))
      if (j == a) return true;
    return false;
  }
  [[nodiscard]] int depth(int j) const {
    int d = 0;
    for (j = parent(j); j >= 0; j = parent(j)) ++d;
    return d;
  }
};

Tree make_tree(const Skeleton& sk, std::span<const Vec3> p) {
  Tree t{.sk = sk, .p = p, .children = {}, .length = {}, .reach = {}};
  const int n = static_cast<int>(sk.joint_count());
  t.children.resize(n);
  t.length.assign(n, 0.0);
  t.reach.assign(n, 0.0);
  for (int j = 0; j < n; ++j) {
    const int parent = t.parent(j);
    if (parent < 0) continue;
    t.children[parent].push_back(j);
    t.length[j] = (p[j] - p[parent]).norm();
  }
  // Depth-first order: children after their parent, so one backward sweep fills the reaches.
  for (int j = n - 1; j >= 0; --j) {
    const int parent = t.parent(j);
    if (parent >= 0) t.reach[parent] = std::max(t.reach[parent], t.branch(j));
  }
  // The figure's size: the bounding box of the body, which starts at the first joint below the
  // (largest) root that branches; a ground root far from the figure (Bandai Namco's joint_Root at
  // the origin while the hips walk away) must not count.
  int body = -1;
  for (int j = 0; j < n; ++j) {
    const auto id = JointId(static_cast<JointId::rep_type>(j));
    if (t.parent(j) < 0 &&
        (body < 0 || sk.subtree_end(id).index() - j >
                         sk.subtree_end(JointId(static_cast<JointId::rep_type>(body))).index() -
                             static_cast<std::size_t>(body)))
      body = j;
  }
  while (t.children[body].size() == 1) body = t.children[body].front();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto end = sk.subtree_end(JointId(static_cast<JointId::rep_type>(body))).index();
  for (std::size_t j = static_cast<std::size_t>(body); j < end; ++j) {
    lo = lo.cwiseMin(p[j]);
    hi = hi.cwiseMax(p[j]);
  }
  t.size = (hi - lo).norm();
  t.eps = kCoincidentFraction * t.size;
  return t;
}

// The limb chain below `member`: at each joint the child with the longest branch.
std::vector<int> main_chain(const Tree& t, int member) {
  std::vector<int> chain{member};
  for (int j = member; !t.children[j].empty();) {
    j = *std::max_element(t.children[j].begin(), t.children[j].end(),
                          [&](int a, int b) { return t.branch(a) < t.branch(b); });
    chain.push_back(j);
  }
  return chain;
}

// Consecutive chain joints at one place, starting at the chain's parent: chain[begin, end) (the
// first group may hold only the parent: begin == end); `joint` its first chain joint or −1.
struct Group {
  std::size_t begin = 0;
  std::size_t end = 0;
  int joint = -1;
  int last = -1;
  Vec3 point = Vec3::Zero();
};

std::vector<Group> groups_of(const Tree& t, const std::vector<int>& chain) {
  std::vector<Group> groups{{.point = t.p[t.parent(chain.front())]}};
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const int j = chain[i];
    if ((t.p[j] - groups.back().point).norm() > t.eps)
      groups.push_back({.begin = i, .end = i, .point = t.p[j]});
    Group& g = groups.back();
    if (g.joint < 0) g.joint = j;
    g.last = j;
    g.end = i + 1;
  }
  return groups;
}

// A site among a group's joints (an End Site at zero length from its joint), or −1.
int site_in(const Tree& t, const std::vector<int>& chain, const Group& g) {
  for (std::size_t i = g.begin; i < g.end; ++i)
    if (t.is_site(chain[i])) return chain[i];
  return -1;
}

double segment(const std::vector<Group>& g, std::size_t k) {
  return (g[k + 1].point - g[k].point).norm();
}

// The start of the limb's two longest consecutive segments (thigh and shin, upper arm and
// forearm), from group `first` on; −1 when the limb has fewer than three places.
int long_pair(const std::vector<Group>& g, std::size_t first) {
  int best = -1;
  double best_length = -1.0;
  for (std::size_t k = first; k + 2 < g.size(); ++k) {
    if (g[k].joint < 0) continue;
    const double l = segment(g, k) + segment(g, k + 1);
    if (l > best_length) {
      best_length = l;
      best = static_cast<int>(k);
    }
  }
  return best;
}

struct Pair {
  int parent = -1;
  int a = -1;
  int b = -1;
  double length = 0.0;      // the shorter branch
  double difference = 0.0;  // |a − b| / the longer branch
  bool same_count = false;  // the two subtrees hold as many joints
};

// Sibling branches of a limb's length and of lengths within kPairTolerance, innermost only (a
// pair with another pair inside a branch is the trunk's split, not two limbs: Character Creator's
// legs and spine under CC_Base_Hip, MocapBank's chest beside its legs), best first: subtrees of
// equal joint counts, then the closer in length.
std::vector<Pair> limb_pairs(const Tree& t) {
  std::vector<Pair> pairs;
  const double limb = kLimbFraction * t.size;
  const auto count = [&](int j) {
    const auto id = JointId(static_cast<JointId::rep_type>(j));
    return t.sk.subtree_end(id).index() - id.index();
  };
  for (std::size_t p = 0; p < t.children.size(); ++p) {
    const auto& c = t.children[p];
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (std::size_t k = i + 1; k < c.size(); ++k) {
        const double a = t.branch(c[i]), b = t.branch(c[k]);
        const double difference = std::abs(a - b) / std::max(a, b);
        if (std::min(a, b) < limb || difference > kPairTolerance) continue;
        pairs.push_back({static_cast<int>(p), c[i], c[k], std::min(a, b), difference,
                         count(c[i]) == count(c[k])});
      }
    }
  }
  const auto holds_a_pair = [&](const Pair& outer) {
    return std::any_of(pairs.begin(), pairs.end(), [&](const Pair& inner) {
      return inner.parent != outer.parent &&
             (t.is_ancestor(outer.a, inner.parent) || t.is_ancestor(outer.b, inner.parent));
    });
  };
  std::vector<Pair> innermost;
  for (const Pair& q : pairs)
    if (!holds_a_pair(q)) innermost.push_back(q);
  std::sort(innermost.begin(), innermost.end(), [](const Pair& x, const Pair& y) {
    if (x.same_count != y.same_count) return x.same_count;
    return x.difference < y.difference;
  });
  return innermost;
}

// −1: the names of `chain`'s joints say left, +1 right, 0 neither or both.
int named_side(const std::vector<int>& chain, std::span<const NameReading> names) {
  int left = 0, right = 0;
  for (int j : chain) {
    left += names[j].side == Side::kLeft;
    right += names[j].side == Side::kRight;
  }
  return left > right ? -1 : (right > left ? 1 : 0);
}

struct Limb {
  int member = -1;
  std::vector<int> chain;
  std::array<int, 5> joints{-1, -1, -1, -1, -1};  // leg: hip knee ankle toe; arm: clav sh el wr fi
};

Limb leg(const Tree& t, int member) {
  Limb l{.member = member, .chain = main_chain(t, member)};
  const auto g = groups_of(t, l.chain);
  const int k = long_pair(g, 0);
  if (k < 0) return l;
  for (int i = 0; i < 4 && k + i < static_cast<int>(g.size()); ++i) l.joints[i] = g[k + i].joint;
  if (l.joints[3] < 0) l.joints[3] = site_in(t, l.chain, g[k + 2]);  // a foot's end at the ankle
  return l;
}

// Distance of x from the line through a and b.
double off_line(const Vec3& x, const Vec3& a, const Vec3& b) {
  if ((b - a).norm() == 0.0) return (x - a).norm();
  const Vec3 axis = (b - a).normalized();
  const Vec3 d = x - a;
  return (d - d.dot(axis) * axis).norm();
}

// An arm: the shoulder is the first place out beyond the hips' width from the trunk axis (so that
// a clavicle as long as the forearm, CMU's, is not taken for the upper arm).
Limb arm(const Tree& t, int member, const Vec3& pelvis, const Vec3& chest, double hip_half) {
  Limb l{.member = member, .chain = main_chain(t, member)};
  const auto g = groups_of(t, l.chain);
  std::size_t first = 0;
  while (first < g.size() &&
         (g[first].joint < 0 || off_line(g[first].point, pelvis, chest) < 1.2 * hip_half))
    ++first;
  const int k = long_pair(g, first);
  if (k < 0) return l;
  if (k >= 1) l.joints[0] = g[k - 1].joint;
  for (int i = 0; i < 3; ++i) l.joints[1 + i] = g[k + i].joint;
  // The finger: the last joint of the hand beyond the wrist (a site when the hand has none).
  const int wrist_last = g[k + 2].last;
  const auto after = std::find(l.chain.begin(), l.chain.end(), wrist_last) + 1;
  for (auto it = after; it != l.chain.end(); ++it)
    if (!t.is_site(*it) || l.joints[4] < 0) l.joints[4] = *it;
  if (l.joints[4] < 0) l.joints[4] = site_in(t, l.chain, g[k + 2]);  // a hand's end at the wrist
  return l;
}

}  // namespace

StructuralMap map_by_structure(const Skeleton& sk, std::span<const Vec3> positions,
                               std::span<const NameReading> names) {
  StructuralMap out;
  out.joints.fill(-1);
  out.region.assign(sk.joint_count(), 0);
  const Tree t = make_tree(sk, positions);
  const auto set = [&](HumanoidRole r, int j) { out.joints[static_cast<std::size_t>(r)] = j; };

  const std::vector<Pair> pairs = limb_pairs(t);
  if (pairs.size() < 2) {
    out.failure = fmt::format(
        "the skeleton's structure shows {} of the two pairs of limbs (sibling branches of like "
        "length, each at least {:.0f}% of the figure's size)",
        pairs.size(), 100.0 * kLimbFraction);
    return out;
  }
  // Two pairs, neither inside the other's branches; the legs are the pair nearer the root.
  Pair legs = pairs[0], arms{};
  for (std::size_t i = 1; i < pairs.size() && arms.parent < 0; ++i) {
    const Pair& q = pairs[i];
    if (q.parent == legs.parent || t.is_ancestor(legs.a, q.parent) ||
        t.is_ancestor(legs.b, q.parent) || t.is_ancestor(q.a, legs.parent) ||
        t.is_ancestor(q.b, legs.parent))
      continue;
    arms = q;
  }
  if (arms.parent < 0) {
    out.failure = "the skeleton's structure shows only one pair of limbs";
    return out;
  }
  const bool swap = t.is_ancestor(arms.parent, legs.parent) ||
                    (!t.is_ancestor(legs.parent, arms.parent) &&
                     (t.depth(arms.parent) < t.depth(legs.parent) ||
                      (t.depth(arms.parent) == t.depth(legs.parent) && arms.length > legs.length)));
  if (swap) std::swap(legs, arms);
  const int pelvis = legs.parent, chest = arms.parent;

  Limb leg_a = leg(t, legs.a), leg_b = leg(t, legs.b);
  if (leg_a.joints[2] < 0 || leg_b.joints[2] < 0) {
    out.failure = "a leg of the skeleton has no hip, knee and ankle (fewer than three places)";
    return out;
  }
  const double hip_half = 0.5 * (off_line(t.p[leg_a.joints[0]], t.p[pelvis], t.p[chest]) +
                                 off_line(t.p[leg_b.joints[0]], t.p[pelvis], t.p[chest]));
  Limb arm_a = arm(t, arms.a, t.p[pelvis], t.p[chest], hip_half);
  Limb arm_b = arm(t, arms.b, t.p[pelvis], t.p[chest], hip_half);
  if (arm_a.joints[3] < 0 || arm_b.joints[3] < 0) {
    out.failure = "an arm of the skeleton has no shoulder, elbow and wrist";
    return out;
  }

  // Sides: from the names where both limbs of a pair say opposite sides, else from the facing
  // direction (the feet point forward; up is pelvis → chest; right = forward × up).
  const Vec3 up = (t.p[chest] - t.p[pelvis]).normalized();
  Vec3 forward = Vec3::Zero();
  for (const Limb* l : {&leg_a, &leg_b}) {
    if (l->joints[3] < 0) continue;
    const Vec3 foot = t.p[l->joints[3]] - t.p[l->joints[2]];
    forward += foot - foot.dot(up) * up;
  }
  const Vec3 right = forward.cross(up);
  const auto a_is_right = [&](const Limb& a, const Limb& b, int at, bool& by_name) {
    const int na = named_side(a.chain, names), nb = named_side(b.chain, names);
    if (na != 0 && nb == -na) {
      by_name = true;
      return na > 0 ? 1 : -1;
    }
    by_name = false;
    if (right.norm() < t.eps) return 0;
    return (t.p[a.joints[at]] - t.p[b.joints[at]]).dot(right) > 0.0 ? 1 : -1;
  };
  bool legs_by_name = false, arms_by_name = false;
  const int legs_side = a_is_right(leg_a, leg_b, 0, legs_by_name);
  const int arms_side = a_is_right(arm_a, arm_b, 1, arms_by_name);
  out.sides_by_name = legs_by_name && arms_by_name;
  if (legs_side == 0 || arms_side == 0) {
    out.failure =
        "the skeleton's limbs were found, but not which is left: the names give no side and the "
        "feet show no facing direction (no toe or foot end beyond the ankles)";
    return out;
  }
  if (legs_side > 0) std::swap(leg_a, leg_b);  // leg_a: left
  if (arms_side > 0) std::swap(arm_a, arm_b);
  out.limbs_found = true;

  const auto mark = [&](int member, std::uint8_t region) {
    const auto m = JointId(static_cast<JointId::rep_type>(member));
    for (std::size_t j = m.index(); j < sk.subtree_end(m).index(); ++j) out.region[j] = region;
  };
  mark(leg_a.member, 1);
  mark(leg_b.member, 2);
  mark(arm_a.member, 3);
  mark(arm_b.member, 4);
  using R = HumanoidRole;
  const std::array<R, 4> left_leg{R::kLeftHip, R::kLeftKnee, R::kLeftAnkle, R::kLeftToe};
  const std::array<R, 4> right_leg{R::kRightHip, R::kRightKnee, R::kRightAnkle, R::kRightToe};
  const std::array<R, 5> left_arm{R::kLeftClavicle, R::kLeftShoulder, R::kLeftElbow, R::kLeftWrist,
                                  R::kLeftFinger};
  const std::array<R, 5> right_arm{R::kRightClavicle, R::kRightShoulder, R::kRightElbow,
                                   R::kRightWrist, R::kRightFinger};
  for (int i = 0; i < 4; ++i) {
    set(left_leg[i], leg_a.joints[i]);
    set(right_leg[i], leg_b.joints[i]);
  }
  for (int i = 0; i < 5; ++i) {
    set(left_arm[i], arm_a.joints[i]);
    set(right_arm[i], arm_b.joints[i]);
  }
  set(R::kPelvis, pelvis);
  set(R::kChest, chest);

  // The spine: the first joint on the way from the pelvis up to the chest (below their common
  // ancestor's descent) that is not at the pelvis's place (CMU's LowerBack is an offset bone).
  const auto path = sk.chain(JointId(static_cast<JointId::rep_type>(pelvis)),
                             JointId(static_cast<JointId::rep_type>(chest)));
  bool descending = false;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const int j = static_cast<int>(path[i].index());
    const int next = static_cast<int>(path[i + 1].index());
    if (!descending) descending = t.parent(next) == j;
    if (!descending) continue;
    if ((t.p[next] - t.p[pelvis]).norm() > t.eps && next != chest) {
      set(R::kSpine, next);
      break;
    }
  }

  // The neck and head: the chest's longest branch besides the arms. The head is where that
  // chain ends (a site follows, or nothing) or branches (a face); the neck its first joint.
  int head_member = -1;
  for (int c : t.children[chest])
    if (c != arms.a && c != arms.b && t.branch(c) > t.eps &&
        (head_member < 0 || t.branch(c) > t.branch(head_member)))
      head_member = c;
  if (head_member < 0) {
    out.failure = "the chest (the arms' parent) has no neck or head branch";
    return out;
  }
  const auto chain = main_chain(t, head_member);
  const auto g = groups_of(t, chain);
  // Branches leaving a group's joints off the chain (a face, eyes).
  const auto spread = [&](const Group& group) {
    int branches = 0;
    for (std::size_t i = group.begin; i < group.end; ++i)
      for (int c : t.children[chain[i]])
        if (t.branch(c) > t.eps && (i + 1 >= chain.size() || c != chain[i + 1])) ++branches;
    return branches;
  };
  std::size_t h = 0;
  while (h < g.size() && g[h].joint < 0) ++h;
  bool branched = false;
  for (std::size_t k = h; k < g.size(); ++k) {
    const bool ends_after = k + 1 >= g.size() || t.is_site(g[k + 1].joint);
    if (spread(g[k]) > 0) {
      h = k;
      branched = true;
      break;
    }
    if (ends_after) {
      h = k;
      break;
    }
  }
  if (h >= g.size() || g[h].joint < 0 || t.is_site(g[h].joint)) {
    out.failure = "the head branch of the skeleton ends before a head";
    return out;
  }
  const int head = g[h].joint;
  set(R::kHead, head);
  if (chain.front() != head) set(R::kNeck, chain.front());
  if (!branched && h + 1 < g.size()) {
    set(R::kHeadTop, g[h + 1].joint);
  } else if (!branched && site_in(t, chain, g[h]) >= 0) {
    set(R::kHeadTop, site_in(t, chain, g[h]));  // an end at the head's own place
  } else {
    // No plain end above the head (a face hangs from it): its highest descendant.
    const auto hid = JointId(static_cast<JointId::rep_type>(head));
    const Vec3 head_up = (t.p[head] - t.p[chest]).normalized();
    int top = -1;
    double best = 0.02 * t.size;
    for (std::size_t j = hid.index() + 1; j < sk.subtree_end(hid).index(); ++j) {
      const double height = (t.p[j] - t.p[head]).dot(head_up);
      if (height > best) {
        best = height;
        top = static_cast<int>(j);
      }
    }
    set(R::kHeadTop, top);
  }
  return out;
}

}  // namespace kinema::skeleton::detail
