package org.flexarm;

/** How a run ended. */
public enum Status {
    /** The run reached t_N. */
    OK("ok", ""),
    /** A state entry became NaN or infinite. */
    DIVERGED("diverged", "non-finite state"),
    /** |theta − q| exceeded limits.max_deflection. */
    DEFLECTION_LIMIT("deflection_limit", "|theta - q| exceeds limits.max_deflection");

    private final String wireName;
    private final String reason;

    Status(String wireName, String reason) {
        this.wireName = wireName;
        this.reason = reason;
    }

    /** The name written in summary.json, e.g. {@code deflection_limit}. */
    public String wireName() {
        return wireName;
    }

    /** The reason written in summary.json; empty for {@link #OK}. */
    public String reason() {
        return reason;
    }

    /** Whether the run stopped before t_N. */
    public boolean stopped() {
        return this != OK;
    }
}
