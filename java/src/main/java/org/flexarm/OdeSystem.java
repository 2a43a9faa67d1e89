package org.flexarm;

/** A first-order system x' = f(t, x) for {@link Rk4}. */
public interface OdeSystem {

    /** The number of state entries. */
    int dimension();

    /** Writes f(t, x) into dxdt; must not allocate in a hot loop. */
    void derivative(double t, double[] x, double[] dxdt);

    /** Applied to the state after every full step (e.g. clamping estimates); no-op by default. */
    default void constrain(double[] x) {
    }
}
