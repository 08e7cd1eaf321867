// src/ident/large_buffer.hpp — the readers' large per-row arrays on huge pages.
//
// A 10^6-row log is read into ~40 arrays of 8-32 MB each (csv_table.cpp's
// columns, column_map.cpp's time and FlightData series), every one touched
// once, in order.
// With 4 KiB pages that is ~90 000 page faults a read, and on the project's
// virtual machines a fault is expensive: `perf` put 26 % of
// BM_CsvLogThroughColumnMap's samples in the hypervisor's interrupt
// enabling of the fault path (docs/identification.md, "Reading speed").
// Linux's transparent huge pages are enabled "madvise" by default on
// Debian: an array advised MADV_HUGEPAGE before its first touch faults once
// per 2 MiB instead of once per 4 KiB. Only the 2 MiB-aligned interior of
// the allocation is advised (the rest keeps 4 KiB pages); the last huge
// page may commit up to 2 MiB beyond the data touched, so an array costs at
// most one 2 MiB page more. Nothing is advised below kHugePageMinBytes
// (small logs keep the allocator's usual pages). Where the
// kernel has no THP (or another OS) the call does nothing, and so does a
// failed madvise: it is advice, not a requirement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace liedyn::ident::internal {

/// Arrays below this size are not advised: they span at most one aligned
/// huge page, so advising saves little and may cost a 2 MiB page. Two huge
/// pages, so that a 10^6-row column of doubles (8 MB) is advised.
inline constexpr std::size_t kHugePageMinBytes = std::size_t{4} << 20;  // 4 MiB
/// The x86-64 (and arm64 4 KiB-granule) transparent huge page size.
inline constexpr std::uintptr_t kHugePageBytes = std::uintptr_t{2} << 20;  // 2 MiB

inline void adviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes < kHugePageMinBytes) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHugePageBytes - 1);
  if (last > first) (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

/// v.reserve(n), with the new storage advised before anything touches it.
template <typename T>
void reserveLarge(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

/// v.resize(n) (values initialised) into storage advised first.
template <typename T>
void resizeLarge(std::vector<T>& v, std::size_t n) {
  reserveLarge(v, n);
  v.resize(n);
}

}  // namespace liedyn::ident::internal
