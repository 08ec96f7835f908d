#pragma once
// What the scenario reader must know of a rig's model and motion to check a rig scenario: the
// model's sites, its joints' types, and the length of the scenario's motion on it. The rig kind
// implements it with MuJoCo (simgen/kinds/rig_model.cc), so that the reader itself stays free of
// MuJoCo and of the kinds above it.

#include <memory>
#include <string>
#include <vector>

namespace simgen {

struct Scenario;

enum class RigJointType { kNone, kHinge, kSlide, kOther };  // kNone: no joint of that name

class RigModelView {
 public:
  virtual ~RigModelView() = default;
  virtual std::vector<std::string> SiteNames() const = 0;  // in the model's order
  virtual RigJointType JointType(const std::string& name) const = 0;
  // The length of the scenario's motion (its motion table or file, or its BVH's frames) [s].
  virtual double MotionDuration_s(const Scenario& scenario) const = 0;
};

// The rig's model: the MJCF built from its BVH (RigSpec::model_xml), or its model file. Throws
// ModelError (simgen/core/mujoco_model.h) with MuJoCo's message.
std::unique_ptr<RigModelView> OpenRigModel(const Scenario& scenario);

}  // namespace simgen
