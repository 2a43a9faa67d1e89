package org.flexarm;

/** Small validation helpers shared by the scenario records. */
final class Checks {
    private Checks() {
    }

    /** A number as a person would write it: {@code -40} rather than {@code -40.0}. */
    static String fmt(double v) {
        if (v == Math.rint(v) && Math.abs(v) < 1e15) {
            return Long.toString((long) v);
        }
        return Double.toString(v);
    }

    /** "1 entry", "3 entries". */
    static String entries(int n) {
        return n + (n == 1 ? " entry" : " entries");
    }

    static double finite(String key, double v) {
        if (!Double.isFinite(v)) {
            throw new ScenarioException(key, "must be finite", "got " + v);
        }
        return v;
    }

    static double positive(String key, double v) {
        finite(key, v);
        if (!(v > 0.0)) {
            throw new ScenarioException(key, "must be > 0", "got " + fmt(v));
        }
        return v;
    }

    static double nonNegative(String key, double v) {
        finite(key, v);
        if (!(v >= 0.0)) {
            throw new ScenarioException(key, "must be >= 0", "got " + fmt(v));
        }
        return v;
    }

    static double[] finiteAll(String key, double[] values) {
        for (int i = 0; i < values.length; i++) {
            if (!Double.isFinite(values[i])) {
                throw new ScenarioException(key, "entries must be finite", "got " + values[i] + " at index " + i);
            }
        }
        return values;
    }
}
