package org.flexarm;

import org.junit.jupiter.api.Test;

import java.util.List;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

/** The integrator converges with order four on a smooth run of the closed loop. */
class Rk4ConvergenceTest {

    private static double[] finalState(double dt) {
        Scenario sc = ScenarioLoader.benchmark(List.of("sim.t_final=1", "sim.dt=" + dt));
        Trace trace = Simulator.simulate(sc);
        assertEquals(Status.OK, trace.status());
        int last = trace.size() - 1;
        assertEquals(1.0, trace.value(Trace.Column.T, last), 1e-12);
        return new double[] {
            trace.value(Trace.Column.Q, last), trace.value(Trace.Column.Q_DOT, last),
            trace.value(Trace.Column.THETA, last), trace.value(Trace.Column.THETA_DOT, last),
            trace.value(Trace.Column.J_HAT, last), trace.value(Trace.Column.B_HAT, last),
        };
    }

    @Test
    void fourthOrder() {
        double[] dts = {1e-3, 5e-4, 2.5e-4, 1.25e-4};
        double[] reference = finalState(dts[dts.length - 1] / 16);
        double[] logDt = new double[dts.length];
        double[] logErr = new double[dts.length];
        StringBuilder report = new StringBuilder();
        for (int i = 0; i < dts.length; i++) {
            double[] x = finalState(dts[i]);
            double err = 0.0;
            for (int j = 0; j < x.length; j++) {
                err = Math.max(err, Math.abs(x[j] - reference[j]));
            }
            logDt[i] = Math.log(dts[i]);
            logErr[i] = Math.log(err);
            report.append(String.format("dt=%.4g err=%.3e%n", dts[i], err));
        }
        double slope = slope(logDt, logErr);
        report.append("slope=").append(slope);
        assertTrue(slope >= 3.7 && slope <= 4.3, report.toString());
    }

    /** Least-squares slope of y against x. */
    static double slope(double[] x, double[] y) {
        double mx = 0;
        double my = 0;
        for (int i = 0; i < x.length; i++) {
            mx += x[i];
            my += y[i];
        }
        mx /= x.length;
        my /= y.length;
        double sxy = 0;
        double sxx = 0;
        for (int i = 0; i < x.length; i++) {
            sxy += (x[i] - mx) * (y[i] - my);
            sxx += (x[i] - mx) * (x[i] - mx);
        }
        return sxy / sxx;
    }
}
