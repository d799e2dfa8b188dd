#include "solver/dynamics/contact_colouring.h"

#include <cstdint>

namespace crush {

ContactColouring colour_contacts(const BodyForm& form, int m, int hub_degree) {
  ContactColouring out;
  const std::size_t nb = static_cast<std::size_t>(form.bodies);
  std::vector<int> degree(nb, 0);
  for (int c = 0; c < m; ++c)
    for (int b : form.body[static_cast<std::size_t>(c)])
      if (b >= 0) ++degree[static_cast<std::size_t>(b)];
  out.hub.assign(nb, 0);
  for (std::size_t b = 0; b < nb; ++b) out.hub[b] = degree[b] > hub_degree ? 1 : 0;

  // Greedy: the first colour used by neither body. The colours used per body are kept as a bit set of
  // 64-bit words; a non-hub body has at most hub_degree contacts, so the colours never exceed
  // 2 hub_degree - 1, but the sets grow on demand anyway (any hub_degree works).
  std::vector<int> colour(static_cast<std::size_t>(m), -1);
  std::vector<std::vector<std::uint64_t>> used(nb);
  int colours = 0;
  for (int c = 0; c < m; ++c) {
    const auto& bodies = form.body[static_cast<std::size_t>(c)];
    bool overflow = false;
    for (int b : bodies)
      if (b >= 0 && out.hub[static_cast<std::size_t>(b)]) overflow = true;
    if (overflow) {
      out.overflow.push_back(c);
      continue;
    }
    int k = 0;
    for (std::size_t w = 0;; ++w) {
      std::uint64_t taken = 0;
      for (int b : bodies)
        if (b >= 0 && w < used[static_cast<std::size_t>(b)].size()) taken |= used[static_cast<std::size_t>(b)][w];
      if (taken != ~std::uint64_t{0}) {
        k = static_cast<int>(64 * w) + __builtin_ctzll(~taken);
        break;
      }
    }
    colour[static_cast<std::size_t>(c)] = k;
    if (k + 1 > colours) colours = k + 1;
    for (int b : bodies) {
      if (b < 0) continue;
      auto& set = used[static_cast<std::size_t>(b)];
      const std::size_t w = static_cast<std::size_t>(k) / 64;
      if (set.size() <= w) set.resize(w + 1, 0);
      set[w] |= std::uint64_t{1} << (k % 64);
    }
  }

  // Counting sort by colour (stable: each colour in increasing contact index).
  out.colour_start.assign(static_cast<std::size_t>(colours) + 1, 0);
  for (int c = 0; c < m; ++c)
    if (colour[static_cast<std::size_t>(c)] >= 0) ++out.colour_start[static_cast<std::size_t>(colour[static_cast<std::size_t>(c)]) + 1];
  for (int k = 0; k < colours; ++k) out.colour_start[static_cast<std::size_t>(k) + 1] += out.colour_start[static_cast<std::size_t>(k)];
  out.order.resize(static_cast<std::size_t>(out.colour_start.back()));
  std::vector<int> fill(out.colour_start.begin(), out.colour_start.end() - 1);
  for (int c = 0; c < m; ++c) {
    const int k = colour[static_cast<std::size_t>(c)];
    if (k >= 0) out.order[static_cast<std::size_t>(fill[static_cast<std::size_t>(k)]++)] = c;
  }
  return out;
}

}  // namespace crush
