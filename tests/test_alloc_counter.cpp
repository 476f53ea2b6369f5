// The global operator new replacement behind CountAllocations, and its own check.
#include "alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <stdlib.h>
#include <new>
#include <vector>

namespace {
thread_local std::size_t g_allocations = 0;
thread_local int g_counting = 0;

void* allocate(std::size_t size) {
    if (g_counting > 0) ++g_allocations;
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
void* allocate_aligned(std::size_t size, std::size_t alignment) {
    if (g_counting > 0) ++g_allocations;
    void* p = nullptr;
    if (alignment < sizeof(void*)) alignment = sizeof(void*);
    if (posix_memalign(&p, alignment, size == 0 ? 1 : size) == 0) return p;
    throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size, std::align_val_t a) { return allocate_aligned(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocate_aligned(size, static_cast<std::size_t>(a)); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
// Every form of operator new and delete is replaced, so that all of them agree on malloc/free
// (a sanitizer reports a mismatch otherwise, e.g. a nothrow new freed by the plain delete).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    try {
        return allocate(size);
    } catch (...) {
        return nullptr;
    }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
    try {
        return allocate(size);
    } catch (...) {
        return nullptr;
    }
}
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
    try {
        return allocate_aligned(size, static_cast<std::size_t>(a));
    } catch (...) {
        return nullptr;
    }
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
    try {
        return allocate_aligned(size, static_cast<std::size_t>(a));
    } catch (...) {
        return nullptr;
    }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace mlpslam::test {
CountAllocations::CountAllocations() : start_(g_allocations) { ++g_counting; }
CountAllocations::~CountAllocations() { --g_counting; }
std::size_t CountAllocations::count() const noexcept { return g_allocations - start_; }
}  // namespace mlpslam::test

TEST_CASE("CountAllocations counts this thread's allocations inside its scope", "[test-support]") {
    std::vector<int> warm;
    warm.reserve(16);
    mlpslam::test::CountAllocations scope;
    warm.push_back(1);  // within capacity: no allocation
    CHECK(scope.count() == 0);
    std::vector<int> fresh(100);
    CHECK(scope.count() == 1);
}
