#include "eval/real/opencv_yml.hpp"

namespace tofnav::eval {
namespace {

Result<cv::FileNode> node(cv::FileStorage& fs, const std::filesystem::path& file,
                          const std::string& key) {
  if (!fs.isOpened()) return fail(file.string() + ": cannot open");
  cv::FileNode n = fs[key];
  if (n.empty()) return fail(file.string() + ": no '" + key + "'");
  return n;
}

}  // namespace

Result<cv::Mat> yml_matrix(const std::filesystem::path& file, const std::string& key, int rows,
                           int cols) {
  try {
    cv::FileStorage fs(file.string(), cv::FileStorage::READ);
    auto n = node(fs, file, key);
    if (!n) return n.take_error();
    cv::Mat m;
    *n >> m;
    if (m.rows * m.cols < rows * cols)
      return fail(file.string() + ": " + key + ": not a " + std::to_string(rows) + " x " +
                  std::to_string(cols) + " matrix");
    cv::Mat d;
    m.convertTo(d, CV_64F);
    return d.reshape(1, rows);
  } catch (const cv::Exception& e) {
    return fail(file.string() + ": " + key + ": " + e.what());
  }
}

Result<double> yml_number(const std::filesystem::path& file, const std::string& key) {
  try {
    cv::FileStorage fs(file.string(), cv::FileStorage::READ);
    auto n = node(fs, file, key);
    if (!n) return n.take_error();
    if (!n->isReal() && !n->isInt()) return fail(file.string() + ": " + key + ": not a number");
    return n->real();
  } catch (const cv::Exception& e) {
    return fail(file.string() + ": " + key + ": " + e.what());
  }
}

}  // namespace tofnav::eval
