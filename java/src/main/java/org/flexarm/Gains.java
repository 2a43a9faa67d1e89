package org.flexarm;

/**
 * Controller gains (§5).
 *
 * @param lambda filtered-error bandwidth [1/s]: s = e' + lambda e, &gt; 0
 * @param kS     outer-loop gain on s [N·m·s/rad], &gt; 0
 * @param kPm    motor servo proportional gain [N·m/rad], &gt; 0
 * @param kDm    motor servo derivative gain [N·m·s/rad], &ge; 0
 */
public record Gains(double lambda, double kS, double kPm, double kDm) {

    public Gains {
        Checks.positive("controller.lambda", lambda);
        Checks.positive("controller.k_s", kS);
        Checks.positive("controller.k_pm", kPm);
        Checks.nonNegative("controller.k_dm", kDm);
    }
}
