// Legacy VTK polydata.
#include "fuzz_util.hpp"
#include "io/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)tofnav::io::parse_vtk(tofnav::fuzz::text(data, size), "fuzz.vtk");
  return 0;
}
