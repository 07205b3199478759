#include "roterr/framework/errors.h"
#include "roterr/framework/parameters.h"
#include "roterr/blocks/mixer_math.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace roterr {
namespace {

void CheckLimits(const char* who, double min_N, double max_N) {
  if (!std::isfinite(min_N)) {
    throw ParamError("rotor_thrust_min_N", std::string(who) + ": rotor_thrust_min_N (" +
                                FormatNumber(min_N) + ") must be finite");
  }
  if (!std::isfinite(max_N)) {
    throw ParamError("rotor_thrust_max_N", std::string(who) + ": rotor_thrust_max_N (" +
                                FormatNumber(max_N) + ") must be finite");
  }
  if (min_N > max_N) {
    throw ParamError("rotor_thrust_min_N", std::string(who) + ": rotor_thrust_min_N (" +
                                FormatNumber(min_N) + ") must be <= rotor_thrust_max_N (" +
                                FormatNumber(max_N) + ")");
  }
}

}  // namespace

void MixerParams::Validate() const {
  CheckLimits("MixerParams", rotor_thrust_min_N, rotor_thrust_max_N);
}

Eigen::Vector4d MixIdeal(const Eigen::Matrix4d& A_inv, double thrust_N,
                         const Eigen::Vector3d& torque_Nm_B) {
  return A_inv * Eigen::Vector4d(thrust_N, torque_Nm_B.x(), torque_Nm_B.y(),
                                 torque_Nm_B.z());
}

Eigen::Vector4d MixSaturated(const Eigen::Matrix4d& A_inv, double thrust_N,
                             const Eigen::Vector3d& torque_Nm_B,
                             double min_N, double max_N,
                             MixSaturationInfo* info) {
  CheckLimits("MixSaturated", min_N, max_N);
  const Eigen::Vector4d b = A_inv.col(0);
  if (!(b.minCoeff() > 0.0)) {
    std::ostringstream out;
    out << "MixSaturated: the thrust column of A_inv (" << b.transpose()
        << ") must be > 0 for every rotor";
    throw InputError(out.str());
  }

  // Step 1: roll/pitch. With r' = r / b, lo = min / b, hi = max / b, a total
  // F exists iff every rotor's lower bound on F is below every upper bound:
  // k (r'_j - r'_i) <= hi_j - lo_i for all pairs.
  const Eigen::Vector4d r =
      A_inv.middleCols<2>(1) * torque_Nm_B.head<2>();
  const Eigen::Vector4d r_n = r.cwiseQuotient(b);
  const Eigen::Vector4d lo = Eigen::Vector4d::Constant(min_N).cwiseQuotient(b);
  const Eigen::Vector4d hi = Eigen::Vector4d::Constant(max_N).cwiseQuotient(b);
  double k_rp = 1.0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double spread = r_n(j) - r_n(i);
      if (spread > 0.0) k_rp = std::min(k_rp, (hi(j) - lo(i)) / spread);
    }
  }
  k_rp = std::max(k_rp, 0.0);

  // Step 2: thrust, clamped into the totals that keep roll/pitch feasible.
  double F_lo = -INFINITY;
  double F_hi = INFINITY;
  for (int i = 0; i < 4; ++i) {
    F_lo = std::max(F_lo, lo(i) - k_rp * r_n(i));
    F_hi = std::min(F_hi, hi(i) - k_rp * r_n(i));
  }
  // At the roll/pitch limit the interval is a single point, which round-off
  // may turn inside out.
  if (F_lo > F_hi) F_lo = F_hi = 0.5 * (F_lo + F_hi);
  // Written out rather than std::clamp so that a NaN command stays NaN.
  double F = thrust_N;
  if (F < F_lo) F = F_lo;
  if (F > F_hi) F = F_hi;

  // Step 3: yaw, with whatever room is left.
  const Eigen::Vector4d base = k_rp * r + b * F;
  const Eigen::Vector4d yaw = A_inv.col(3) * torque_Nm_B.z();
  double k_yaw = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (yaw(i) > 0.0) k_yaw = std::min(k_yaw, (max_N - base(i)) / yaw(i));
    if (yaw(i) < 0.0) k_yaw = std::min(k_yaw, (min_N - base(i)) / yaw(i));
  }
  k_yaw = std::max(k_yaw, 0.0);

  Eigen::Vector4d T = base + k_yaw * yaw;
  for (int i = 0; i < 4; ++i) {
    if (T(i) < min_N) T(i) = min_N;
    if (T(i) > max_N) T(i) = max_N;
  }
  if (info != nullptr) {
    info->roll_pitch_scale = k_rp;
    info->yaw_scale = k_yaw;
    info->thrust_N = F;
  }
  return T;
}

Eigen::Vector4d Mix(const MixerParams& params, const Eigen::Matrix4d& A_inv,
                    double thrust_N, const Eigen::Vector3d& torque_Nm_B,
                    MixSaturationInfo* info) {
  if (params.mode == MixerParams::Mode::kIdeal) {
    const Eigen::Vector4d T = MixIdeal(A_inv, thrust_N, torque_Nm_B);
    if (info != nullptr) *info = MixSaturationInfo{1.0, 1.0, thrust_N};
    return T;
  }
  return MixSaturated(A_inv, thrust_N, torque_Nm_B, params.rotor_thrust_min_N,
                      params.rotor_thrust_max_N, info);
}

Eigen::Vector4d Wrench(const Eigen::Matrix4d& A,
                       const Eigen::Vector4d& rotor_thrusts_N) {
  return A * rotor_thrusts_N;
}

}  // namespace roterr
