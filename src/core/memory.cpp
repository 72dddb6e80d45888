#include "wetcd/core/memory.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace wetcd {

namespace {

std::string gib(double bytes) {
  char text[48];
  std::snprintf(text, sizeof text, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return text;
}

}  // namespace

std::optional<double> available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);) {
    std::istringstream fields(line);
    std::string name, unit;
    double kib = 0;
    if (fields >> name >> kib >> unit && name == "MemAvailable:" && unit == "kB") return kib * 1024.0;
  }
  // Older kernels have no MemAvailable: the free pages are a lower bound of what can be had.
  const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return double(pages) * double(page);
  return std::nullopt;
}

std::string memory_problem(double grains, double model_bytes_per_grain, const std::string& model) {
  const std::optional<double> available = available_memory_bytes();
  const double needed = grains * (kBytesPerGrain + model_bytes_per_grain);  // in double: no count can overflow it
  if (!available || needed <= *available) return "";
  char count[32];
  std::snprintf(count, sizeof count, "%.6g", grains);
  const std::string per_grain = std::to_string(int(kBytesPerGrain)) + " bytes per grain" +
                                (model_bytes_per_grain > 0 ? " and " + std::to_string(int(model_bytes_per_grain)) +
                                                                 " more with liquid.model " + model
                                                           : std::string());
  return std::string(count) + " grains need at least " + gib(needed) + " of memory on one rank (" + per_grain +
         "; every rank holds all grains while the scene is set up), but only " + gib(*available) +
         " are available (MemAvailable, /proc/meminfo)";
}

}  // namespace wetcd
