package org.flexarm;

import java.util.Arrays;
import java.util.Objects;

/**
 * The sampled trajectory of a run, one sample per grid point t_k = k·dt up to the last sample that
 * passed the stopping checks, plus how the run ended. Immutable: column accessors return copies.
 */
public final class Trace {

    /** The trace columns in CSV order: the canonical seven first, then the extra ones. */
    public enum Column {
        T("t"), Q("q"), Q_REF("q_ref"), THETA("theta"), J_HAT("J_hat"), B_HAT("b_hat"), ERROR("error"),
        Q_DOT("q_dot"), THETA_DOT("theta_dot");

        private final String header;

        Column(String header) {
            this.header = header;
        }

        /** The CSV header of the column. */
        public String header() {
            return header;
        }
    }

    private static final Column[] COLUMNS = Column.values();

    private final double[][] columns;
    private final int size;
    private final Status status;
    private final double stopTime;

    Trace(double[][] columns, int size, Status status, double stopTime) {
        if (size < 1) {
            throw new IllegalArgumentException("a trace has at least the sample at t = 0");
        }
        this.columns = columns;
        this.size = size;
        this.status = Objects.requireNonNull(status);
        this.stopTime = stopTime;
    }

    /** The number of samples (steps + 1). */
    public int size() {
        return size;
    }

    /** The number of steps taken and accepted: samples − 1. */
    public int steps() {
        return size - 1;
    }

    public Status status() {
        return status;
    }

    /** The reason the run stopped; empty for a finished run. */
    public String reason() {
        return status.reason();
    }

    /** The time of the failing sample for a stopped run, else t_N. */
    public double stopTime() {
        return stopTime;
    }

    /** One value: column c at sample k. */
    public double value(Column c, int k) {
        Objects.checkIndex(k, size);
        return columns[c.ordinal()][k];
    }

    /** A copy of one column. */
    public double[] column(Column c) {
        return Arrays.copyOf(columns[c.ordinal()], size);
    }

    public double[] t() {
        return column(Column.T);
    }

    public double[] q() {
        return column(Column.Q);
    }

    public double[] qRef() {
        return column(Column.Q_REF);
    }

    public double[] theta() {
        return column(Column.THETA);
    }

    public double[] jHat() {
        return column(Column.J_HAT);
    }

    public double[] bHat() {
        return column(Column.B_HAT);
    }

    public double[] error() {
        return column(Column.ERROR);
    }

    public double[] qDot() {
        return column(Column.Q_DOT);
    }

    public double[] thetaDot() {
        return column(Column.THETA_DOT);
    }

    /** The summary of this run. */
    public Summary summary() {
        return Summary.of(this);
    }

    /** Package-private fast access for the writers (no copy). */
    double raw(int column, int k) {
        return columns[column][k];
    }

    /** Collects samples during a run; grows by doubling up to the expected size. */
    static final class Builder {
        private static final int INITIAL_CAPACITY = 1 << 16;

        private double[][] columns;
        private int size;
        private final int expected;

        Builder(int expectedSamples) {
            this.expected = expectedSamples;
            int capacity = Math.max(1, Math.min(expectedSamples, INITIAL_CAPACITY));
            columns = new double[COLUMNS.length][capacity];
        }

        void add(double t, double[] x, double qRef) {
            if (size == columns[0].length) {
                int capacity = (int) Math.min((long) size * 2, Math.max(expected, size + 1L));
                for (int c = 0; c < columns.length; c++) {
                    columns[c] = Arrays.copyOf(columns[c], capacity);
                }
            }
            int k = size++;
            columns[0][k] = t;
            columns[1][k] = x[Dynamics.Q];
            columns[2][k] = qRef;
            columns[3][k] = x[Dynamics.THETA];
            columns[4][k] = x[Dynamics.J_HAT];
            columns[5][k] = x[Dynamics.B_HAT];
            columns[6][k] = x[Dynamics.Q] - qRef;
            columns[7][k] = x[Dynamics.Q_DOT];
            columns[8][k] = x[Dynamics.THETA_DOT];
        }

        Trace build(Status status, double stopTime) {
            if (columns[0].length != size) {
                for (int c = 0; c < columns.length; c++) {
                    columns[c] = Arrays.copyOf(columns[c], size);
                }
            }
            Trace trace = new Trace(columns, size, status, stopTime);
            columns = null;
            return trace;
        }
    }
}
