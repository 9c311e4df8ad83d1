// PointSetQuery (layer 4): the sets in their frames, packing of the classification boxes, one
// ordered compaction per call (contact_launch.h), the CPU answer (every point, as band) when
// there is no device. Built with and without CUDA.
#include "manipcd/gpu/point_set_query.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>

#include "contact_classify.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"

#if defined(MANIPCD_HAVE_CUDA)
#include <cuda_runtime_api.h>

#include "contact_launch.h"
#include "cuda_check.h"
#include "device_buffer.h"
#endif

namespace manipcd::gpu {

// The kernels write RawRecord, the caller reads PointRecord: the same bytes.
static_assert(sizeof(PointRecord) == sizeof(detail::RawRecord) &&
              alignof(PointRecord) == alignof(detail::RawRecord));
static_assert(offsetof(PointRecord, bits) == offsetof(detail::RawRecord, bits) &&
              offsetof(PointRecord, slack) == offsetof(detail::RawRecord, slack));

#if defined(MANIPCD_HAVE_CUDA)
namespace {

struct DeviceSets {
  detail::Stream stream;
  detail::DeviceBuffer<float> x, y, z;
  // One upload per launch: the items, then their first tiles.
  detail::PinnedBuffer<unsigned char> stage;
  detail::DeviceBuffer<unsigned char> stage_dev;
  detail::DeviceBuffer<std::uint32_t> tile_count, tile_offset;
  detail::DeviceBuffer<unsigned char> scan_temp;
  // Mapped page-locked memory the write kernel fills: the records and the header.
  detail::PinnedBuffer<detail::RawRecord> records;
  detail::RawRecord* records_dev = nullptr;
  detail::PinnedBuffer<std::uint32_t> header;
  std::uint32_t* header_dev = nullptr;
  // The one-pass variant's tile states and counter (contact_launch.h).
  bool one_pass = true;
  detail::DeviceBuffer<unsigned long long> tile_state;
  detail::DeviceBuffer<std::uint32_t> tile_counter;
  std::uint32_t epoch = 0;
};

// MANIPCD_GPU_CLASSIFY=three-step selects the three-launch classification (count, CUB scan,
// write) instead of the one-pass kernel: the benchmark times both, the device tests check both.
bool onePassWanted() {
  const char* v = std::getenv("MANIPCD_GPU_CLASSIFY");
  return !(v && std::string(v) == "three-step");
}

template <typename T>
void growDevice(detail::DeviceBuffer<T>& b, std::size_t n) {
  if (b.size() < n) b.resize(std::max(n, b.size() + b.size() / 2));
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

detail::SetFrame frameOf(const PointsSoA& p) {
  return detail::frameOf(p.x.data(), p.y.data(), p.z.data(), p.size());
}

// The float form of the set in frame f, into [dst, dst + n) of each coordinate array.
void convert(const PointsSoA& p, const detail::SetFrame& f, float* x, float* y, float* z) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    x[i] = detail::toFrame(p.x[i], f.origin[0]);
    y[i] = detail::toFrame(p.y[i], f.origin[1]);
    z[i] = detail::toFrame(p.z[i], f.origin[2]);
  }
}

}  // namespace

struct PointSetQuery::Impl {
  std::vector<std::size_t> begin{0};  // prefix offsets of the sets in the concatenation
  std::vector<detail::SetFrame> frames;
  std::vector<float> x, y, z;  // host copy of the concatenation, each set in its frame
  std::string status;
  std::uint64_t tests = 0;
  std::vector<PointRecord> cpu_records;  // the CPU answer
  PointClassification scratch;           // candidates()'s classification
#if defined(MANIPCD_HAVE_CUDA)
  std::unique_ptr<DeviceSets> dev;
  std::vector<detail::ClassifyItem> items;
  std::vector<int> item_query;
  std::vector<std::pair<std::size_t, std::size_t>> item_range;  // each item's records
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
    detail::uploadVector(dev->x, x);
    detail::uploadVector(dev->y, y);
    detail::uploadVector(dev->z, z);
  }
  void launch(std::span<const BoxQuery> queries, PointClassification& out);
  /// Items [first, last) with their first tiles, copied to the device; returns the tiles.
  int stageChunk(std::size_t first, std::size_t last);
  /// Items [first, last) in one launch, their records from records[base]; returns the records
  /// written and sets each item's range in item_range.
  std::size_t launchChunk(std::size_t first, std::size_t last, std::size_t base);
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
    impl_->status =
        why;  // no device is not a failure worth a warning: the caller asked gpuAvailable
    return;
  }
#if defined(MANIPCD_HAVE_CUDA)
  try {
    auto d = std::make_unique<DeviceSets>();
    d->records.resize(1u << 16);
    d->records_dev = d->records.device();
    d->header.resize(1024);
    d->header_dev = d->header.device();
    d->one_pass = onePassWanted();
    d->tile_counter.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemset(d->tile_counter.get(), 0, sizeof(std::uint32_t)));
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
  if (set < 0 || set >= numSets())
    fail("PointSetQuery", "unknown point set " + std::to_string(set));
  return impl_->begin[set + 1] - impl_->begin[set];
}
std::uint64_t PointSetQuery::lastTests() const { return impl_->tests; }

void PointSetQuery::replacePointSet(int set, const PointsSoA& points) {
  Impl& m = *impl_;
  if (set < 0 || set >= numSets())
    fail("PointSetQuery::replacePointSet", "unknown point set " + std::to_string(set));
  const std::size_t n = points.size();
  requireFinite(points);
  const std::size_t s = static_cast<std::size_t>(set);
  const std::size_t b = m.begin[s], end = m.begin[s + 1];
  if (m.x.size() - (end - b) + n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    fail("PointSetQuery", "more than 2^31 points in all");
  m.frames[s] = frameOf(points);
  std::vector<float> mid[3];
  for (std::vector<float>& v : mid) v.resize(n);
  convert(points, m.frames[s], mid[0].data(), mid[1].data(), mid[2].data());
  std::vector<float>* all[3] = {&m.x, &m.y, &m.z};
  for (int j = 0; j < 3; ++j) {
    std::vector<float>& v = *all[j];
    v.erase(v.begin() + static_cast<long>(b), v.begin() + static_cast<long>(end));
    v.insert(v.begin() + static_cast<long>(b), mid[j].begin(), mid[j].end());
  }
  const std::ptrdiff_t delta =
      static_cast<std::ptrdiff_t>(n) - static_cast<std::ptrdiff_t>(end - b);
  for (std::size_t k = s + 1; k < m.begin.size(); ++k)
    m.begin[k] = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(m.begin[k]) + delta);
  m.resync();
}

int PointSetQuery::addPointSet(const PointsSoA& points) {
  Impl& m = *impl_;
  const std::size_t n = points.size();
  if (m.x.size() + n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    fail("PointSetQuery", "more than 2^31 points in all");
  requireFinite(points);
  m.frames.push_back(frameOf(points));
  const std::size_t b = m.x.size();
  for (std::vector<float>* v : {&m.x, &m.y, &m.z}) v->resize(b + n);
  convert(points, m.frames.back(), m.x.data() + b, m.y.data() + b, m.z.data() + b);
  m.begin.push_back(m.x.size());
  m.resync();
  return numSets() - 1;
}

#if defined(MANIPCD_HAVE_CUDA)
int PointSetQuery::Impl::stageChunk(std::size_t first, std::size_t last) {
  using T = detail::ClassifyTuning;
  DeviceSets& d = *dev;
  const int n_items = static_cast<int>(last - first);
  int tiles = 0;
  for (std::size_t i = first; i < last; ++i) {
    items[i].first_tile = tiles;
    tiles += (items[i].count + T::kTilePoints - 1) / T::kTilePoints;
  }
  const std::size_t item_bytes = static_cast<std::size_t>(n_items) * sizeof(detail::ClassifyItem);
  const std::size_t stage_bytes = item_bytes + static_cast<std::size_t>(n_items) * sizeof(int);
  if (d.stage.size() < stage_bytes) d.stage.resize(stage_bytes + stage_bytes / 2);
  growDevice(d.stage_dev, stage_bytes);
  std::memcpy(d.stage.get(), items.data() + first, item_bytes);
  int* first_tile = reinterpret_cast<int*>(d.stage.get() + item_bytes);
  for (int i = 0; i < n_items; ++i)
    first_tile[i] = items[first + static_cast<std::size_t>(i)].first_tile;
  MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.stage_dev.get(), d.stage.get(), stage_bytes,
                                     cudaMemcpyHostToDevice, d.stream.get()));
  return tiles;
}

std::size_t PointSetQuery::Impl::launchChunk(std::size_t first, std::size_t last,
                                             std::size_t base) {
  DeviceSets& d = *dev;
  const int n_items = static_cast<int>(last - first);
  const int tiles = stageChunk(first, last);
  const std::size_t item_bytes = static_cast<std::size_t>(n_items) * sizeof(detail::ClassifyItem);
  if (d.one_pass) {
    if (d.tile_state.size() < static_cast<std::size_t>(tiles) || d.epoch + 1 >= (1u << 30)) {
      // Fresh memory may hold anything, an old epoch wraps: clear (no state is then current).
      growDevice(d.tile_state, static_cast<std::size_t>(tiles));
      MANIPCD_CUDA_CHECK(
          cudaMemsetAsync(d.tile_state.get(), 0, d.tile_state.bytes(), d.stream.get()));
      d.epoch = 0;
    }
  } else {
    growDevice(d.tile_count, static_cast<std::size_t>(tiles));
    growDevice(d.tile_offset, static_cast<std::size_t>(tiles));
    growDevice(d.scan_temp, detail::classifyScanBytes(tiles));
  }
  if (d.header.size() < static_cast<std::size_t>(n_items) + 2) {
    d.header.resize(static_cast<std::size_t>(n_items) + 2 + n_items / 2);
    d.header_dev = d.header.device();
  }
  cudaStream_t s = d.stream.get();
  detail::ClassifyLaunch a;
  a.items = reinterpret_cast<const detail::ClassifyItem*>(d.stage_dev.get());
  a.item_first_tile = reinterpret_cast<const int*>(d.stage_dev.get() + item_bytes);
  a.num_items = n_items;
  a.num_tiles = tiles;
  a.x = d.x.get();
  a.y = d.y.get();
  a.z = d.z.get();
  a.tile_count = d.tile_count.get();
  a.tile_offset = d.tile_offset.get();
  a.scan_temp = d.scan_temp.get();
  a.scan_temp_bytes = d.scan_temp.size();
  a.header = d.header_dev;
  a.tile_state = d.tile_state.get();
  a.tile_counter = d.tile_counter.get();
  auto write = [&] {
    a.out = d.records_dev + base;
    a.capacity =
        static_cast<std::uint32_t>(std::min<std::size_t>(d.records.size() - base, UINT32_MAX));
    if (d.one_pass) {
      a.epoch = ++d.epoch;
      detail::launchClassifyOnePass(a, s);
    } else {
      detail::launchClassifyWrite(a, s);
    }
    d.stream.sync();
    return static_cast<std::size_t>(d.header.get()[0]);
  };
  if (!d.one_pass) detail::launchClassifyCount(a, s);
  std::size_t total = write();
  if (base + total > d.records.size()) {
    // Too many records for the buffer: grow it (keeping the earlier chunks' records) and write
    // again (three steps: the counts and offsets are still on the device; one pass: all again).
    std::vector<detail::RawRecord> keep(d.records.get(), d.records.get() + base);
    d.records.resize(base + total + total / 4 + 4096);
    std::copy(keep.begin(), keep.end(), d.records.get());
    d.records_dev = d.records.device();
    total = write();
  }
  const std::uint32_t* h = d.header.get();
  for (int i = 0; i < n_items; ++i)
    item_range[first + static_cast<std::size_t>(i)] = {base + h[1 + i], base + h[2 + i]};
  return total;
}

void PointSetQuery::Impl::launch(std::span<const BoxQuery> queries, PointClassification& out) {
  items.clear();
  item_query.clear();
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const BoxQuery& q = queries[i];
    const std::size_t set = static_cast<std::size_t>(q.set);
    const detail::ClassifyBox box =
        detail::packClassifyBox(q.c, q.axis, q.h, q.reach, frames[set], &out.slack_tol[i]);
    const std::size_t n = begin[set + 1] - begin[set];
    if (n == 0) continue;
    detail::ClassifyItem it{};
    it.box = box;
    it.begin = static_cast<int>(begin[set]);
    it.count = static_cast<int>(n);
    items.push_back(it);
    item_query.push_back(static_cast<int>(i));
  }
  std::size_t total = 0;
  item_range.assign(items.size(), {0, 0});
  // Chunks of at most kMaxLaunchPoints tests (one chunk unless the call is huge).
  for (std::size_t first = 0; first < items.size();) {
    std::size_t last = first;
    std::int64_t points = 0;
    while (last < items.size() && (last == first || points + items[last].count <=
                                                        detail::ClassifyTuning::kMaxLaunchPoints))
      points += items[last++].count;
    total += launchChunk(first, last, total);
    first = last;
  }
  // Queries without an item (an empty set) get an empty range where they stand.
  std::size_t pos = 0, k = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    out.begin[i] = pos;
    if (k < items.size() && static_cast<std::size_t>(item_query[k]) == i)
      pos = item_range[k++].second;
  }
  out.begin[queries.size()] = pos;
  out.all = {reinterpret_cast<const PointRecord*>(dev->records.get()), total};
}
#endif

void PointSetQuery::classify(std::span<const BoxQuery> queries, PointClassification& out) const {
  Impl& m = *impl_;
  for (const BoxQuery& q : queries) {
    if (q.set < 0 || q.set >= numSets())
      fail("PointSetQuery::classify", "unknown point set " + std::to_string(q.set));
    if (!(q.reach >= 0.0) || !std::isfinite(q.reach))
      fail("PointSetQuery::classify", "reach must be finite and >= 0");
  }
  m.tests = 0;
  for (const BoxQuery& q : queries) m.tests += setSize(q.set);
  out.begin.assign(queries.size() + 1, 0);
  out.slack_tol.assign(queries.size(), std::numeric_limits<double>::infinity());
#if defined(MANIPCD_HAVE_CUDA)
  if (m.dev) {
    try {
      m.launch(queries, out);
      return;
    } catch (const detail::GpuError& e) {
      m.disable(e.what());
      out.slack_tol.assign(queries.size(), std::numeric_limits<double>::infinity());
    }
  }
#endif
  std::size_t total = 0;
  for (const BoxQuery& q : queries) total += setSize(q.set);
  m.cpu_records.resize(total);
  std::size_t pos = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    out.begin[i] = pos;
    const std::size_t n = setSize(queries[i].set);
    for (std::size_t p = 0; p < n; ++p) {
      PointRecord& r = m.cpu_records[pos++];
      r.bits = static_cast<std::uint32_t>(p) | detail::kBandBit;
      r.slack = 0.0f;
    }
  }
  out.begin[queries.size()] = pos;
  out.all = m.cpu_records;
}

void PointSetQuery::candidates(std::span<const BoxQuery> queries,
                               std::vector<std::vector<std::int64_t>>& out) const {
  PointClassification& c = impl_->scratch;
  classify(queries, c);
  out.resize(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    out[i].clear();
    for (const PointRecord& r : c.records(i)) out[i].push_back(r.point());
  }
}

}  // namespace manipcd::gpu
