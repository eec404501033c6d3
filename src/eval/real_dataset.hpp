#pragma once
// The real datasets of the `real` experiment: each registers itself from its own file
// (real/<dataset>.cpp) with the code path its real-data test exercises and the published
// reference it is compared with:
//
//   const bool registered = register_real_dataset({"pcl-milk-recognition", "...", measure_milk});

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "eval/real_figures.hpp"

namespace tofnav::eval {

struct RealDataset {
  std::string name;         ///< its folder under shared/data
  std::string description;  ///< what is measured against what
  /// The measures on the dataset in `folder` (which exists); an error names the file.
  std::function<Result<std::vector<RealMeasure>>(const std::filesystem::path& folder)> measure;
};

bool register_real_dataset(RealDataset dataset);
/// Every registered dataset, by name.
std::vector<const RealDataset*> real_datasets();
const RealDataset* find_real_dataset(const std::string& name);

/// The dataset `name` in `data_dir` (empty = the simulator's shared/data) measured and timed;
/// a missing folder, an unknown dataset or a failed measurement is kept as the figures' error.
RealFigures measure_real_dataset(const std::string& name, const std::filesystem::path& data_dir);

}  // namespace tofnav::eval
