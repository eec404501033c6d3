#pragma once
// An allocator for large arrays read or built in one go (a cached model's pair table, the
// bytes of its file): from 2 MiB on, memory is mapped 2 MiB-aligned and advised for
// transparent huge pages, so 16 MiB costs 8 page faults instead of 4096. On a virtual machine
// a page fault is expensive, and fresh memory was most of the time of reading a cached model.
// Smaller arrays come from operator new. Where the kernel gives no huge pages (THP "never"),
// the mapping is ordinary memory.

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <string_view>
#include <utility>

namespace tofnav {

inline constexpr std::size_t kHugePage = std::size_t(2) << 20;

/// `bytes` (rounded up to whole huge pages) of zeroed memory, 2 MiB-aligned; nullptr when
/// the system has none.
inline void* map_huge(std::size_t bytes) {
  const std::size_t size = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* raw =
      ::mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + kHugePage - 1) / kHugePage * kHugePage;
  // The unaligned head and tail go back at once: what stays is exactly [aligned, +size).
  if (aligned > start) ::munmap(raw, aligned - start);
  const std::uintptr_t end = start + size + kHugePage;
  if (end > aligned + size) ::munmap(reinterpret_cast<void*>(aligned + size), end - aligned - size);
  void* p = reinterpret_cast<void*>(aligned);
  ::madvise(p, size, MADV_HUGEPAGE);  // advice only: without THP the memory is still good
  return p;
}

/// Gives back what map_huge(bytes) returned.
inline void unmap_huge(void* p, std::size_t bytes) {
  if (p != nullptr) ::munmap(p, (bytes + kHugePage - 1) / kHugePage * kHugePage);
}

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: rebinding is implicit

  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
    void* p = map_huge(bytes);
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) {
      ::operator delete(p);
    } else {
      unmap_huge(p, bytes);
    }
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

/// A fixed number of bytes in huge-page memory (zeroed), e.g. a whole file read at once;
/// data() is nullptr when the system had no memory.
class HugeBytes {
 public:
  explicit HugeBytes(std::size_t size)
      : data_(static_cast<char*>(map_huge(size > 0 ? size : 1))), size_(size), mapped_(size) {}
  ~HugeBytes() { unmap_huge(data_, mapped_ > 0 ? mapped_ : 1); }
  HugeBytes(HugeBytes&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), size_(o.size_), mapped_(o.mapped_) {}
  HugeBytes(const HugeBytes&) = delete;
  HugeBytes& operator=(const HugeBytes&) = delete;
  HugeBytes& operator=(HugeBytes&&) = delete;
  char* data() const { return data_; }
  std::size_t size() const { return size_; }
  /// Only the first `n` bytes are the content (a file that came out shorter than announced).
  void shrink(std::size_t n) { size_ = n < size_ ? n : size_; }
  std::string_view view() const { return {data_, data_ ? size_ : 0}; }

 private:
  char* data_ = nullptr;
  std::size_t size_ = 0, mapped_ = 0;
};

}  // namespace tofnav
