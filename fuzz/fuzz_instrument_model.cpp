// The instrument model's preparation (model::prepare_instrument_mesh: cleaning, units, winding,
// frame) on what a hostile file gives: the input parsed as PLY, else STL, else taken raw
// (a uint16 vertex count, that many float triples, then int32 index triples).
#include <cstring>

#include "fuzz_util.hpp"
#include "io/mesh_io.hpp"
#include "model/instrument_mesh.hpp"

namespace {

tofnav::geometry::Mesh raw_mesh(const std::uint8_t* data, std::size_t size) {
  tofnav::geometry::Mesh m;
  if (size < 2) return m;
  std::uint16_t n = 0;
  std::memcpy(&n, data, 2);
  std::size_t at = 2;
  for (std::uint16_t i = 0; i < n && at + 12 <= size; ++i, at += 12) {
    float v[3];
    std::memcpy(v, data + at, 12);
    m.vertices.emplace_back(v[0], v[1], v[2]);
  }
  for (; at + 12 <= size; at += 12) {
    std::array<std::int32_t, 3> f{};
    std::memcpy(f.data(), data + at, 12);
    m.faces.push_back(f);
  }
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = tofnav::fuzz::text(data, size);
  tofnav::geometry::Mesh mesh;
  if (auto ply = tofnav::io::parse_ply(bytes, "fuzz.ply")) {
    mesh = std::move(*ply);
  } else if (auto stl = tofnav::io::parse_stl(bytes, "fuzz.stl")) {
    mesh = std::move(*stl);
  } else {
    mesh = raw_mesh(data, size);
  }
  tofnav::model::InstrumentMeshOptions options;
  options.frame_params.samples = 2000;  // a fuzzing speed, the same code paths
  options.max_faces = 200000;
  auto prepared = tofnav::model::prepare_instrument_mesh(std::move(mesh), options);
  if (prepared) {
    for (const auto& v : prepared->mesh.vertices)
      if (!v.allFinite()) __builtin_trap();  // a prepared mesh is finite
    (void)prepared->messages();
  }
  return 0;
}
