package org.flexarm;

/**
 * Classical fourth-order Runge–Kutta on the canonical grid t_k = k·dt. The stage arrays are
 * allocated once, so a step allocates nothing. An instance is not thread-safe.
 */
public final class Rk4 {
    private final OdeSystem system;
    private final int n;
    private final double[] k1;
    private final double[] k2;
    private final double[] k3;
    private final double[] k4;
    private final double[] stage;

    public Rk4(OdeSystem system) {
        this.system = system;
        this.n = system.dimension();
        this.k1 = new double[n];
        this.k2 = new double[n];
        this.k3 = new double[n];
        this.k4 = new double[n];
        this.stage = new double[n];
    }

    /**
     * Step k of the canonical grid, from t_k = k·dt to t_(k+1); the time is computed from k,
     * never accumulated.
     *
     * @param k   step index, 0 &le; k &lt; N
     * @param dt  step
     * @param x   state at t_k (not modified unless it is {@code out})
     * @param out receives the state at t_(k+1), constrained by the system; may be {@code x}
     */
    public void rk4Step(long k, double dt, double[] x, double[] out) {
        step(k * dt, dt, x, out);
    }

    /**
     * One classical RK4 step from time t, followed by {@link OdeSystem#constrain}.
     *
     * @param out receives x(t + dt); may be the same array as x
     */
    public void step(double t, double dt, double[] x, double[] out) {
        double half = 0.5 * dt;
        system.derivative(t, x, k1);
        for (int i = 0; i < n; i++) {
            stage[i] = x[i] + half * k1[i];
        }
        double tHalf = t + half;
        system.derivative(tHalf, stage, k2);
        for (int i = 0; i < n; i++) {
            stage[i] = x[i] + half * k2[i];
        }
        system.derivative(tHalf, stage, k3);
        for (int i = 0; i < n; i++) {
            stage[i] = x[i] + dt * k3[i];
        }
        system.derivative(t + dt, stage, k4);
        double sixth = dt / 6.0;
        for (int i = 0; i < n; i++) {
            out[i] = x[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        system.constrain(out);
    }
}
