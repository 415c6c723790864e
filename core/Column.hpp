// The column type of the body and link stores: a std::vector whose storage starts on a
// 64-byte boundary (a cache line, an AVX-512 vector). With the default allocator a column
// starts wherever malloc puts it (16-byte aligned): then every full-width vector load of the
// kernels straddles two cache lines, and the speed of a run depended on the heap's history
// (integrate.Verlet 4.3 or 4.8 us per step at L(25,51) between two builds of the same code,
// 175 or 300 us at L(200,400); doc/performance.md). Same contents, same bits.
#pragma once
#include <cstddef>
#include <new>
#include <vector>

namespace mesolith {

template <class T>
struct CacheAligned {
    using value_type = T;
    static constexpr std::size_t kAlign = 64;
    CacheAligned() noexcept = default;
    template <class U>
    CacheAligned(const CacheAligned<U>&) noexcept {}
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kAlign)));
    }
    void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(kAlign)); }
    template <class U>
    bool operator==(const CacheAligned<U>&) const noexcept {
        return true;
    }
    template <class U>
    bool operator!=(const CacheAligned<U>&) const noexcept {
        return false;
    }
};

template <class T>
using Column = std::vector<T, CacheAligned<T>>;

}  // namespace mesolith
