package org.flexarm;

/**
 * Adaptation law gains and projection intervals (§5).
 *
 * @param gammaJ adaptation gain of J_hat, &ge; 0 (0 freezes the estimate)
 * @param gammaB adaptation gain of b_hat, &ge; 0
 * @param jMin   lower projection bound of J_hat, &gt; 0
 * @param jMax   upper projection bound of J_hat, &ge; jMin
 * @param bMin   lower projection bound of b_hat, &ge; 0
 * @param bMax   upper projection bound of b_hat, &ge; bMin
 */
public record Adaptation(double gammaJ, double gammaB, double jMin, double jMax, double bMin, double bMax) {

    public Adaptation {
        Checks.nonNegative("adaptation.gamma_J", gammaJ);
        Checks.nonNegative("adaptation.gamma_b", gammaB);
        checkBounds("adaptation.J_bounds", jMin, jMax, true);
        checkBounds("adaptation.b_bounds", bMin, bMax, false);
    }

    private static void checkBounds(String key, double lo, double hi, boolean strictlyPositive) {
        if (!Double.isFinite(lo) || !Double.isFinite(hi)) {
            throw new ScenarioException(key, "entries must be finite", "got [" + lo + ", " + hi + "]");
        }
        String got = "got [" + Checks.fmt(lo) + ", " + Checks.fmt(hi) + "]";
        if (strictlyPositive && !(lo > 0.0)) {
            throw new ScenarioException(key, "min must be > 0", got);
        }
        if (!strictlyPositive && !(lo >= 0.0)) {
            throw new ScenarioException(key, "min must be >= 0", got);
        }
        if (!(lo <= hi)) {
            throw new ScenarioException(key, "min must be <= max", got);
        }
    }

    /** J_hat clamped to [jMin, jMax] (NaN stays NaN). */
    public double clampJ(double v) {
        return Math.min(Math.max(v, jMin), jMax);
    }

    /** b_hat clamped to [bMin, bMax] (NaN stays NaN). */
    public double clampB(double v) {
        return Math.min(Math.max(v, bMin), bMax);
    }
}
