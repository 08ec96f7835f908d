#include "rfu/methods/none.h"

namespace rfu {

RfuMethodInfo NoneMethodInfo() {
  RfuMethodInfo m;
  m.name = "none";
  m.summary = "identity: both estimates trusted to share the Earth frame";
  m.make = [](const RfuContext&, const RfuParams&) -> std::unique_ptr<RfuMethod> {
    return std::make_unique<NoneMethod>();
  };
  return m;
}

}  // namespace rfu
