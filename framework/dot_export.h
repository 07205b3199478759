#pragma once

#include <string>

#include "roterr/framework/system.h"

namespace roterr {

/// The system as a Graphviz DOT graph: one node per leaf (a record listing
/// its input and output ports), an edge per connection, nested diagrams as
/// clusters, and exported ports as plain nodes at the border.
std::string ToDot(const System& system);

}  // namespace roterr
