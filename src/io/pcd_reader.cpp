// PCD reader: DATA ascii, binary (point records) and binary_compressed (LZF of the fields laid
// out one after another). Fields x y z, normal_x normal_y normal_z and rgb / rgba (packed
// 0x00RRGGBB in a float or a uint32) are read; the others are skipped by SIZE x COUNT.
#include <bit>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "io/lzf.hpp"
#include "io/mesh_io.hpp"
#include "io/parse_text.hpp"
#include "io/pcd_header.hpp"

namespace tofnav::io {
namespace {

using detail::fail_at_byte;
using detail::fail_at_line;
using detail::PcdField;
using detail::PcdHeader;
using detail::quote_token;

// What each field becomes: index into the 3 coordinates, 3 normal components, or the colour.
struct Layout {
  const PcdField* xyz[3] = {};
  const PcdField* normal[3] = {};
  const PcdField* rgb = nullptr;
};

Result<Layout> layout_of(const PcdHeader& h, std::string_view name) {
  static constexpr const char* xyz[3] = {"x", "y", "z"};
  static constexpr const char* normal[3] = {"normal_x", "normal_y", "normal_z"};
  Layout layout;
  const auto line = h.fields_line;
  for (const auto& f : h.fields) {
    const PcdField** slot = nullptr;
    for (int k = 0; k < 3; ++k) {
      if (f.name == xyz[k]) slot = &layout.xyz[k];
      if (f.name == normal[k]) slot = &layout.normal[k];
    }
    if (f.name == "rgb" || f.name == "rgba") {
      if (layout.rgb) continue;  // both present: the first one wins
      slot = &layout.rgb;
      if (f.size != 4)
        return fail_at_line(name, line,
                            "field " + quote_token(f.name) + " has SIZE " + std::to_string(f.size) +
                                " (4 expected)");
    }
    if (!slot) continue;
    if (*slot) return fail_at_line(name, line, "second field " + quote_token(f.name));
    if (f.count != 1)
      return fail_at_line(name, line,
                          "field " + quote_token(f.name) + " has COUNT " + std::to_string(f.count) +
                              " (1 expected)");
    *slot = &f;
  }
  for (int k = 0; k < 3; ++k)
    if (!layout.xyz[k]) return fail_at_line(name, line, std::string("no field '") + xyz[k] + "'");
  const int normals =
      (layout.normal[0] != nullptr) + (layout.normal[1] != nullptr) + (layout.normal[2] != nullptr);
  if (normals != 0 && normals != 3)
    return fail_at_line(name, line, "only " + std::to_string(normals) + " of the 3 normal fields");
  return layout;
}

template <class T>
T load(const char* p) {
  // PCD binary data is little-endian (PCL writes host order; every platform it runs on is LE).
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, raw, sizeof(T));
  return v;
}

float load_float(const PcdField& f, const char* p) {
  switch (f.type) {
    case 'F':
      return f.size == 4 ? load<float>(p) : detail::to_float(load<double>(p));
    case 'I':
      switch (f.size) {
        case 1:
          return load<std::int8_t>(p);
        case 2:
          return load<std::int16_t>(p);
        case 4:
          return static_cast<float>(load<std::int32_t>(p));
        default:
          return static_cast<float>(load<std::int64_t>(p));
      }
    default:
      switch (f.size) {
        case 1:
          return load<std::uint8_t>(p);
        case 2:
          return load<std::uint16_t>(p);
        case 4:
          return static_cast<float>(load<std::uint32_t>(p));
        default:
          return static_cast<float>(load<std::uint64_t>(p));
      }
  }
}

std::array<std::uint8_t, 3> unpack_rgb(std::uint32_t bits) {
  return {static_cast<std::uint8_t>((bits >> 16) & 0xff),
          static_cast<std::uint8_t>((bits >> 8) & 0xff), static_cast<std::uint8_t>(bits & 0xff)};
}

geometry::Mesh make_mesh(const PcdHeader& h, const Layout& layout) {
  geometry::Mesh mesh;
  const auto n = static_cast<std::size_t>(h.points);
  mesh.vertices.resize(n);
  if (layout.normal[0]) mesh.normals.resize(n);
  if (layout.rgb) mesh.colors.resize(n);
  if (h.info.height > 1) {
    mesh.organized_width = h.info.width;
    mesh.organized_height = h.info.height;
  }
  return mesh;
}

// Binary and decompressed data: field f of point i is at base(f) + i * stride(f).
template <class Base, class Stride>
void fill_binary(const PcdHeader& h, const Layout& layout, geometry::Mesh& mesh, Base base,
                 Stride stride) {
  const auto n = static_cast<std::size_t>(h.points);
  for (int k = 0; k < 3; ++k) {
    const PcdField& f = *layout.xyz[k];
    for (std::size_t i = 0; i < n; ++i)
      mesh.vertices[i][k] = load_float(f, base(f) + i * stride(f));
    if (layout.normal[k]) {
      const PcdField& g = *layout.normal[k];
      for (std::size_t i = 0; i < n; ++i)
        mesh.normals[i][k] = load_float(g, base(g) + i * stride(g));
    }
  }
  if (layout.rgb) {
    const PcdField& f = *layout.rgb;
    for (std::size_t i = 0; i < n; ++i)
      mesh.colors[i] = unpack_rgb(load<std::uint32_t>(base(f) + i * stride(f)));
  }
}

// PCL pads binary and binary_compressed files with zero bytes (it maps a file of the estimated
// size); anything else after the points is an error. Returns the first non-zero byte.
std::optional<std::size_t> nonzero_tail(std::string_view bytes, std::size_t from) {
  for (std::size_t i = from; i < bytes.size(); ++i)
    if (bytes[i] != '\0') return i;
  return std::nullopt;
}

Result<geometry::Mesh> read_binary(std::string_view bytes, const PcdHeader& h, const Layout& layout,
                                   std::string_view name) {
  const std::size_t available = bytes.size() - h.data_offset;
  const auto needed = detail::checked_mul(h.points, h.point_size);
  if (!needed || *needed > available)
    return fail_at_byte(name, h.data_offset,
                        "header declares " + std::to_string(h.points) + " points of " +
                            std::to_string(h.point_size) + " bytes, but only " +
                            std::to_string(available) + " bytes follow");
  if (const auto junk = nonzero_tail(bytes, h.data_offset + *needed))
    return fail_at_byte(name, *junk, "data after the last point");
  geometry::Mesh mesh = make_mesh(h, layout);
  const char* data = bytes.data() + h.data_offset;
  fill_binary(
      h, layout, mesh, [&](const PcdField& f) { return data + f.offset; },
      [&](const PcdField&) { return h.point_size; });
  return mesh;
}

Result<geometry::Mesh> read_compressed(std::string_view bytes, const PcdHeader& h,
                                       const Layout& layout, std::string_view name) {
  detail::ByteCursor cursor(bytes, h.data_offset, false);
  std::uint32_t compressed = 0, uncompressed = 0;
  if (!cursor.read(compressed) || !cursor.read(uncompressed))
    return fail_at_byte(name, h.data_offset, "binary_compressed data has no size fields");
  const std::size_t start = cursor.offset();
  if (compressed > cursor.remaining())
    return fail_at_byte(name, h.data_offset,
                        "compressed size " + std::to_string(compressed) + " but only " +
                            std::to_string(cursor.remaining()) + " bytes follow");
  if (const auto junk = nonzero_tail(bytes, start + compressed))
    return fail_at_byte(name, *junk, "data after the compressed points");
  const auto needed = detail::checked_mul(h.points, h.point_size);
  if (!needed || *needed != uncompressed)
    return fail_at_byte(name, h.data_offset + 4,
                        "uncompressed size " + std::to_string(uncompressed) + " is not POINTS " +
                            std::to_string(h.points) + " x " + std::to_string(h.point_size) +
                            " bytes");
  if (uncompressed > detail::lzf_max_output(compressed))
    return fail_at_byte(name, h.data_offset + 4,
                        "uncompressed size " + std::to_string(uncompressed) +
                            " is more than LZF can expand " + std::to_string(compressed) +
                            " bytes to");
  std::string plain;
  if (const auto err = detail::lzf_decompress(bytes.substr(start, compressed), plain, uncompressed))
    return fail_at_byte(name, start, "LZF data: " + err->problem);
  geometry::Mesh mesh = make_mesh(h, layout);
  // Decompressed: each field's values for all points, one field after another.
  const char* data = plain.data();
  fill_binary(
      h, layout, mesh, [&](const PcdField& f) { return data + f.offset * h.points; },
      [&](const PcdField& f) { return f.size * f.count; });
  return mesh;
}

// One ascii token of field f; rgb keeps the bits of a packed float.
bool parse_token(std::string_view token, const PcdField& f, float& value, std::uint32_t& rgb) {
  if (f.type == 'F') {
    if (f.size == 4) {
      if (!detail::parse_number(token, value)) return false;
      rgb = std::bit_cast<std::uint32_t>(value);
      return true;
    }
    double d = 0;
    if (!detail::parse_number(token, d)) return false;
    value = detail::to_float(d);
    return true;
  }
  const unsigned bits = f.size * 8;
  if (f.type == 'U') {
    std::uint64_t u = 0;
    if (!detail::parse_number(token, u) || (bits < 64 && u >> bits != 0)) return false;
    value = static_cast<float>(u);
    rgb = static_cast<std::uint32_t>(u);
    return true;
  }
  std::int64_t s = 0;
  if (!detail::parse_number(token, s)) return false;
  if (bits < 64) {
    const std::int64_t lim = std::int64_t{1} << (bits - 1);
    if (s < -lim || s >= lim) return false;
  }
  value = static_cast<float>(s);
  rgb = static_cast<std::uint32_t>(static_cast<std::uint64_t>(s));
  return true;
}

Result<geometry::Mesh> read_ascii(std::string_view bytes, const PcdHeader& h, const Layout& layout,
                                  std::string_view name) {
  const std::size_t available = bytes.size() - h.data_offset;
  detail::TextCursor cursor(bytes, h.data_offset, h.data_line);
  const auto trailing = [&]() -> Status {
    if (cursor.at_end()) return ok_status();
    cursor.next_token();
    return fail_at_line(name, cursor.line(), "data after the last point");
  };
  if (h.points == 0) {
    if (auto s = trailing(); !s) return s.take_error();
    return make_mesh(h, layout);
  }
  // Each value takes a character and a separator (the token table below has one entry per value).
  const auto per_point = detail::checked_mul(2, h.point_tokens);
  const auto needed = per_point ? detail::checked_mul(h.points, *per_point) : std::nullopt;
  if (!needed || *needed > available + 1)
    return fail_at_line(name, h.data_line - 1,
                        "header declares " + std::to_string(h.points) + " points, more than the " +
                            std::to_string(available) + " bytes of data can hold");
  // Token index -> field, and where each wanted value goes.
  std::vector<const PcdField*> field_of(static_cast<std::size_t>(h.point_tokens));
  for (const auto& f : h.fields)
    for (std::uint64_t c = 0; c < f.count; ++c)
      field_of[static_cast<std::size_t>(f.token + c)] = &f;
  geometry::Mesh mesh = make_mesh(h, layout);
  const auto n = static_cast<std::size_t>(h.points);
  std::size_t i = 0;
  while (i < n) {
    const auto line = cursor.next_line();
    if (!line)
      return fail_at_line(
          name, cursor.current_line(),
          "file ends after " + std::to_string(i) + " of " + std::to_string(n) + " points");
    // Tokens of the line, without allocating.
    std::size_t pos = 0, t = 0;
    const std::string_view text = *line;
    while (true) {
      while (pos < text.size() && detail::is_space(text[pos])) ++pos;
      if (pos >= text.size()) break;
      const std::size_t start = pos;
      while (pos < text.size() && !detail::is_space(text[pos])) ++pos;
      const std::string_view token = text.substr(start, pos - start);
      if (t >= field_of.size())
        return fail_at_line(
            name, cursor.line(),
            "more than the " + std::to_string(field_of.size()) + " values of a point");
      const PcdField& f = *field_of[t];
      float value = 0;
      std::uint32_t rgb = 0;
      if (!parse_token(token, f, value, rgb))
        return fail_at_line(name, cursor.line(),
                            "field " + quote_token(f.name) + ": " + quote_token(token) +
                                " is not a valid " + f.type + std::to_string(f.size) + " value");
      for (int k = 0; k < 3; ++k) {
        if (&f == layout.xyz[k]) mesh.vertices[i][k] = value;
        if (&f == layout.normal[k]) mesh.normals[i][k] = value;
      }
      if (&f == layout.rgb) mesh.colors[i] = unpack_rgb(rgb);
      ++t;
    }
    if (t == 0) continue;  // blank line
    if (t != field_of.size())
      return fail_at_line(
          name, cursor.line(),
          "point has " + std::to_string(t) + " of " + std::to_string(field_of.size()) + " values");
    ++i;
  }
  if (auto s = trailing(); !s) return s.take_error();
  return mesh;
}

}  // namespace

Result<PcdCloud> parse_pcd(std::string_view bytes, std::string_view name) {
  auto header = detail::parse_pcd_header(bytes, name);
  if (!header) return header.take_error();
  auto layout = layout_of(*header, name);
  if (!layout) return layout.take_error();
  Result<geometry::Mesh> mesh =
      header->info.data == "ascii"    ? read_ascii(bytes, *header, *layout, name)
      : header->info.data == "binary" ? read_binary(bytes, *header, *layout, name)
                                      : read_compressed(bytes, *header, *layout, name);
  if (!mesh) return mesh.take_error();
  return PcdCloud{std::move(*mesh), std::move(header->info)};
}

}  // namespace tofnav::io
