#include "roterr/framework/type_name.h"

#include <cxxabi.h>

#include <cstdlib>
#include <memory>

#include "roterr/framework/abstract_value.h"
#include "roterr/framework/errors.h"

namespace roterr {
namespace {

std::string Demangled(const char* mangled) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> name(
      abi::__cxa_demangle(mangled, nullptr, nullptr, &status), std::free);
  return status == 0 && name ? std::string(name.get()) : std::string(mangled);
}

}  // namespace

std::string TypeName(const std::type_info& type) { return Demangled(type.name()); }
std::string TypeName(std::type_index type) { return Demangled(type.name()); }

void AbstractValue::ThrowWrongType(const std::type_info& asked, std::type_index held,
                                   const std::string& what) {
  throw ContractError(what + " holds a " + TypeName(held) + ", read as a " + TypeName(asked));
}

}  // namespace roterr
