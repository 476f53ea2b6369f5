#pragma once
// Counts heap allocations made by the current thread while a CountAllocations scope is alive
// (the global operator new replacement lives in test_alloc_counter.cpp). Used by the tests that
// check "no allocation per frame after warm-up".

#include <cstddef>

namespace mlpslam::test {

/// Allocations (operator new calls) by this thread since the scope began.
class CountAllocations {
public:
    CountAllocations();
    ~CountAllocations();
    CountAllocations(const CountAllocations&) = delete;
    CountAllocations& operator=(const CountAllocations&) = delete;
    [[nodiscard]] std::size_t count() const noexcept;

private:
    std::size_t start_;
};

}  // namespace mlpslam::test
