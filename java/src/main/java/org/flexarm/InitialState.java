package org.flexarm;

/**
 * The state at t = 0.
 *
 * @param q        link angle [rad]
 * @param qDot     link rate [rad/s]
 * @param theta    motor angle [rad]
 * @param thetaDot motor rate [rad/s]
 * @param jHat     initial link-inertia estimate [kg·m²]
 * @param bHat     initial link-damping estimate [N·m·s/rad]
 */
public record InitialState(double q, double qDot, double theta, double thetaDot, double jHat, double bHat) {

    public InitialState {
        Checks.finiteAll("initial.state", new double[] {q, qDot, theta, thetaDot});
        Checks.finite("initial.J_hat", jHat);
        Checks.finite("initial.b_hat", bHat);
    }

    /** The full state vector x = [q, q_dot, theta, theta_dot, J_hat, b_hat]. */
    public double[] toStateVector() {
        return new double[] {q, qDot, theta, thetaDot, jHat, bHat};
    }
}
