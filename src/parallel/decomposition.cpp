#include "parallel/decomposition.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/error.h"

namespace pebbledem::parallel {

std::array<int, 3> Decomposition::cell_of(int rank) const {
  return {rank % grid[0], (rank / grid[0]) % grid[1], rank / (grid[0] * grid[1])};
}

int Decomposition::slab_of(int axis, double c) const {
  const auto& cut = cuts[static_cast<std::size_t>(axis)];
  return static_cast<int>(std::upper_bound(cut.begin(), cut.end(), c) - cut.begin());
}

int Decomposition::owner_of(double x, double y, double z) const {
  return rank_of({slab_of(0, x), slab_of(1, y), slab_of(2, z)});
}

double Decomposition::lower(int rank, int axis) const {
  const auto ua = static_cast<std::size_t>(axis);
  const int k = cell_of(rank)[ua];
  if (k > 0) return cuts[ua][static_cast<std::size_t>(k - 1)];
  return periodic[ua] ? box_lo[ua] : -std::numeric_limits<double>::infinity();
}

double Decomposition::upper(int rank, int axis) const {
  const auto ua = static_cast<std::size_t>(axis);
  const int k = cell_of(rank)[ua];
  if (k < grid[ua] - 1) return cuts[ua][static_cast<std::size_t>(k)];
  return periodic[ua] ? box_hi[ua] : std::numeric_limits<double>::infinity();
}

int Decomposition::neighbour(int rank, int axis, int direction) const {
  const auto ua = static_cast<std::size_t>(axis);
  if (grid[ua] < 2) return -1;
  auto cell = cell_of(rank);
  cell[ua] += direction;
  if (cell[ua] < 0 || cell[ua] >= grid[ua]) {
    if (!periodic[ua]) return -1;
    cell[ua] = (cell[ua] + grid[ua]) % grid[ua];  // across the wrap
  }
  return rank_of(cell);
}

std::string Decomposition::describe() const {
  std::string out = fmt::format("{} x {} x {} sub-domains", grid[0], grid[1], grid[2]);
  static const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (grid[static_cast<std::size_t>(a)] < 2) continue;
    out += fmt::format(", {} cuts at", names[a]);
    for (double c : cuts[static_cast<std::size_t>(a)]) out += fmt::format(" {:.4g} mm", c * 1e3);
    if (periodic[static_cast<std::size_t>(a)]) out += " and the periodic faces";
  }
  return out;
}

std::array<int, 3> choose_grid(int ranks, const dem::Domain& box, const std::array<double, 3>& lo,
                               const std::array<double, 3>& hi, double min_width, const GridRequest& request) {
  static const char* names[3] = {"x", "y", "z"};
  std::array<double, 3> length{};
  for (int a = 0; a < 3; ++a) length[static_cast<std::size_t>(a)] = std::max(hi[static_cast<std::size_t>(a)] - lo[static_cast<std::size_t>(a)], 0.0);
  const bool whole_grid_given = request.grid[0] > 0 && request.grid[1] > 0 && request.grid[2] > 0;
  const long long product = static_cast<long long>(request.grid[0]) * request.grid[1] * request.grid[2];
  if (whole_grid_given && product != ranks)
    throw InputError(fmt::format("[parallel] grid_x x grid_y x grid_z = {} x {} x {} = {} sub-domains, but the run has {} MPI ranks",
                                 request.grid[0], request.grid[1], request.grid[2], product, ranks));
  std::array<int, 3> best{0, 0, 0};
  double best_area = std::numeric_limits<double>::infinity();
  std::string why_not;  // why the requested grid does not fit, for the error
  for (int px = 1; px <= ranks; ++px) {
    if (ranks % px) continue;
    for (int py = 1; py <= ranks / px; ++py) {
      if ((ranks / px) % py) continue;
      const int pz = ranks / px / py;
      const std::array<int, 3> p{px, py, pz};
      bool requested = true;
      for (int a = 0; a < 3; ++a) requested = requested && (request.grid[static_cast<std::size_t>(a)] <= 0 || request.grid[static_cast<std::size_t>(a)] == p[static_cast<std::size_t>(a)]);
      if (!requested) continue;
      bool fits = true;
      for (int a = 0; a < 3; ++a) {
        const auto ua = static_cast<std::size_t>(a);
        if (p[ua] < 2) continue;
        if (box.periodic[ua] && !request.split_periodic && request.grid[ua] <= 0) fits = false;
        else if (length[ua] / p[ua] < min_width) {
          fits = false;
          why_not = fmt::format("{} sub-domains along {} would be {:.3g} mm wide", p[ua], names[a], length[ua] / p[ua] * 1e3);
        }
      }
      if (!fits) continue;
      // Face area: the planes between sub-domains across the other two extents, per split axis.
      double area = 0;
      for (int a = 0; a < 3; ++a) {
        const auto ua = static_cast<std::size_t>(a);
        if (p[ua] < 2) continue;
        area += (box.periodic[ua] ? p[ua] : p[ua] - 1) * length[(ua + 1) % 3] * length[(ua + 2) % 3];
      }
      if (area < best_area * (1.0 - 1e-12)) best_area = area, best = p;
    }
  }
  if (best[0] == 0) {
    if (request.grid[0] > 0 || request.grid[1] > 0 || request.grid[2] > 0)
      throw InputError(fmt::format("[parallel] grid_x/grid_y/grid_z: no grid of {} sub-domains matches the request {} x {} x {} "
                                   "(0 = chosen){}{}; each sub-domain must be at least the halo width {:.3g} mm",
                                   ranks, request.grid[0], request.grid[1], request.grid[2], why_not.empty() ? "" : ": ", why_not,
                                   min_width * 1e3));
    throw InputError(fmt::format("cannot split the bed into {} sub-domains: along its {}axes ({:.3g} x {:.3g} x "
                                 "{:.3g} mm) each must be at least the halo width {:.3g} mm; use fewer ranks",
                                 ranks, request.split_periodic ? "" : "non-periodic ", length[0] * 1e3, length[1] * 1e3,
                                 length[2] * 1e3, min_width * 1e3));
  }
  return best;
}

void AxisHistogram::add(double c, double weight) {
  if (counts.empty()) return;
  const double scaled = (c - lo) / (hi - lo) * static_cast<double>(counts.size());
  const auto bin = static_cast<std::ptrdiff_t>(std::floor(std::clamp(scaled, 0.0, static_cast<double>(counts.size()) - 0.5)));
  counts[static_cast<std::size_t>(bin)] += weight;
}

std::vector<double> quantile_cuts(const AxisHistogram& h, int parts, double min_width, bool closed_ends) {
  std::vector<double> cuts;
  if (parts < 2) return cuts;
  double total = 0;
  for (double c : h.counts) total += c;
  const double width = (h.hi - h.lo) / static_cast<double>(h.counts.size());
  double below = 0;
  std::size_t bin = 0;
  for (int k = 1; k < parts; ++k) {
    const double target = total * k / parts;
    while (bin < h.counts.size() && below + h.counts[bin] < target) below += h.counts[bin++];
    const double inside = bin < h.counts.size() && h.counts[bin] > 0 ? (target - below) / h.counts[bin] : 0.0;
    cuts.push_back(h.lo + (static_cast<double>(bin) + inside) * width);
  }
  // Interior sub-domains at least min_width wide: push cuts up, then pull them back from the top.
  for (std::size_t k = 1; k < cuts.size(); ++k) cuts[k] = std::max(cuts[k], cuts[k - 1] + min_width);
  for (std::size_t k = cuts.size() - 1; k > 0; --k) cuts[k - 1] = std::min(cuts[k - 1], cuts[k] - min_width);
  if (closed_ends) {
    // The end sub-domains end at the bounds: push the cuts in from both ends, first from below,
    // then from above (the caller's grid fits, so there is room for every sub-domain).
    cuts.front() = std::max(cuts.front(), h.lo + min_width);
    for (std::size_t k = 1; k < cuts.size(); ++k) cuts[k] = std::max(cuts[k], cuts[k - 1] + min_width);
    cuts.back() = std::min(cuts.back(), h.hi - min_width);
    for (std::size_t k = cuts.size() - 1; k > 0; --k) cuts[k - 1] = std::min(cuts[k - 1], cuts[k] - min_width);
  }
  return cuts;
}

}  // namespace pebbledem::parallel
