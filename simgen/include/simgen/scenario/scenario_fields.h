#pragma once
// The field tables of the scenario's parameter blocks (simgen/scenario/field_table.h): every key,
// its member, range, unit and meaning. LoadScenario reads these blocks through them,
// Scenario::ToJson writes them through them, the sweep checks its axis keys against them, and
// docs/scenarios.md's tables of these blocks are generated from them
// (tests/docs/scenario_fields_docs_test.cc).
//
// The filters' blocks analysis.<filter>.* come from the filter registry (rfu/filter_registry.h).
//
// Blocks read by hand (the IMU error model, the field's dipoles and zones, a rig's lists) are
// documented by hand; their keys are still checked when the scenario is read.

#include <optional>
#include <string>
#include <vector>

#include "simgen/core/realism.h"
#include "simgen/motion/motion.h"
#include "simgen/motion/walking_population.h"
#include "simgen/scenario/field_table.h"
#include "simgen/scenario/scenario.h"
#include "simgen/sensors/magnetic_field.h"

namespace simgen {

const FieldTable<Scenario>& CommonFields();                      // seed, trials
const FieldTable<WalkingSpec>& WalkingSpecFields();              // subjects
const FieldTable<WalkingParams>& WalkingFields();                // walking.*
const FieldTable<RigCalibrationParams>& RigCalibrationFields();  // calibration.* (rig)
const FieldTable<EncoderParams>& EncoderFields();                // encoders.*
const FieldTable<ManualMotionParams>& ManualMotionFields();      // motion.j1.* (gimbal)
const FieldTable<EarthFieldParams>& EarthFieldFields();          // field.earth_*
const FieldTable<AnalysisScenario>& AnalysisFields();            // analysis.*
const FieldTable<RealismParams>& RealismFields();                // realism.*
const FieldTable<OmcParams>& OmcFields();                        // realism.omc.*
const FieldTable<OmcSegmentParams>& OmcSegmentFields();          // realism.omc.<segment>.*

// The generated docs blocks: their names ("common", "walking", ...) and each one's Markdown table.
std::vector<std::string> FieldDocBlocks();
// Throws std::invalid_argument for a name FieldDocBlocks() does not list.
std::string FieldDocTable(const std::string& block);

// The generated table of docs/filters.md: every filter of the registry with its summary and keys.
std::string FilterDocTable();

// Checks a dotted scenario key (a sweep axis, e.g. "walking.speed_m_s") of a scenario of `kind`
// against the tables: returns an error text ("unknown key (did you mean 'walking.speed_m_s'?)",
// "belongs to kind 'walking'") or nothing. Keys under blocks read by hand (imu, field's lists, a
// rig's) are left to LoadScenario, which checks them when the job's scenario is read.
std::optional<std::string> CheckScenarioKey(const std::string& kind, const std::string& key);

}  // namespace simgen
