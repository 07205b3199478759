#include "roterr/framework/primitives/mux.h"

#include <numeric>

namespace roterr {
namespace {

void CheckSizes(const char* who, const std::vector<int>& sizes, size_t max_parts) {
  if (sizes.empty() || sizes.size() > max_parts)
    throw InputError(std::string(who) + ": needs 1 to " + std::to_string(max_parts) +
                     " sizes, got " + std::to_string(sizes.size()));
  for (size_t i = 0; i < sizes.size(); ++i)
    if (sizes[i] < 1)
      throw InputError(std::string(who) + ": size " + std::to_string(i) + " is " +
                       std::to_string(sizes[i]) + "; each must be at least 1");
}

}  // namespace

Mux::Mux(const std::vector<int>& sizes) : sizes_(sizes) {
  DeclareTimeIndependent();
  CheckSizes("Mux", sizes, 1000);
  for (size_t i = 0; i < sizes.size(); ++i)
    DeclareVectorInputPort("u" + std::to_string(i), sizes[i]);
  DeclareVectorOutputPort<&Mux::CalcY>("y", std::accumulate(sizes.begin(), sizes.end(), 0));
}

void Mux::CalcY(const LeafContext& context, VectorOut y) const {
  Eigen::Index k = 0;
  for (size_t i = 0; i < sizes_.size(); ++i) {
    const double* u = context.EvalInput(static_cast<int>(i));
    for (int j = 0; j < sizes_[i]; ++j) y[k++] = u[j];
  }
}

Demux::Demux(const std::vector<int>& sizes) : sizes_(sizes) {
  DeclareTimeIndependent();
  CheckSizes("Demux", sizes, kMaxParts);
  starts_.assign(sizes.size(), 0);
  for (size_t i = 1; i < sizes.size(); ++i) starts_[i] = starts_[i - 1] + sizes[i - 1];
  u_ = &DeclareVectorInputPort("u", std::accumulate(sizes.begin(), sizes.end(), 0));
  DeclareParts(std::make_integer_sequence<int, kMaxParts>{});
}

template <int... I>
void Demux::DeclareParts(std::integer_sequence<int, I...>) {
  (
      [&] {
        if (I < static_cast<int>(sizes_.size()))
          DeclareVectorOutputPort<&Demux::CalcPart<I>>("y" + std::to_string(I), sizes_[I]);
      }(),
      ...);
}

template <int I>
void Demux::CalcPart(const LeafContext& context, VectorOut y) const {
  const double* u = context.EvalInput(0) + starts_[I];
  for (Eigen::Index j = 0; j < y.size(); ++j) y[j] = u[j];
}

}  // namespace roterr
