// Orientation kernels: kinema next to Eigen and GLM, same compiler flags, same data.
// Each benchmark processes a batch of kBatch precomputed inputs so that loads and loop overhead are
// the same for every library; the reported time is per batch (divide by kBatch for one call).
#include <benchmark/benchmark.h>

#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/euler_angles.hpp>

#include "kinema/math/euler.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace {

using kinema::math::Mat3;
using kinema::math::Quat;
using kinema::math::Vec3;

constexpr int kBatch = 1024;

struct Data {
  std::vector<Quat> a, b;
  std::vector<Vec3> v, euler;
  std::vector<Mat3> m;
  std::vector<double> t;
  std::vector<glm::dquat> ga, gb;
  std::vector<glm::dvec3> gv;
  std::vector<glm::dmat3> gm;
  Data() {
    kinema::math::SplitMix64 rng(2026);
    for (int i = 0; i < kBatch; ++i) {
      a.push_back(kinema::math::random_rotation(rng));
      b.push_back(kinema::math::random_rotation(rng));
      if (a.back().coeffs().dot(b.back().coeffs()) < 0) b.back().coeffs() *= -1.0;
      v.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      euler.emplace_back(rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3));
      m.push_back(a.back().toRotationMatrix());
      t.push_back(rng.uniform());
      ga.emplace_back(a.back().w(), a.back().x(), a.back().y(), a.back().z());
      gb.emplace_back(b.back().w(), b.back().x(), b.back().y(), b.back().z());
      gv.emplace_back(v.back().x(), v.back().y(), v.back().z());
      gm.push_back(glm::mat3_cast(ga.back()));
    }
  }
};

const Data& data() {
  static const Data d;
  return d;
}

const kinema::math::EulerConvention kZYX = kinema::math::parse_euler_convention("ZYX").value();

// Runs `kernel(i)` on every input of the batch; the result goes through DoNotOptimize.
template <class Kernel>
void run_batch(benchmark::State& state, Kernel kernel) {
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kernel(i));
  }
}

// The macro names each benchmark BM_<kernel>_<library>, the names docs/PERFORMANCE.md quotes.
#define KINEMA_BENCH(name, expression)                    \
  void BM_##name(benchmark::State& state) {               \
    const Data& d = data();                               \
    run_batch(state, [&d](int i) { return expression; }); \
  }                                                       \
  BENCHMARK(BM_##name)

namespace km = kinema::math;

KINEMA_BENCH(Multiply_Kinema, km::multiply(d.a[i], d.b[i]));
KINEMA_BENCH(Multiply_Eigen, Quat(d.a[i] * d.b[i]));
KINEMA_BENCH(Multiply_GLM, d.ga[i] * d.gb[i]);

KINEMA_BENCH(Rotate_Kinema, km::rotate_unit(d.a[i], d.v[i]));
KINEMA_BENCH(Rotate_Eigen, Vec3(d.a[i] * d.v[i]));
KINEMA_BENCH(Rotate_GLM, d.ga[i] * d.gv[i]);

KINEMA_BENCH(Normalize_Kinema, km::normalized(d.a[i]));
KINEMA_BENCH(Normalize_Eigen, d.a[i].normalized());
KINEMA_BENCH(Normalize_GLM, glm::normalize(d.ga[i]));

KINEMA_BENCH(Slerp_Kinema, km::slerp(d.a[i], d.b[i], d.t[i]));
KINEMA_BENCH(Slerp_Eigen, d.a[i].slerp(d.t[i], d.b[i]));
KINEMA_BENCH(Slerp_GLM, glm::slerp(d.ga[i], d.gb[i], d.t[i]));

// The batched kernel: the whole batch in one call (same inputs, same per-batch time).
void BM_SlerpBatch_Kinema(benchmark::State& state) {
  const Data& d = data();
  std::vector<Quat> out(kBatch);
  for (auto _ : state) {
    km::slerp(d.a, d.b, d.t, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_SlerpBatch_Kinema);

KINEMA_BENCH(ToMatrix_Kinema, km::matrix_from_quat(d.a[i]));
KINEMA_BENCH(ToMatrix_Eigen, Mat3(d.a[i].toRotationMatrix()));
KINEMA_BENCH(ToMatrix_GLM, glm::mat3_cast(d.ga[i]));

KINEMA_BENCH(FromMatrix_Kinema, km::quat_from_matrix(d.m[i]));
KINEMA_BENCH(FromMatrix_Eigen, Quat(d.m[i]));
KINEMA_BENCH(FromMatrix_GLM, glm::quat_cast(d.gm[i]));

// Euler angles: intrinsic ZYX (yaw, pitch, roll) for all three.
KINEMA_BENCH(EulerToQuat_Kinema, km::quat_from_euler(d.euler[i], kZYX));
KINEMA_BENCH(EulerToQuat_Eigen, Quat(Eigen::AngleAxisd(d.euler[i][0], Vec3::UnitZ()) *
                                     Eigen::AngleAxisd(d.euler[i][1], Vec3::UnitY()) *
                                     Eigen::AngleAxisd(d.euler[i][2], Vec3::UnitX())));
KINEMA_BENCH(EulerToQuat_GLM,
             glm::quat_cast(glm::dmat3(glm::eulerAngleZYX(d.euler[i][0], d.euler[i][1],
                                                          d.euler[i][2]))));

KINEMA_BENCH(QuatToEuler_Kinema, km::euler_from_quat(d.a[i], kZYX).angles);
KINEMA_BENCH(QuatToEuler_Eigen, Vec3(d.a[i].toRotationMatrix().eulerAngles(2, 1, 0)));
KINEMA_BENCH(QuatToEuler_GLM, [&] {
  glm::dvec3 zyx;
  glm::extractEulerAngleZYX(glm::dmat4(glm::mat4_cast(d.ga[i])), zyx.x, zyx.y, zyx.z);
  return zyx;
}());

}  // namespace

BENCHMARK_MAIN();
