package org.flexarm;

import java.util.LinkedHashMap;
import java.util.Map;

/**
 * The summary of a run (SEMANTICS.md, "Outputs"), written as summary.json.
 *
 * @param status      how the run ended
 * @param reason      why it stopped; empty when it finished
 * @param stopTime    time of the failing sample, or t_N
 * @param steps       samples − 1
 * @param rmsError    sqrt(mean of error_k² over the samples)
 * @param maxAbsError max |error_k|
 * @param jHatFinal   J_hat of the last sample
 * @param bHatFinal   b_hat of the last sample
 * @param qFinal      q of the last sample
 * @param qDotFinal   q_dot of the last sample
 * @param thetaFinal  theta of the last sample
 * @param thetaDotFinal theta_dot of the last sample
 */
public record Summary(Status status, String reason, double stopTime, int steps, double rmsError,
                      double maxAbsError, double jHatFinal, double bHatFinal, double qFinal,
                      double qDotFinal, double thetaFinal, double thetaDotFinal) {

    /** Summarises a trace; the mean square uses compensated (Neumaier) summation. */
    public static Summary of(Trace trace) {
        int n = trace.size();
        int err = Trace.Column.ERROR.ordinal();
        double sum = 0.0;
        double comp = 0.0;
        double maxAbs = 0.0;
        for (int k = 0; k < n; k++) {
            double e = trace.raw(err, k);
            double sq = e * e;
            double t = sum + sq;
            if (Math.abs(sum) >= Math.abs(sq)) {
                comp += (sum - t) + sq;
            } else {
                comp += (sq - t) + sum;
            }
            sum = t;
            maxAbs = Math.max(maxAbs, Math.abs(e));
        }
        int last = n - 1;
        return new Summary(trace.status(), trace.reason(), trace.stopTime(), trace.steps(),
                Math.sqrt((sum + comp) / n), maxAbs,
                trace.value(Trace.Column.J_HAT, last), trace.value(Trace.Column.B_HAT, last),
                trace.value(Trace.Column.Q, last), trace.value(Trace.Column.Q_DOT, last),
                trace.value(Trace.Column.THETA, last), trace.value(Trace.Column.THETA_DOT, last));
    }

    /** JSON has no NaN or infinity: a non-finite figure is written as null (SEMANTICS.md "Outputs"). */
    private static Double finiteOrNull(double v) {
        return Double.isFinite(v) ? v : null;
    }

    /** The fields under their summary.json names, in the order of SEMANTICS.md. */
    public Map<String, Object> toMap() {
        Map<String, Object> m = new LinkedHashMap<>();
        m.put("status", status.wireName());
        m.put("reason", reason);
        m.put("stop_time", finiteOrNull(stopTime));
        m.put("steps", steps);
        m.put("rms_error", finiteOrNull(rmsError));
        m.put("max_abs_error", finiteOrNull(maxAbsError));
        m.put("J_hat_final", finiteOrNull(jHatFinal));
        m.put("b_hat_final", finiteOrNull(bHatFinal));
        m.put("q_final", finiteOrNull(qFinal));
        m.put("q_dot_final", finiteOrNull(qDotFinal));
        m.put("theta_final", finiteOrNull(thetaFinal));
        m.put("theta_dot_final", finiteOrNull(thetaDotFinal));
        return m;
    }
}
