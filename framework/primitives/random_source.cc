#include "roterr/framework/primitives/random_source.h"

#include <cmath>
#include <utility>

namespace roterr {
namespace {

uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

double CounterUniform01(uint64_t seed, int64_t k, int i, int stream) {
  uint64_t h = Mix(seed + 0x9e3779b97f4a7c15ull);
  h = Mix(h ^ static_cast<uint64_t>(k));
  h = Mix(h ^ (static_cast<uint64_t>(static_cast<uint32_t>(i)) << 8 |
               static_cast<uint64_t>(static_cast<uint8_t>(stream))));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double CounterGaussian(uint64_t seed, int64_t k, int i, int stream) {
  // Two uniforms of their own streams (2 stream, 2 stream + 1).
  const double u1 = 1.0 - CounterUniform01(seed, k, i, 2 * stream);  // (0, 1]
  const double u2 = CounterUniform01(seed, k, i, 2 * stream + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

RandomSource::RandomSource(const Options& o) : options_(o) {
  auto fail = [](const char* field, const std::string& what) {
    throw ParamError(field, "RandomSource: " + what);
  };
  if (o.size < 1) fail("size", "size is " + std::to_string(o.size) + "; must be at least 1");
  for (const auto& [name, v] : {std::pair<const char*, double>{"mean", o.mean},
                                {"stddev", o.stddev}, {"low", o.low}, {"high", o.high}})
    if (!std::isfinite(v)) fail(name, "mean, stddev, low and high must be finite");
  if (o.distribution == RandomDistribution::kGaussian && o.stddev < 0)
    fail("stddev", "stddev is " + std::to_string(o.stddev) + "; must be >= 0");
  if (o.distribution == RandomDistribution::kUniform && !(o.low < o.high))
    fail("low", "low (" + std::to_string(o.low) + ") must be below high (" +
                    std::to_string(o.high) + ")");
  Eigen::VectorXd first(o.size);
  for (int i = 0; i < o.size; ++i) first[i] = Sample(0, i);
  DeclareDiscreteStateOutputPort("y", 0, o.size);
  DeclareDiscreteState(first);
  DeclarePeriodicDiscreteUpdate(o.period_s, o.offset_s, &RandomSource::Update);
}

double RandomSource::Sample(int64_t k, int i) const {
  const Options& o = options_;
  if (o.distribution == RandomDistribution::kGaussian)
    return o.mean + o.stddev * CounterGaussian(o.seed, k, i);
  return o.low + (o.high - o.low) * CounterUniform01(o.seed, k, i);
}

void RandomSource::Update(const LeafContext& context, VectorOut next) const {
  const int64_t k =
      std::llround((context.time() - options_.offset_s) / options_.period_s);
  for (Eigen::Index i = 0; i < next.size(); ++i) next[i] = Sample(k, static_cast<int>(i));
}

}  // namespace roterr
