// The arm's step path never touches the heap: the allocations of a whole simulate_arm() do not
// depend on the number of steps (setup allocates; the loop does not), continuous and sampled with
// delay, saturation, disturbances, leakage, a safety limit, the physical-consistency projection and
// sensing (encoders; noise and filtered velocities when sampled);
// and one controller update (regressor + law) allocates nothing at all.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "flexarm/arm/arm_loop.hpp"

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

using flexarm::Scenario;

Scenario arm(double t_final, bool options) {
    Scenario sc;
    sc.plant.kind = "flexible_joint";
    sc.arm.urdf = std::string(FLEXARM_SPEC_DIR) + "/urdf/two_link_planar.urdf";
    sc.arm.stiffness = {800.0, 500.0};
    sc.arm.motor_inertia = {0.4, 0.2};
    sc.arm.joint_damping = {0.3, 0.2};
    sc.arm.initial_q = {0.3, -0.4};
    sc.arm.k_pm = {2000.0, 1200.0};
    sc.arm.k_dm = {40.0, 20.0};
    sc.arm.estimate_scale = 0.7;
    sc.sim.dt = 2e-4;
    sc.sim.t_final = t_final;
    if (options) {
        sc.controller.sample_period = 1e-3;
        sc.controller.delay_samples = 2;
        sc.actuator.max_torque = 40.0;
        sc.adaptation.leakage = 0.1;
        sc.disturbance.link.sine_amplitude = 0.05;
        sc.disturbance.link.sine_frequency = 2.0;
        sc.limits.max_velocity = 100.0;
        sc.arm.physical_consistency = "pseudo_inertia";
        sc.sensing.link_counts = 4096;
        sc.sensing.motor_counts = 4096;
        sc.sensing.link_noise = 1e-5;
        sc.sensing.velocity = "filtered_difference";
    }
    sc.validate();
    return sc;
}

long allocations_of_run(const Scenario& sc) {
    const flexarm::ArmLoopModel L(sc);
    const long before = g_allocations.load();
    const auto res = flexarm::simulate_arm(L);
    const long after = g_allocations.load();
    EXPECT_TRUE(res.summary.ok()) << res.summary.reason;
    return after - before;
}

TEST(ArmNoAlloc, ContinuousLoopAllocatesNothingPerStep) {
    allocations_of_run(arm(0.2, false));
    const long short_run = allocations_of_run(arm(0.2, false));
    EXPECT_EQ(allocations_of_run(arm(0.6, false)), short_run);
}

TEST(ArmNoAlloc, ContinuousLoopWithOptionsAllocatesNothingPerStep) {
    Scenario a = arm(0.2, true), b = arm(0.6, true);
    a.controller.sample_period = b.controller.sample_period = 0.0;
    a.controller.delay_samples = b.controller.delay_samples = 0;
    a.sensing.link_noise = b.sensing.link_noise = 0.0;  // noise and filtered velocities need sampling
    a.sensing.velocity = b.sensing.velocity = "exact";
    allocations_of_run(a);  // first run: one-time allocations (function-local statics) when the test runs alone
    const long short_run = allocations_of_run(a);
    EXPECT_EQ(allocations_of_run(b), short_run);
}

TEST(ArmNoAlloc, SampledLoopWithEveryOptionAllocatesNothingPerStep) {
    allocations_of_run(arm(0.2, true));
    const long short_run = allocations_of_run(arm(0.2, true));
    EXPECT_EQ(allocations_of_run(arm(0.6, true)), short_run);
}

TEST(ArmNoAlloc, OneControllerUpdateAllocatesNothing) {
    const flexarm::ArmLoopModel L(arm(0.2, false));
    flexarm::ArmLoopData d(L);
    Eigen::VectorXd X = L.initial;
    X[2] = 0.3;  // moving
    const auto r = flexarm::reference(L.reference, 0.1);
    flexarm::arm_control(L, d, r, X);
    const long before = g_allocations.load();
    for (int k = 0; k < 100; ++k) flexarm::arm_control(L, d, r, X);
    EXPECT_EQ(g_allocations.load(), before);
}

TEST(ArmNoAlloc, TheCounterCounts) {
    const long before = g_allocations.load();
    auto* v = new std::vector<double>(8);
    EXPECT_GT(g_allocations.load(), before);
    delete v;
}

}  // namespace
