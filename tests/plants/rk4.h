#pragma once

#include <vector>

namespace roterr {
namespace testing {

// Classic fixed-step fourth-order Runge-Kutta for the plant tests, which
// cannot use the framework's Simulator. Buffers are allocated once.
class Rk4 {
 public:
  explicit Rk4(int n) : k1_(n), k2_(n), k3_(n), k4_(n), tmp_(n) {}

  // Advances x (n doubles) from t to t + h; f(t, x, xdot) evaluates the
  // derivatives.
  template <typename F>
  void Step(F&& f, double t, double h, double* x) {
    const int n = static_cast<int>(tmp_.size());
    f(t, x, k1_.data());
    for (int i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k1_[i];
    f(t + 0.5 * h, tmp_.data(), k2_.data());
    for (int i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k2_[i];
    f(t + 0.5 * h, tmp_.data(), k3_.data());
    for (int i = 0; i < n; ++i) tmp_[i] = x[i] + h * k3_[i];
    f(t + h, tmp_.data(), k4_.data());
    for (int i = 0; i < n; ++i) {
      x[i] += h / 6.0 * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
    }
  }

 private:
  std::vector<double> k1_, k2_, k3_, k4_, tmp_;
};

}  // namespace testing
}  // namespace roterr
