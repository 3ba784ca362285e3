// Named parameters of a run or a sample, as they are recorded in its files (H5MD /parameters): text,
// real numbers (SI, the unit in the name) and whole numbers (counts, seeds, switches as 0/1).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace dustagg {

struct RunParameters {
  std::vector<std::pair<std::string, std::string>> text;
  std::vector<std::pair<std::string, double>> numbers;
  std::vector<std::pair<std::string, std::int64_t>> integers;
};

}  // namespace dustagg
