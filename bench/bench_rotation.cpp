// Orientation kernels: kinema next to Eigen and GLM, same compiler flags, same data.
// Each benchmark processes a batch of kBatch precomputed inputs so that loads and loop overhead are
// the same for every library; the reported time is per batch (divide by kBatch for one call).
#include <benchmark/benchmark.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/euler_angles.hpp>
#include <vector>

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

const kinema::math::EulerConvention kZYX = kinema::math::EulerConvention::parse("ZYX").value();

// --- multiply
void BM_Multiply_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::multiply(d.a[i], d.b[i]));
  }
}
void BM_Multiply_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(Quat(d.a[i] * d.b[i]));
  }
}
void BM_Multiply_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(d.ga[i] * d.gb[i]);
  }
}

// --- rotate a vector
void BM_Rotate_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::rotate_unit(d.a[i], d.v[i]));
  }
}
void BM_Rotate_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(Vec3(d.a[i] * d.v[i]));
  }
}
void BM_Rotate_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(d.ga[i] * d.gv[i]);
  }
}

// --- normalise
void BM_Normalize_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::normalized(d.a[i]));
  }
}
void BM_Normalize_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(d.a[i].normalized());
  }
}
void BM_Normalize_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(glm::normalize(d.ga[i]));
  }
}

// --- slerp
void BM_Slerp_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::slerp(d.a[i], d.b[i], d.t[i]));
  }
}
void BM_Slerp_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(d.a[i].slerp(d.t[i], d.b[i]));
  }
}
void BM_Slerp_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(glm::slerp(d.ga[i], d.gb[i], d.t[i]));
  }
}

// --- quaternion → matrix
void BM_ToMatrix_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::matrix_from_quat(d.a[i]));
  }
}
void BM_ToMatrix_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(Mat3(d.a[i].toRotationMatrix()));
  }
}
void BM_ToMatrix_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(glm::mat3_cast(d.ga[i]));
  }
}

// --- matrix → quaternion
void BM_FromMatrix_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::quat_from_matrix(d.m[i]));
  }
}
void BM_FromMatrix_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(Quat(d.m[i]));
  }
}
void BM_FromMatrix_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(glm::quat_cast(d.gm[i]));
  }
}

// --- Euler (intrinsic ZYX: yaw, pitch, roll) → quaternion
void BM_EulerToQuat_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::quat_from_euler(d.euler[i], kZYX));
  }
}
void BM_EulerToQuat_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) {
      const Vec3& e = d.euler[i];
      benchmark::DoNotOptimize(Quat(Eigen::AngleAxisd(e[0], Vec3::UnitZ()) * Eigen::AngleAxisd(e[1], Vec3::UnitY()) *
                                    Eigen::AngleAxisd(e[2], Vec3::UnitX())));
    }
  }
}
void BM_EulerToQuat_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) {
      const Vec3& e = d.euler[i];
      benchmark::DoNotOptimize(glm::quat_cast(glm::dmat3(glm::eulerAngleZYX(e[0], e[1], e[2]))));
    }
  }
}

// --- quaternion → Euler (intrinsic ZYX)
void BM_QuatToEuler_Kinema(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(kinema::math::euler_from_quat(d.a[i], kZYX).angles);
  }
}
void BM_QuatToEuler_Eigen(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(Vec3(d.a[i].toRotationMatrix().eulerAngles(2, 1, 0)));
  }
}
void BM_QuatToEuler_GLM(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) {
      double z, y, x;
      glm::extractEulerAngleZYX(glm::dmat4(glm::mat4_cast(d.ga[i])), z, y, x);
      benchmark::DoNotOptimize(z + y + x);
    }
  }
}

}  // namespace

BENCHMARK(BM_Multiply_Kinema);
BENCHMARK(BM_Multiply_Eigen);
BENCHMARK(BM_Multiply_GLM);
BENCHMARK(BM_Rotate_Kinema);
BENCHMARK(BM_Rotate_Eigen);
BENCHMARK(BM_Rotate_GLM);
BENCHMARK(BM_Normalize_Kinema);
BENCHMARK(BM_Normalize_Eigen);
BENCHMARK(BM_Normalize_GLM);
BENCHMARK(BM_Slerp_Kinema);
BENCHMARK(BM_Slerp_Eigen);
BENCHMARK(BM_Slerp_GLM);
BENCHMARK(BM_ToMatrix_Kinema);
BENCHMARK(BM_ToMatrix_Eigen);
BENCHMARK(BM_ToMatrix_GLM);
BENCHMARK(BM_FromMatrix_Kinema);
BENCHMARK(BM_FromMatrix_Eigen);
BENCHMARK(BM_FromMatrix_GLM);
BENCHMARK(BM_EulerToQuat_Kinema);
BENCHMARK(BM_EulerToQuat_Eigen);
BENCHMARK(BM_EulerToQuat_GLM);
BENCHMARK(BM_QuatToEuler_Kinema);
BENCHMARK(BM_QuatToEuler_Eigen);
BENCHMARK(BM_QuatToEuler_GLM);
BENCHMARK_MAIN();
