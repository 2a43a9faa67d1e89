package org.flexarm;

import org.junit.jupiter.api.Test;

import java.util.ArrayList;
import java.util.List;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

/**
 * The unforced, undamped plant (u = 0) oscillates in its elastic mode at
 * omega_e = sqrt(K (1/J_m + 1/J_l)): the deflection theta − q crosses zero every half period.
 */
class NaturalFrequencyTest {

    /** The free plant as an ODE on [q, q_dot, theta, theta_dot]. */
    private static OdeSystem freePlant(PlantParameters p) {
        return new OdeSystem() {
            @Override
            public int dimension() {
                return 4;
            }

            @Override
            public void derivative(double t, double[] x, double[] dxdt) {
                dxdt[0] = x[1];
                dxdt[1] = Dynamics.linkAcceleration(p, x[0], x[1], x[2]);
                dxdt[2] = x[3];
                dxdt[3] = Dynamics.motorAcceleration(p, x[0], x[2], x[3], 0.0);
            }
        };
    }

    private static double measuredFrequency(PlantParameters p, double dt, double tEnd) {
        Rk4 rk4 = new Rk4(freePlant(p));
        double[] x = {0.0, 0.0, 0.01, 0.0};
        double[] next = new double[4];
        List<Double> crossings = new ArrayList<>();
        long n = Math.round(tEnd / dt);
        double prev = x[2] - x[0];
        for (long k = 0; k < n; k++) {
            rk4.rk4Step(k, dt, x, next);
            double d = next[2] - next[0];
            if (prev != 0.0 && Math.signum(d) != Math.signum(prev)) {
                double t0 = k * dt;
                crossings.add(t0 + dt * prev / (prev - d));
            }
            prev = d;
            System.arraycopy(next, 0, x, 0, 4);
        }
        assertTrue(crossings.size() >= 10, "too few zero crossings: " + crossings.size());
        double halfPeriod = (crossings.get(crossings.size() - 1) - crossings.get(0)) / (crossings.size() - 1);
        return Math.PI / halfPeriod;
    }

    @Test
    void benchmarkPlant() {
        PlantParameters p = new PlantParameters(0.35, 0.0, 0.05, 0.0, 40.0);
        double expected = Math.sqrt(40.0 * (1 / 0.05 + 1 / 0.35));
        assertEquals(expected, p.elasticFrequency(), 1e-12);
        double measured = measuredFrequency(p, 1e-4, 5.0);
        assertEquals(expected, measured, 1e-5 * expected, "omega_e");
    }

    @Test
    void heavyMotorAndSoftJoint() {
        for (PlantParameters p : List.of(new PlantParameters(0.35, 0.0, 0.2, 0.0, 40.0),
                new PlantParameters(0.35, 0.0, 0.05, 0.0, 10.0))) {
            double measured = measuredFrequency(p, 1e-4, 5.0);
            assertEquals(p.elasticFrequency(), measured, 1e-5 * p.elasticFrequency(), p.toString());
        }
        // The figures quoted in spec/scenarios: 30.2 rad/s for the benchmark, 15.1 for K = 10.
        // (heavy_motor.toml quotes 15.6 rad/s for J_m = 0.2, but the formula gives 17.7 rad/s.)
        assertEquals(30.2, new PlantParameters(0.35, 0.08, 0.05, 0.03, 40.0).elasticFrequency(), 0.05);
        assertEquals(17.7, new PlantParameters(0.35, 0.08, 0.2, 0.03, 40.0).elasticFrequency(), 0.05);
        assertEquals(15.1, new PlantParameters(0.35, 0.08, 0.05, 0.03, 10.0).elasticFrequency(), 0.05);
    }
}
