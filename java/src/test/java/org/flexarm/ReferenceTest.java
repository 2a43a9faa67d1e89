package org.flexarm;

import org.junit.jupiter.api.Test;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;

class ReferenceTest {

    @Test
    void derivativesMatchFiniteDifferences() {
        Reference r = new Reference(new double[] {0.5, 0.2, 0.15}, new double[] {1.2, 0.4, 2.5},
                new double[] {0.0, 0.3, -1.0}, 0.1);
        double h = 1e-5;
        for (double t : new double[] {0.0, 0.37, 2.0, 11.5}) {
            Reference.Sample s = r.evaluate(t);
            assertEquals(r.position(t), s.q(), 0.0);
            double qd = (r.position(t + h) - r.position(t - h)) / (2 * h);
            double qdd = (r.evaluate(t + h).qDot() - r.evaluate(t - h).qDot()) / (2 * h);
            assertEquals(qd, s.qDot(), 1e-8);
            assertEquals(qdd, s.qDdot(), 1e-8);
        }
    }

    @Test
    void closedForm() {
        Reference r = new Reference(new double[] {0.5, 0.2}, new double[] {1.2, 0.4}, new double[0], 0.0);
        assertArrayEquals(new double[] {0.0, 0.0}, r.phases());
        double t = 0.7;
        Reference.Sample s = r.evaluate(t);
        assertEquals(0.5 * Math.sin(1.2 * t) + 0.2 * Math.sin(0.4 * t), s.q(), 1e-15);
        assertEquals(0.5 * 1.2 * Math.cos(1.2 * t) + 0.2 * 0.4 * Math.cos(0.4 * t), s.qDot(), 1e-15);
        assertEquals(-0.5 * 1.44 * Math.sin(1.2 * t) - 0.2 * 0.16 * Math.sin(0.4 * t), s.qDdot(), 1e-15);
    }

    @Test
    void constant() {
        Reference r = Reference.constant(0.5);
        assertEquals(new Reference.Sample(0.5, 0.0, 0.0), r.evaluate(3.0));
    }

    @Test
    void projection() {
        assertEquals(-1.0, Projection.apply(0.5, -1.0, 0.0, 1.0));
        assertEquals(1.0, Projection.apply(0.5, 1.0, 0.0, 1.0));
        assertEquals(0.0, Projection.apply(0.0, -1.0, 0.0, 1.0));
        assertEquals(1.0, Projection.apply(0.0, 1.0, 0.0, 1.0));
        assertEquals(0.0, Projection.apply(1.0, 1.0, 0.0, 1.0));
        assertEquals(-1.0, Projection.apply(1.0, -1.0, 0.0, 1.0));
        assertEquals(0.0, Projection.apply(-0.1, -1.0, 0.0, 1.0));
        assertEquals(0.0, Projection.apply(2.0, 1.0, 0.0, 1.0));
    }

    @Test
    void controllerSignals() {
        Controller c = new Controller(new Gains(3.0, 5.0, 120.0, 4.0), 40.0);
        double u = c.update(0.1, 0.2, -0.3, 0.05, 0.1, 0.07, 0.2, 0.18, 0.02);
        double e = 0.05 - 0.1;
        double eDot = 0.1 - 0.2;
        double qDotR = 0.2 - 3.0 * e;
        double qDdotR = -0.3 - 3.0 * eDot;
        double s = 0.1 - qDotR;
        double tauSd = 0.18 * qDdotR + 0.02 * qDotR - 5.0 * s;
        double thetaD = 0.05 + tauSd / 40.0;
        double tauS = 40.0 * (0.07 - 0.05);
        assertEquals(qDotR, c.qDotR(), 1e-15);
        assertEquals(qDdotR, c.qDdotR(), 1e-15);
        assertEquals(s, c.s(), 1e-15);
        assertEquals(tauSd, c.desiredElasticTorque(), 1e-15);
        assertEquals(thetaD, c.thetaD(), 1e-15);
        assertEquals(tauS, c.elasticTorque(), 1e-15);
        assertEquals(tauS - 120.0 * (0.07 - thetaD) - 4.0 * (0.2 - qDotR), u, 1e-13);
        assertEquals(u, c.u());
    }
}
