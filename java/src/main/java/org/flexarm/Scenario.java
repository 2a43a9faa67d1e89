package org.flexarm;

import java.util.regex.Pattern;

/**
 * A complete, validated scenario: the plant, the controller, the reference, the grid and the
 * initial state. The constructor enforces the cross-field rules of the schema's {@code x-rules};
 * each component record enforces its own ranges.
 */
public record Scenario(String name, String description, PlantParameters plant, Gains gains,
                       Adaptation adaptation, InitialState initial, Reference reference, SimSettings sim) {

    /** The pattern a scenario name must match. */
    public static final Pattern NAME_PATTERN = Pattern.compile("^[A-Za-z0-9_][A-Za-z0-9_.-]*$");

    /** The schema's rule: at least this many RK4 steps per elastic period. */
    public static final int STEPS_PER_ELASTIC_PERIOD = 20;

    public Scenario {
        if (name == null) {
            throw new ScenarioException("name", "must be a string", "got null");
        }
        if (!NAME_PATTERN.matcher(name).matches()) {
            throw new ScenarioException("name", "must match " + NAME_PATTERN.pattern(), "got \"" + name + "\"");
        }
        if (description == null) {
            throw new ScenarioException("description", "must be a string", "got null");
        }
        requireNonNull("plant", plant);
        requireNonNull("controller", gains);
        requireNonNull("adaptation", adaptation);
        requireNonNull("initial", initial);
        requireNonNull("reference", reference);
        requireNonNull("sim", sim);

        if (!(initial.jHat() >= adaptation.jMin() && initial.jHat() <= adaptation.jMax())) {
            throw new ScenarioException("initial.J_hat", "must lie in adaptation.J_bounds",
                    "got " + Checks.fmt(initial.jHat()) + ", bounds [" + Checks.fmt(adaptation.jMin()) + ", "
                            + Checks.fmt(adaptation.jMax()) + "]");
        }
        if (!(initial.bHat() >= adaptation.bMin() && initial.bHat() <= adaptation.bMax())) {
            throw new ScenarioException("initial.b_hat", "must lie in adaptation.b_bounds",
                    "got " + Checks.fmt(initial.bHat()) + ", bounds [" + Checks.fmt(adaptation.bMin()) + ", "
                            + Checks.fmt(adaptation.bMax()) + "]");
        }
        double omega = plant.elasticFrequency();
        double dtMax = 2.0 * Math.PI / (STEPS_PER_ELASTIC_PERIOD * omega);
        if (!(sim.dt() <= dtMax)) {
            throw new ScenarioException("sim.dt",
                    "must resolve the elastic mode (dt <= 2 pi / (20 omega_e))",
                    "got " + sim.dt() + ", omega_e = " + omega + " rad/s allows dt <= " + dtMax);
        }
        if (sim.hasDeflectionLimit()) {
            double deflection = Math.abs(initial.theta() - initial.q());
            if (deflection > sim.maxDeflection()) {
                throw new ScenarioException("limits.max_deflection", "exceeded by initial.state",
                        "|theta - q| = " + Checks.fmt(deflection) + " > " + Checks.fmt(sim.maxDeflection()));
            }
        }
    }

    private static void requireNonNull(String key, Object value) {
        if (value == null) {
            throw new ScenarioException(key, "is required");
        }
    }
}
