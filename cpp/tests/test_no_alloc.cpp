// The step path never touches the heap: count global operator new calls around rk4_step.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "common.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
    ++g_allocations;
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

TEST(NoAlloc, Rk4StepAndControllerDoNotAllocate) {
    const auto sc = flexarm::test::load_scenario("rich_excitation");
    flexarm::State<double> x{0.0, 0.0, 0.0, 0.0, sc.initial.J_hat, sc.initial.b_hat};
    flexarm::ControlOutput<double> c;
    const long before = g_allocations.load();
    for (int k = 0; k < 10000; ++k) x = flexarm::rk4_step<double>(sc, k * sc.sim.dt, x, sc.sim.dt, &c);
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0);
    EXPECT_TRUE(std::isfinite(x[0]));
    // The counter works: a vector allocates.
    std::vector<double>* v = new std::vector<double>(8);
    EXPECT_GT(g_allocations.load(), after);
    delete v;
}

}  // namespace
