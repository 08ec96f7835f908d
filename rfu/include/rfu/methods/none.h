#pragma once
// none: no correction, q_E1E2 = identity (both estimates trusted to share the Earth frame).

#include "rfu/rfu_method.h"

namespace rfu {

class NoneMethod final : public RfuMethod {
 public:
  Quat Update(const PairSample&) override { return Quat::Identity(); }
  RfuStatus status() const override { return RfuStatus::kOk; }
};

RfuMethodInfo NoneMethodInfo();

}  // namespace rfu
