package org.flexarm;

/**
 * Runs a scenario on the canonical grid: exactly N RK4 steps from t_0 = 0 to t_N = N·dt, each
 * followed by the stopping checks (non-finite state, then the deflection limit).
 */
public final class Simulator {
    private Simulator() {
    }

    /** Simulates the scenario and returns its trace (which also gives the summary). */
    public static Trace simulate(Scenario scenario) {
        SimSettings sim = scenario.sim();
        int n = sim.steps();
        double dt = sim.dt();
        double limit = sim.maxDeflection();
        boolean limited = sim.hasDeflectionLimit();
        Dynamics dynamics = new Dynamics(scenario);
        Rk4 rk4 = new Rk4(dynamics);
        double[] x = scenario.initial().toStateVector();
        double[] next = new double[Dynamics.DIMENSION];
        Trace.Builder trace = new Trace.Builder(n + 1);
        trace.add(0.0, x, dynamics.desiredPosition(0.0));

        Status status = Status.OK;
        double stopTime = n * dt;
        for (int k = 0; k < n; k++) {
            rk4.rk4Step(k, dt, x, next);
            double tNext = (k + 1) * dt;
            if (!allFinite(next)) {
                status = Status.DIVERGED;
                stopTime = tNext;
                break;
            }
            if (limited && Math.abs(next[Dynamics.THETA] - next[Dynamics.Q]) > limit) {
                status = Status.DEFLECTION_LIMIT;
                stopTime = tNext;
                break;
            }
            double[] swap = x;
            x = next;
            next = swap;
            trace.add(tNext, x, dynamics.desiredPosition(tNext));
        }
        return trace.build(status, stopTime);
    }

    private static boolean allFinite(double[] x) {
        for (double v : x) {
            if (!Double.isFinite(v)) {
                return false;
            }
        }
        return true;
    }
}
