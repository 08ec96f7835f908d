#include "motion/subject_model.h"

#include "motion/walking_internal.h"

namespace simgen::walking_internal {
namespace fs = std::filesystem;
using rfu::Quat;

namespace {

constexpr double kNominalThigh = 0.424, kNominalShank = 0.436, kNominalFoot = 0.259;

}  // namespace

MjModelPtr SubjectModel(const mjModel* base, const fs::path& file, const Subject& s,
                        std::array<Quat, kLimbImus.size()>* q_BS_out) {
  MjModelPtr m(mj_copyModel(nullptr, base));
  const double k = s.height_m / kNominalHeight;
  const double kt = s.thigh_m / kNominalThigh, ks = s.shank_m / kNominalShank,
               kf = s.foot_m / kNominalFoot;
  auto body = [&](const char* name) { return RequireId(m.get(), file, mjOBJ_BODY, name); };
  const int pelvis = body("pelvis"), thigh = body("thigh"), shank = body("shank"),
            foot = body("foot");
  // Hip joint centre offset scales with stature; the knee and ankle sit at the end of their
  // segments.
  for (int i = 0; i < 3; ++i) m->body_pos[3 * thigh + i] *= k;
  m->body_pos[3 * shank + 1] = -s.thigh_m;
  m->body_pos[3 * foot + 1] = -s.shank_m;
  const double ankle_height = 0.039 * s.height_m;
  m->body_pos[3 * pelvis + 2] = -m->body_pos[3 * thigh + 1] + s.thigh_m + s.shank_m + ankle_height;
  for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
    const int sid = RequireId(m.get(), file, mjOBJ_SITE, kImuSites[i]);
    const double along = i == 1   ? kt
                         : i == 2 ? ks
                         : i == 3 ? kf
                                  : k;  // along the segment's long axis
    m->site_pos[3 * sid + 0] *= i == 3 ? kf : k;
    m->site_pos[3 * sid + 1] *= i == 3 ? k : along;
    m->site_pos[3 * sid + 2] *= k;
    const Quat nominal = SiteQuat(m.get(), sid);
    const Quat q_BS = (nominal * s.misalignment[i]).normalized();
    SetSiteQuat(m.get(), sid, q_BS);
    (*q_BS_out)[i] = q_BS;
  }
  return m;
}

}  // namespace simgen::walking_internal
