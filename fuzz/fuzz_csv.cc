// libFuzzer target: dataset::ReadTable (dataset/csv.h). The first byte picks the rules, the rest is
// the file. Bad input must be a FormatError with a one-line message; a table that reads must keep
// its promises.

#include <cmath>

#include "dataset/csv.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  dataset::TableRules rules;
  switch (data[0] % 4) {
    case 0:
      break;  // defaults: t_s increasing, no NaN
    case 1:
      rules.required = {"t_s", "a", "b_rad_s"};
      rules.nan_allowed = {"c"};
      break;
    case 2:
      rules.time_column = "";
      rules.allow_nan_everywhere_else = true;
      break;
    default:
      rules.required = {"gyr_x_rad_s"};
      rules.check_units = false;
      break;
  }
  const auto file = fuzz::Dir() / "table.csv";
  fuzz::WriteInput(file, data + 1, size - 1);
  try {
    const dataset::Table t = dataset::ReadTable(file, rules);
    fuzz::Check(t.rows() > 0, "a table has rows");
    fuzz::Check(t.values.size() == t.columns.size(), "one value column per name");
    for (const auto& col : t.values) fuzz::Check(col.size() == t.rows(), "columns of equal length");
    for (const auto& req : rules.required) fuzz::Check(t.Has(req), "required columns present");
    if (!rules.time_column.empty() && t.Has(rules.time_column)) {
      const auto& ts = t.Col(rules.time_column);
      for (std::size_t i = 1; i < ts.size(); ++i)
        fuzz::Check(ts[i] > ts[i - 1], "time strictly increasing");
    }
  } catch (const dataset::FormatError& e) {
    fuzz::CheckMessage(e.what());
  }
  return 0;
}
