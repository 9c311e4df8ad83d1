// PointSetQuery (layer 4): uploads, packing of the conservative boxes, one launch per call, the
// CPU answer (every point) when there is no device. Built with and without CUDA.
#include "manipcd/gpu/point_set_query.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numeric>

#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"

#if defined(MANIPCD_HAVE_CUDA)
#include <cuda_runtime_api.h>
#include <vector_functions.h>

#include "cuda_check.h"
#include "device_buffer.h"
#include "pair_launch.h"
#endif

namespace manipcd::gpu {

#if defined(MANIPCD_HAVE_CUDA)
namespace {

struct DeviceSets {
  detail::Stream stream;
  detail::DeviceBuffer<float> x, y, z;
  detail::DeviceBuffer<detail::PairItem> items;
  detail::PinnedBuffer<detail::PairItem> items_host;
  detail::DeviceBuffer<unsigned int> count;
  detail::PinnedBuffer<unsigned int> count_host{1};
  detail::PinnedBuffer<uint2> out;
  uint2* out_dev = nullptr;
};

/// Row k of the scaled box: axis_k / h'_k and -axis_k . c / h'_k, with h' = h + reach + pad.
detail::PairItem packItem(const BoxQuery& q, int begin, int count, int query) {
  detail::PairItem it{};
  float4* rows[3] = {&it.r0, &it.r1, &it.r2};
  for (int k = 0; k < 3; ++k) {
    const double h = q.h[k] + q.reach + PointSetQuery::kPad;
    const double w = -(q.axis[k][0] * q.c[0] + q.axis[k][1] * q.c[1] + q.axis[k][2] * q.c[2]);
    *rows[k] = make_float4(static_cast<float>(q.axis[k][0] / h), static_cast<float>(q.axis[k][1] / h),
                           static_cast<float>(q.axis[k][2] / h), static_cast<float>(w / h));
  }
  it.begin = begin;
  it.count = count;
  it.query = query;
  return it;
}

}  // namespace
#endif

namespace {
// The sets are uploaded as float: every coordinate must be a number first.
void requireFinite(const PointsSoA& points) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points.x[i]) || !std::isfinite(points.y[i]) || !std::isfinite(points.z[i]))
      fail("PointSetQuery", "point " + std::to_string(i) + " of the new set is not finite");
}

}  // namespace

struct PointSetQuery::Impl {
  std::vector<std::size_t> begin{0};  // prefix offsets of the sets in the concatenation
  std::vector<float> x, y, z;         // host copy of the concatenation (re-uploaded on add)
  std::string status;
  std::uint64_t tests = 0;
#if defined(MANIPCD_HAVE_CUDA)
  std::unique_ptr<DeviceSets> dev;
#endif

  void disable(const std::string& why) {
#if defined(MANIPCD_HAVE_CUDA)
    dev.reset();
#endif
    status = why;
    std::cerr << "manipcd: GPU point sets unavailable (" << why << "); the CPU tests every point\n";
  }

#if defined(MANIPCD_HAVE_CUDA)
  void upload() {
    DeviceSets& d = *dev;
    for (auto [dst, src] : {std::pair{&d.x, &x}, std::pair{&d.y, &y}, std::pair{&d.z, &z}}) {
      dst->resize(std::max<std::size_t>(1, src->size()));
      if (!src->empty())
        MANIPCD_CUDA_CHECK(cudaMemcpy(dst->get(), src->data(), src->size() * sizeof(float), cudaMemcpyHostToDevice));
    }
  }
  void launch(std::span<const BoxQuery> queries, std::vector<std::vector<std::int64_t>>& out);
#endif
  // After the host copy changed: the device gets it again, or the device is given up (the CPU
  // then tests every point).
  void resync() {
#if defined(MANIPCD_HAVE_CUDA)
    if (!dev) return;
    try {
      upload();
    } catch (const detail::GpuError& e) {
      disable(e.what());
    }
#endif
  }
};

PointSetQuery::PointSetQuery() : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!gpuAvailable(&why)) {
    impl_->status = why;  // no device is not a failure worth a warning: the caller asked gpuAvailable
    return;
  }
#if defined(MANIPCD_HAVE_CUDA)
  try {
    auto d = std::make_unique<DeviceSets>();
    d->count.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemset(d->count.get(), 0, sizeof(unsigned int)));
    d->out.resize(1u << 16);
    d->out_dev = d->out.device();
    impl_->dev = std::move(d);
    impl_->status = gpuDescription();
  } catch (const detail::GpuError& e) {
    impl_->disable(e.what());
  }
#endif
}

PointSetQuery::~PointSetQuery() = default;
PointSetQuery::PointSetQuery(PointSetQuery&&) noexcept = default;
PointSetQuery& PointSetQuery::operator=(PointSetQuery&&) noexcept = default;

bool PointSetQuery::usesGpu() const {
#if defined(MANIPCD_HAVE_CUDA)
  return impl_->dev != nullptr;
#else
  return false;
#endif
}
const std::string& PointSetQuery::status() const { return impl_->status; }
int PointSetQuery::numSets() const { return static_cast<int>(impl_->begin.size()) - 1; }
std::size_t PointSetQuery::setSize(int set) const {
  if (set < 0 || set >= numSets()) fail("PointSetQuery", "unknown point set " + std::to_string(set));
  return impl_->begin[set + 1] - impl_->begin[set];
}
std::uint64_t PointSetQuery::lastTests() const { return impl_->tests; }

void PointSetQuery::replacePointSet(int set, const PointsSoA& points) {
  Impl& m = *impl_;
  if (set < 0 || set >= numSets()) fail("PointSetQuery::replacePointSet", "unknown point set " + std::to_string(set));
  const std::size_t n = points.size();
  requireFinite(points);
  const std::size_t b = m.begin[static_cast<std::size_t>(set)], end = m.begin[static_cast<std::size_t>(set) + 1];
  if (m.x.size() - (end - b) + n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    fail("PointSetQuery", "more than 2^31 points in all");
  for (std::vector<float>* v : {&m.x, &m.y, &m.z}) {
    const std::vector<double>& src = v == &m.x ? points.x : v == &m.y ? points.y : points.z;
    std::vector<float> mid(n);
    std::transform(src.begin(), src.end(), mid.begin(), [](double d) { return static_cast<float>(d); });
    v->erase(v->begin() + static_cast<long>(b), v->begin() + static_cast<long>(end));
    v->insert(v->begin() + static_cast<long>(b), mid.begin(), mid.end());
  }
  const std::ptrdiff_t delta = static_cast<std::ptrdiff_t>(n) - static_cast<std::ptrdiff_t>(end - b);
  for (std::size_t k = static_cast<std::size_t>(set) + 1; k < m.begin.size(); ++k)
    m.begin[k] = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(m.begin[k]) + delta);
  m.resync();
}

int PointSetQuery::addPointSet(const PointsSoA& points) {
  Impl& m = *impl_;
  const std::size_t n = points.size();
  if (m.x.size() + n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    fail("PointSetQuery", "more than 2^31 points in all");
  requireFinite(points);
  for (std::size_t i = 0; i < n; ++i) {
    m.x.push_back(static_cast<float>(points.x[i]));
    m.y.push_back(static_cast<float>(points.y[i]));
    m.z.push_back(static_cast<float>(points.z[i]));
  }
  m.begin.push_back(m.x.size());
  m.resync();
  return numSets() - 1;
}

#if defined(MANIPCD_HAVE_CUDA)
void PointSetQuery::Impl::launch(std::span<const BoxQuery> queries,
                                 std::vector<std::vector<std::int64_t>>& out) {
  DeviceSets& d = *dev;
  std::vector<detail::PairItem> items;
  items.reserve(queries.size());
  int max_count = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const BoxQuery& q = queries[i];
    const int b = static_cast<int>(begin[q.set]);
    const int n = static_cast<int>(begin[q.set + 1] - begin[q.set]);
    if (n == 0) continue;
    items.push_back(packItem(q, b, n, static_cast<int>(i)));
    max_count = std::max(max_count, n);
  }
  if (items.empty()) return;
  if (d.items.size() < items.size()) {
    d.items.resize(items.size());
    d.items_host.resize(items.size());
  }
  std::copy(items.begin(), items.end(), d.items_host.get());
  cudaStream_t s = d.stream.get();
  MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.items.get(), d.items_host.get(), items.size() * sizeof(detail::PairItem),
                                     cudaMemcpyHostToDevice, s));
  // Accepted points land straight in mapped host memory; only the counter travels back. A chunk
  // whose list overflows the buffer is rerun once with room for all of it.
  auto runChunk = [&](std::size_t first, std::size_t n) {
    detail::CandidateLaunch a;
    a.items = d.items.get() + first;
    a.num_items = static_cast<int>(n);
    a.max_count = max_count;
    a.x = d.x.get();
    a.y = d.y.get();
    a.z = d.z.get();
    a.out = d.out_dev;
    a.capacity = static_cast<unsigned int>(d.out.size());
    a.count = d.count.get();
    MANIPCD_CUDA_CHECK(cudaMemsetAsync(d.count.get(), 0, sizeof(unsigned int), s));
    detail::launchCandidates(a, s);
    MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.count_host.get(), d.count.get(), sizeof(unsigned int),
                                       cudaMemcpyDeviceToHost, s));
    d.stream.sync();
    const unsigned int total = *d.count_host.get();
    if (total > a.capacity) {
      d.out.resize(static_cast<std::size_t>(total) + total / 4 + 1024);
      d.out_dev = d.out.device();
      return false;
    }
    for (unsigned int k = 0; k < total; ++k) {
      const uint2 e = d.out.get()[k];
      out[items[first + e.x].query].push_back(static_cast<std::int64_t>(e.y));
    }
    return true;
  };
  constexpr std::size_t kMaxItems = 65535;  // gridDim.y
  for (std::size_t first = 0; first < items.size(); first += kMaxItems) {
    const std::size_t n = std::min(kMaxItems, items.size() - first);
    if (!runChunk(first, n) && !runChunk(first, n))
      throw detail::GpuError(cudaErrorMemoryAllocation, "candidate list overflowed twice");
  }
  for (auto& v : out) std::sort(v.begin(), v.end());
}
#endif

void PointSetQuery::candidates(std::span<const BoxQuery> queries,
                               std::vector<std::vector<std::int64_t>>& out) const {
  Impl& m = *impl_;
  for (const BoxQuery& q : queries) {
    if (q.set < 0 || q.set >= numSets()) fail("PointSetQuery::candidates", "unknown point set " + std::to_string(q.set));
    if (!(q.reach >= 0.0) || !std::isfinite(q.reach)) fail("PointSetQuery::candidates", "reach must be finite and >= 0");
  }
  out.assign(queries.size(), {});
  m.tests = 0;
  for (const BoxQuery& q : queries) m.tests += setSize(q.set);
#if defined(MANIPCD_HAVE_CUDA)
  if (m.dev) {
    try {
      m.launch(queries, out);
      return;
    } catch (const detail::GpuError& e) {
      m.disable(e.what());
      out.assign(queries.size(), {});
    }
  }
#endif
  for (std::size_t i = 0; i < queries.size(); ++i) {
    out[i].resize(setSize(queries[i].set));
    std::iota(out[i].begin(), out[i].end(), std::int64_t{0});
  }
}

}  // namespace manipcd::gpu
