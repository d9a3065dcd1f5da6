// Sweep files (SweepSpec::parse, strict JSON): bad input must be an InputError; accepted input
// must have a canonical form that reads back to itself (stores compare it on resume).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_reader.hpp"
#include "sweep/sweep_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rodperc;
  const std::string text(reinterpret_cast<const char*>(data), size);
  SweepSpec spec;
  if (!fuzz::accepts([&] { spec = SweepSpec::parse(text, "<fuzz>"); })) return 0;
  const nlohmann::json canonical = spec.to_json();
  SweepSpec again;
  if (!fuzz::accepts([&] { again = SweepSpec::from_json(canonical, "<canonical>"); }))
    fuzz::finding("the canonical form of an accepted sweep is refused: " + canonical.dump());
  if (again.to_json() != canonical)
    fuzz::finding("the canonical form does not read back to itself: " + canonical.dump() + " vs " +
                  again.to_json().dump());
  return 0;
}
