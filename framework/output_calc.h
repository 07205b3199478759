#pragma once

namespace roterr {

class LeafContext;
class LeafSystem;

/// How one numeric output is computed: a trampoline that calls the block's
/// calc method. Plain data so the context can call it with one indirect call
/// (no std::function in the hot path).
struct OutputCalc {
  using Fn = void (*)(const OutputCalc&, const LeafContext&, double*);
  Fn fn = nullptr;
  const LeafSystem* self = nullptr;
  int size = 0;
  alignas(void*) unsigned char method[2 * sizeof(void*)] = {};
};

}  // namespace roterr
