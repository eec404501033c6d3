#include "eval/real/plus_config.hpp"

#include "core/json_fields.hpp"

#include <optional>
#include <sstream>

namespace tofnav::eval {
namespace {

Result<std::string> read_text(const std::filesystem::path& file) {
  return json::read_text(file, "PLUS file");
}

/// The value of attribute `name` at or after `from` in `text`, or nothing.
std::optional<std::string> attribute(const std::string& text, std::size_t from,
                                     const std::string& name, std::size_t end) {
  const std::size_t at = text.find(" " + name + "=\"", from);
  if (at == std::string::npos || at >= end) return std::nullopt;
  const std::size_t begin = at + name.size() + 3;
  const std::size_t close = text.find('"', begin);
  if (close == std::string::npos) return std::nullopt;
  return text.substr(begin, close - begin);
}

std::vector<double> numbers(const std::string& s) {
  std::istringstream in(s);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

}  // namespace

Result<PlusTransform> plus_transform(const std::filesystem::path& file, const std::string& from,
                                     const std::string& to) {
  auto text = read_text(file);
  if (!text) return text.take_error();
  const std::string what = "Transform From=\"" + from + "\" To=\"" + to + "\"";
  const std::size_t at = text->find(what);
  if (at == std::string::npos) return fail(file.string() + ": no <" + what + ">");
  const std::size_t end = text->find("/>", at);
  const auto matrix = attribute(*text, at, "Matrix", end);
  const auto error = attribute(*text, at, "Error", end);
  if (!matrix || !error) return fail(file.string() + ": <" + what + "> without Matrix or Error");
  const std::vector<double> m = numbers(*matrix), e = numbers(*error);
  if (m.size() != 16 || e.size() != 1)
    return fail(file.string() + ": <" + what + ">: Matrix is not 16 numbers or Error not one");
  PlusTransform t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      t.from_to_to.matrix()(r, c) = m[static_cast<std::size_t>(4 * r + c)];
  t.error = e[0];
  return t;
}

Result<std::vector<Eigen::Vector3d>> plus_landmarks(const std::filesystem::path& file) {
  auto text = read_text(file);
  if (!text) return text.take_error();
  const std::size_t begin = text->find("<Landmarks>"), end = text->find("</Landmarks>");
  if (begin == std::string::npos || end == std::string::npos || end < begin)
    return fail(file.string() + ": no <Landmarks> block");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t at = text->find("<Landmark ", begin); at < end;
       at = text->find("<Landmark ", at + 1)) {
    const auto position = attribute(*text, at, "Position", text->find("/>", at));
    const std::vector<double> p = position ? numbers(*position) : std::vector<double>{};
    if (p.size() != 3)
      return fail(file.string() + ": landmark " + std::to_string(out.size() + 1) +
                  ": Position is not 3 numbers");
    out.emplace_back(p[0], p[1], p[2]);
  }
  if (out.size() < 3) return fail(file.string() + ": fewer than 3 landmarks");
  return out;
}

}  // namespace tofnav::eval
