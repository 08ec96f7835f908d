// The estimates' files read back into typed estimates (eval/estimates_files.h), and a joint's role
// taken from the manifest, never from its name. Known answers: with the truth pseudo-filter every
// orientation is the simulated q_WS and `none`'s correction the identity; renamed joints with their
// roles give the angles the original names give.

#include "eval/estimates_files.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dataset/dataset.h"
#include "estimate/estimate.h"
#include "eval/score.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One short walking trial, generated once for the suite.
class EstimatesFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new rfutest::TempDir();
    std::ofstream(*dir_ / "w.yaml")
        << "kind: walking\nseed: 4\nsubjects: 1\ntrials: 1\nduration_s: 12\n"
           "walking: {static_s: 3, functional_s: 8, hip_abduction_s: 6}\n";
    simgen::GenerateDataset(simgen::LoadScenario(*dir_ / "w.yaml"), *dir_ / "d");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path Dataset() { return *dir_ / "d"; }
  static rfutest::TempDir* dir_;
};
rfutest::TempDir* EstimatesFiles::dir_ = nullptr;

// `rfulab estimate --filter truth` of the suite's dataset into `out`, with these methods.
void EstimateTruth(const fs::path& dataset, const fs::path& out,
                   const std::vector<std::string>& methods,
                   dataset::StorageFormat format = dataset::StorageFormat::kCsv) {
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = methods;
  o.storage.format = format;
  eval::RunEstimate(dataset, out, o);
}

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}
void WriteJson(const fs::path& p, const json& j) { std::ofstream(p) << j.dump(2); }

TEST_F(EstimatesFiles, ReadBackTheTruthIsTheSimulatedOrientationAndNoneIsTheIdentity) {
  rfutest::TempDir out;
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = {"none", "gravity"};
  eval::RunEstimate(Dataset(), out / "e", o);
  const eval::DatasetEstimates e = eval::ReadEstimates(out / "e");
  EXPECT_EQ(e.filter, "truth");
  EXPECT_EQ(e.alignment, "functional");
  EXPECT_EQ(e.methods, (std::vector<std::string>{"none", "gravity"}));
  ASSERT_EQ(e.pairs.size(), 3u);
  EXPECT_EQ(e.pairs[1].pair.joint, "knee");
  EXPECT_EQ(e.pairs[1].pair.proximal, "thigh");
  EXPECT_EQ(e.pairs[1].pair.distal, "shank");
  const dataset::Manifest m = dataset::ReadManifest(Dataset());
  const dataset::TrialData td = dataset::ReadTrial(m, m.trials[0]);
  ASSERT_EQ(e.trials.size(), 1u);
  const eval::TrialEstimates& t = e.trials[0];
  EXPECT_EQ(t.trial, m.trials[0].id);
  ASSERT_EQ(t.orientations.size(), 4u);  // the IMUs the pairs name
  for (const eval::OrientationEstimate& oe : t.orientations) {
    const auto q_WS = eval::QuatSeries(td.truth.at(oe.imu), "q_WS");
    ASSERT_EQ(oe.q_ES.size(), q_WS.size()) << oe.imu;
    double worst = 0.0;
    for (std::size_t i = 0; i < q_WS.size(); ++i)
      worst = std::max(worst, rfu::AngleBetween(oe.q_ES[i], q_WS[i]));
    EXPECT_LT(worst, 1e-9) << oe.imu;  // shortest round-trip text: exact to rounding
    EXPECT_EQ(oe.t_s, td.imu.at(oe.imu).imu.t_s) << oe.imu;
  }
  ASSERT_EQ(t.pairs.size(), 3u);
  for (const eval::PairEstimates& p : t.pairs) {
    ASSERT_EQ(p.methods.size(), 2u);
    const eval::MethodEstimate& none = p.methods[0];
    EXPECT_EQ(none.method, "none");
    ASSERT_EQ(none.q_E1E2.size(), p.t_s.size());
    for (const auto& q : none.q_E1E2) EXPECT_LT(rfu::AngleBetween(q, rfu::Quat::Identity()), 1e-12);
    ASSERT_EQ(none.angles_deg.size(), p.t_s.size());
    EXPECT_TRUE(p.angles);
  }
  // The values are those of the estimates in memory as the files give them back.
  const eval::DatasetEstimates mem = eval::EstimateDataset(m, o);
  const eval::MethodEstimate& g = t.pairs[1].methods[1];
  const eval::MethodEstimate& gm = mem.trials[0].pairs[1].methods[1];
  ASSERT_EQ(g.q_E1E2.size(), gm.q_E1E2.size());
  for (std::size_t i = 0; i < g.q_E1E2.size(); i += 97) {
    EXPECT_LT(rfu::AngleBetween(g.q_E1E2[i], gm.q_E1E2[i]), 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(g.angles_deg[i][k], gm.angles_deg[i][k], 1e-9);
  }
}

TEST_F(EstimatesFiles, TheHdf5FileReadsAsTheDirectoryDoes) {
  rfutest::TempDir out;
  EstimateTruth(Dataset(), out / "e", {"none"}, dataset::StorageFormat::kHdf5);
  const eval::DatasetEstimates a = eval::ReadEstimates(out / "e");
  const eval::DatasetEstimates b = eval::ReadEstimates(out / "e" / dataset::kEstimatesHdf5File);
  ASSERT_EQ(a.trials.size(), 1u);
  ASSERT_EQ(b.trials.size(), 1u);
  ASSERT_EQ(a.trials[0].pairs.size(), b.trials[0].pairs.size());
  for (std::size_t p = 0; p < a.trials[0].pairs.size(); ++p) {
    EXPECT_EQ(a.trials[0].pairs[p].t_s, b.trials[0].pairs[p].t_s);
    EXPECT_EQ(a.trials[0].pairs[p].methods[0].angles_deg,
              b.trials[0].pairs[p].methods[0].angles_deg);
  }
  ASSERT_EQ(a.trials[0].orientations.size(), b.trials[0].orientations.size());
  for (std::size_t k = 0; k < a.trials[0].orientations.size(); ++k) {
    const auto& qa = a.trials[0].orientations[k].q_ES;
    const auto& qb = b.trials[0].orientations[k].q_ES;
    ASSERT_EQ(qa.size(), qb.size());
    for (std::size_t i = 0; i < qa.size(); ++i)
      EXPECT_EQ(qa[i].coeffs(), qb[i].coeffs());  // float64, exact
  }
}

TEST_F(EstimatesFiles, AnotherProgramsManifestWithoutPairsIsReadWithItsDataset) {
  rfutest::TempDir out;
  EstimateTruth(Dataset(), out / "e", {"none"});
  json j = ReadJson(out / "e" / "manifest.json");
  j.erase("pairs");
  WriteJson(out / "e" / "manifest.json", j);
  try {
    eval::ReadEstimates(out / "e");
    FAIL() << "no pairs: refused";
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'pairs': missing"), std::string::npos) << e.what();
  }
  // With the dataset's pairs it reads.
  const eval::EstimatesDir e = eval::OpenEstimates(out / "e");
  const dataset::Manifest m = dataset::ReadManifest(Dataset());
  std::vector<eval::EstimatesPair> pairs;
  for (const auto& p : m.pairs) pairs.push_back({p, false, {}});
  const eval::TrialEstimates t = eval::ReadTrialEstimates(e, e.trials.at(0), m.ImuNames(), pairs);
  EXPECT_EQ(t.pairs.size(), 3u);
  EXPECT_EQ(t.orientations.size(), 4u);
}

TEST_F(EstimatesFiles, AMethodFileWithOtherSampleTimesIsRefusedNamingIt) {
  rfutest::TempDir out;
  EstimateTruth(Dataset(), out / "e", {"none", "gravity"});
  const dataset::Manifest m = dataset::ReadManifest(Dataset());
  const fs::path f = out / "e" / m.trials[0].id / "knee_gravity.csv";
  // Drop the last row: the pair's two methods then disagree on their sample times.
  std::ifstream in(f);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  text.erase(text.rfind('\n', text.size() - 2) + 1);
  std::ofstream(f) << text;
  try {
    eval::ReadEstimates(out / "e");
    FAIL() << "other sample times: refused";
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("knee_gravity.csv"), std::string::npos) << e.what();
  }
}

// Renames the manifest's joints, keeping (or dropping) their roles.
void RenameJoints(const fs::path& dataset, bool keep_roles) {
  json j = ReadJson(dataset / "manifest.json");
  for (auto& p : j.at("pairs")) {
    p["joint"] = p.at("joint").get<std::string>() + "_r";
    if (!keep_roles) p.erase("role");
  }
  WriteJson(dataset / "manifest.json", j);
}

TEST_F(EstimatesFiles, AJointsRoleComesFromTheManifestNotItsName) {
  const dataset::Manifest m = dataset::ReadManifest(Dataset());
  ASSERT_EQ(m.pairs.size(), 3u);
  EXPECT_EQ(m.pairs[0].role, rfu::Joint::kHip);
  EXPECT_EQ(m.pairs[1].role, rfu::Joint::kKnee);
  EXPECT_EQ(m.pairs[2].role, rfu::Joint::kAnkle);
  // A copy with the joints renamed (hip_r, knee_r, ankle_r) and their roles kept: the same angles
  // as the original (before the roles, any name but hip and knee was taken for the ankle).
  rfutest::TempDir out;
  fs::copy(Dataset(), out / "d", fs::copy_options::recursive);
  RenameJoints(out / "d", true);
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = {"none"};
  const eval::DatasetEstimates a = eval::EstimateDataset(m, o);
  const eval::DatasetEstimates b = eval::EstimateDataset(dataset::ReadManifest(out / "d"), o);
  ASSERT_EQ(b.pairs.size(), 3u);
  EXPECT_EQ(b.pairs[2].pair.joint, "ankle_r");
  EXPECT_EQ(b.pairs[2].pair.role, rfu::Joint::kAnkle);
  for (std::size_t p = 0; p < 3; ++p) {
    const auto& x = a.trials[0].pairs[p].methods[0].angles_deg;
    const auto& y = b.trials[0].pairs[p].methods[0].angles_deg;
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); i += 53) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(x[i][k], y[i][k]) << p;
    }
    EXPECT_EQ(a.trials[0].pairs[p].axis.samples, b.trials[0].pairs[p].axis.samples) << p;
  }
  // Without the roles, a name that is not a role is refused, naming the field.
  RenameJoints(out / "d", false);
  try {
    dataset::ReadManifest(out / "d");
    FAIL() << "no role and no sequence: refused";
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'pairs[0].role': missing"), std::string::npos)
        << e.what();
  }
}

TEST_F(EstimatesFiles, AManifestFromBeforeTheRolesTakesThemFromTheWalkingNames) {
  rfutest::TempDir out;
  fs::copy(Dataset(), out / "d", fs::copy_options::recursive);
  json j = ReadJson(out / "d" / "manifest.json");
  for (auto& p : j.at("pairs")) p.erase("role");
  WriteJson(out / "d" / "manifest.json", j);
  const dataset::Manifest m = dataset::ReadManifest(out / "d");
  EXPECT_EQ(m.pairs[0].role, rfu::Joint::kHip);
  EXPECT_EQ(m.pairs[2].role, rfu::Joint::kAnkle);
  // A role that is none.
  j.at("pairs")[1]["role"] = "elbow";
  WriteJson(out / "d" / "manifest.json", j);
  try {
    dataset::ReadManifest(out / "d");
    FAIL() << "unknown role: refused";
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("pairs[1].role"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("elbow"), std::string::npos) << e.what();
  }
}

}  // namespace
