// The scenario reader's view of a rig's model (simgen/scenario/rig_model.h), through MuJoCo.
#include "simgen/scenario/rig_model.h"

#include "simgen/kinds/rig.h"

namespace simgen {
namespace {

class MujocoRigModel final : public RigModelView {
 public:
  explicit MujocoRigModel(MjModelPtr model) : model_(std::move(model)) {}
  std::vector<std::string> SiteNames() const override {
    std::vector<std::string> sites;
    for (int i = 0; i < model_->nsite; ++i) {
      const char* n = mj_id2name(model_.get(), mjOBJ_SITE, i);
      if (n) sites.push_back(n);
    }
    return sites;
  }
  RigJointType JointType(const std::string& name) const override {
    const int j = mj_name2id(model_.get(), mjOBJ_JOINT, name.c_str());
    if (j < 0) return RigJointType::kNone;
    switch (model_->jnt_type[j]) {
      case mjJNT_HINGE:
        return RigJointType::kHinge;
      case mjJNT_SLIDE:
        return RigJointType::kSlide;
      default:
        return RigJointType::kOther;
    }
  }
  double MotionDuration_s(const Scenario& scenario) const override {
    return MakeRigMotion(scenario, model_.get()).duration_s();
  }

 private:
  MjModelPtr model_;
};

}  // namespace

std::unique_ptr<RigModelView> OpenRigModel(const Scenario& scenario) {
  return std::make_unique<MujocoRigModel>(LoadRigModel(scenario));
}

}  // namespace simgen
