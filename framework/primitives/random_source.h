#pragma once

#include <cstdint>

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// Counter-based random numbers: the value for (seed, sample k, component
/// i, stream j) is a hash of those four integers (SplitMix64's mixing), so
/// it needs no generator state. A context's run is then reproducible from
/// its seed alone, whatever else runs in parallel, and two seeds give
/// independent-looking sequences.
double CounterUniform01(uint64_t seed, int64_t k, int i, int stream = 0);
/// A standard normal number from two CounterUniform01 (Box-Muller).
double CounterGaussian(uint64_t seed, int64_t k, int i, int stream = 0);

enum class RandomDistribution { kGaussian, kUniform };

/// Seeded noise, held between samples: at t_k = offset_s + k period_s each
/// component i of y becomes a new number, mean + stddev * N(0, 1) or
/// uniform in [low, high), from CounterGaussian / CounterUniform01(seed,
/// k, i). White noise of variance stddev^2 per sample.
///
///     (no inputs) -> [RandomSource] -> y (vector(n))
class RandomSource final : public LeafSystem {
 public:
  struct Options {
    int size = 1;
    RandomDistribution distribution = RandomDistribution::kGaussian;
    /// Gaussian: mean and standard deviation; uniform: low and high.
    double mean = 0, stddev = 1, low = 0, high = 1;
    uint64_t seed = 0;
    double period_s = 0.001, offset_s = 0;
  };
  /// Throws InputError for size < 1, stddev < 0, low >= high, a
  /// non-positive period or non-finite numbers.
  explicit RandomSource(const Options& options);
  std::string type_name() const override { return "RandomSource"; }
  const OutputPort& y() const { return get_output_port(0); }
  const Options& options() const { return options_; }

 private:
  double Sample(int64_t k, int i) const;
  void Update(const LeafContext& context, VectorOut next) const;
  Options options_;
};

}  // namespace roterr
