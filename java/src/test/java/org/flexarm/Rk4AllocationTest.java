package org.flexarm;

import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;

import java.lang.management.ManagementFactory;
import java.lang.management.ThreadMXBean;

import static org.junit.jupiter.api.Assertions.assertTrue;

/** An RK4 step of the closed loop allocates nothing (HotSpot's per-thread allocation counter). */
class Rk4AllocationTest {

    @Test
    void stepsDoNotAllocate() {
        ThreadMXBean bean = ManagementFactory.getThreadMXBean();
        Assumptions.assumeTrue(bean instanceof com.sun.management.ThreadMXBean);
        com.sun.management.ThreadMXBean hotspot = (com.sun.management.ThreadMXBean) bean;
        Assumptions.assumeTrue(hotspot.isThreadAllocatedMemorySupported() && hotspot.isThreadAllocatedMemoryEnabled());

        Scenario sc = ScenarioLoader.benchmark();
        Rk4 rk4 = new Rk4(new Dynamics(sc));
        double[] x = sc.initial().toStateVector();
        double[] next = new double[Dynamics.DIMENSION];
        double dt = sc.sim().dt();
        for (int k = 0; k < 24_000; k++) {
            rk4.rk4Step(k, dt, x, next);
            System.arraycopy(next, 0, x, 0, next.length);
        }
        long tid = Thread.currentThread().getId();
        long before = hotspot.getThreadAllocatedBytes(tid);
        for (int k = 0; k < 24_000; k++) {
            rk4.rk4Step(k, dt, x, next);
            System.arraycopy(next, 0, x, 0, next.length);
        }
        long allocated = hotspot.getThreadAllocatedBytes(tid) - before;
        assertTrue(allocated < 4096, "24,000 steps allocated " + allocated + " bytes");
    }
}
