package org.flexarm;

/**
 * The projection operator of the adaptation law: an update rate that would push an estimate
 * further outside its interval is set to zero.
 *
 * <pre>Proj(v, r, [lo, hi]) = 0 if (v &lt;= lo and r &lt; 0) or (v &gt;= hi and r &gt; 0), else r</pre>
 */
public final class Projection {
    private Projection() {
    }

    /**
     * @param value current estimate v
     * @param rate  unprojected rate r
     * @param low   lower bound lo
     * @param high  upper bound hi
     * @return the projected rate
     */
    public static double apply(double value, double rate, double low, double high) {
        if ((value <= low && rate < 0.0) || (value >= high && rate > 0.0)) {
            return 0.0;
        }
        return rate;
    }
}
