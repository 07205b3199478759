#pragma once

#include <string>
#include <typeindex>
#include <typeinfo>

namespace roterr {

/// The readable C++ name of a type ("roterr::MixerParams", not its mangled
/// form), for error messages.
std::string TypeName(const std::type_info& type);
std::string TypeName(std::type_index type);

}  // namespace roterr
