#include "eval/real_dataset.hpp"

#include <algorithm>
#include <chrono>

#include "sim/simulator.hpp"

namespace tofnav::eval {
namespace {

std::vector<RealDataset>& registry() {
  static std::vector<RealDataset> datasets;
  return datasets;
}

}  // namespace

bool register_real_dataset(RealDataset dataset) {
  registry().push_back(std::move(dataset));
  return true;
}

std::vector<const RealDataset*> real_datasets() {
  std::vector<const RealDataset*> out;
  for (const RealDataset& d : registry()) out.push_back(&d);
  std::sort(out.begin(), out.end(),
            [](const RealDataset* a, const RealDataset* b) { return a->name < b->name; });
  return out;
}

const RealDataset* find_real_dataset(const std::string& name) {
  for (const RealDataset& d : registry())
    if (d.name == name) return &d;
  return nullptr;
}

RealFigures measure_real_dataset(const std::string& name, const std::filesystem::path& data_dir) {
  RealFigures f;
  f.dataset = name;
  const std::filesystem::path folder =
      (data_dir.empty() ? sim::default_data_dir() : data_dir) / name;
  f.path = folder.string();
  const RealDataset* d = find_real_dataset(name);
  std::error_code ec;
  if (!d) {
    f.error = "no real dataset '" + name + "' known to this tofnav";
  } else if (!std::filesystem::is_directory(folder, ec)) {
    f.error = folder.string() + ": no such dataset folder (give --data-dir shared/data)";
  } else {
    const auto start = std::chrono::steady_clock::now();
    auto measures = d->measure(folder);
    f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (measures)
      f.measures = std::move(*measures);
    else
      f.error = measures.error();
  }
  return f;
}

}  // namespace tofnav::eval
