#pragma once
// Published OpenCV results (FileStorage YAML / XML) read for the `real` datasets: a matrix or a
// number by key; errors name the file and the key.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "core/result.hpp"

namespace tofnav::eval {

/// The CV_64F matrix stored under `key` in `file` (at least rows x cols).
Result<cv::Mat> yml_matrix(const std::filesystem::path& file, const std::string& key, int rows,
                           int cols);
Result<double> yml_number(const std::filesystem::path& file, const std::string& key);

}  // namespace tofnav::eval
