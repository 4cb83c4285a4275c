// The timing the benchmarks share: the median over batches of the mean time per call.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace quadctl::bench {

// Median over `batches` of the mean time per call [ns] within a batch of `n` calls; `body(k)`
// makes k calls. One warm-up batch of n / 10 + 1 calls first.
inline double ns_per_call(const std::function<void(int)>& body, int n, int batches) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> t;
  body(n / 10 + 1);  // warm-up
  for (int b = 0; b < batches; ++b) {
    const auto t0 = Clock::now();
    body(n);
    const auto t1 = Clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / n);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace quadctl::bench
