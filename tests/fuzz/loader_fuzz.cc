// libFuzzer target of the diagram loader: no input may crash it, hang it or
// make it use unbounded memory. An input either loads, builds and runs a few
// steps, or is refused with an InputError (a located DiagramError); a
// loaded diagram saved and loaded again must give the same file. Anything
// else (a crash, a sanitizer report, another exception, an abort) is a
// finding. Built by the `fuzz` preset, run by scripts/fuzz.sh.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/simulator.h"

namespace {

// The shortest of: the duration, ten steps, ten periods of the fastest
// event, so a run of any input stays short.
double ShortHorizon(const roterr::DiagramSpec& spec, const roterr::Diagram& diagram) {
  double t = std::min(spec.simulation.duration_s, 10 * spec.simulation.step_s);
  const roterr::FlatSystem& flat = diagram.flat();
  for (const auto& leaf : flat.leaves)
    for (const auto& e : leaf.system->periodic_events()) t = std::min(t, 10 * e.period_s);
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  roterr::DiagramSpec spec;
  try {
    spec = roterr::LoadDiagramString(text, "fuzz.json");
    roterr::BuiltDiagram built = roterr::BuildDiagram(spec);
    roterr::CheckRunSize(spec, *built.diagram, spec.simulation.duration_s);
    if (built.diagram->num_input_ports() == 0) {
      roterr::Simulator sim(*built.diagram, nullptr, spec.simulation.options());
      sim.AdvanceTo(ShortHorizon(spec, *built.diagram));
    }
  } catch (const roterr::InputError&) {
    return 0;  // refused with a message: what a bad file should get
  } catch (const roterr::SimulationError&) {
    // A diagram that blows up is the file's fault; it was loaded, so the
    // round trip below still applies.
  }
  // Not caught: a loaded diagram must save and load again unchanged.
  const std::string saved = roterr::SaveDiagramJson(spec);
  const std::string again = roterr::SaveDiagramJson(roterr::LoadDiagramString(saved, "saved.json"));
  if (again != saved) std::abort();
  return 0;
}
