package org.flexarm;

/**
 * The true one-joint elastic plant (§4).
 *
 * @param linkInertia  J_l [kg·m²], unknown to the controller, &gt; 0
 * @param linkDamping  b_l [N·m·s/rad], unknown to the controller, &ge; 0
 * @param motorInertia J_m [kg·m²], &gt; 0
 * @param motorDamping b_m [N·m·s/rad], &ge; 0
 * @param stiffness    K [N·m/rad], known to the controller, &gt; 0
 */
public record PlantParameters(double linkInertia, double linkDamping, double motorInertia,
                              double motorDamping, double stiffness) {

    public PlantParameters {
        Checks.positive("plant.link_inertia", linkInertia);
        Checks.nonNegative("plant.link_damping", linkDamping);
        Checks.positive("plant.motor_inertia", motorInertia);
        Checks.nonNegative("plant.motor_damping", motorDamping);
        Checks.positive("plant.stiffness", stiffness);
    }

    /** The elastic (anti-phase) mode of the free plant: omega_e = sqrt(K (1/J_m + 1/J_l)) [rad/s]. */
    public double elasticFrequency() {
        return Math.sqrt(stiffness * (1.0 / motorInertia + 1.0 / linkInertia));
    }
}
