package org.flexarm;

/**
 * The adaptive outer loop and the motor servo (§5).
 *
 * <pre>
 * e = q − q_d,  e' = q_dot − q_d',  q_dot_r = q_d' − λ e,  q_ddot_r = q_d'' − λ e',  s = q_dot − q_dot_r
 * tau_s_d = J_hat q_ddot_r + b_hat q_dot_r − k_s s,   theta_d = q + tau_s_d / K
 * u = tau_s − k_pm (theta − theta_d) − k_dm (theta_dot − q_dot_r),   tau_s = K (theta − q)
 * </pre>
 *
 * <p>{@link #update} computes every signal at once and keeps them for the accessors, so the
 * integration loop allocates nothing. An instance is therefore not thread-safe.
 */
public final class Controller {
    private final double lambda;
    private final double kS;
    private final double kPm;
    private final double kDm;
    private final double stiffness;

    private double qDotR;
    private double qDdotR;
    private double s;
    private double elasticTorque;
    private double desiredElasticTorque;
    private double thetaD;
    private double u;

    /**
     * @param gains     the controller gains
     * @param stiffness the joint stiffness K, known to the controller
     */
    public Controller(Gains gains, double stiffness) {
        this.lambda = gains.lambda();
        this.kS = gains.kS();
        this.kPm = gains.kPm();
        this.kDm = gains.kDm();
        this.stiffness = stiffness;
    }

    /**
     * Computes the control signals for one instant.
     *
     * @param qD     q_d, desired link angle
     * @param qDotD  q_d'
     * @param qDdotD q_d''
     * @param q      link angle
     * @param qDot   link rate
     * @param theta  motor angle
     * @param thetaDot motor rate
     * @param jHat   link-inertia estimate
     * @param bHat   link-damping estimate
     * @return the motor torque u
     */
    public double update(double qD, double qDotD, double qDdotD, double q, double qDot,
                         double theta, double thetaDot, double jHat, double bHat) {
        double e = q - qD;
        double eDot = qDot - qDotD;
        qDotR = qDotD - lambda * e;
        qDdotR = qDdotD - lambda * eDot;
        s = qDot - qDotR;
        elasticTorque = stiffness * (theta - q);
        desiredElasticTorque = jHat * qDdotR + bHat * qDotR - kS * s;
        thetaD = q + desiredElasticTorque / stiffness;
        u = elasticTorque - kPm * (theta - thetaD) - kDm * (thetaDot - qDotR);
        return u;
    }

    /** Reference velocity q_dot_r of the last update. */
    public double qDotR() {
        return qDotR;
    }

    /** Reference acceleration q_ddot_r of the last update. */
    public double qDdotR() {
        return qDdotR;
    }

    /** Filtered tracking error s of the last update. */
    public double s() {
        return s;
    }

    /** Elastic torque tau_s = K (theta − q) of the last update. */
    public double elasticTorque() {
        return elasticTorque;
    }

    /** Desired elastic torque tau_s_d of the last update. */
    public double desiredElasticTorque() {
        return desiredElasticTorque;
    }

    /** Desired motor angle theta_d of the last update. */
    public double thetaD() {
        return thetaD;
    }

    /** Motor torque u of the last update. */
    public double u() {
        return u;
    }
}
