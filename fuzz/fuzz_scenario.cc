// libFuzzer target: simgen::LoadScenario (simgen/scenario/scenario.h). Bad input must be one of the
// errors the CLI maps to exit status 2, with a one-line message; a scenario that loads must give a
// manifest-ready JSON.

#include "dataset/error.h"
#include "fuzz_util.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::Dir() / "scenario.yaml";
  fuzz::WriteInput(file, data, size);
  try {
    const simgen::Scenario s = simgen::LoadScenario(file);
    const auto* w = std::get_if<simgen::WalkingSpec>(&s.spec);
    fuzz::Check(s.trials >= 1 && (!w || w->subjects >= 1) && s.duration_s > 0.0, "positive sizes");
    fuzz::Check(s.imu.sample_period_ms > 0.0, "positive sample period");
    (void)s.ToJson().dump(2);  // what generate writes into manifest.json
  } catch (const simgen::ScenarioError& e) {
    fuzz::CheckMessage(e.what());
  } catch (const simgen::ModelError& e) {
    fuzz::CheckMessage(e.what());
  } catch (const dataset::FormatError& e) {
    fuzz::CheckMessage(e.what());
  } catch (const std::invalid_argument& e) {
    fuzz::CheckMessage(e.what());
  }
  return 0;
}
