#include "batch_args.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "manipcd/core/error.h"

namespace manipcd::gpu::detail {

void checkBatchArgs(std::size_t values, std::size_t n, std::size_t dof, std::size_t hits, const Request& r) {
  if (values != n * dof)
    fail("GpuChecker::checkBatch", std::to_string(values) + " joint values for " + std::to_string(n) +
                                       " configurations of " + std::to_string(dof) + " joints");
  if (hits != 0 && hits != n)
    fail("GpuChecker::checkBatch", "first_hits must be empty or hold one entry per configuration");
  if (!(r.margin >= 0.0) || !std::isfinite(r.margin))
    fail("GpuChecker::checkBatch", "margin must be a finite value >= 0");
}

std::vector<double> widenRows(std::span<const float> q) { return {q.begin(), q.end()}; }

void cpuBatch(const Checker& cpu, std::span<const double> q, std::span<std::uint8_t> verdicts,
              const Request& request, std::span<BatchHit> first_hits) {
  Request r = request;
  r.contacts = ContactMode::kNone;
  std::vector<std::uint8_t> v;
  if (first_hits.empty()) {
    v = cpu.checkBatch(q, r);
  } else {
    std::vector<PairHit> first(first_hits.size());
    v = cpu.checkBatch(q, first, r);
    for (std::size_t i = 0; i < first.size(); ++i) first_hits[i] = BatchHit{first[i], -1};
  }
  std::copy(v.begin(), v.end(), verdicts.begin());
}

}  // namespace manipcd::gpu::detail
