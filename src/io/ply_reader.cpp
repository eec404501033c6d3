// PLY reader: ascii, binary_little_endian, binary_big_endian (header in ply_header.cpp).
#include <algorithm>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "io/mesh_io.hpp"
#include "io/parse_text.hpp"
#include "io/ply_header.hpp"

namespace tofnav::io {
namespace {

using detail::fail_at_byte;
using detail::fail_at_line;
using detail::PlyElement;
using detail::PlyHeader;
using detail::PlyProperty;
using detail::PlyType;
using detail::quote_token;

bool in_range(PlyType type, std::int64_t v) {
  switch (type) {
    case PlyType::int8:
      return v >= -128 && v <= 127;
    case PlyType::uint8:
      return v >= 0 && v <= 255;
    case PlyType::int16:
      return v >= -32768 && v <= 32767;
    case PlyType::uint16:
      return v >= 0 && v <= 65535;
    case PlyType::int32:
      return v >= std::numeric_limits<std::int32_t>::min() &&
             v <= std::numeric_limits<std::int32_t>::max();
    case PlyType::uint32:
      return v >= 0 && v <= std::numeric_limits<std::uint32_t>::max();
    default:
      return true;
  }
}

/// Values of an ascii body, token by token.
class AsciiValues {
 public:
  AsciiValues(std::string_view bytes, const PlyHeader& h, std::string_view name)
      : cursor_(bytes, h.data_offset, h.data_line), name_(name) {}

  bool read(PlyType type, double& value) {
    const std::string_view token = cursor_.next_token();
    if (token.empty()) {
      problem_ = "unexpected end of file";
      return false;
    }
    bool ok = false;
    if (type == PlyType::float32) {
      float f = 0;
      ok = detail::parse_number(token, f);
      value = f;
    } else if (type == PlyType::float64) {
      ok = detail::parse_number(token, value);
    } else {
      std::int64_t i = 0;
      ok = detail::parse_number(token, i) && in_range(type, i);
      value = static_cast<double>(i);
    }
    if (!ok) problem_ = quote_token(token) + " is not a valid " + detail::ply_type_name(type);
    return ok;
  }
  /// Error at the value read last.
  Error error(std::string_view problem) const {
    return fail_at_line(name_, cursor_.line(), problem.empty() ? problem_ : std::string(problem));
  }
  std::size_t remaining() const { return cursor_.remaining(); }
  Status finish() {
    if (!cursor_.at_end()) {
      cursor_.next_token();
      return error("data after the last element");
    }
    return ok_status();
  }

 private:
  detail::TextCursor cursor_;
  std::string_view name_;
  std::string problem_;
};

/// Values of a binary body.
class BinaryValues {
 public:
  BinaryValues(std::string_view bytes, const PlyHeader& h, std::string_view name)
      : cursor_(bytes, h.data_offset, h.encoding == detail::PlyEncoding::binary_big_endian),
        name_(name) {}

  bool read(PlyType type, double& value) {
    start_ = cursor_.offset();
    bool ok = false;
    switch (type) {
      case PlyType::int8:
        ok = get<std::int8_t>(value);
        break;
      case PlyType::uint8:
        ok = get<std::uint8_t>(value);
        break;
      case PlyType::int16:
        ok = get<std::int16_t>(value);
        break;
      case PlyType::uint16:
        ok = get<std::uint16_t>(value);
        break;
      case PlyType::int32:
        ok = get<std::int32_t>(value);
        break;
      case PlyType::uint32:
        ok = get<std::uint32_t>(value);
        break;
      case PlyType::float32:
        ok = get<float>(value);
        break;
      case PlyType::float64:
        ok = get<double>(value);
        break;
    }
    if (!ok) problem_ = "unexpected end of file";
    return ok;
  }
  Error error(std::string_view problem) const {
    return fail_at_byte(name_, start_, problem.empty() ? problem_ : std::string(problem));
  }
  std::size_t remaining() const { return cursor_.remaining(); }
  Status finish() {
    if (cursor_.remaining() != 0) {
      start_ = cursor_.offset();
      return error(std::to_string(cursor_.remaining()) + " bytes after the last element");
    }
    return ok_status();
  }

 private:
  template <class T>
  bool get(double& value) {
    T v{};
    if (!cursor_.read(v)) return false;
    value = static_cast<double>(v);
    return true;
  }
  detail::ByteCursor cursor_;
  std::string_view name_;
  std::size_t start_ = 0;
  std::string problem_;
};

// What each vertex property becomes.
enum Role : int { skip = -1, x = 0, y, z, nx, ny, nz, red, green, blue };

struct VertexLayout {
  std::vector<int> roles;  // per property
  bool normals = false;
  bool colors = false;
};

Result<VertexLayout> vertex_layout(const PlyElement& e, std::string_view name) {
  static constexpr std::array<std::string_view, 9> names = {"x",  "y",   "z",     "nx",  "ny",
                                                            "nz", "red", "green", "blue"};
  VertexLayout layout;
  std::array<bool, 9> seen{};
  for (const auto& p : e.properties) {
    int role = skip;
    for (int r = 0; r < 9; ++r)
      if (p.name == names[static_cast<std::size_t>(r)]) role = r;
    if (role != skip) {
      if (p.is_list)
        return fail_at_line(name, e.line, "vertex property " + quote_token(p.name) + " is a list");
      if (role >= red && p.type != PlyType::uint8)
        return fail_at_line(name, e.line,
                            "vertex colour " + quote_token(p.name) + " has type " +
                                detail::ply_type_name(p.type) + "; uchar expected");
      seen[static_cast<std::size_t>(role)] = true;
    }
    layout.roles.push_back(role);
  }
  for (int r = x; r <= z; ++r)
    if (!seen[static_cast<std::size_t>(r)])
      return fail_at_line(
          name, e.line,
          "element vertex has no property " + quote_token(names[static_cast<std::size_t>(r)]));
  const auto group = [&](int first, bool& has, const char* what) -> Status {
    const int n = seen[static_cast<std::size_t>(first)] +
                  seen[static_cast<std::size_t>(first + 1)] +
                  seen[static_cast<std::size_t>(first + 2)];
    if (n != 0 && n != 3)
      return fail_at_line(name, e.line,
                          std::string("element vertex has ") + std::to_string(n) + " of the 3 " +
                              what + " properties");
    has = n == 3;
    return ok_status();
  };
  if (auto s = group(nx, layout.normals, "normal (nx ny nz)"); !s) return s.take_error();
  if (auto s = group(red, layout.colors, "colour (red green blue)"); !s) return s.take_error();
  return layout;
}

Result<int> face_index_property(const PlyElement& e, std::string_view name) {
  for (std::size_t i = 0; i < e.properties.size(); ++i) {
    const PlyProperty& p = e.properties[i];
    if (p.name != "vertex_indices" && p.name != "vertex_index") continue;
    if (!p.is_list || !detail::ply_type_is_integer(p.type))
      return fail_at_line(name, e.line,
                          "face property " + quote_token(p.name) + " is not an integer list");
    return static_cast<int>(i);
  }
  return fail_at_line(name, e.line, "element face has no 'vertex_indices' list");
}

template <class Values>
Status skip_property(Values& in, const PlyProperty& p) {
  double v = 0;
  if (!in.read(p.is_list ? p.count_type : p.type, v)) return in.error({});
  if (!p.is_list) return ok_status();
  if (v < 0) return in.error("list " + quote_token(p.name) + " has a negative length");
  const auto n = static_cast<std::uint64_t>(v);
  for (std::uint64_t k = 0; k < n; ++k)
    if (!in.read(p.type, v)) return in.error({});
  return ok_status();
}

template <class Values>
Status read_vertices(Values& in, const PlyElement& e, const VertexLayout& layout,
                     geometry::Mesh& mesh) {
  const auto n = static_cast<std::size_t>(e.count);
  mesh.vertices.resize(n);
  if (layout.normals) mesh.normals.resize(n);
  if (layout.colors) mesh.colors.resize(n);
  const std::size_t np = e.properties.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < np; ++j) {
      const PlyProperty& p = e.properties[j];
      const int role = layout.roles[j];
      if (role == skip) {
        if (auto s = skip_property(in, p); !s) return s;
        continue;
      }
      double v = 0;
      if (!in.read(p.type, v)) return in.error({});
      const float f = p.type == PlyType::float64 ? detail::to_float(v) : static_cast<float>(v);
      if (role <= z) {
        mesh.vertices[i][role] = f;
      } else if (role <= nz) {
        mesh.normals[i][role - nx] = f;
      } else {
        mesh.colors[i][static_cast<std::size_t>(role - red)] = static_cast<std::uint8_t>(v);
      }
    }
  }
  return ok_status();
}

template <class Values>
Status read_faces(Values& in, const PlyElement& e, int index_property, std::uint64_t vertex_count,
                  std::size_t data_bytes, geometry::Mesh& mesh) {
  // A triangle takes at least its count and three indices: reserve what the data can hold,
  // never the header's count alone (a 1-byte record would reserve 12 bytes).
  const PlyProperty& list = e.properties[static_cast<std::size_t>(index_property)];
  const std::size_t triangle_bytes = ply_type_size(list.count_type) + 3 * ply_type_size(list.type);
  mesh.faces.reserve(static_cast<std::size_t>(
      std::min<std::uint64_t>(e.count, data_bytes / std::max<std::size_t>(triangle_bytes, 1))));
  std::vector<std::int32_t> polygon;
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (std::size_t j = 0; j < e.properties.size(); ++j) {
      const PlyProperty& p = e.properties[j];
      if (static_cast<int>(j) != index_property) {
        if (auto s = skip_property(in, p); !s) return s;
        continue;
      }
      double v = 0;
      if (!in.read(p.count_type, v)) return in.error({});
      if (v < 3)
        return in.error("face " + std::to_string(i) + " has " +
                        std::to_string(static_cast<long long>(v)) +
                        " vertices (at least 3 needed)");
      const auto n = static_cast<std::uint64_t>(v);
      polygon.clear();
      for (std::uint64_t k = 0; k < n; ++k) {
        if (!in.read(p.type, v)) return in.error({});
        if (v < 0 || v >= static_cast<double>(vertex_count))
          return in.error("face " + std::to_string(i) + " has vertex index " +
                          std::to_string(static_cast<long long>(v)) + " outside [0, " +
                          std::to_string(vertex_count) + ")");
        polygon.push_back(static_cast<std::int32_t>(v));
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
        mesh.faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
  }
  return ok_status();
}

template <class Values>
Result<geometry::Mesh> read_body(Values& in, const PlyHeader& h, std::string_view name,
                                 std::size_t data_bytes) {
  const bool ascii = h.encoding == detail::PlyEncoding::ascii;
  // The structure first (what the elements mean), then their counts against the data size.
  const PlyElement* vertex = nullptr;
  int face_indices = -1;
  for (const auto& e : h.elements) {
    if (e.count > 0 && e.properties.empty())
      return fail_at_line(name, e.line, "element " + quote_token(e.name) + " has no properties");
    if (e.name == "vertex") vertex = &e;
    if (e.name == "face") {
      auto index = face_index_property(e, name);
      if (!index) return index.take_error();
      face_indices = *index;
    }
  }
  if (!vertex) return fail_at_line(name, 1, "no element 'vertex'");
  auto layout = vertex_layout(*vertex, name);
  if (!layout) return layout.take_error();
  std::uint64_t min_bytes = 0;
  for (const auto& e : h.elements) {
    const auto bytes = detail::checked_mul(e.count, e.min_record_bytes(ascii));
    const auto total = bytes ? detail::checked_add(min_bytes, *bytes) : std::nullopt;
    // An ascii body needs a separator between values but not after the last one.
    if (!total || *total > data_bytes + (ascii ? 1 : 0))
      return fail_at_line(name, e.line,
                          "header declares " + std::to_string(e.count) + " " + e.name +
                              " records, more than the " + std::to_string(data_bytes) +
                              " bytes of data can hold");
    min_bytes = *total;
  }
  if (vertex->count > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
    return fail_at_line(name, vertex->line, "too many vertices for 32-bit indices");

  geometry::Mesh mesh;
  for (const auto& e : h.elements) {
    if (&e == vertex) {
      if (auto s = read_vertices(in, e, *layout, mesh); !s) return s.take_error();
    } else if (e.name == "face") {
      if (auto s = read_faces(in, e, face_indices, vertex->count, data_bytes, mesh); !s)
        return s.take_error();
    } else {
      for (std::uint64_t i = 0; i < e.count; ++i)
        for (const auto& p : e.properties)
          if (auto s = skip_property(in, p); !s) return s.take_error();
    }
  }
  if (auto s = in.finish(); !s) return s.take_error();
  return mesh;
}

}  // namespace

Result<geometry::Mesh> parse_ply(std::string_view bytes, std::string_view name) {
  auto header = detail::parse_ply_header(bytes, name);
  if (!header) return header.take_error();
  const std::size_t data_bytes = bytes.size() - header->data_offset;
  if (header->encoding == detail::PlyEncoding::ascii) {
    AsciiValues in(bytes, *header, name);
    return read_body(in, *header, name, data_bytes);
  }
  BinaryValues in(bytes, *header, name);
  return read_body(in, *header, name, data_bytes);
}

}  // namespace tofnav::io
