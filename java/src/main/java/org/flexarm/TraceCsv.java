package org.flexarm;

import java.io.IOException;
import java.io.Writer;
import java.nio.file.Path;

/**
 * Writes a trace as CSV: the header {@code t,q,q_ref,theta,J_hat,b_hat,error} first, then the
 * extra columns {@code q_dot,theta_dot}; one row per sample. Numbers are written with
 * {@link Double#toString(double)}, which parses back to the identical double (like {@code %.17g}).
 */
public final class TraceCsv {
    private TraceCsv() {
    }

    /** The header line, without the line break. */
    public static String header() {
        StringBuilder sb = new StringBuilder();
        for (Trace.Column c : Trace.Column.values()) {
            if (sb.length() > 0) {
                sb.append(',');
            }
            sb.append(c.header());
        }
        return sb.toString();
    }

    /** Writes the whole trace to a writer (not closed). */
    public static void write(Trace trace, Writer out) throws IOException {
        int columns = Trace.Column.values().length;
        StringBuilder row = new StringBuilder(256);
        out.write(header());
        out.write('\n');
        for (int k = 0; k < trace.size(); k++) {
            row.setLength(0);
            for (int c = 0; c < columns; c++) {
                if (c > 0) {
                    row.append(',');
                }
                row.append(trace.raw(c, k));
            }
            row.append('\n');
            out.append(row);
        }
    }

    /** Writes the trace to a file atomically (temporary file in the same folder, then renamed). */
    public static void write(Trace trace, Path file) throws IOException {
        AtomicFiles.write(file, w -> write(trace, w));
    }
}
