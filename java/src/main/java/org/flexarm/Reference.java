package org.flexarm;

import java.util.Arrays;

/**
 * The desired link trajectory, a sum of sines:
 * q_d(t) = offset + Σ a_i sin(w_i t + φ_i), with its first two time derivatives.
 *
 * <p>The arrays are copied on the way in and out, so a {@code Reference} is immutable. An empty
 * {@code phases} array means every phase is zero and is stored as zeros.
 *
 * @param amplitudes  a_i [rad]
 * @param frequencies w_i [rad/s], each &ge; 0, as many as amplitudes
 * @param phases      φ_i [rad], empty or as many as amplitudes
 * @param offset      constant added to the sum [rad]
 */
public record Reference(double[] amplitudes, double[] frequencies, double[] phases, double offset) {

    /** q_d, q_d' and q_d'' at one instant. */
    public record Sample(double q, double qDot, double qDdot) {
    }

    public Reference {
        amplitudes = Checks.finiteAll("reference.amplitudes", amplitudes.clone());
        frequencies = Checks.finiteAll("reference.frequencies", frequencies.clone());
        phases = Checks.finiteAll("reference.phases", phases.clone());
        Checks.finite("reference.offset", offset);
        int n = amplitudes.length;
        if (frequencies.length != n) {
            throw new ScenarioException("reference.frequencies", "must have the same length as amplitudes",
                    "got " + Checks.entries(frequencies.length) + ", amplitudes has " + n);
        }
        for (int i = 0; i < n; i++) {
            if (!(frequencies[i] >= 0.0)) {
                throw new ScenarioException("reference.frequencies", "entries must be >= 0",
                        "got " + Checks.fmt(frequencies[i]) + " at index " + i);
            }
        }
        if (phases.length == 0) {
            phases = new double[n];
        } else if (phases.length != n) {
            throw new ScenarioException("reference.phases", "must be empty or same length as amplitudes",
                    "got " + Checks.entries(phases.length) + ", amplitudes has " + n);
        }
    }

    /** A constant reference q_d = offset. */
    public static Reference constant(double offset) {
        return new Reference(new double[0], new double[0], new double[0], offset);
    }

    @Override
    public double[] amplitudes() {
        return amplitudes.clone();
    }

    @Override
    public double[] frequencies() {
        return frequencies.clone();
    }

    @Override
    public double[] phases() {
        return phases.clone();
    }

    /** The number of sines. */
    public int terms() {
        return amplitudes.length;
    }

    /** q_d(t). */
    public double position(double t) {
        double q = offset;
        for (int i = 0; i < amplitudes.length; i++) {
            q += amplitudes[i] * Math.sin(frequencies[i] * t + phases[i]);
        }
        return q;
    }

    /** q_d, q_d' and q_d'' at time t. */
    public Sample evaluate(double t) {
        double[] out = new double[3];
        evaluate(t, out);
        return new Sample(out[0], out[1], out[2]);
    }

    /** Writes q_d, q_d', q_d'' at time t into out[0..2] without allocating. */
    public void evaluate(double t, double[] out) {
        double q = offset;
        double qd = 0.0;
        double qdd = 0.0;
        for (int i = 0; i < amplitudes.length; i++) {
            double a = amplitudes[i];
            double w = frequencies[i];
            double arg = w * t + phases[i];
            double sn = Math.sin(arg);
            double cs = Math.cos(arg);
            q += a * sn;
            qd += a * w * cs;
            qdd -= a * w * w * sn;
        }
        out[0] = q;
        out[1] = qd;
        out[2] = qdd;
    }

    @Override
    public boolean equals(Object o) {
        return o instanceof Reference r
                && Arrays.equals(amplitudes, r.amplitudes)
                && Arrays.equals(frequencies, r.frequencies)
                && Arrays.equals(phases, r.phases)
                && Double.compare(offset, r.offset) == 0;
    }

    @Override
    public int hashCode() {
        int h = Arrays.hashCode(amplitudes);
        h = 31 * h + Arrays.hashCode(frequencies);
        h = 31 * h + Arrays.hashCode(phases);
        return 31 * h + Double.hashCode(offset);
    }

    @Override
    public String toString() {
        return "Reference[amplitudes=" + Arrays.toString(amplitudes)
                + ", frequencies=" + Arrays.toString(frequencies)
                + ", phases=" + Arrays.toString(phases)
                + ", offset=" + offset + "]";
    }
}
