// The global operator new replacement behind CountAllocations, and its own check.
#include "alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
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
}  // namespace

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
