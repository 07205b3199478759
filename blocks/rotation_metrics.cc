#include "roterr/blocks/rotation_metrics.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "roterr/framework/parameters.h"

namespace roterr {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Below this cos(pitch) the ZYX roll and yaw are separately ill-defined
// (their error grows like eps / cos(pitch)); see EulerZYXFromRotation.
constexpr double kGimbalLockCos = 1e-9;

struct MetricNames {
  MetricId id;
  std::string_view letter;
  std::string_view name;
};

constexpr std::array<MetricNames, 8> kMetricNames = {{
    {MetricId::kA, "A", "so3_sin"},
    {MetricId::kB, "B", "quat_half_angle"},
    {MetricId::kC, "C", "rotation_vector"},
    {MetricId::kD, "D", "tilt_prioritized_sin"},
    {MetricId::kE, "E", "decomposed_half_angle"},
    {MetricId::kF, "F", "mixed_angle"},
    {MetricId::kG, "G", "decomposed_angle"},
    {MetricId::kZYX, "ZYX", "euler_zyx"},
}};

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto ca = static_cast<unsigned char>(a[i]);
    const auto cb = static_cast<unsigned char>(b[i]);
    if (std::tolower(ca) != std::tolower(cb)) return false;
  }
  return true;
}

const MetricNames& NamesOf(MetricId id) {
  for (const MetricNames& entry : kMetricNames) {
    if (entry.id == id) return entry;
  }
  throw InputError("MetricId (" +
                              std::to_string(static_cast<int>(id)) +
                              ") is not a valid metric id");
}

void ValidateAYaw(double a_yaw) {
  // Written so that NaN fails too.
  if (!(a_yaw >= 0.0 && a_yaw <= 1.0)) {
    throw ParamError("a_yaw", "MetricOptions: a_yaw (" +
                                FormatNumber(a_yaw) + ") must be in [0, 1]");
  }
}

void ValidateDYaw(DYawTerm d_yaw) {
  if (d_yaw != DYawTerm::kNone && d_yaw != DYawTerm::kSin) {
    throw ParamError("d_yaw", "MetricOptions: d_yaw (" +
                                std::to_string(static_cast<int>(d_yaw)) +
                                ") must be kNone or kSin");
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// SO(3) helpers
// ---------------------------------------------------------------------------

namespace {
// sqrt(x^2 + y^2) for the entries of rotations (|x|, |y| <= ~1): the plain
// form where the squares cannot underflow, std::hypot (several times
// slower in glibc) only where they could, below 1e-150.
inline double Hypot2(double x, double y) {
  const double s = x * x + y * y;
  return s > 1e-300 ? std::sqrt(s) : std::hypot(x, y);
}
}  // namespace

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(),
       v.z(), 0.0, -v.x(),
       -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& S) {
  return Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0));
}

Eigen::Matrix3d RotationFromAxisAngle(const Eigen::Vector3d& axis,
                                      double angle_rad) {
  const Eigen::Matrix3d K = Hat(axis);
  // 1 - cos(a) as 2 sin^2(a/2): the same value without the cancellation.
  const double half_sin = std::sin(0.5 * angle_rad);
  return Eigen::Matrix3d::Identity() + std::sin(angle_rad) * K +
         (2.0 * half_sin * half_sin) * (K * K);
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& rotation_vector) {
  // hypot rather than norm(): squaring underflows for angles below 1e-154.
  const double angle = std::hypot(rotation_vector.x(), rotation_vector.y(),
                                  rotation_vector.z());
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return RotationFromAxisAngle(rotation_vector / angle, angle);
}

AxisAngle AxisAngleFromRotation(const Eigen::Matrix3d& R) {
  // sin(rho) n from the skew part, cos(rho) from the trace: atan2 of the two
  // keeps full precision at every angle, unlike acos near 0 and pi.
  const Eigen::Vector3d sin_n = 0.5 * Vee(R - R.transpose());
  const double cos_rho = 0.5 * (R.trace() - 1.0);
  // hypot rather than norm(): squaring underflows for angles below 1e-154.
  const double sin_rho = std::hypot(sin_n.x(), sin_n.y(), sin_n.z());
  AxisAngle result;
  result.angle_rad = std::atan2(sin_rho, cos_rho);
  if (cos_rho >= 0.0) {
    // rho <= pi/2: the skew part has full relative precision. At rho = 0 the
    // axis is undefined and stays the documented default +x.
    if (sin_rho > 0.0) result.axis = sin_n / sin_rho;
    return result;
  }
  // rho > pi/2: the skew part vanishes as rho -> pi, so its direction carries
  // only eps / sin(rho) of precision. The symmetric part does not vanish:
  //   (R + R^T) / 2 - cos(rho) I = (1 - cos(rho)) n n^T,
  // and its column with the largest diagonal is +-n scaled by >= 1/3.
  const Eigen::Matrix3d n_nT =
      0.5 * (R + R.transpose()) - cos_rho * Eigen::Matrix3d::Identity();
  Eigen::Index k = 0;
  n_nT.diagonal().maxCoeff(&k);
  Eigen::Vector3d axis = n_nT.col(k).normalized();
  // The skew part fixes the sign (sin(rho) >= 0). At rho = pi exactly it is
  // zero and the sign stays the one making component k (the largest) positive.
  if (axis.dot(sin_n) < 0.0) axis = -axis;
  result.axis = axis;
  return result;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const AxisAngle aa = AxisAngleFromRotation(R);
  return aa.angle_rad * aa.axis;
}

double WrapToPi(double angle_rad) {
  // std::remainder is exact and lands in [-pi, pi]; -pi is moved to pi so the
  // range is the half-open (-pi, pi]. An angle already in that range is
  // its own remainder (the quotient rounds to 0), returned without the call.
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

Eigen::Matrix3d RotationFromEulerZYX(
    const Eigen::Vector3d& roll_pitch_yaw_rad) {
  // eq. (21), F(psi, theta, phi) = Rz(psi) Ry(theta) Rx(phi).
  const double cphi = std::cos(roll_pitch_yaw_rad.x());
  const double sphi = std::sin(roll_pitch_yaw_rad.x());
  const double cth = std::cos(roll_pitch_yaw_rad.y());
  const double sth = std::sin(roll_pitch_yaw_rad.y());
  const double cpsi = std::cos(roll_pitch_yaw_rad.z());
  const double spsi = std::sin(roll_pitch_yaw_rad.z());
  Eigen::Matrix3d R;
  R << cpsi * cth, cpsi * sth * sphi - cphi * spsi,
       spsi * sphi + cpsi * cphi * sth,
       cth * spsi, cpsi * cphi + spsi * sth * sphi,
       cphi * spsi * sth - cpsi * sphi,
       -sth, cth * sphi, cth * cphi;
  return R;
}

Eigen::Vector3d EulerZYXFromRotation(const Eigen::Matrix3d& R) {
  // From eq. (21): R(2,0) = -sin(theta); (R(0,0), R(1,0)) = cos(theta)
  // (cos psi, sin psi); (R(2,2), R(2,1)) = cos(theta) (cos phi, sin phi).
  // atan2 instead of asin for theta: asin loses half the digits near +-pi/2.
  const double cos_theta = std::hypot(R(0, 0), R(1, 0));
  const double theta = std::atan2(-R(2, 0), cos_theta);
  double phi = 0.0;
  double psi = 0.0;
  if (cos_theta >= kGimbalLockCos) {
    phi = std::atan2(R(2, 1), R(2, 2));
    psi = std::atan2(R(1, 0), R(0, 0));
  } else {
    // Gimbal lock. With sin(theta) = s = +-1, eq. (21) reduces to
    // R(0,1) = s sin(phi - s psi), R(1,1) = cos(phi - s psi): only that
    // combination is defined. psi = 0 is chosen; phi takes the whole angle.
    const double s = R(2, 0) < 0.0 ? 1.0 : -1.0;
    phi = std::atan2(s * R(0, 1), R(1, 1));
  }
  // atan2 can return -pi; the documented range is (-pi, pi].
  return Eigen::Vector3d(WrapToPi(phi), theta, WrapToPi(psi));
}

Eigen::Matrix3d ErrorRotation(const Eigen::Matrix3d& R_WB,
                              const Eigen::Matrix3d& R_WD) {
  return R_WD.transpose() * R_WB;  // eq. (2)
}

// ---------------------------------------------------------------------------
// Thrust-vector / yaw decomposition
// ---------------------------------------------------------------------------

namespace {

// The tilt part of R_e without transcendental functions: the tilt angle's
// sine and cosine come straight from z_des_B, and R_tv from them.
struct Tilt {
  double sin_rho = 0, cos_rho = 1;  // of rho_tv, normalised
  double one_minus_cos = 0;         // 1 - cos(rho_tv), without cancellation
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double y = 0, x = 1;  // rho_tv = atan2(y, x), unnormalised
};

Tilt TiltOf(const Eigen::Matrix3d& R_e) {
  Tilt t;
  // Desired body z in the body frame, R_e^T e3 = R_BD e3: the third row of
  // R_e, so no arithmetic (and no rounding) is involved.
  const double zx = R_e(2, 0), zy = R_e(2, 1), zz = R_e(2, 2);
  t.y = Hypot2(zx, zy);
  t.x = zz;
  // eqs. (5)-(6). The cross product z_des_B x e3 = (z_y, -z_x, 0) is
  // exactly zero only when the z axes are parallel (rho_tv = 0: n_tv is
  // multiplied by zero in every metric) or opposite (rho_tv = pi: every
  // horizontal axis is a shortest tilt). The body x axis is chosen in both
  // cases, so n_tv is always a unit vector with n_tv.z() == 0 exactly.
  if (t.y > 0.0) t.n = Eigen::Vector3d(zy / t.y, -zx / t.y, 0.0);
  const double r = Hypot2(t.y, t.x);
  if (!(r > 0.0)) return t;  // not a rotation; the identity tilt
  t.sin_rho = t.y / r;
  t.cos_rho = t.x / r;
  // 1 - cos as sin^2 / (1 + cos) where cos > 0: no cancellation near 0.
  t.one_minus_cos = t.cos_rho > 0.0 ? t.sin_rho * t.sin_rho / (1.0 + t.cos_rho)
                                    : 1.0 - t.cos_rho;
  // Rot(n, rho) = I + sin K + (1 - cos) K^2 with K = Hat(n), n = (a, b, 0):
  // K^2 = n n^T - I.
  const double a = t.n.x(), b = t.n.y(), s = t.sin_rho, w = t.one_minus_cos;
  t.R << 1.0 - w * b * b, w * a * b, s * b,
         w * a * b, 1.0 - w * a * a, -s * a,
         -s * b, s * a, 1.0 - w;
  return t;
}

}  // namespace

TiltYawDecomposition Decompose(const Eigen::Matrix3d& R_e) {
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const Tilt tilt = TiltOf(R_e);
  TiltYawDecomposition d;
  // eq. (4) as atan2: acos(e3^T R_e e3) loses half the digits near 0 and pi.
  d.rho_tv = std::atan2(tilt.y, tilt.x);
  d.n_tv = tilt.n;
  d.R_tv = tilt.R;

  // eq. (7). R_yaw e3 = R_e R_tv^T e3 = R_e z_des_B = e3, so R_yaw is a
  // rotation about the body z axis by some psi in (-pi, pi].
  d.R_yaw = R_e * d.R_tv.transpose();
  // The symmetric combination of the four xy entries averages the rounding.
  double psi = std::atan2(d.R_yaw(1, 0) - d.R_yaw(0, 1),
                          d.R_yaw(0, 0) + d.R_yaw(1, 1));
  // rho_yaw = pi: +e3 and -e3 give the same rotation; atan2 returns -pi for a
  // numerator of -0.0 (or a tiny negative one), and +e3 is chosen.
  if (psi <= -kPi) psi = kPi;
  d.rho_yaw = std::abs(psi);
  // psi = 0 (also -0.0) keeps +e3: the axis is irrelevant there.
  d.n_yaw = psi < 0.0 ? Eigen::Vector3d(-e3) : e3;
  return d;
}

double rho_tv(const Eigen::Matrix3d& R_e) { return Decompose(R_e).rho_tv; }
Eigen::Vector3d n_tv(const Eigen::Matrix3d& R_e) { return Decompose(R_e).n_tv; }
Eigen::Matrix3d R_tv(const Eigen::Matrix3d& R_e) { return Decompose(R_e).R_tv; }
Eigen::Matrix3d R_yaw(const Eigen::Matrix3d& R_e) {
  return Decompose(R_e).R_yaw;
}
double rho_yaw(const Eigen::Matrix3d& R_e) { return Decompose(R_e).rho_yaw; }
Eigen::Vector3d n_yaw(const Eigen::Matrix3d& R_e) {
  return Decompose(R_e).n_yaw;
}

// ---------------------------------------------------------------------------
// Metrics
// ---------------------------------------------------------------------------

void MetricOptions::Validate() const {
  ValidateAYaw(a_yaw);
  ValidateDYaw(d_yaw);
}

Eigen::Vector3d MetricA(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD) {
  const Eigen::Matrix3d R_DB = ErrorRotation(R_WB, R_WD);
  return 0.5 * Vee(R_DB - R_DB.transpose());  // eq. (8)
}

Eigen::Vector3d MetricB(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD) {
  // eqs. (9)-(10) via the error quaternion: q = (cos(rho/2), sin(rho/2) n)
  // up to sign, so 2 sign(q.w) q.vec = 2 sin(rho/2) n with rho in [0, pi].
  // This avoids eq. (9)'s 1/sqrt(1 + tr R_e), infinite at tr R_e = -1.
  // sign(0) = +1 (also for -0.0): at rho = pi the sign of n is whichever the
  // conversion (largest-diagonal branch, that component positive) produced.
  const Eigen::Quaterniond q_DB(ErrorRotation(R_WB, R_WD));
  const double sign = q_DB.w() >= 0.0 ? 1.0 : -1.0;
  return 2.0 * sign * q_DB.vec();
}

Eigen::Vector3d MetricC(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD) {
  return LogSO3(ErrorRotation(R_WB, R_WD));  // eq. (11)
}

Eigen::Vector3d MetricD(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD, DYawTerm d_yaw) {
  ValidateDYaw(d_yaw);
  const TiltYawDecomposition d = Decompose(ErrorRotation(R_WB, R_WD));
  // eq. (17). Beyond pi/2 the response stays at its peak magnitude 1 instead
  // of falling with sin; at rho_tv = pi, n_tv is the chosen +x axis.
  Eigen::Vector3d e_R =
      d.rho_tv <= 0.5 * kPi ? Eigen::Vector3d(std::sin(d.rho_tv) * d.n_tv)
                            : d.n_tv;
  if (d_yaw == DYawTerm::kSin) e_R += std::sin(d.rho_yaw) * d.n_yaw;
  return e_R;
}

Eigen::Vector3d MetricE(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD) {
  // eq. (18), 2 sin(rho_tv / 2) n_tv + 2 sin(rho_yaw / 2) n_yaw, with the
  // half-angle sines from the decomposition's sines and cosines instead of
  // from the angles: no atan2 and no sin where |yaw error| <= pi/2.
  const Eigen::Matrix3d R_e = ErrorRotation(R_WB, R_WD);
  Eigen::Vector3d e_R;
  double s, c;  // proportional to sin(psi) and cos(psi), psi the yaw angle
  const double zx = R_e(2, 0), zy = R_e(2, 1), zz = R_e(2, 2);
  const double rr = zx * zx + zy * zy + zz * zz;
  if (zz > 0.0 && rr > 1e-300) {
    // Tilt below a quarter turn, straight from R_e's entries. With
    // z = (zx, zy, zz) = R_e^T e3, r = |z|, sin(rho) = |(zx, zy)| / r and
    // cos(rho) = zz / r:
    //   2 sin(rho / 2) n_tv = (zy, -zx) sqrt(2 / (r (r + zz))),
    // no cancellation since zz > 0, and no division by |(zx, zy)|.
    const double r = std::sqrt(rr);
    const double k = std::sqrt(2.0 / (r * (r + zz)));
    e_R = Eigen::Vector3d(zy * k, -zx * k, 0.0);
    // R_e = R_yaw R_tv with quaternions q_yaw = (cos(psi/2), 0, 0,
    // sin(psi/2)) and q_tv = (cos(rho/2), sin(rho/2) n_tv), n_tv.z() = 0:
    // R_e's quaternion has w = cos(psi/2) cos(rho/2) and z = sin(psi/2)
    // cos(rho/2), so R_e(1,0) - R_e(0,1) = 4 w z and R_e(0,0) + R_e(1,1) =
    // 2 (w^2 - z^2) are 2 sin(psi) and 2 cos(psi) times cos^2(rho/2), which
    // is at least 1/2 here: the yaw remainder R_yaw is never formed.
    s = R_e(1, 0) - R_e(0, 1);
    c = R_e(0, 0) + R_e(1, 1);
  } else {
    const Tilt tilt = TiltOf(R_e);
    // 2 sin(rho / 2) = sqrt(2 (1 - cos rho)).
    e_R = std::sqrt(2.0 * tilt.one_minus_cos) * tilt.n;
    // The yaw remainder's entries give 2 sin(psi) and 2 cos(psi).
    const Eigen::Matrix3d R_yaw = R_e * tilt.R.transpose();
    s = R_yaw(1, 0) - R_yaw(0, 1);
    c = R_yaw(0, 0) + R_yaw(1, 1);
  }
  if (c >= 0.0) {
    // |psi| <= pi/2: 2 sin(psi / 2) = 2 sin(psi) / sqrt(2 (1 + cos psi)),
    // with sin psi = s / h, cos psi = c / h; its sign is psi's (n_yaw).
    const double h = Hypot2(s, c);
    if (h > 0.0) e_R.z() += 2.0 * s / std::sqrt(2.0 * h * (h + c));
  } else {
    // Near pi the sign of psi decides n_yaw: the angle itself, as in
    // Decompose (-pi counts as +pi).
    double psi = std::atan2(s, c);
    if (psi <= -kPi) psi = kPi;
    e_R.z() += 2.0 * std::sin(0.5 * psi);
  }
  return e_R;
}

Eigen::Vector3d MetricF(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD, double a_yaw) {
  ValidateAYaw(a_yaw);
  const Eigen::Matrix3d R_DB = ErrorRotation(R_WB, R_WD);
  const TiltYawDecomposition d = Decompose(R_DB);
  return a_yaw * LogSO3(R_DB) + (1.0 - a_yaw) * d.rho_tv * d.n_tv;  // eq. (19)
}

Eigen::Vector3d MetricG(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD) {
  const TiltYawDecomposition d = Decompose(ErrorRotation(R_WB, R_WD));
  return d.rho_tv * d.n_tv + d.rho_yaw * d.n_yaw;  // eq. (20)
}

Eigen::Vector3d MetricZYX(const Eigen::Matrix3d& R_WB,
                          const Eigen::Matrix3d& R_WD) {
  // eq. (22): each angle's shortest signed difference, current minus desired.
  const Eigen::Vector3d rpy = EulerZYXFromRotation(R_WB);
  const Eigen::Vector3d rpy_des = EulerZYXFromRotation(R_WD);
  return Eigen::Vector3d(WrapToPi(rpy.x() - rpy_des.x()),
                         WrapToPi(rpy.y() - rpy_des.y()),
                         WrapToPi(rpy.z() - rpy_des.z()));
}

Eigen::Vector3d EvalMetric(MetricId id, const Eigen::Matrix3d& R_WB,
                           const Eigen::Matrix3d& R_WD,
                           const MetricOptions& options) {
  options.Validate();
  return EvalMetricPrevalidated(id, R_WB, R_WD, options);
}

Eigen::Vector3d EvalMetricPrevalidated(MetricId id, const Eigen::Matrix3d& R_WB,
                                       const Eigen::Matrix3d& R_WD,
                                       const MetricOptions& options) {
  switch (id) {
    case MetricId::kA: return MetricA(R_WB, R_WD);
    case MetricId::kB: return MetricB(R_WB, R_WD);
    case MetricId::kC: return MetricC(R_WB, R_WD);
    case MetricId::kD: return MetricD(R_WB, R_WD, options.d_yaw);
    case MetricId::kE: return MetricE(R_WB, R_WD);
    case MetricId::kF: return MetricF(R_WB, R_WD, options.a_yaw);
    case MetricId::kG: return MetricG(R_WB, R_WD);
    case MetricId::kZYX: return MetricZYX(R_WB, R_WD);
  }
  NamesOf(id);  // Throws: id is out of range.
  return Eigen::Vector3d::Zero();
}

std::string RotationProblem(const Eigen::Matrix3d& R, std::string_view symbol) {
  char buf[200];
  if (!R.allFinite()) return "not finite";
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= kRotationTolerance)) {
    const std::string m(symbol);
    std::snprintf(buf, sizeof(buf),
                  "not orthonormal: the largest |entry| of %s^T %s - I is %.3g (tolerance 1e-6)",
                  m.c_str(), m.c_str(), off);
    return buf;
  }
  const double det = R.determinant();
  if (!(det > 0.0)) {
    std::snprintf(buf, sizeof(buf), "determinant is %.9g (a reflection), must be +1", det);
    return buf;
  }
  return "";
}

MetricId MetricFromName(std::string_view name) {
  // "metric_<name>", the block type's name, is accepted too.
  constexpr std::string_view kPrefix = "metric_";
  const bool type_name =
      name.size() > kPrefix.size() && EqualsIgnoreCase(name.substr(0, kPrefix.size()), kPrefix);
  const std::string_view rest = type_name ? name.substr(kPrefix.size()) : name;
  for (const MetricNames& entry : kMetricNames) {
    if ((!type_name && EqualsIgnoreCase(rest, entry.letter)) ||
        EqualsIgnoreCase(rest, entry.name)) {
      return entry.id;
    }
  }
  std::string valid;
  for (const MetricNames& entry : kMetricNames) {
    if (!valid.empty()) valid += ", ";
    valid += std::string(entry.letter) + " (" + std::string(entry.name) + ")";
  }
  throw InputError("MetricFromName: unknown metric '" +
                              std::string(name) +
                              "'; valid names (case-insensitive) are: " +
                              valid);
}

std::string_view MetricLetter(MetricId id) { return NamesOf(id).letter; }

std::string_view MetricName(MetricId id) { return NamesOf(id).name; }

}  // namespace roterr
